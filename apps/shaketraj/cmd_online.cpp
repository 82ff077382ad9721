// shaketraj online <job.yaml>: estimate the table and re-plan during one trial, beside a
// real-time loop (docs/online.md), on an emulated table: trial.csv, plans.csv, summary.json
// and the figure.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/online_config.hpp"
#include "shaketraj/io/online_output.hpp"

namespace shaketraj::cli {

void registerOnline(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("online", "Estimate the table and re-plan during one trial (emulated table)");
  struct Args {
    std::string config, output_dir, pace;
    bool no_plot = false, floor = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config,
                  "YAML job: the solve job's blocks (table, record, prepare, weights, bounds, solver, output), plant, "
                  "online")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_option("--pace", args->pace, "Override online.pace: realtime | fast")
      ->check(CLI::IsMember({"realtime", "fast"}));
  cmd->add_flag("--no-plot", args->no_plot, "Skip the figure");
  cmd->add_flag("--floor", args->floor,
                "Also play the optimum planned on the plant's table and the nominal plan (summary.json: floor, "
                "nominal_plan)");
  cmd->callback([args, &exit_code]() {
    OnlineConfig config = loadOnlineConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    if (!args->pace.empty()) config.pace = args->pace == "fast" ? OnlinePace::Fast : OnlinePace::Realtime;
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
    std::fprintf(
        stderr,
        "online (%s): %s, window [%g, %g] s (from rest at %g s to %g s, lead-in %g s), planned on %s, played on "
        "%s\n",
        toString(config.pace), rec.source.c_str(), w[0], w[1], config.problem.t_begin, config.problem.t_end,
        config.online.lead_in.seconds, config.table.name.empty() ? "(unnamed)" : config.table.name.c_str(),
        config.plant_table.name.empty() ? "(unnamed)" : config.plant_table.name.c_str());
    OnlineTrialResult result;
    try {
      result = runOnlineTrial(*motion, config.problem, config.online, config.plant, config.pace);
    } catch (const std::invalid_argument& e) {
      throw InputError(config.origin, 0, "online", e.what());
    }

    std::optional<PlayedPlan> floor, nominal;
    if (args->floor) {
      SeismicProblemSpec truth = config.problem;
      truth.table = config.plant.table;
      try {
        floor = playPlannedTrial(*motion, truth, config.online, config.plant);
        nominal = playPlannedTrial(*motion, config.problem, config.online, config.plant);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "online: no floor: %s\n", e.what());
        floor.reset();
        nominal.reset();
      }
    }

    const std::filesystem::path dir(config.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string trial = (dir / "trial.csv").string(), plans = (dir / "plans.csv").string(),
                      json = (dir / "summary.json").string(), png = (dir / "online.png").string();
    writeFileAtomically(trial, onlineTrialCsv(result));
    writeFileAtomically(plans, onlinePlansCsv(result, config.online));
    writeFileAtomically(
        json, onlineSummaryJson(result, config, floor ? &*floor : nullptr, nominal ? &*nominal : nullptr).dump());
    const bool plotted = !args->no_plot && plotOnlineFigure(png, result, config);

    std::fputs(result.fullReport().c_str(), stdout);
    if (floor && nominal)
      std::printf(
          "floor       %.5g m/s^2 (the plant's optimum played on it): the trial %.3f x; the nominal plan %.3f x\n",
          floor->rms_accel_error, result.rms_accel_error_true / floor->rms_accel_error,
          nominal->rms_accel_error / floor->rms_accel_error);
    for (const std::string& f : {trial, plans, json}) std::printf("wrote       %s\n", f.c_str());
    if (plotted)
      std::printf("wrote       %s\n", png.c_str());
    else if (!args->no_plot)
      std::printf("no figure   (gnuplot is not available)\n");
    if (!result.completed()) {
      std::fprintf(stderr, "shaketraj: numerical failure: online: aborted: %s\n", result.message.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
