#pragma once
/// \file online_config.hpp
/// The `online` job (docs/online.md): the solve job's blocks (docs/config.md: table, the
/// planning model; record, prepare, weights, bounds, ends, initial_state, solver with
/// PRONTO's keys, output) plus
///
///   plant:                           # the emulated table the trial is played on (the truth)
///     table: true_table.yaml         #   a file or a mapping (with valve_tau: a spool lag)
///     noise: {fraction: 0.01, seed: 7}   # std per channel / the peak of its desired channel
///     substeps: 16                   #   RK4 steps of the table per tick
///   online:
///     rate_hz: 1024                  # loop rate [Hz]
///     kp: 0, kv: 0                   # displacement servo gains (as emulate)
///     horizon: 2                     # [s] each re-plan plans up to t + horizon
///     replan_every: 0.25             # [s]
///     latency: 0.25                  # [s] a plan takes effect this long after its data (default replan_every)
///     blend: 0.05                    # [s] the new plan takes over from the old one over this long
///     estimate: [Mt, Kl, Cd, kappa, valve_tau]   # table parameters, as identify
///     initial: {}, bounds: {}, weights: {}, fit: {max_iterations: 3}   # as identify
///     estimation_window: 4           # [s] the fit's window
///     min_estimation_window: 1       # [s] data before the first fit
///     lead_in: {seconds: 5, level: 0.05, f_min: 0.5, f_max: 40, fade: 0.5, seed: 3, fit_iterations: 20}
///     ramp_down: 0.5                 # [s] after a fault, the command to zero
///     pace: realtime                 # or fast (as fast as the threads go; for tests)
///
/// Every error is an InputError naming the file, the line and the key.

#include <string>

#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/online.hpp"
#include "shaketraj/problems/online_trial.hpp"

namespace shaketraj {

/// An online job read from YAML.
struct OnlineConfig : SolveConfig {
  TableConfig plant_table;                 ///< the emulated table (also in plant.table)
  OnlinePlant plant;                       ///< the truth, its noise and substeps
  OnlineOptions online;                    ///< the loop, the estimator and the planner
  OnlinePace pace = OnlinePace::Realtime;  ///< online.pace
};

/// Reads an online job (relative paths against its directory, or the working directory).
OnlineConfig loadOnlineConfig(const std::string& path);
/// Parses an online job's text; `origin` names it in messages and anchors relative paths.
OnlineConfig parseOnlineConfig(const std::string& yaml_text, const std::string& origin);

}  // namespace shaketraj
