#pragma once
/// \file pronto_driver.hpp
/// The PRONTO loop (projection operator Newton method, Hauser 2002; docs/algorithms.md),
/// written once over an integrator back end, in the manner of Crocoddyl's solver base:
/// the driver owns the barrier continuation (core/barrier.hpp), Newton with the
/// first-order fallback, Armijo backtracking on the projected curve, the stopping test,
/// the progress lines, the bound check of the result and the summary; the back end
/// supplies the projection, the backward sweep (regulator and LQ direction) and the trial
/// steps.
///
/// A back end B (solvers/pronto_discrete.hpp, solvers/pronto_continuous.hpp) provides:
///
///     using Model = ...;
///     std::string name() const;                         // e.g. "PRONTO (discrete, rk4, h = 0.001 s)"
///     std::string setup(const TrackingProblem<Model>&, SolverSummary&);  // "" or why the problem is unusable;
///                                                       // counts its projections in evaluations, the
///                                                       // rest in the summary's pronto counters
///     ScaledProblem<Model>& scaled();                   // the driver sets the barrier weights on it
///     void firstCurve(const Solution<Model>* warm);     // eta_0: the desired curve or the warm start
///     void regulate();                                  // the projection's regulator along the curve
///     ProntoCost project();                             // P(current curve) into the trial
///     ProntoDirection direction(ProntoOrder, double w);  // backward sweep, direction zeta, Dh(xi) zeta
///                                                       // (Newton: second-order terms weighted by w)
///     ProntoCost tryStep(double gamma);                 // P(xi + gamma zeta) into the trial
///     void accept();                                    // the trial becomes the iterate (a back end
///                                                       // keeping BarrierMultipliers updates them here)
///     ProntoCost& current();                            // the iterate's cost figures
///     double accuracyFloor() const;                     // relative accuracy of its costs
///     double resolvableDecrement() const;               // relative decrement no step can verify
///                                                       // (integration noise; 0: any)
///     bool primalDual() const;                          // its barrier Hessians are primal-dual
///                                                       // (BarrierMultipliers): inexact stages
///     void output(Solution<Model>&);                    // the iterate on the output grid, SI
///     std::size_t points() const;                       // the points the bounds are checked on ...
///     double pointTime(std::size_t k) const;            // ... its times [s] ...
///     double pointSlack(std::size_t j, std::size_t k) const;  // ... and normalised slacks
///     std::string verify();                             // "" or why the result is not valid (e.g. unstable)
///     bool sensitivity(OptimumSensitivity<NX>&);        // at the iterate (ProntoOptions::sensitivity)
///
/// A back end throws IntegrationError only where no iteration can go on (the first
/// projection, a first-order sweep); a trial that fails is a non-finite cost.

#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <string>

#include "shaketraj/core/barrier.hpp"
#include "shaketraj/core/scaled_problem.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/solvers/integrator.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// The cost figures of a trajectory (scaled problem).
struct ProntoCost {
  double cost = std::numeric_limits<double>::infinity();  ///< h(xi) with the barrier
  double tracking = 0.0;                                  ///< without it
  double barrier = 0.0;  ///< integral of the unweighted barrier sum (cost = tracking + epsilon barrier)
  double min_slack = std::numeric_limits<double>::infinity();  ///< smallest normalised slack the cost saw
  /// The trajectory and its cost are finite.
  bool finite() const { return std::isfinite(cost); }
};

/// Which LQ problem the backward sweep solves.
enum class ProntoOrder {
  Newton,      ///< with the second-order terms of the dynamics (co-state x Hessians)
  FirstOrder,  ///< cost Hessians only (Gauss-Newton): always well posed for R > 0
};

/// A search direction from a backward sweep.
struct ProntoDirection {
  bool ok = false;   ///< false: the LQ problem broke down (not positive definite, escape); `why` says where
  double dh = 0.0;   ///< Dh(xi) zeta (negative for a descent direction)
  std::string why;   ///< the breakdown, when not ok
  std::string note;  ///< where the second-order terms were faded, if anywhere
};

/// The PRONTO loop over back end `Backend` (see the file comment).
template <class Backend>
class ProntoDriver {
 public:
  using Model = typename Backend::Model;

  /// The driver with `options`, on `backend` (which must outlive it).
  ProntoDriver(const ProntoOptions& options, Backend& backend) : o_(options), b_(backend) {}

