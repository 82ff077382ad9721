#pragma once
/// \file seismic.hpp
/// Paper Example I (eq. 14; docs/problems.md): the table trajectory compatible with an
/// accelerogram.
///
///   min 1/2 int ||x - x_d||_Q^2 + ||u - u_d||_R^2 dt + 1/2 ||x(T) - x_d(T)||_P1^2
///   s.t. the table model in (x, v, dP, sP) (paper eq. 12), |u| <= u_max, |x| <= stroke,
///        Pr <= P1, P2 <= Ps (by barrier),
/// with x_d = (x_d, v_d, Mt/Ap a_c, 0) from the consistent motion of paper eq. 13 and
/// u_d = 0. Units of the objective: those of the weights (SI); with Q in 1/m^2, 1/(m/s)^2,
/// 1/Pa^2 and R in 1/m^2 the objective is in seconds (an integral of dimensionless squares).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/solution.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/table_model.hpp"
#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/shooting.hpp"
#include "shaketraj/solvers/transcription.hpp"

namespace shaketraj {

/// Names of the bounds of Example I (prefixes of ActiveConstraint::name).
inline constexpr const char* kSeismicBoundSpool = "spool u";
inline constexpr const char* kSeismicBoundStroke = "table x";

/// Everything Example I needs besides the record.
struct SeismicProblemSpec {
  TableParams table;
  Eigen::Matrix4d Q = Eigen::Vector4d(1.0e4, 1.0e2, 1.0e-12, 1.0e-12).asDiagonal();  ///< state weights (SI)
  double R = 1.0e6;                                                                  ///< spool weight [1/m^2]
  Eigen::Matrix4d P1 = Eigen::Matrix4d::Zero();                                      ///< terminal weight (SI)
  /// With a spool lag (table.valve_tau > 0): the terminal weight on (x, v, dP, sP, u) of the
  /// lifted problem (problems/seismic_valve.hpp; e.g. valveTerminalWeight); none: P1 with a
  /// zero row and column for the spool.
  std::optional<Eigen::Matrix<double, 5, 5>> P1_valve;
  /// With a specimen (table.specimen has modes): the terminal weight over the specimen
  /// model's states (the spool, with a lag, and the modes included; problems/seismic_specimen.hpp,
  /// e.g. specimenTerminalWeight); none: P1 mapped by specimenWeightMap.
  std::optional<Eigen::MatrixXd> P1_specimen;
  /// With a specimen: the weight of the error of its base shear F / Ap (pressure units)
  /// relative to Q's dP entry, which weighs Mt a / Ap (problems/seismic_specimen.hpp,
  /// docs/problems.md). Default 1: the platen's and the specimen's forces alike.
  double base_shear_weight = 1.0;
  double u_max = 1.5e-3;                         ///< spool bound [m]
  double stroke = 0.245;                         ///< table displacement bound [m] (<= x0)
  bool pressure_bounds = true;                   ///< keep both chamber pressures within [Pr, Ps]
  double t_begin = 0.0;                          ///< start of the problem on the record's clock [s]
  double t_end = 0.0;                            ///< end of the problem [s]
  Eigen::Vector4d x0 = Eigen::Vector4d::Zero();  ///< initial state (equilibrium at rest)
  /// The record window inside [t_begin, t_end] [s, record time]: the span the errors and the
  /// spectra are taken over, the rest being lead-in and settle (windowSeismic). None: all of
  /// [t_begin, t_end].
  std::optional<std::array<double, 2>> record_window;
  /// The end layer [s]: the last this long of [t_begin, t_end], where the free end and the
  /// terminal weight bend the optimum, is reported apart (SeismicResult::end_layer) and left
  /// out of the window's errors. Default 0.1 s, about 4 periods of table A's oil column
  /// (docs/config.md, from rest to rest).
  double end_layer = 0.1;
};

/// Tracking errors of the achieved motion over a span of the solution grid.
struct TrackingErrors {
  double t_begin = 0.0, t_end = 0.0;                      ///< the span [s], record time
  std::size_t samples = 0;                                ///< grid points in it
  double rms_accel_error = 0, max_accel_error = 0;        ///< Ap dP/Mt - a_c [m/s^2]
  double t_max_accel_error = 0;                           ///< where the largest is [s], record time
  double rms_position_error = 0, max_position_error = 0;  ///< x - x_d [m]
};

/// The response of a flexible specimen (docs/models.md, "The specimen") on a solution grid:
/// per mode i (0-based; the outputs number them from 1) and grid point k.
struct SpecimenResponse {
  std::vector<std::vector<double>> y;          ///< relative displacement y_i [m]
  std::vector<std::vector<double>> z;          ///< relative velocity y_i' [m/s]
  std::vector<std::vector<double>> y_desired;  ///< its desired value (driven by a_c) [m]
  std::vector<std::vector<double>> z_desired;  ///< [m/s]
  std::vector<std::vector<double>> accel;      ///< absolute acceleration a + y_i'' = -(k_i y_i + c_i z_i)/m_i [m/s^2]
  /// The force between the table and the specimen, F = sum_i k_i y_i + c_i z_i, on the table
  /// (the base shear) [N].
  std::vector<double> base_shear;

