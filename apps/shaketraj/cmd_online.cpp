// shaketraj online <job.yaml>: estimate the table and re-plan during one trial, beside a
// real-time loop (docs/online.md), on an emulated table: trial.csv, plans.csv, summary.json
// and the figure.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "record_args.hpp"
#include "runners/online_job.hpp"
#include "shaketraj/io/online_config.hpp"

namespace shaketraj::cli {

void registerOnline(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("online", "Estimate the table and re-plan during one trial (emulated table)");
  struct Args {
    std::string config, output_dir, pace;
    bool quiet = false, no_plot = false, floor = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config,
                  "YAML job: the solve job's blocks (table, record, prepare, weights, bounds, solver, output), plant, "
                  "online")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_option("--pace", args->pace, "Override online.pace: realtime | fast")
      ->check(CLI::IsMember({"realtime", "fast"}));
  cmd->add_flag("-q,--quiet", args->quiet, "No per-re-plan progress on stderr");
  cmd->add_flag("--no-plot", args->no_plot, "Skip the figure");
  cmd->add_flag("--floor", args->floor,
                "Also play the optimum planned on the plant's table and the nominal plan (summary.json: floor, "
                "nominal_plan)");
  cmd->callback([args, &exit_code]() {
    OnlineConfig config = loadOnlineConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    if (!args->pace.empty()) config.pace = *onlinePaceFromString(args->pace);  // one of them: checked above
    const Accelerogram rec = readRecord(config.record);
    warnAboutUnits(rec);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    const Accelerogram ground = windowProblem(config, rec);
    const auto& w = *config.problem.record_window;
    std::fprintf(
        stderr,
        "online (%s): %s, window [%g, %g] s (from rest at %g s to %g s, lead-in %g s), planned on %s, played on "
        "%s\n",
        toString(config.pace), rec.source.c_str(), w[0], w[1], config.problem.t_begin, config.problem.t_end,
        config.online.lead_in.seconds, config.table.name.empty() ? "(unnamed)" : config.table.name.c_str(),
        config.plant_table.name.empty() ? "(unnamed)" : config.plant_table.name.c_str());
    if (!args->quiet)
      config.online.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const OnlineJobRun run = runOnlineJob(config, ground, args->floor);
    if (!run.no_floor.empty()) std::fprintf(stderr, "online: no floor: %s\n", run.no_floor.c_str());
    const std::vector<std::string> written = run.write(config.output_directory, config, !args->no_plot);
    std::fputs(run.report().c_str(), stdout);
    for (const std::string& f : written) std::printf("wrote       %s\n", f.c_str());
    if (!args->no_plot && !written.back().ends_with("online.png"))
      std::printf("no figure   (gnuplot is not available)\n");
    if (!run.result.completed()) {
      std::fprintf(stderr, "shaketraj: numerical failure: online: aborted: %s\n", run.result.message.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
