#pragma once
/// \file pronto_options.hpp
/// Settings of PRONTO (docs/algorithms.md#pronto): the driver's, shared by both back ends,
/// and each back end's own. Defaults suit the table problems of docs/problems.md.

#include <string>

#include "shaketraj/core/barrier.hpp"
#include "shaketraj/core/progress.hpp"
#include "shaketraj/solvers/integrator.hpp"

namespace shaketraj {

/// The PRONTO driver: the barrier continuation, Newton with the first-order fallback,
/// Armijo on the projected curve and the stopping test (solvers/pronto_driver.hpp).
struct ProntoOptions {
  int max_iterations = 100;           ///< Newton iterations per barrier stage
  double tolerance = 1e-8;            ///< stop when the decrement -Dh(xi) zeta is below this [cost units]
  double relative_tolerance = 1e-12;  ///< ... or below this times the cost [-]
  /// Use the second-order terms (cost + co-state x dynamics Hessians); off: Gauss-Newton
  /// (first-order) directions only.
  bool newton = true;
  /// On a cold start (no warm start: the first curve is the projection of the desired
  /// curve), the first this-many iterations take the first-order direction. Far from the
  /// optimum the residuals, and with them the co-states, are large: the Newton terms
  /// (co-state x dynamics Hessians) then describe the cost worse than the Gauss-Newton
  /// model does, and the first Newton step lands further from the optimum. 0: Newton from
  /// the start. Default 1.
  int cold_start_first_order = 1;
  /// A barrier stage that solves the last one again with a steeper extension (it ended
  /// outside a bound; BarrierContinuation::steepened) takes this many first-order iterations
  /// first. Its first curve lies in the extension, whose curvature has just grown
  /// 1 / infeasible_delta_factor^2-fold: the co-states carry the extension's force there, and
  /// the Newton terms (co-state x dynamics Hessians) model the cost worse than the
  /// Gauss-Newton model, which has the extension's curvature exactly. On El Centro x 2.5
  /// (10 s, the spool bound active) every such Newton LQ problem broke down and was tried
  /// twice more, damped, before the first-order one was taken: at 1, the cold start takes 15
  /// backward sweeps instead of 18, a warm start from the optimum at 1 % less 9 instead of 14,
  /// with the same iterations and optimum; the continuous back end on 1.5-3.5 s of it 68
  /// projections instead of 179. El Centro x 3 on 200 mm of stroke takes 52 iterations
  /// instead of 42 (docs/algorithms.md#bounds). 0: Newton at once.
  int resolve_first_order = 1;
  double armijo_alpha = 0.4;            ///< sufficient-decrease fraction of Armijo's test
  double armijo_beta = 0.7;             ///< step reduction factor of the backtracking
  int armijo_max = 25;                  ///< backtracking steps at most
  double regulator_weight_scale = 1.0;  ///< projection regulator weights = scale x (Q, R) of the problem
  /// Where the input Hessian of the LQ problem, R + lambda f_uu, falls below
  /// newton_blend_high x R, the second-order terms of the dynamics are faded out
  /// continuously, entirely below newton_blend_low x R (the spool crossing the orifice
  /// area blend near u = 0, where f_uu is large). The discrete back end compares a step's
  /// Hessian over its end input with that input's share of the step's input cost, R h / 3.
  double newton_blend_low = 0.1;
  double newton_blend_high = 0.5;  ///< see newton_blend_low
  /// A Newton LQ problem that breaks down (its Riccati solution escapes, an input Hessian
  /// is not positive definite) is solved again with its second-order terms multiplied by
  /// newton_damping, up to newton_damping_steps times (0: first order at once); if it
  /// still breaks down the iteration takes the first-order direction.
  double newton_damping = 0.5;
  int newton_damping_steps = 2;  ///< see newton_damping
  /// Take the last Newton step (the one whose decrement is below the tolerance) even when
  /// the projected cost does not decrease: that far down the cost difference is the
  /// back end's accuracy, and rejecting the step leaves the iterate a full step less
  /// accurate in directions where the cost is flat. Off by default.
  bool accept_final_newton_step = false;
  BarrierOptions barrier;  ///< the bounds' barrier and its continuation
  /// After convergence, compute the sensitivities of the optimum to its initial state and
  /// terminal data (Solution::sensitivity; the periodic drivers need them). Off by default.
  bool sensitivity = false;
  /// One line per iteration, per barrier stage and per retry of solvePronto.
  ProgressFn progress;
};

/// The back end that integrates the problem for the driver.
enum class ProntoBackend {
  Discrete,    ///< the problem discretised on a fixed grid first, then optimised exactly (the default)
  Continuous,  ///< the continuous-time problem, integrated by CVODES
};
/// "discrete", "continuous".
const char* toString(ProntoBackend b);

/// The discrete back end (solvers/pronto_discrete.hpp): a fixed grid, one RK4 step per
/// interval, the input linear over each step.
struct DiscreteBackendOptions {
  /// Target step [s]; the horizon is split into equal steps of about this length, aligned
  /// with the reference's period when the problem gives one (discreteSteps). Example I
  /// uses 2 ms (SeismicSolverOptions).
  double step = 1e-3;
  /// A decrement below this fraction of the cost that no step can realise is taken as
  /// converged to rounding (sums of N step costs carry about N x 1e-16 relative error).
  double accuracy_floor = 1e-11;
  /// The regulator that projects the first curve from the Jacobians of a second-order
  /// Taylor step, A = I + hF + (hF)^2/2, B = hG + h^2 F G/2 (F, G = f_x, f_u at the step's
  /// start), instead of the step's own Jacobians: any stabilising gain defines a
  /// projection, and the later regulators are exact. On by default.
  bool taylor_first_regulator = true;
  /// A solve that stops short of convergence for a reason a finer grid can remove (no
  /// descent, a failed line search, an RK4 step outside its stability region; near a
  /// chamber pressure limit the flow is stiff) is repeated with the step halved, at most
  /// this many times; the summary's message says so. 0: never.
  int max_step_halvings = 2;
};

/// The continuous back end (solvers/pronto_continuous.hpp): CVODES projections (forward)
/// and Riccati / co-state sweeps (backward).
///
/// The defaults are a planning accuracy: on the whole El Centro record the objective is
/// within 1.0e-6 of the grid-converged one in 2.4 s of CPU (docs/performance.md). reference()
/// gives the tight settings that cross-checks compare with.
struct ContinuousBackendOptions {
  double grid_dt = 1e-3;  ///< output grid of the solution, and first-curve sampling [s]
  /// Projections (the nonlinear simulations): their accuracy sets the noise floor of the
  /// cost and of the decrement (accuracy_floor). Default rtol = atol = 1e-6.
  IntegratorOptions integrator{IntegratorOptions::Method::BDF, 1e-6, 1e-6, 1000000, 0.0};
  /// Backward sweeps (Riccati, co-state): they shape the direction, whose decrement the
  /// projection measures; the direction only has to be good enough for Newton's rate at
  /// the projections' accuracy. Default rtol = atol = 1e-5.
  IntegratorOptions backward_integrator{IntegratorOptions::Method::BDF, 1e-5, 1e-5, 1000000, 0.0};
  double quadrature_scale = 1e-6;  ///< nominal magnitude of the cost quadratures for their absolute tolerance
  /// A decrement below this fraction of the cost that no step can realise is taken as
  /// converged to the accuracy of the projections; 0 (the default): 10 x integrator.rtol.
  double accuracy_floor = 0.0;
  /// The accuracy floor in effect: accuracy_floor, or 10 x integrator.rtol when it is 0.
  double effectiveAccuracyFloor() const { return accuracy_floor > 0.0 ? accuracy_floor : 10.0 * integrator.rtol; }
  /// The sensitivities of the optimum (ProntoOptions::sensitivity) are integrated with these.
  IntegratorOptions sensitivity_integrator{IntegratorOptions::Method::BDF, 1e-10, 1e-10, 1000000, 0.0};

