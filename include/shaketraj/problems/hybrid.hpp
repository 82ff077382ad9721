#pragma once
/// \file hybrid.hpp
/// Paper Example II (eq. 17; docs/problems.md): periodic compatible trajectories of the table's
/// pressure states for hybrid simulation of the two-story building.
///
///   min 1/2 int_0^T ||x - x_d||_Q^2 + ||u||_R^2 dt + 1/2 ||x(T) - x_d(T)||_P1^2
///   s.t. (dP, sP)' = (f3, f4)(x1d(t), x2d(t), dP, sP, u),  |u| <= u_max,  Pr <= P1, P2 <= Ps,
///   x = (dP, sP), x_d = (dP_d(t), 0), T = 2 pi / Omega,
/// with the periodicity x(T) = x(0) met as the fixed point of pi: x0 -> x(T), by Picard or
/// Newton (periodic_fixed_point.hpp), or as the periodic optimum, start and end optimised
/// jointly, without the terminal term (periodic_optimum.hpp).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/periodic_optimum.hpp"

namespace shaketraj {

/// Everything Example II needs (SI units).
struct HybridProblemSpec {
  TableParams table;
  BuildingParams building;
  SineForce excitation;
  Eigen::Matrix2d Q = Eigen::Vector2d(1.0e-12, 1.0e-12).asDiagonal();  ///< weights on (dP, sP) [1/Pa^2]
  double R = 1.0e6;                                                    ///< spool weight [1/m^2]
  std::optional<Eigen::Matrix2d> P1;  ///< terminal weight [1/Pa^2]; none: hybridAreTerminalWeight
  double u_max = 1.5e-3;              ///< spool bound [m]
  bool pressure_bounds = true;        ///< keep both chamber pressures within [Pr, Ps]
};

/// P1 from the algebraic Riccati equation of the pressure states linearised about
/// mid-stroke at rest (x = v = 0, dP = sP = 0, u = 0), with the weights Q, R; solved on the
/// scaled system (states by Ps - Pr, input by u_max). The sP mode is uncontrollable there
/// but stable, so the stabilising solution exists.
Eigen::Matrix2d hybridAreTerminalWeight(const TableParams& table, const Eigen::Matrix2d& Q, double R);

/// The desired motion, the model and the tracking problem of Example II. Holds the model
/// the problem points to: not copyable or movable.
class HybridPeriodicProblem {
 public:
  using Model = HybridPressureModel<double>;
  explicit HybridPeriodicProblem(const HybridProblemSpec& spec);
  HybridPeriodicProblem(const HybridPeriodicProblem&) = delete;
  HybridPeriodicProblem& operator=(const HybridPeriodicProblem&) = delete;

  /// The problem over one period from x(0) = x0 = (dP0, sP0) [Pa].
  TrackingProblem<Model> problem(const Eigen::Vector2d& x0) const;

  /// The settings it was made with.
  const HybridProblemSpec& spec() const { return spec_; }
  /// The desired periodic motion.
  const HybridDesiredMotion& motion() const { return motion_; }
  /// The pressure-state model the problems use.
  const Model& model() const { return model_; }
  const Eigen::Matrix2d& P1() const { return P1_; }
  /// Period T = 2 pi / Omega [s].
  double period() const { return motion_.period(); }

