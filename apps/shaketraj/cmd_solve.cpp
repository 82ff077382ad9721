// shaketraj solve <config.yaml>: the table trajectory compatible with an accelerogram
// (paper Example I), with its CSV, summary.json and Fig. 3.
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/seismic_output.hpp"
#include "shaketraj/io/solve_config.hpp"

namespace shaketraj::cli {

void registerSolve(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("solve", "Compatible table trajectory for an accelerogram (paper Example I)");
  struct Args {
    std::string config, output_dir;
    bool quiet = false, no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config, "YAML job: table, record, prepare, weights, bounds, solver, output")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_flag("-q,--quiet", args->quiet, "No per-iteration progress on stderr");
  cmd->add_flag("--no-plot", args->no_plot, "Skip the figure");
  cmd->callback([args, &exit_code]() {
    SolveConfig config = loadSolveConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    const Accelerogram rec = readRecord(config.record);
    warnAboutUnits(rec);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    const Accelerogram ground = windowProblem(config, rec);
    std::unique_ptr<ConsistentMotion> motion;
    try {
      motion = std::make_unique<ConsistentMotion>(ground, config.motion);
    } catch (const std::invalid_argument& e) {
      throw InputError(config.origin, 0, "prepare", e.what());
    }
    const auto& w = *config.problem.record_window;
    std::fprintf(stderr, "solve: %s, window [%g, %g] s (from rest at %g s to %g s), table %s\n", rec.source.c_str(),
                 w[0], w[1], config.problem.t_begin, config.problem.t_end,
                 config.table.name.empty() ? "(unnamed)" : config.table.name.c_str());
    if (!args->quiet)
      config.solver.setProgress([](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });

    const SeismicResult result = solveSeismic(*motion, config.problem, config.solver);
    const SolverSummary& s = result.solution.summary;

    const std::filesystem::path dir(config.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string csv = (dir / "trajectory.csv").string(), json = (dir / "summary.json").string(),
                      png = (dir / "fig3.png").string();
    // The figure (its spectra and gnuplot) runs beside the writing of the other files.
    std::future<bool> figure;
    if (!args->no_plot)
      figure =
          std::async(std::launch::async, [&result, &config, &png] { return plotSeismicFigure(png, result, config); });
    writeFileAtomically(csv, seismicTrajectoryCsv(result, config.problem.t_begin));
    std::vector<std::string> drive_files;
    // A drive is written only for a solution that converged within every bound: a lab sends
    // it to the valve.
    if (config.drive_rate_hz && s.converged()) {
      const DriveSignal d = seismicDrive(result, *config.drive_rate_hz, config.problem.t_begin, config.drive_scaling);
      drive_files = {(dir / "drive.csv").string(), (dir / "drive.f64").string(), (dir / "drive.json").string()};
      writeDriveFiles(d, drive_files[0], drive_files[1], drive_files[2]);
    }
    writeFileAtomically(json, seismicSummaryJson(result, config).dump());
    const bool plotted = figure.valid() && figure.get();

    std::fputs(formatSeismicSummary(result, config).c_str(), stdout);
    std::printf("wrote       %s\n", csv.c_str());
    std::printf("wrote       %s\n", json.c_str());
    for (const std::string& f : drive_files) std::printf("wrote       %s\n", f.c_str());
    if (plotted)
      std::printf("wrote       %s\n", png.c_str());
    else if (!args->no_plot)
      std::printf("no figure   (gnuplot is not available)\n");
    if (config.drive_rate_hz && !s.converged()) std::printf("no drive    (the solve did not converge)\n");
    if (s.status == SolverStatus::Infeasible) {
      std::fprintf(stderr,
                   "shaketraj: infeasible: no trajectory of this table follows the record within its bounds%s%s\n",
                   s.message.empty() ? "" : ": ", s.message.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    if (!s.converged()) {
      std::fprintf(stderr, "shaketraj: numerical failure: %s stopped without converging: %s%s%s\n", s.solver.c_str(),
                   toString(s.status), s.message.empty() ? "" : ": ", s.message.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
