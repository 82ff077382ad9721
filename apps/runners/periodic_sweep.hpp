#pragma once
/// \file periodic_sweep.hpp
/// The excitation-frequency sweep of `shaketraj periodic` (sweep:): Example II at each
/// frequency, for the curve a lab plans a hybrid test with: where does the table run out of
/// valve (max |u| -> u_max) or stroke (|X1| -> x0)?

#include <functional>
#include <string>
#include <vector>

#include "shaketraj/problems/hybrid.hpp"

namespace shaketraj {

/// solvePeriodicAt for each of `frequencies_hz` (same building, weights, start and method);
/// `progress`, if set, receives one line per frequency.
std::vector<PeriodicSweepPoint> runPeriodicSweep(const HybridProblemSpec& spec,
                                                 const std::vector<double>& frequencies_hz,
                                                 const PeriodicSolveOptions& options,
                                                 const std::function<void(const std::string&)>& progress = {});

}  // namespace shaketraj
