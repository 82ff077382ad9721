#pragma once
/// \file online_output.hpp
/// The results of `shaketraj online` (docs/online.md): trial.csv, plans.csv, summary.json
/// and the figure.

#include <string>
#include <vector>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/online_config.hpp"
#include "shaketraj/problems/online_trial.hpp"

namespace shaketraj {

/// trial.csv: one row per tick: t, u (as sent), u_ff, x_ref, the measured x, v, a, dP,
/// a_desired (a_c of eq. 13) and a_true (the emulated table's, noise-free); SI units.
std::string onlineTrialCsv(const OnlineTrialResult& r);
/// plans.csv: one row per re-plan: its times, outcome, the fit's and the solve's status,
/// iterations and times, and the estimate after it (one column per estimated parameter).
std::string onlinePlansCsv(const OnlineTrialResult& r, const OnlineOptions& options);
/// summary.json: status (completed | aborted) and why, the loop's ticks and tick times, the
/// re-plans and their times, missed deadlines, the RMS acceleration errors, the estimate at
/// the end with its standard errors, and the job's settings; with `floor` and `nominal`
/// (playPlannedTrial of the plant's and of the planning table), their errors and the
/// trial's against the floor.
Json onlineSummaryJson(const OnlineTrialResult& r, const OnlineConfig& config, const PlayedPlan* floor = nullptr,
                       const PlayedPlan* nominal = nullptr);
/// The figure: the acceleration error over time (the table's, and the measured) with the
/// re-plans marked, and each estimated parameter over the re-plans relative to the truth.
/// Returns false when gnuplot is not available.
bool plotOnlineFigure(const std::string& png_path, const OnlineTrialResult& r, const OnlineConfig& config);

/// The files of `shaketraj online` in `directory` (created if need be), each atomically:
/// trial.csv, plans.csv, summary.json (with `floor` and `nominal` when given) and, with
/// `plot`, online.png when gnuplot is there. Returns the paths written, in that order.
std::vector<std::string> writeOnlineFiles(const std::string& directory, const OnlineTrialResult& r,
                                          const OnlineConfig& config, const PlayedPlan* floor,
                                          const PlayedPlan* nominal, bool plot);

}  // namespace shaketraj
