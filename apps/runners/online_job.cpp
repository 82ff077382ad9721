#include "online_job.hpp"

#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>

#include "shaketraj/io/errors.hpp"
#include "shaketraj/io/online_output.hpp"
#include "shaketraj/signal/consistent_motion.hpp"

namespace shaketraj {

std::string OnlineJobRun::report() const {
  std::string out = result.fullReport();
  if (floor && nominal) {
    char b[300];
    std::snprintf(b, sizeof b,
                  "floor       %.5g m/s^2 (the plant's optimum played on it): the trial %.3f x; the nominal plan "
                  "%.3f x\n",
                  floor->rms_accel_error, result.rms_accel_error_true / floor->rms_accel_error,
                  nominal->rms_accel_error / floor->rms_accel_error);
    out += b;
  }
  return out;
}

Json OnlineJobRun::summary(const OnlineConfig& config) const {
  return onlineSummaryJson(result, config, floor ? &*floor : nullptr, nominal ? &*nominal : nullptr);
}

std::vector<std::string> OnlineJobRun::write(const std::string& directory, const OnlineConfig& config,
                                             bool plot) const {
  return writeOnlineFiles(directory, result, config, floor ? &*floor : nullptr, nominal ? &*nominal : nullptr, plot);
}

OnlineJobRun runOnlineJob(const OnlineConfig& config, const Accelerogram& ground, bool floor) {
  std::unique_ptr<ConsistentMotion> motion;
  try {
    motion = std::make_unique<ConsistentMotion>(ground, config.motion);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.origin, 0, "prepare", e.what());
  }
  OnlineJobRun run;
  try {
    run.result = runOnlineTrial(*motion, config.problem, config.online, config.plant, config.pace);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.origin, 0, "online", e.what());
  }
  if (!floor) return run;
  // the floor's lines (the trial's progress) come after each solve: a throw there stops the run
  auto play = [&](const SeismicProblemSpec& spec, const char* what) -> std::optional<PlayedPlan> {
    std::optional<PlayedPlan> p;
    try {
      p = playPlannedTrial(*motion, spec, config.online, config.plant);
    } catch (const std::exception& e) {
      run.no_floor = e.what();
      return std::nullopt;
    }
    if (config.online.progress) {
      char b[200];
      std::snprintf(b, sizeof b, "online: %s: %s, rms accel error %.5g m/s^2, %.3f s", what, toString(p->plan.status),
                    p->rms_accel_error, p->plan.time_s);
      config.online.progress(b);
    }
    return p;
  };
  SeismicProblemSpec truth = config.problem;
  truth.table = config.plant.table;
  run.floor = play(truth, "floor (the plant's optimum)");
  if (run.floor) run.nominal = play(config.problem, "nominal plan");
  if (!run.nominal) run.floor.reset();
  return run;
}

}  // namespace shaketraj