  /// Number of modes (0: no specimen).
  int modes() const { return static_cast<int>(y.size()); }
};

/// Example I solved: the trajectory and the figures a lab looks at.
struct SeismicResult {
  using Model = ShaketableModel<double>;
  /// The table's trajectory: states (x, v, dP, sP) and, as u, the spool.
  Solution<Model> solution;
  /// With a spool lag (table.valve_tau > 0; problems/seismic_valve.hpp): the spool command,
  /// the drive, on the solution grid [m]; empty without one (the spool is the drive).
  std::vector<double> command;
  std::vector<double> accel_desired;  ///< a_c on the grid [m/s^2]
  /// The table's acceleration on the grid, (Ap dP + F)/Mt with F the specimen's force (0
  /// without one) [m/s^2].
  std::vector<double> accel_achieved;
  /// With a specimen: its modes' response (empty without one).
  SpecimenResponse specimen;
  /// The grid points of the record window: indices [window_first, window_last] of solution.t.
  std::size_t window_first = 0, window_last = 0;
  TrackingErrors window;     ///< over the record window, the end layer left out (unless it is all of it)
  TrackingErrors end_layer;  ///< over the end layer, the last spec.end_layer of the problem
  double max_abs_u = 0;      ///< of the drive (the command with a lag), over the whole problem [m]
  double max_abs_x = 0;      ///< over the whole problem [m]
};

/// The solver of Example I and its settings: PRONTO (the default, on its discrete back end
/// unless pronto.backend says otherwise), or one of the independent methods, Ipopt on a
/// Hermite-Simpson transcription (solvers/transcription.hpp) or NLopt single shooting with
/// the adjoint gradient (solvers/shooting.hpp).
/// The default discrete step of Example I [s].
inline constexpr double kSeismicDiscreteStep = 2e-3;
/// PRONTO's defaults with the discrete step of Example I.
inline ProntoSolverOptions seismicProntoDefaults() {
  ProntoSolverOptions o;
  o.discrete.step = kSeismicDiscreteStep;
  return o;
}

struct SeismicSolverOptions {
  /// Which method solves the problem.
  enum class Method { Pronto, Ipopt, Nlopt };
  Method method = Method::Pronto;
  /// PRONTO: the driver and its back end. The discrete step defaults to
  /// kSeismicDiscreteStep: the steps divide the record's sampling step, and the reference
  /// is linear between samples, so 2 ms keeps the objective within 5e-6 of the
  /// grid-converged one on El Centro (docs/performance.md).
  ProntoSolverOptions pronto = seismicProntoDefaults();
  /// With a spool lag (valve_tau > 0), the discrete step is at most valve_tau / this: a
  /// step that does not resolve the lag lets the optimum exploit RK4's stages with a command
  /// that zigzags from knot to knot (measured on 3 s of the synthetic record, 5 ms lag: the
  /// spool's lag equation off by 49 % at a 2 ms step, 15 % at 1 ms, below 5 % at 0.5 ms).
  double valve_lag_steps = 10.0;
  /// With a specimen, each mode's period 1/f spans at least this many steps of a fixed-step
  /// method (the discrete back end's step, Ipopt's collocation interval): the jobs refuse a
  /// mode the step does not resolve, naming the step that would (kDefaultStepsPerModePeriod,
  /// models/table_model.hpp).
  double steps_per_mode_period = kDefaultStepsPerModePeriod;
  TranscriptionOptions ipopt;  ///< Method::Ipopt
  ShootingOptions nlopt;       ///< Method::Nlopt
  /// Sends every solver's progress lines to `progress` (none: silent).
  void setProgress(const std::function<void(const std::string&)>& progress) {
    pronto.driver.progress = progress;
    ipopt.progress = progress;
    nlopt.progress = progress;
  }
};
/// "pronto", "ipopt", "nlopt".
const char* toString(SeismicSolverOptions::Method m);

/// A seismic job as the library takes it: the consistent motion's weights (eq. 13), the
/// problem (table, weights, bounds; its span and initial state set by windowSeismic), the
/// window of record time with the ground at rest around it, and the solver.
struct SeismicJob {
  ConsistentMotionOptions motion;                ///< eq. 13 weights
  SeismicProblemSpec problem;                    ///< t_begin, t_end, record_window, x0 set by windowSeismic()
  std::optional<std::array<double, 2>> window;   ///< [t_begin, t_end] of record time; none: all of it
  RestEnds ends;                                 ///< lead-in, settle and taper around the window
  std::optional<Eigen::Vector4d> initial_state;  ///< x0 [m, m/s, Pa, Pa]; none: the equilibrium at rest
  SeismicSolverOptions solver;                   ///< the method and its settings
};

/// The ground the job plays and its problem's span: windowAtRest (signal/accelerogram.hpp)
/// of `record` over job.window (default: all of it) with job.ends, returned for eq. 13
/// (ConsistentMotion) to run on. Sets job.problem.t_begin / t_end to the ground's span (the
/// lead-in's start to the settle's end), job.problem.record_window to the window, and x0 to
/// job.initial_state, or else the equilibrium at rest (the motion of eq. 13 starts at rest
/// where the ground does). Throws std::invalid_argument when the window is not inside the
/// record or the ends are invalid.
Accelerogram windowSeismic(SeismicJob& job, const Accelerogram& record);

/// The tracking problem of Example I for `motion` on `model` (both must outlive it): the
/// window [t_begin, t_end] of the record mapped to [0, T], the weights, x0 and the bounds
/// |u| <= u_max, |x| <= stroke and, if asked, Pr <= P1, P2 <= Ps as constraints.
TrackingProblem<ShaketableModel<double>> seismicProblem(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                                        const ShaketableModel<double>& model);

/// Builds the tracking problem of Example I for `motion` and solves it with the method
/// `options` selects; `warm_start` (e.g. the solution for the same record at another
/// scale) seeds PRONTO's first projection instead of the desired curve. A table with a spool
/// lag (table.valve_tau > 0) is solved on the valve model (problems/seismic_valve.hpp) by
/// PRONTO, the drive in SeismicResult::command and the warm start's u taken as both spool
/// and command; the other methods throw std::invalid_argument for it. A table carrying a
/// specimen (table.specimen has modes) is solved by solveSpecimenSeismic
/// (problems/seismic_specimen.hpp). A valve_delay is not
/// modelled: the plan is the undelayed table's (docs/models.md, "Servovalve dynamics").
SeismicResult solveSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                           const SeismicSolverOptions& options = {},
                           const Solution<ShaketableModel<double>>* warm_start = nullptr);

namespace detail {
/// The figures of a solved Example I from its trajectory and accelerations (solution,
/// command, accel_desired, accel_achieved set): the peaks, the record window's grid points,
/// its errors and the end layer's.
void finishSeismicResult(SeismicResult& result, const SeismicProblemSpec& spec);
}  // namespace detail

}  // namespace shaketraj