  /// Solves `problem`; `warm_start` (a previous solution on any grid) seeds the first
  /// projection instead of the desired curve.
  Solution<Model> solve(const TrackingProblem<Model>& problem, const Solution<Model>* warm_start = nullptr);

 private:
  enum class StageEnd { Converged, MaxIterations, LineSearchFailed, NoDescent };
  /// The Armijo search along an iteration's direction.
  struct LineSearch {
    double gamma = 1.0;       ///< the last step length tried
    ProntoCost trial;         ///< P(xi + gamma zeta), in the back end's trial
    bool sufficient = false;  ///< Armijo's test held within armijo_max reductions (or `stop` asked for none)
  };
  /// The Newton iterations of one barrier stage: each takes computeDirection, then
  /// lineSearch, redoing a Newton step whose line search fails with the first-order
  /// direction once (the globalisation), and ends on stoppingCriteria.
  StageEnd iterateStage(const BarrierContinuation& bc, int& index, SolverSummary& sum);
  /// The iteration's direction: Newton (its LQ problem solved again with damped
  /// second-order terms when it breaks down) unless the options or the cold start ask for
  /// first order; a Newton direction that breaks down or does not descend is replaced by
  /// the first-order one. Sets log.newton and, where first order was taken or the terms
  /// were faded, log.fallback.
  ProntoDirection computeDirection(ProntoIteration& log);
  /// Armijo backtracking from gamma = 1 on the projected curve, from the iterate's cost
  /// cost0 along a direction of slope dh; with `stop` the first trial is the only one.
  LineSearch lineSearch(double dh, double cost0, bool stop, ProntoIteration& log);
  /// The stage ends after this step: the decrement -dh is below the tolerance, below the
  /// relative tolerance or the back end's resolvable decrement of the cost cost0; or, before
  /// the last barrier weight, below the stage's relative tolerance, or (primal-dual) below
  /// stage_epsilon_tolerance x epsilon strictly inside every bound.
  bool stoppingCriteria(double dh, double cost0, const BarrierContinuation& bc) const;
  void restage(const BarrierContinuation& bc, double delta_old);
  void say(const char* fmt, ...) const;

  const ProntoOptions& o_;
  Backend& b_;
  int first_order_left_ = 0;               // first-order iterations still to take ...
  const char* first_order_why_ = nullptr;  // ... and why (a cold start, a steepened stage)
  bool warm_ = false;                      // the solve started from a warm start
};

// ======================= implementation =======================

template <class Backend>
void ProntoDriver<Backend>::restage(const BarrierContinuation& bc, double delta_old) {
  ScaledProblem<Model>& S = b_.scaled();
  S.epsilon = bc.epsilon();
  S.barrier.delta = bc.delta();
  ProntoCost& c = b_.current();
  if (bc.barrierUnchanged(c.min_slack, delta_old)) {
    // Re-projecting would only reproduce the iterate and this figure.
    c.cost = c.tracking + S.epsilon * c.barrier;
  } else {
    // the same trajectory under the new barrier; a back end with integration noise can
    // land a hair outside a bound the iterate touches: it then keeps the iterate, with the
    // barrier sum of the old threshold
    if (b_.project().finite())
      b_.accept();
    else
      c.cost = c.tracking + S.epsilon * c.barrier;
  }
}

template <class Backend>
ProntoDirection ProntoDriver<Backend>::computeDirection(ProntoIteration& log) {
  bool newton = o_.newton && first_order_left_ == 0;
  if (first_order_left_ > 0) {
    --first_order_left_;
    if (o_.newton) log.fallback = first_order_why_;
  }
  ProntoDirection d;
  if (newton) {
    // A Newton LQ problem that breaks down is tried again with its second-order terms
    // damped (newton_damping, at most newton_damping_steps times), then first order.
    double weight = 1.0;
    d = b_.direction(ProntoOrder::Newton, weight);
    for (int r = 0; !d.ok && r < o_.newton_damping_steps; ++r) {
      weight *= o_.newton_damping;
      const std::string first_why = d.why;
      d = b_.direction(ProntoOrder::Newton, weight);
      if (d.ok) {
        char b[64];
        std::snprintf(b, sizeof b, "second-order terms x %.3g after: ", weight);
        d.note = b + first_why;
      } else {
        d.why = first_why;
      }
    }
    if (!d.ok) {
      newton = false;
      log.fallback = d.why;
    }
  }
  if (!newton) d = b_.direction(ProntoOrder::FirstOrder);
  if (newton && d.dh >= 0.0) {
    // not a descent direction: the Hessian is indefinite somewhere; take first order
    log.fallback = "Newton direction is not a descent direction";
    newton = false;
    d = b_.direction(ProntoOrder::FirstOrder);
  }
  if (newton && log.fallback.empty()) log.fallback = d.note;
  log.newton = newton;
  return d;
}

