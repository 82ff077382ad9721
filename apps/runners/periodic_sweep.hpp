#pragma once
/// \file periodic_sweep.hpp
/// The excitation-frequency sweep of `shaketraj periodic` (sweep:): Example II at each
/// frequency, for the curve a lab plans a hybrid test with: where does the table run out of
/// valve (max |u| -> u_max) or stroke (|X1| -> x0)?

#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/problems/hybrid.hpp"

namespace shaketraj {

/// How the sweep runs.
struct PeriodicSweepOptions {
  PeriodicSolveOptions periodic;  ///< every frequency's run (its progress: the lines of each run)
  ProgressFn progress;            ///< one line per frequency
};

/// solvePeriodicAt for each of `frequencies_hz` (same building, weights, start and method).
std::vector<PeriodicSweepPoint> runPeriodicSweep(const HybridProblemSpec& spec,
                                                 const std::vector<double>& frequencies_hz,
                                                 const PeriodicSweepOptions& options);

}  // namespace shaketraj
