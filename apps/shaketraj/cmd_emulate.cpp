// shaketraj emulate <job.yaml>: a trial played on a model table and recorded as a lab records
// it (docs/identification.md): measured.csv (t, u, x, a[, dP]) for `identify`.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/emulate_config.hpp"
#include "shaketraj/io/identify_config.hpp"

namespace shaketraj::cli {

void registerEmulate(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("emulate", "Play a drive on a model table and record the trial (no hardware)");
  struct Args {
    std::string config, output_dir;
    long noise_seed = -1;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config, "YAML job: table, drive, servo, noise, output")->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_option("--noise-seed", args->noise_seed, "Override noise.seed (a non-negative whole number)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([args, &exit_code]() {
    EmulateConfig config = loadEmulateConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    if (args->noise_seed >= 0) config.emulation.seed = static_cast<std::uint64_t>(args->noise_seed);
    std::vector<double> u_ff, x_ref;
    emulateDrive(config, u_ff, x_ref);
    MeasuredTrial trial;
    try {
      trial = emulateTrial(config.table.params, u_ff, x_ref, config.emulation);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "shaketraj: numerical failure: %s\n", e.what());
      exit_code = kNumericalFailure;
      return;
    }
    const std::filesystem::path dir(config.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string csv = (dir / "measured.csv").string();
    writeFileAtomically(csv, measuredTrialCsv(trial));
    double peak_x = 0, peak_a = 0, peak_u = 0;
    for (std::size_t k = 0; k < trial.size(); ++k) {
      peak_u = std::max(peak_u, std::abs(trial.u[k]));
      peak_x = std::max(peak_x, std::abs(trial.channel(TrialChannel::x)[k]));
      peak_a = std::max(peak_a, std::abs(trial.channel(TrialChannel::a)[k]));
    }
    std::printf(
        "emulate: %zu samples at %.6g s on %s: peak |u| %.4g m (%.3g %% of u_max), |x| %.4g m, |a| %.4g m/s^2\n",
        trial.size(), trial.dt, config.table.name.empty() ? "(unnamed)" : config.table.name.c_str(), peak_u,
        100.0 * peak_u / config.table.params.u_max, peak_x, peak_a);
    std::printf("wrote       %s\n", csv.c_str());
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
