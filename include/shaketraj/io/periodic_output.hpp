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

/// The fixed point of pi (Newton) that a periodic-optimum run is compared with.
struct PeriodicFixedPointComparison {
  bool available = false;  ///< the run was `optimum` (the fixed point was computed)
  bool converged = false;
  std::string status;
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< its periodic start [Pa]
  double objective = 0;          ///< eq. 17 with the terminal term (the fixed-start problem's objective)
  double running_objective = 0;  ///< the same without the terminal term: the periodic optimum's functional
  int iterations = 0;            ///< period-map evaluations
  double residual = 0;           ///< ||pi(x0) - x0|| / scale
  double time_s = 0;
};

/// What `shaketraj periodic` computed, whichever the method.
struct PeriodicRun {
  using Solution = Pronto<HybridPeriodicProblem::Model>::Solution;
  PeriodicMethod method = PeriodicMethod::Newton;
  bool converged = false;
  std::string status;  ///< "converged", or why it stopped
  std::string message;
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< periodic start [Pa]
  Solution first;                                ///< the optimal period from the configured initial state
  Solution periodic;                             ///< the optimal period from x0
  /// objective of the periodic period: eq. 17 (fixed point), the running cost without the
  /// terminal term (optimum, periodic_optimum.hpp)
  double objective = 0;
  int iterations = 0;                        ///< period-map evaluations (fixed point) or PRONTO solves (optimum)
  std::vector<double> residuals;             ///< ||x(T) - x0|| / scale per iteration
  std::vector<double> stationarity;          ///< optimum only: ||s .* (lambda(T) - lambda(0))|| / objective
  std::vector<Eigen::Vector2d> starts;       ///< x0 per iteration [Pa]
  double contraction = 0;                    ///< observed linear rate (Picard), NaN if undefined
  double time_s = 0;                         ///< the method's wall time (optimum: without the fixed point)
  PeriodicFixedPointComparison fixed_point;  ///< optimum only
};

/// Runs the configured method on `problem` from config.initial.
PeriodicRun runPeriodic(const HybridPeriodicProblem& problem, const PeriodicConfig& config,
                        const std::function<void(const std::string&)>& progress = {});

/// The period CSV (header plus one row per grid point, 10 significant digits).
std::string periodicTrajectoryCsv(const HybridPeriodicProblem& problem, const PeriodicRun& run);

/// summary.json.
Json periodicSummaryJson(const HybridPeriodicProblem& problem, const PeriodicRun& run, const PeriodicConfig& config);

/// The human-readable summary printed by the CLI.
std::string formatPeriodicSummary(const HybridPeriodicProblem& problem, const PeriodicRun& run);

/// One frequency of a sweep.
struct PeriodicSweepPoint {
  double frequency_hz = 0;
  double table_amplitude = 0;                    ///< |X1|, the desired table displacement amplitude [m]
  bool within_stroke = true;                     ///< |X1| below the table's half stroke (else not solved)
  bool converged = false;                        ///< the fixed point was found
  std::string status;                            ///< "converged", "stroke", or why the fixed point failed
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< periodic start [Pa]
  double max_abs_u = 0;                          ///< spool amplitude of the periodic period [m]
  double max_abs_dP = 0;                         ///< differential pressure amplitude [Pa]
  double max_abs_dP_desired = 0;                 ///< of the desired dP [Pa]
  int iterations = 0;                            ///< period-map evaluations
  double time_s = 0;
};

/// Runs the configured fixed point at each frequency of config.sweep (same method,
/// building, weights and start), for the curve a lab plans a hybrid test with: where does
/// the table run out of valve (max |u| -> u_max) or stroke (|X1| -> x0)?
std::vector<PeriodicSweepPoint> runPeriodicSweep(const PeriodicConfig& config,
                                                 const std::function<void(const std::string&)>& progress = {});

/// sweep.csv: one row per frequency.
std::string periodicSweepCsv(const std::vector<PeriodicSweepPoint>& sweep);

/// The sweep PNG: max |u| (with u_max) and max |dP| against frequency. False without gnuplot.
bool plotPeriodicSweep(const std::string& png_path, const std::vector<PeriodicSweepPoint>& sweep, double u_max);

/// The Fig. 5 PNG (dP and sP, u for the first and the periodic start). False when gnuplot
/// is missing.
bool plotPeriodicFigure(const std::string& png_path, const HybridPeriodicProblem& problem, const PeriodicRun& run);

}  // namespace shaketraj