  /// A solve that stops short of convergence for a reason tighter integration can remove
  /// (no descent, a failed line search, an integrator failure; near an active bound under
  /// the exact barrier the default sweeps are too loose for the line search) is repeated
  /// with every tolerance multiplied by `tightening`, at most this many times; the
  /// summary's message says so. 0: never.
  int max_tightenings = 2;
  double tightening = 0.01;  ///< factor on the tolerances at each repeat (see max_tightenings)

  /// The tight settings of a reference solve: projections at rtol = atol = 1e-10, sweeps
  /// at 1e-8 (accuracy floor 1e-9 of the cost); about 7 x the default's time.
  static ContinuousBackendOptions reference() {
    ContinuousBackendOptions o;
    o.integrator.rtol = o.integrator.atol = 1e-10;
    o.backward_integrator.rtol = o.backward_integrator.atol = 1e-8;
    return o;
  }
};

/// PRONTO with its back end: what solvePronto (solvers/pronto.hpp) takes.
struct ProntoSolverOptions {
  ProntoOptions driver;                             ///< the driver
  ProntoBackend backend = ProntoBackend::Discrete;  ///< which back end integrates
  DiscreteBackendOptions discrete;                  ///< its settings, when Discrete
  ContinuousBackendOptions continuous;              ///< its settings, when Continuous
};

}  // namespace shaketraj
