#pragma once
/// \file online_job.hpp
/// What `shaketraj online` runs on a job (docs/online.md), for the CLI and the Python
/// package: the trial on the emulated plant and, when asked, the floor and the nominal plan
/// to compare it with.

#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/online_config.hpp"
#include "shaketraj/problems/online_trial.hpp"
#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// An online job run.
struct OnlineJobRun {
  OnlineTrialResult result;  ///< the trial
  /// With `floor`: playPlannedTrial of the plant's table (the floor) and of the planning
  /// table (the nominal plan); none when either threw, `no_floor` says why.
  std::optional<PlayedPlan> floor, nominal;
  std::string no_floor;

  /// What the CLI prints: the trial's full report, then the floor's line when there is one.
  std::string report() const;
  /// summary.json (onlineSummaryJson, with the floor and the nominal plan when there are).
  Json summary(const OnlineConfig& config) const;
  /// The command's files in `directory` (writeOnlineFiles); the paths written.
  std::vector<std::string> write(const std::string& directory, const OnlineConfig& config, bool plot) const;
};

/// The trial of `config` (its problem windowed by windowProblem, which gave `ground`):
/// eq. 13 on `ground`, then runOnlineTrial with config.online (its progress gets the trial's
/// lines, and one after each of the floor's two solves), config.plant and config.pace; with
/// `floor`, the floor and the nominal plan. Bad eq. 13 weights and settings runOnlineTrial
/// refuses are an InputError naming config.origin and the block (`prepare`, `online`).
OnlineJobRun runOnlineJob(const OnlineConfig& config, const Accelerogram& ground, bool floor);

}  // namespace shaketraj
