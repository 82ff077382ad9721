#pragma once
/// \file solution.hpp
/// What every solver of a TrackingProblem returns: the trajectory on its grid (SI units)
/// and a SolverSummary whose fields mean the same for every method (why it stopped, the
/// objective, the objective evaluations, time, the bound stretches and the worst
/// violation), with each method's own counters (its iterations among them) in its own
/// sub-struct.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/step_counters.hpp"

namespace shaketraj {

/// Why a solver stopped.
enum class SolverStatus {
  Converged,         ///< optimal to the tolerance, and every hard bound holds on the solution grid
  MaxIterations,     ///< the iteration (or evaluation) limit was reached
  LineSearchFailed,  ///< no step gave sufficient decrease
  NoDescent,         ///< the direction is not a descent direction
  IntegratorFailed,  ///< an integration failed, or the fixed-step scheme is unstable on the solution
  Infeasible,        ///< no trajectory within every hard bound was found (SolverSummary::violation says where)
  InvalidProblem,    ///< the problem or the options are not usable (message says why)
};
/// "converged", "max_iterations", "line_search_failed", "no_descent", "integrator_failed",
/// "infeasible", "invalid_problem".
const char* toString(SolverStatus s);

/// A stretch of time where a constraint is (nearly) active.
struct ActiveConstraint {
  std::string name;
  double t_begin = 0.0, t_end = 0.0;
  double min_slack = 0.0;  ///< smallest normalised slack in the stretch (negative: the bound is crossed)
  /// The bound is crossed somewhere in the stretch.
  bool violated() const { return min_slack < 0.0; }
};

/// Appends to `out` the stretches of the samples k = 0 .. n-1 of one constraint where its
/// normalised slack `slack(k)` is below `threshold`, timed by `time(k)` (samples in time order).
template <class Slack, class Time>
void appendActiveStretches(const std::string& name, std::size_t n, Slack&& slack, Time&& time, double threshold,
                           std::vector<ActiveConstraint>& out) {
  bool in = false;
  ActiveConstraint cur;
  for (std::size_t k = 0; k < n; ++k) {
    const double s = slack(k);
    if (s < threshold) {
      const double tk = time(k);
      if (!in) {
        cur = ActiveConstraint{name, tk, tk, s};
        in = true;
      }
      cur.t_end = tk;
      cur.min_slack = std::min(cur.min_slack, s);
    } else if (in) {
      out.push_back(cur);
      in = false;
    }
  }
  if (in) out.push_back(cur);
}

/// The worst crossing of a hard bound on a solution grid.
struct BoundViolation {
  std::string name;     ///< the bound, as TrackingProblem names it (e.g. "spool u <= 0.0015")
  double t = 0.0;       ///< where [s, problem time]
  double slack = 0.0;   ///< normalised slack there (negative)
  double amount = 0.0;  ///< how far past the bound, in the bound's units (SI) [> 0]
};

/// One PRONTO iteration.
struct ProntoIteration {
  int index = 0;           ///< iteration number within the whole solve
  int stage = 0;           ///< barrier continuation stage
  double epsilon = 0.0;    ///< barrier weight of the stage
  double delta = 0.0;      ///< quadratic-extension threshold of the stage (0: exact barrier)
  double cost = 0.0;       ///< cost after the iteration (including the barrier)
  double decrement = 0.0;  ///< -Dh(xi) zeta of the direction taken
  double step = 0.0;       ///< accepted step length gamma
  bool newton = false;     ///< second-order (Newton) or first-order direction
  std::string fallback;    ///< why the first-order direction was used, or where second-order terms were faded
  int projections = 0;     ///< closed-loop simulations used (line search trials)
  double time_s = 0.0;     ///< wall time of the iteration
};

/// PRONTO's own counters.
struct ProntoDetails {
  int iterations = 0;                ///< Newton (or first-order) iterations over all barrier stages: log.size()
  std::vector<ProntoIteration> log;  ///< every iteration
  double initial_cost = 0.0;         ///< cost of the first projected curve (with the barrier)
  double cost = 0.0;                 ///< final cost including the barrier
  double decrement = 0.0;            ///< last decrement -Dh(xi) zeta
  double epsilon = 0.0;              ///< barrier weight of the last stage
  double delta = 0.0;                ///< quadratic-extension threshold of the last stage (0: exact)
  int stages = 0;                    ///< barrier stages solved
  int backward_sweeps = 0;           ///< Riccati / co-state sweeps in all
  double time_forward_s = 0.0;       ///< time in the projections
  double time_backward_s = 0.0;      ///< time in the backward sweeps
  /// Steps and model evaluations of all projections and of all sweeps (CVODES steps for
  /// the continuous back end; fixed steps and model evaluations for the discrete one).
  IntegratorStats forward_stats, backward_stats;
  bool fixed_step = false;  ///< the counters are fixed steps (discrete back end)
};

/// Ipopt's own counters (direct transcription).
struct IpoptDetails {
  int iterations = 0;              ///< Ipopt's iterations
  double initial_objective = 0.0;  ///< objective at Ipopt's first iterate
  double mu = 0.0;                 ///< final barrier parameter
  double kkt_error = 0.0;          ///< final overall NLP error (scaled KKT residual)
  double primal_infeasibility = 0.0;
  double dual_infeasibility = 0.0;
  int gradient_evaluations = 0;
  int hessian_evaluations = 0;
  int line_search_trials = 0;  ///< in all
  int intervals = 0;           ///< transcription intervals
};

/// NLopt's own counters (single shooting with the adjoint gradient).
struct NloptDetails {
  int gradient_evaluations = 0;     ///< evaluations with the adjoint gradient (SolverSummary::evaluations: all)
  double projected_gradient = 0.0;  ///< largest projected gradient component at the best point
  double initial_cost = 0.0;        ///< cost of the first evaluation
  std::vector<double> costs;        ///< cost of every evaluation
  IntegratorStats forward_stats, backward_stats;
};

/// Why a solver stopped, and how it got there. The common fields mean the same for every
/// method; the method's own counters are in the sub-struct of the one that ran.
struct SolverSummary {
  std::string solver;  ///< the method that ran, e.g. "PRONTO (discrete, rk4, h = 0.001 s)"
  SolverStatus status = SolverStatus::InvalidProblem;
  std::string message;
  double objective = 0.0;  ///< tracking cost of the returned trajectory (no barrier) [cost units]
  /// Evaluations of the objective: the trajectories (or NLP points) whose cost the method
  /// computed, failed trials included. PRONTO: its projections (closed-loop simulations);
  /// Ipopt: its objective evaluations; NLopt: its cost evaluations. The method's iterations
  /// are in its sub-struct (pronto->iterations, ipopt->iterations; NLopt reports none).
  int evaluations = 0;
  double time_s = 0.0;                      ///< wall time of the solve [s]
  std::vector<ActiveConstraint> active;     ///< stretches where a bound is (nearly) active
  std::optional<BoundViolation> violation;  ///< the worst crossing of a hard bound on the grid; none: all hold
  std::optional<ProntoDetails> pronto;
  std::optional<IpoptDetails> ipopt;
  std::optional<NloptDetails> nlopt;

