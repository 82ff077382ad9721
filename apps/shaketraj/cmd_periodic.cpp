// shaketraj periodic <config.yaml>: the periodic compatible trajectory of the table's
// pressures for hybrid simulation (paper Example II), with its CSV, summary.json and Fig. 5.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "runners/periodic_sweep.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/periodic_config.hpp"
#include "shaketraj/io/periodic_output.hpp"

namespace shaketraj::cli {

void registerPeriodic(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("periodic", "Periodic compatible trajectory for hybrid simulation (paper Example II)");
  struct Args {
    std::string config, output_dir, method;
    bool quiet = false, no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config, "YAML job: table, building, excitation, weights, bounds, periodic, output")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_option("-m,--method", args->method, "Override periodic.method: newton, picard or optimum");
  cmd->add_flag("-q,--quiet", args->quiet, "No per-iteration progress on stderr");
  cmd->add_flag("--no-plot", args->no_plot, "Skip the figures");
  cmd->callback([args, &exit_code]() {
    PeriodicConfig config = loadPeriodicConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    if (!args->method.empty()) {
      const auto m = periodicMethodFromString(args->method);
      if (!m)
        throw InputError("", 0, "--method",
                         "unknown method '" + args->method + "'; expected: newton, picard or optimum");
      config.method = *m;
    }
    const HybridPeriodicProblem problem(config.problem);
    std::fprintf(stderr, "periodic: %s, T = %.6g s, table %s, start [%g, %g] Pa\n", toString(config.method),
                 problem.period(), config.table.name.empty() ? "(unnamed)" : config.table.name.c_str(),
                 config.initial(0), config.initial(1));
    ProgressFn progress;
    if (!args->quiet) progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    config.progress = progress;

    const PeriodicRun run = solvePeriodic(problem, config);

    const std::filesystem::path dir(config.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string csv = (dir / "periodic.csv").string(), json = (dir / "summary.json").string(),
                      png = (dir / "fig5.png").string();
    writeFileAtomically(csv, periodicTrajectoryCsv(problem, run));
    const bool plotted = !args->no_plot && plotPeriodicFigure(png, problem, run);
    writeFileAtomically(json, periodicSummaryJson(problem, run, config).dump());

    std::fputs(formatPeriodicSummary(problem, run).c_str(), stdout);
    std::printf("wrote       %s\n", csv.c_str());
    std::printf("wrote       %s\n", json.c_str());
    if (plotted)
      std::printf("wrote       %s\n", png.c_str());
    else if (!args->no_plot)
      std::printf("no figure   (gnuplot is not available)\n");
    if (config.sweep) {
      PeriodicSweepOptions so;
      so.periodic = config;
      so.periodic.progress = nullptr;  // one line per frequency, not per period
      so.progress = progress;
      const auto sweep = runPeriodicSweep(config.problem, config.sweep->frequencies_hz, so);
      const std::string scsv = (dir / "sweep.csv").string(), spng = (dir / "sweep.png").string();
      writeFileAtomically(scsv, periodicSweepCsv(sweep));
      std::printf("wrote       %s\n", scsv.c_str());
      if (!args->no_plot && plotPeriodicSweep(spng, sweep, config.problem.u_max))
        std::printf("wrote       %s\n", spng.c_str());
    }
    if (!run.converged()) {
      std::fprintf(stderr, "shaketraj: numerical failure: no periodic trajectory: %s%s%s\n", toString(run.status),
                   run.message.empty() ? "" : ": ", run.message.c_str());
      // the diagnosis when the valve cannot supply the motion at all (docs/hybrid.md)
      const ValveFlowDemand demand = hybridFlowDemand(config.problem);
      if (config.problem.pressure_bounds && demand.exceeded())
        std::fprintf(stderr,
                     "shaketraj: the excitation asks more oil than the valve passes: %s; lower the excitation "
                     "(excitation.w0 or Omega) or raise bounds.u_max or the table's Ps\n",
                     demand.report().c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
