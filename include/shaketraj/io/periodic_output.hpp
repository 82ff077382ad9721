#pragma once
/// \file periodic_output.hpp
/// The result files of `shaketraj periodic` (paper Example II), as text the caller writes
/// atomically:
///  - periodic.csv: one period at the periodic start: `t` [s]; the prescribed table motion
///    `x_table` [m], `v_table` [m/s]; desired `dP_d` [Pa]; achieved `dP`, `sP` [Pa]; spool
///    `u` [m]; and the same three for the first start: `dP_first`, `sP_first`, `u_first`;
///  - summary.json: status, method, initial_condition [dP0, sP0] (Pa), objective,
///    iterations, time_s, the iteration log (docs/hybrid.md); for method optimum also the
///    fixed point it is compared with and the differences;
///  - a figure like the paper's Fig. 5: dP and sP, and u, for the first and the periodic
///    start.

#include <string>
#include <vector>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/periodic_config.hpp"
#include "shaketraj/problems/hybrid.hpp"

namespace shaketraj {

/// The period CSV (header plus one row per grid point, 10 significant digits).
std::string periodicTrajectoryCsv(const HybridPeriodicProblem& problem, const PeriodicRun& run);

/// summary.json.
Json periodicSummaryJson(const HybridPeriodicProblem& problem, const PeriodicRun& run, const PeriodicConfig& config);

/// The human-readable summary printed by the CLI.
std::string formatPeriodicSummary(const HybridPeriodicProblem& problem, const PeriodicRun& run);

/// sweep.csv: one row per frequency.
std::string periodicSweepCsv(const std::vector<PeriodicSweepPoint>& sweep);

/// The sweep PNG: max |u| (with u_max) and max |dP| against frequency. False without gnuplot.
bool plotPeriodicSweep(const std::string& png_path, const std::vector<PeriodicSweepPoint>& sweep, double u_max);

/// The Fig. 5 PNG (dP and sP, u for the first and the periodic start). False when gnuplot
/// is missing.
bool plotPeriodicFigure(const std::string& png_path, const HybridPeriodicProblem& problem, const PeriodicRun& run);

}  // namespace shaketraj