template <class Backend>
typename ProntoDriver<Backend>::LineSearch ProntoDriver<Backend>::lineSearch(double dh, double cost0, bool stop,
                                                                             ProntoIteration& log) {
  LineSearch ls;
  ls.trial = b_.tryStep(ls.gamma);
  log.projections += 1;
  int reductions = 0;
  while (!(ls.trial.cost <= cost0 + o_.armijo_alpha * ls.gamma * dh) && !stop) {
    if (++reductions > o_.armijo_max) break;
    ls.gamma *= o_.armijo_beta;
    ls.trial = b_.tryStep(ls.gamma);
    log.projections += 1;
  }
  ls.sufficient = reductions <= o_.armijo_max;
  return ls;
}

template <class Backend>
bool ProntoDriver<Backend>::stoppingCriteria(double dh, double cost0, const BarrierContinuation& bc) const {
  // converged also when the decrement is below what the back end's costs resolve: no line
  // search could verify a step that small
  if (-dh < o_.tolerance || -dh < o_.relative_tolerance * std::abs(cost0) ||
      -dh <= b_.resolvableDecrement() * std::abs(cost0))
    return true;
  const bool inside = b_.current().min_slack > 0.0;
  // The last weight's stage is the last stage unless its iterate lies outside a bound that a
  // steeper extension can still enforce (BarrierOptions::last_weight_outside_inexact).
  if (bc.lastWeight() && !(o_.barrier.last_weight_outside_inexact && !inside && !bc.exact() && bc.canSteepen()))
    return false;
  // Inexact stages (on a primal-dual back end, whose first step of the next stage predicts its
  // optimum): one strictly inside every bound before the last weight is followed by the next
  // weight; once the decrement is below stage_epsilon_tolerance x epsilon, that first step
  // moves further than this stage's remaining error. A stage outside a bound is solved to the
  // relative tolerance: whether, and how far, its extension steepens is judged on its optimum
  // (BarrierOptions::stage_epsilon_tolerance); a warm start's, which begins next to that
  // optimum, to warm_outside_stage_tolerance x epsilon.
  const bool inexact = b_.primalDual() && -dh < o_.barrier.stage_epsilon_tolerance * bc.epsilon();
  const bool warm_outside =
      !inside && warm_ && b_.primalDual() && -dh < o_.barrier.warm_outside_stage_tolerance * bc.epsilon();
  return -dh < o_.barrier.stage_relative_tolerance * std::abs(cost0) || (inside && inexact) || warm_outside;
}

