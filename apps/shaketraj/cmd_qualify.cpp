// shaketraj qualify <job.yaml>: can this table produce a motion whose test response spectrum
// envelops this required response spectrum, and with what drive? The verdict, the limiting
// factor, the largest level that passes, and the drive (docs/qualify.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "runners/qualify_job.hpp"
#include "shaketraj/io/qualify_config.hpp"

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
    std::fprintf(stderr, "qualify: %s x %g, band %g-%g Hz, %g s motion (%g s strong), table %s\n",
                 config.rrs_description.c_str(), config.spec.level, config.spec.band[0], config.spec.band[1],
                 config.spec.duration.duration(), config.spec.duration.strong,
                 config.job.table.name.empty() ? "(unnamed)" : config.job.table.name.c_str());
    const QualificationReport rep =
        runQualifyJob(config, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    const QualificationTrial& t = rep.trial;
    const std::vector<std::string> written =
        writeQualifyFiles(config.job.output_directory, rep, config, !args->no_plot);
    std::fputs(formatQualifyReport(rep, config).c_str(), stdout);
    std::string list;
    for (const std::string& w : written)
      list += (list.empty() ? "" : ", ") + std::filesystem::path(w).filename().string();
    std::printf("wrote       %s/{%s}\n", config.job.output_directory.c_str(), list.c_str());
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