  /// The status is Converged.
  bool converged() const { return status == SolverStatus::Converged; }
  /// The method's iterations: PRONTO's or Ipopt's; 0 for NLopt, which reports none.
  int iterations() const { return pronto ? pronto->iterations : (ipopt ? ipopt->iterations : 0); }
  /// One line: method, status, the method's iterations and the evaluations, objective, time
  /// (and the violation, if any).
  std::string briefReport() const;
  /// Several lines: the brief report, the message, the method's iteration log and counters.
  std::string fullReport() const;
};

/// The sensitivities of an optimal trajectory to its initial state and its terminal data,
/// from the second-order LQ problem at the optimum (the period-map Jacobian and the
/// periodic-optimum Newton step need them; docs/algorithms.md#sensitivities). SI units.
/// Perturbing x0 by dx0 moves the optimum, to first order, along the closed loop
/// dx' = (A - B K_o) dx (K_o the LQ feedback), so x(T) moves by transition * dx0; a change
/// ds of the terminal co-state moves x(T) by -gramian * ds; the optimal cost changes by
/// costate0' dx0 + 1/2 dx0' riccati0 dx0.
template <int NX>
struct OptimumSensitivity {
  using MatX = Eigen::Matrix<double, NX, NX>;
  bool available = false;          ///< computed (asked for, converged, and the Newton LQ problem well posed)
  bool newton = false;             ///< the second-order terms were kept everywhere (else partly faded)
  MatX transition = MatX::Zero();  ///< Phi(T, 0) of the closed loop: d x(T) / d x0
  MatX gramian = MatX::Zero();     ///< int Phi(T,t) B R2^-1 B' Phi(T,t)' dt [state^2 per cost unit]
  Eigen::Matrix<double, NX, 1> costate0 = Eigen::Matrix<double, NX, 1>::Zero();  ///< d(optimal cost)/d x0
  MatX riccati0 = MatX::Zero();                                                  ///< d^2(optimal cost)/d x0^2
};

/// An optimal (or the last) trajectory of a TrackingProblem on the solver's grid, SI units.
template <class Model>
struct Solution {
  using State = Eigen::Matrix<double, Model::nx, 1>;
  using Input = Eigen::Matrix<double, Model::nu, 1>;
  std::vector<double> t;
  std::vector<State> x;
  std::vector<Input> u;
  std::vector<State> x_desired;
  std::vector<Input> u_desired;
  SolverSummary summary;
  /// Filled by PRONTO when ProntoOptions::sensitivity asks for it.
  OptimumSensitivity<Model::nx> sensitivity;
  /// Multiplies the states and inputs by k: a nearly linear response's optimum scaled, the
  /// warm start of the same problem with its reference scaled by k (the searches of `check`
  /// and `qualify`).
  void scaleTrajectory(double k) {
    for (State& v : x) v *= k;
    for (Input& v : u) v *= k;
  }
};

}  // namespace shaketraj