template <class Backend>
typename ProntoDriver<Backend>::StageEnd ProntoDriver<Backend>::iterateStage(const BarrierContinuation& bc, int& index,
                                                                             SolverSummary& sum) {
  ProntoDetails& det = *sum.pronto;
  for (int it = 0; it < o_.max_iterations; ++it) {
    const auto t_it = std::chrono::steady_clock::now();
    const double cost0 = b_.current().cost;
    ProntoIteration log;
    log.index = ++index;
    log.stage = bc.stage();
    log.epsilon = bc.epsilon();
    log.delta = bc.delta();
    ProntoDirection d = computeDirection(log);
    auto finishLog = [&](double step) {
      log.step = step;
      log.cost = b_.current().cost;
      log.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_it).count();
      det.log.push_back(log);
    };
    double dh = 0.0;
    bool stop = false;
    LineSearch ls;
    // A Newton direction whose line search fails (the quadratic model is poor far from the
    // optimum) is replaced by the first-order direction once.
    for (int attempt = 0;; ++attempt) {
      dh = d.dh;
      log.decrement = -dh;
      det.decrement = -dh;
      if (!d.ok || !std::isfinite(dh) || (dh >= 0.0 && -dh > o_.tolerance)) {
        finishLog(0.0);
        sum.message = !d.ok ? "the first-order LQ problem broke down: " + d.why
                            : "the first-order direction is not a descent direction (Dh = " + std::to_string(dh) + ")";
        return StageEnd::NoDescent;
      }
      stop = stoppingCriteria(dh, cost0, bc);
      ls = lineSearch(dh, cost0, stop, log);
      if (ls.sufficient || !log.newton || attempt > 0 || -dh <= b_.accuracyFloor() * std::abs(cost0)) break;
      log.newton = false;
      log.fallback = "the Newton step failed the line search";
      d = b_.direction(ProntoOrder::FirstOrder);
    }
    if (!ls.sufficient) {
      finishLog(0.0);
      if (-dh <= b_.accuracyFloor() * std::abs(cost0)) {
        // The decrement is below what the back end resolves: the cost differences that
        // Armijo compares are at its accuracy. Converged to that accuracy.
        sum.message = "decrement " + std::to_string(-dh) + " at the accuracy of the back end";
        return StageEnd::Converged;
      }
      sum.message = "no sufficient decrease after " + std::to_string(o_.armijo_max) + " step reductions";
      return StageEnd::LineSearchFailed;
    }
    if (ls.trial.cost <= cost0 || (stop && log.newton && o_.accept_final_newton_step && ls.trial.finite())) b_.accept();
    finishLog(ls.gamma);
    say("pronto: iter %3d  cost %.12g  decrement %.3e  step %.4f  %s  sims %d  %.3fs%s%s%s", log.index, log.cost,
        log.decrement, log.step, log.newton ? "newton" : "first-order", log.projections, log.time_s,
        log.fallback.empty() ? "" : "  (", log.fallback.c_str(), log.fallback.empty() ? "" : ")");
    if (stop) {
      // said when the back end's accuracy, and no tolerance, is what stopped it
      const bool at_accuracy = -dh >= o_.tolerance && -dh >= o_.relative_tolerance * std::abs(cost0) &&
                               -dh <= b_.resolvableDecrement() * std::abs(cost0);
      if (at_accuracy) {
        char b[160];
        std::snprintf(b, sizeof b, "decrement %.3g at the accuracy of the back end (%.3g of the cost)", -dh,
                      b_.resolvableDecrement());
        sum.message = b;
      }
      return StageEnd::Converged;
    }
  }
  sum.message = "no convergence within " + std::to_string(o_.max_iterations) + " iterations";
  return StageEnd::MaxIterations;
}

