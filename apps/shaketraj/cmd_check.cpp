// shaketraj check <job.yaml>: will this table reproduce this record? The verdict, the
// limiting factor, and the largest scale that still passes.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/check_config.hpp"

namespace shaketraj::cli {

void registerCheck(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("check", "Feasibility verdict of a record on a table, with the largest passing scale");
  struct Args {
    std::string config, output_dir;
    bool no_search = false, no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config, "YAML job: a solve job with an optional check: block")->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_flag("--no-scale-search", args->no_search, "Only the verdict at the configured scale");
  cmd->add_flag("--no-plot", args->no_plot, "Skip the figure");
  cmd->callback([args, &exit_code]() {
    CheckConfig config = loadCheckConfig(args->config);
    if (!args->output_dir.empty()) config.job.output_directory = args->output_dir;
    if (args->no_search) config.check.scale.enabled = false;
    const Accelerogram rec = readRecord(config.job.record);
    warnAboutUnits(rec);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    windowProblem(config.job, rec);  // the window checked before any solve (checkFeasibility would find it later)
    config.check.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const FeasibilityReport rep = checkFeasibility(rec, config.job, config.check);
    const std::filesystem::path dir(config.job.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string report = formatCheckReport(rep, config);
    writeFileAtomically((dir / "spectra.csv").string(), checkSpectraCsv(rep, config));
    writeFileAtomically((dir / "report.txt").string(), report);
    const bool plotted = !args->no_plot && plotCheckSpectra((dir / "spectra.png").string(), rep, config) &&
                         plotCheckFigure((dir / "fig3.png").string(), rep, config);
    writeFileAtomically((dir / "summary.json").string(), checkSummaryJson(rep, config).dump());
    std::fputs(report.c_str(), stdout);
    std::printf("wrote       %s/{summary.json, report.txt, spectra.csv%s}\n", dir.string().c_str(),
                plotted ? ", spectra.png, fig3.png" : "");
    if (rep.verdict.factor == LimitingFactor::Solver) {
      std::fprintf(stderr, "shaketraj: numerical failure: %s\n", rep.verdict.reason.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;  // a failing verdict is a result, not an error
  });
}

}  // namespace shaketraj::cli
