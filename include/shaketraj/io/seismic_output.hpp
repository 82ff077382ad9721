#pragma once
/// \file seismic_output.hpp
/// The result files of `shaketraj solve` (paper Example I), as text the caller writes
/// atomically:
///  - trajectory.csv: `t` (record time, s); desired `x_d` [m], `v_d` [m/s], `dP_d`, `sP_d`
///    [Pa]; achieved `x`, `v`, `dP`, `sP`; spool `u` [m]; `a_desired` (a_c of eq. 13) and
///    `a_table` ((Ap dP + F) / Mt, F the specimen's force) [m/s^2]; with a spool lag also
///    `u_cmd`, the spool's command [m] (the drive); with a specimen, per mode i = 1.. its
///    displacement relative to the table `y<i>` [m] and absolute acceleration `a<i>` [m/s^2],
///    then `base_shear`, the force between the table and the specimen F [N];
///  - summary.json: why the solver stopped and the figures a lab reads (docs/config.md);
///  - a figure like the paper's Fig. 3: the table acceleration, x, u, the pressures and a
///    response-spectrum panel (docs/config.md).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/seismic.hpp"

namespace shaketraj {

/// The record window of a problem (record time [s]): its record_window, or all of it.
std::array<double, 2> recordWindow(const SeismicProblemSpec& problem);

/// The errors of a span as a JSON object: t_begin, t_end, samples, rms_accel_error,
/// max_accel_error (and its time max_accel_error_t), rms_position_error, max_position_error.
Json trackingErrorsJson(const TrackingErrors& errors);

/// The trajectory CSV (header plus one row per grid point, 10 significant digits).
std::string seismicTrajectoryCsv(const SeismicResult& result, double t_begin);

/// The peak forces of a solution: the actuator's Ap |dP| against its capacity Ap (Ps - Pr),
/// and with a specimen each mode's peak |y|, |a| and the peak base shear.
struct ForcePeaks {
  double actuator = 0.0;    ///< peak Ap |dP| [N]
  double t_actuator = 0.0;  ///< where [s, problem time]
  double capacity = 0.0;    ///< Ap (Ps - Pr) [N]
  double base_shear = 0.0;  ///< peak |F| [N]
  struct Mode {
    double displacement = 0.0;  ///< peak |y_i| [m]
    double acceleration = 0.0;  ///< peak absolute |a_i| [m/s^2]
  };
  std::vector<Mode> modes;
};
/// The peaks of `result` on `table` (its specimen's modes, if any).
ForcePeaks forcePeaks(const SeismicResult& result, const TableParams& table);
/// Sets "actuator" ({peak_force, peak_force_t (record time), capacity, ratio}) and, with a
/// specimen, "specimen" ({modes: [{mode, mass, frequency, damping, peak_relative_displacement,
/// peak_absolute_acceleration}], peak_base_shear}) in the JSON object `summary`.
void setForcePeaks(Json& summary, const ForcePeaks& peaks, const SeismicResult& result, const TableParams& table,
                   double t_begin);

/// summary.json of a solve: status, objective, iterations, time_s, errors, max |u|, the
/// actuator's peak force and, with a specimen, its peaks (setForcePeaks), active constraints
/// (record time), the iteration log and the settings used.
Json seismicSummaryJson(const SeismicResult& result, const SolveConfig& config);

/// The human-readable summary printed by the CLI.
std::string formatSeismicSummary(const SeismicResult& result, const SolveConfig& config);

/// A spectral panel given by the caller (check's): the PSA of the target and of the achieved
/// acceleration on `period`, with the tolerance band on PSA(achieved)/PSA(target) - 1.
struct FigureSpectra {
  std::vector<double> period;    ///< [s]
  std::vector<double> target;    ///< [m/s^2]
  std::vector<double> achieved;  ///< [m/s^2]
  double lower = 0.0, upper = 0.0;
  std::string target_title = "target";  ///< its legend
};

/// What the figure shows besides the solution.
struct SeismicFigureOptions {
  /// The spectral panel; none: desired vs achieved over the record window, 5 % damped,
  /// 0.02 to 5 s.
  std::optional<FigureSpectra> spectra;
  std::string status;  ///< the title's status; empty: the solver's
};

/// The Fig. 3 PNG (five stacked panels over record time). False when gnuplot is missing.
bool plotSeismicFigure(const std::string& png_path, const SeismicResult& result, const SolveConfig& config,
                       const SeismicFigureOptions& options = {});
/// The gnuplot script of that figure, writing its PNG to `output` (for tests).
std::string seismicFigureScript(const SeismicResult& result, const SolveConfig& config,
                                const SeismicFigureOptions& options, const std::string& output);

}  // namespace shaketraj