template <class Backend>
void ProntoDriver<Backend>::say(const char* fmt, ...) const {
  if (!o_.progress) return;
  char b[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(b, sizeof b, fmt, args);
  va_end(args);
  o_.progress(b);
}

template <class Backend>
Solution<typename Backend::Model> ProntoDriver<Backend>::solve(const TrackingProblem<Model>& problem,
                                                               const Solution<Model>* warm_start) {
  const auto t_start = std::chrono::steady_clock::now();
  Solution<Model> sol;
  SolverSummary& sum = sol.summary;
  ProntoDetails& det = sum.pronto.emplace();
  sum.solver = b_.name();
  auto finish = [&] {
    det.iterations = static_cast<int>(det.log.size());
    sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  if (!problem.model || !problem.reference || !(problem.T > 0)) {
    sum.status = SolverStatus::InvalidProblem;
    sum.message = "the problem needs a model, a reference and T > 0";
    finish();
    return sol;
  }
  // A bound on the state alone that x(0) = x0 already crosses holds for no trajectory.
  for (const auto& c : problem.constraints) {
    if (!c.a.template tail<Model::nu>().isZero()) continue;
    const double slack = (c.b - c.a.template head<Model::nx>().dot(problem.x0)) / c.scale;
    if (slack < 0.0 && (!sum.violation || slack < sum.violation->slack))
      sum.violation = BoundViolation{c.name, 0.0, slack, -slack * c.scale};
  }
  if (sum.violation) {
    sum.status = SolverStatus::Infeasible;
    char b[256];
    std::snprintf(b, sizeof b, "the initial state is outside the bound %s by %.4g: no trajectory from it is feasible",
                  sum.violation->name.c_str(), sum.violation->amount);
    sum.message = b;
    finish();
    return sol;
  }
  if (const std::string why = b_.setup(problem, sum); !why.empty()) {
    sum.status = SolverStatus::InvalidProblem;
    sum.message = why;
    finish();
    return sol;
  }
  ScaledProblem<Model>& S = b_.scaled();
  BarrierContinuation bc(o_.barrier, S.constraints() > 0);
  S.epsilon = bc.epsilon();
  S.barrier.delta = bc.delta();
  int index = 0;
  bool have_iterate = false;
  first_order_left_ = warm_start ? 0 : std::max(0, o_.cold_start_first_order);
  first_order_why_ = "first order on the cold start";
  warm_ = warm_start != nullptr;
  try {
    b_.firstCurve(warm_start);
    b_.regulate();
    if (!b_.project().finite()) {
      sum.status = SolverStatus::IntegratorFailed;
      sum.message =
          "the first projection is not finite (for the discrete back end: the step may be too large for "
          "the scheme's stability)";
      finish();
      return sol;
    }
    b_.accept();
    have_iterate = true;
    {
      const double delta0 = bc.delta();
      const double min_slack = b_.current().min_slack;
      if (bc.start(min_slack) || (warm_start && bc.startWarm(min_slack))) restage(bc, delta0);
    }
    det.initial_cost = b_.current().cost;
    say("pronto: %s, initial projection, cost %.10g, smallest slack %.3g, epsilon %.3g, delta %.3g", sum.solver.c_str(),
        det.initial_cost, b_.current().min_slack, bc.epsilon(), bc.delta());
    for (;;) {  // barrier continuation stages
      const StageEnd end = iterateStage(bc, index, sum);
      det.stages = bc.stage() + 1;
      if (end != StageEnd::Converged) {
        sum.status = end == StageEnd::MaxIterations      ? SolverStatus::MaxIterations
                     : end == StageEnd::LineSearchFailed ? SolverStatus::LineSearchFailed
                                                         : SolverStatus::NoDescent;
        break;
      }
      double delta_old = 0.0;
      const BarrierContinuation::Next next = bc.next(b_.current().min_slack, delta_old);
      if (next == BarrierContinuation::Next::Done) {
        sum.status = SolverStatus::Converged;
        break;
      }
      if (next == BarrierContinuation::Next::Infeasible) {
        sum.status = SolverStatus::Infeasible;
        sum.message =
            "no trajectory within every bound found: the last stage, with the steepest barrier "
            "extension, still crosses a bound";
        break;
      }
      say("pronto: barrier stage %d: epsilon %.3g, delta %.3g%s (the last one ended with smallest slack %.3g)",
          bc.stage(), bc.epsilon(), bc.delta(), bc.exact() ? ", exact" : "", b_.current().min_slack);
      if (bc.steepened()) {
        first_order_left_ = std::max(0, o_.resolve_first_order);
        first_order_why_ = "first order on the steeper extension";
      }
      restage(bc, delta_old);
    }
  } catch (const IntegrationError& e) {
    sum.status = SolverStatus::IntegratorFailed;
    sum.message = e.what();
  }
  det.epsilon = bc.epsilon();
  det.delta = bc.delta();
  if (!have_iterate) {
    finish();
    return sol;
  }
  b_.output(sol);
  // ---- the hard bounds on the result's grid ----
  const std::size_t np = b_.points();
  for (std::size_t j = 0; j < S.constraints(); ++j) {
    const auto& c = problem.constraints[j];
    for (std::size_t k = 0; k < np; ++k) {
      const double s = b_.pointSlack(j, k);
      if (s < 0.0 && (!sum.violation || s < sum.violation->slack))
        sum.violation = BoundViolation{c.name, b_.pointTime(k), s, -s * c.scale};
    }
    appendActiveStretches(
        c.name, np, [&](std::size_t k) { return b_.pointSlack(j, k); }, [&](std::size_t k) { return b_.pointTime(k); },
        o_.barrier.active_threshold, sum.active);
  }
  if (sum.violation && sum.converged()) {
    sum.status = SolverStatus::Infeasible;
    sum.message = "the optimum crosses a bound on the grid";
  }
  if (sum.violation) {
    char b[256];
    std::snprintf(b, sizeof b, "%s%s crossed by %.4g at t = %.4f s", sum.message.empty() ? "" : "; ",
                  sum.violation->name.c_str(), sum.violation->amount, sum.violation->t);
    sum.message += b;
  }
  // ---- the back end's own verdict (e.g. the explicit scheme's stability) ----
  if (const std::string bad = b_.verify(); !bad.empty()) {
    if (sum.converged()) {
      sum.status = SolverStatus::IntegratorFailed;
      sum.message = bad;
    } else {
      sum.message += (sum.message.empty() ? "" : "; ") + bad;
    }
  }
  if (o_.sensitivity && sum.converged()) b_.sensitivity(sol.sensitivity);
  sum.objective = b_.current().tracking;
  det.cost = b_.current().cost;
  finish();
  return sol;
}

}  // namespace shaketraj