 private:
  HybridProblemSpec spec_;
  HybridDesiredMotion motion_;
  Model model_;
  Eigen::Matrix2d P1_;
};

/// The ways of making the period periodic.
enum class PeriodicMethod {
  Picard,   ///< fixed point of pi by x0 <- pi(x0)
  Newton,   ///< fixed point of pi by Newton on pi(x0) - x0
  Optimum,  ///< the periodic optimum (a different problem: docs/problems.md)
};
const char* toString(PeriodicMethod m);
/// "picard", "newton", "optimum"; nullopt otherwise.
std::optional<PeriodicMethod> periodicMethodFromString(const std::string& name);

/// How solvePeriodic makes the period periodic.
struct PeriodicSolveOptions {
  PeriodicMethod method = PeriodicMethod::Newton;     ///< the method
  Eigen::Vector2d initial = Eigen::Vector2d::Zero();  ///< the first start [dP0, sP0] [Pa]
  /// Every PRONTO solve of the run (the fixed point's periods and the optimum's): back end
  /// and settings, FixedPointOptions::defaultPronto() by default; pronto.driver.progress
  /// receives PRONTO's own lines.
  ProntoSolverOptions pronto = FixedPointOptions::defaultPronto();
  /// The fixed point's iteration: methods picard and newton, and the Newton fixed point the
  /// optimum starts from.
  FixedPointSettings fixed_point;
  /// Method optimum: its iteration (stationarity_tolerance, max_newton_step, ...).
  PeriodicOptimumSettings optimum;
  /// One line per PRONTO solve of the run (per period-map evaluation, per optimum iteration).
  ProgressFn progress;
};

/// Why a periodic run stopped (the fixed point's FixedPointStatus and the optimum's
/// PeriodicOptimumStatus in one set).
enum class PeriodicStatus {
  Converged,          ///< periodic (and, for the optimum, stationary) within the tolerances
  MaxIterations,      ///< the iteration limit was reached
  SolverFailed,       ///< a PRONTO solve did not converge (message says why)
  SensitivityFailed,  ///< the LQ problem at an optimum broke down: no d pi/d x0, no co-state
  SingularJacobian,   ///< the Newton system is singular (no isolated fixed point or optimum)
  InvalidProblem,     ///< the problem does not suit the method (e.g. P1 not positive definite)
};
/// "converged", "max_iterations", "solver_failed", "sensitivity_failed",
/// "singular_jacobian", "invalid_problem".
const char* toString(PeriodicStatus s);
/// The fixed point's status as a PeriodicStatus.
PeriodicStatus periodicStatus(FixedPointStatus s);
/// The optimum's status as a PeriodicStatus (LinearisationFailed: SensitivityFailed).
PeriodicStatus periodicStatus(PeriodicOptimumStatus s);

/// The fixed point of pi that a run found (methods picard and newton) or started from
/// (method optimum: the Newton fixed point from PeriodicSolveOptions::initial).
struct PeriodicFixedPoint {
  FixedPointSummary summary;                     ///< status, the log of period-map evaluations, residual, time
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< its periodic start (the last start when not converged) [Pa]
  double objective = 0;     ///< eq. 17 of its period, the terminal term included: the problem each period solves
  double running_cost = 0;  ///< the same without the terminal term (PeriodicRun::running_cost)
  /// The observed linear rate r_k+1 / r_k (FixedPointSummary::contractionEstimate); NaN if undefined.
  double contraction = 0;
};

/// The periodic optimum a run found (method optimum).
struct PeriodicOptimum {
  PeriodicOptimumSummary summary;                    ///< status, the log of PRONTO solves, periodicity, stationarity
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  ///< the terminal target c of the last solve [Pa]
};

/// A periodic compatible trajectory of Example II. The common fields mean the same for
/// every method; each method's own figures are in its sub-struct.
struct PeriodicRun {
  PeriodicMethod method = PeriodicMethod::Newton;
  PeriodicStatus status = PeriodicStatus::InvalidProblem;  ///< of the method (optimum: of the optimum)
  std::string message;
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< periodic start [Pa]
  /// The optimal period of eq. 17 from PeriodicSolveOptions::initial (the fixed-start
  /// problem, terminal term included; paper Fig. 5 a, b).
  Solution<HybridPressureModel<double>> first;
  Solution<HybridPressureModel<double>> periodic;  ///< the period from x0
  /// The running cost of the period from x0, 1/2 int ||x - x_d||_Q^2 + ||u||_R^2 dt, without
  /// the terminal term and the barrier: the functional the methods are compared on
  /// (the periodic optimum minimises it; the fixed point's own objective, with the terminal
  /// term, is fixed_point->objective).
  double running_cost = 0;
  double periodicity = 0;     ///< ||(x(T) - x0) ./ state scale||_2 of the period from x0 [-]
  int pronto_solves = 0;      ///< PRONTO solves of the whole run (one per period-map evaluation or optimum iteration)
  int pronto_iterations = 0;  ///< PRONTO (Newton) iterations of those solves, in all
  double time_s = 0;          ///< wall time of the whole run (optimum: its fixed point included)
  /// Methods picard and newton: the fixed point found; optimum: the Newton fixed point it started from.
  std::optional<PeriodicFixedPoint> fixed_point;
  std::optional<PeriodicOptimum> optimum;  ///< method optimum only
  /// The method converged.
  bool converged() const { return status == PeriodicStatus::Converged; }
};

/// Solves Example II on `problem` from options.initial with options.method; the optimum
/// starts from the Newton fixed point (or, when that fails, from options.initial) and is
/// compared with it.
PeriodicRun solvePeriodic(const HybridPeriodicProblem& problem, const PeriodicSolveOptions& options);

/// One frequency of an excitation sweep.
struct PeriodicSweepPoint {
  double frequency_hz = 0;
  double table_amplitude = 0;  ///< |X1|, the desired table displacement amplitude [m]
  bool within_stroke = true;   ///< |X1| below the table's half stroke (else not solved)
  /// "converged", "stroke" (|X1| beyond the half stroke), "flow" (with the pressure bounds:
  /// hybridFlowDemand exceeded, no drive within u_max keeps the pressures in range), or why
  /// the method failed; for "stroke" and "flow" nothing is solved
  std::string status;
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< periodic start [Pa]
  double max_abs_u = 0;                          ///< spool amplitude of the periodic period [m]
  double max_abs_dP = 0;                         ///< differential pressure amplitude [Pa]
  double max_abs_dP_desired = 0;                 ///< of the desired dP [Pa]
  int pronto_solves = 0;                         ///< PeriodicRun::pronto_solves (0 when not solved)
  double time_s = 0;                             ///< PeriodicRun::time_s
  /// The periodic trajectory was found.
  bool converged() const { return status == "converged"; }
};

/// Whether the valve can supply the oil the desired table motion of Example II displaces
/// (docs/hybrid.md, "Where the valve runs out"). The table follows the desired floor motion
/// x(t) = X1 sin(Omega t), so a chamber must take in Ap v(t). Into a chamber the valve can
/// pass at most Q = q(Ps - Pr, u_max) (the supply land fully open, the chamber at return
/// pressure) + Kl (Ps - Pr) (the leakage from the other chamber); where Ap v(t) exceeds it,
/// the chamber's pressure must fall, and over a half period it can fall by at most Ps - Pr,
/// which releases at most Ap (x0 + |X1|) (Ps - Pr) / kappa of oil. A shortfall above that
/// holds for every drive within u_max: no trajectory keeps the chamber pressures in
/// [Pr, Ps]. (The converse is not claimed: a demand within it may still be out of reach.)
struct ValveFlowDemand {
  double peak_velocity = 0.0;   ///< Omega |X1| [m/s]
  double valve_velocity = 0.0;  ///< the largest inflow Q over Ap [m/s]
  double shortfall = 0.0;       ///< of Ap v(t) over Q, over a half period [m^3]
  double buffer = 0.0;          ///< the oil a chamber releases from Ps to Pr [m^3]
  /// The shortfall exceeds the buffer: no drive within u_max keeps the pressures in range.
  bool exceeded() const { return shortfall > buffer; }
  /// One line: the velocities, the shortfall against the buffer.
  std::string report() const;
};
/// The demand of Example II at `spec`'s excitation.
ValveFlowDemand hybridFlowDemand(const HybridProblemSpec& spec);

/// Example II at excitation frequency `frequency_hz` (the rest of `spec` as given): the
/// desired table amplitude and, when it is within the stroke, the periodic trajectory's
/// valve and pressure demand.
PeriodicSweepPoint solvePeriodicAt(const HybridProblemSpec& spec, double frequency_hz,
                                   const PeriodicSolveOptions& options);

}  // namespace shaketraj
