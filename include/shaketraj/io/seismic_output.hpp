#pragma once
/// \file seismic_output.hpp
/// The result files of `shaketraj solve` (paper Example I), as text the caller writes
/// atomically:
///  - trajectory.csv: `t` (record time, s); desired `x_d` [m], `v_d` [m/s], `dP_d`, `sP_d`
///    [Pa]; achieved `x`, `v`, `dP`, `sP`; spool `u` [m]; `a_desired` (a_c of eq. 13) and
///    `a_table` (Ap dP / Mt) [m/s^2]; with a spool lag also `u_cmd`, the spool's command [m]
///    (the drive);
///  - summary.json: why the solver stopped and the figures a lab reads (docs/config.md);
///  - a figure like the paper's Fig. 3 (desired vs achieved x, v, dP, sP, and u).

#include <string>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/seismic.hpp"

namespace shaketraj {

/// The trajectory CSV (header plus one row per grid point, 10 significant digits).
std::string seismicTrajectoryCsv(const SeismicResult& result, double t_begin);

/// summary.json of a solve: status, objective, iterations, time_s, errors, max |u|,
/// active constraints (record time), the iteration log and the settings used.
Json seismicSummaryJson(const SeismicResult& result, const SolveConfig& config);

/// The human-readable summary printed by the CLI.
std::string formatSeismicSummary(const SeismicResult& result, const SolveConfig& config);

/// The Fig. 3 PNG (five stacked panels over record time). False when gnuplot is missing.
bool plotSeismicFigure(const std::string& png_path, const SeismicResult& result, const SolveConfig& config);

}  // namespace shaketraj
