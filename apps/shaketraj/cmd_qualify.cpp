// shaketraj qualify <job.yaml>: can this table produce a motion whose test response spectrum
// envelops this required response spectrum, and with what drive? The verdict, the limiting
// factor, the largest level that passes, and the drive (docs/qualify.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/qualify_config.hpp"
#include "shaketraj/io/seismic_output.hpp"

namespace shaketraj::cli {

void registerQualify(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "qualify", "Qualification to a required response spectrum: verdict, limiting factor, largest level, drive");
  struct Args {
    std::string config, output_dir;
    bool no_search = false, no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config, "YAML job: table, rrs, duration, bounds, weights, solver, output, drive")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_flag("--no-level-search", args->no_search, "Only the verdict at the configured level");
  cmd->add_flag("--no-plot", args->no_plot, "Skip the figure");
  cmd->callback([args, &exit_code]() {
    QualifyConfig config = loadQualifyConfig(args->config);
    if (!args->output_dir.empty()) config.job.output_directory = args->output_dir;
    if (args->no_search) config.options.level_search.enabled = false;
    if (config.from) {
      const Accelerogram rec = readRecord(*config.from);
      if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
      config.spec.phase_source = resampleLinear(rec, config.options.dt);
    }
    std::fprintf(stderr, "qualify: %s x %g, band %g-%g Hz, %g s motion (%g s strong), table %s\n",
                 config.rrs_description.c_str(), config.spec.level, config.spec.band[0], config.spec.band[1],
                 config.spec.duration.duration(), config.spec.duration.strong,
                 config.job.table.name.empty() ? "(unnamed)" : config.job.table.name.c_str());
    QualificationReport rep;
    try {
      rep = qualify(config.job, config.spec, config.options,
                    [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    } catch (const std::invalid_argument& e) {
      throw InputError(config.job.origin, 0, "", e.what());
    }
    const QualificationTrial& t = rep.trial;
    const std::filesystem::path dir(config.job.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string report = formatQualifyReport(rep, config);
    std::vector<std::string> written = {"summary.json", "report.txt", "trs.csv", "trajectory.csv"};
    writeFileAtomically((dir / "trs.csv").string(), qualifyTrsCsv(rep));
    writeFileAtomically((dir / "trajectory.csv").string(), seismicTrajectoryCsv(t.result, t.problem.t_begin));
    writeFileAtomically((dir / "report.txt").string(), report);
    // A drive is written only for a motion that qualifies: a lab sends it to the valve. A
    // motion that does not leaves none behind, not even an earlier run's.
    const std::string drive_files[3] = {(dir / "drive.csv").string(), (dir / "drive.f64").string(),
                                        (dir / "drive.json").string()};
    if (t.verdict.pass) {
      writeDriveFiles(seismicDrive(t.result, *config.job.drive_rate_hz, t.problem.t_begin, config.job.drive_scaling),
                      drive_files[0], drive_files[1], drive_files[2]);
      written.insert(written.end(), {"drive.csv", "drive.f64", "drive.json"});
    } else {
      for (const std::string& f : drive_files) std::filesystem::remove(f, ec);
    }
    if (!args->no_plot && plotQualifyFigure((dir / "qualify.png").string(), rep, config))
      written.push_back("qualify.png");
    writeFileAtomically((dir / "summary.json").string(), qualifySummaryJson(rep, config).dump());
    std::fputs(report.c_str(), stdout);
    std::string list;
    for (const std::string& w : written) list += (list.empty() ? "" : ", ") + w;
    std::printf("wrote       %s/{%s}\n", dir.string().c_str(), list.c_str());
    if (!t.verdict.pass)
      std::printf("no drive    (the motion does not meet the RRS at this level%s)\n",
                  rep.max_level ? "; a job at the max level would" : "");
    if (t.verdict.factor == LimitingFactor::Solver) {
      std::fprintf(stderr, "shaketraj: numerical failure: %s\n", t.verdict.reason.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;  // a failing verdict is a result, not an error
  });
}

}  // namespace shaketraj::cli
