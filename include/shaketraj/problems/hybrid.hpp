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
#include <functional>
#include <optional>
#include <string>
#include <vector>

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
  /// The fixed point's settings (tolerance, max_iterations, PRONTO and its back end); the
  /// periodic optimum uses its PRONTO settings too.
  FixedPointOptions fixed_point;
  /// Method Optimum: its own tolerances (stationarity_tolerance, max_newton_step).
  PeriodicOptimumOptions optimum;
};

/// The fixed point of pi (Newton) that a periodic-optimum run is compared with.
struct PeriodicFixedPointComparison {
  bool available = false;                        ///< the run was `optimum` (the fixed point was computed)
  std::string status;                            ///< "converged", or why it stopped
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();  ///< its periodic start [Pa]
  double objective = 0;          ///< eq. 17 with the terminal term (the fixed-start problem's objective)
  double running_objective = 0;  ///< the same without the terminal term: the periodic optimum's functional
  int iterations = 0;            ///< period-map evaluations
  double residual = 0;           ///< ||pi(x0) - x0|| / scale
  double time_s = 0;
  /// The fixed point was found.
  bool converged() const { return status == "converged"; }
};

/// A periodic compatible trajectory of Example II, whichever the method.
struct PeriodicRun {
  PeriodicMethod method = PeriodicMethod::Newton;
  std::string status;  ///< "converged", or why it stopped
  std::string message;
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();    ///< periodic start [Pa]
  Solution<HybridPressureModel<double>> first;     ///< the optimal period from the configured initial state
  Solution<HybridPressureModel<double>> periodic;  ///< the optimal period from x0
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
  /// The method converged.
  bool converged() const { return status == "converged"; }
};

/// Solves Example II on `problem` from options.initial with options.method; the optimum
/// starts from the Newton fixed point (or, when that fails, from options.initial) and is
/// compared with it. `progress`, if set, receives one line per period-map evaluation.
PeriodicRun solvePeriodic(const HybridPeriodicProblem& problem, const PeriodicSolveOptions& options,
                          const std::function<void(const std::string&)>& progress = {});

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
  int iterations = 0;                            ///< period-map evaluations
  double time_s = 0;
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
