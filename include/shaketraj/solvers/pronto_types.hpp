#pragma once
/// \file pronto_types.hpp
/// Options, iteration log and summary of the PRONTO solver (the Options/Summary pair of
/// STYLE.md, after Ceres).

#include <algorithm>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "shaketraj/solvers/integrator.hpp"

namespace shaketraj {

/// Approximate log barrier of Hauser & Saccon (2006) with continuation.
struct BarrierOptions {
  double epsilon0 = 1e-3;          ///< first barrier weight [cost units per second]
  double epsilon_factor = 0.1;     ///< epsilon <- factor * epsilon between continuation stages
  double epsilon_min = 1e-6;       ///< last barrier weight
  double delta0 = 0.1;             ///< first quadratic-extension threshold of the normalised slack
  double delta_factor = 0.1;       ///< delta <- factor * delta between stages
  double delta_min = 1e-4;         ///< smallest delta
  double active_threshold = 1e-2;  ///< a constraint is reported active where its normalised slack is below this
  /// When every normalised slack stays above this in the first projected curve, or in the
  /// trajectory a stage converged to, the barrier is a small smooth term there and the
  /// continuation starts at, or goes straight to, its last stage (epsilon_min, delta_min):
  /// the intermediate stages would only confirm convergence. The problem solved is the same
  /// (the last stage's); 0 or less keeps every stage.
  double inactive_slack = 0.25;
};

/// PRONTO settings. Defaults suit the table problems of the SPEC.
struct ProntoOptions {
  double grid_dt = 1e-3;              ///< output grid of the solution, and first-curve sampling [s]
  int max_iterations = 100;           ///< Newton iterations per barrier stage
  double tolerance = 1e-8;            ///< stop when the decrement -Dh(xi) zeta is below this [cost units]
  double relative_tolerance = 1e-12;  ///< ... or below this times the cost
  /// A decrement below this fraction of the cost that no step can realise is taken as
  /// converged to the accuracy of the projections (about 10 x their rtol).
  double accuracy_floor = 1e-9;
  bool newton = true;                   ///< second-order terms (cost + co-state x dynamics Hessians)
  double armijo_alpha = 0.4;            ///< sufficient-decrease fraction
  double armijo_beta = 0.7;             ///< step reduction factor
  int armijo_max = 25;                  ///< backtracking steps at most
  double regulator_weight_scale = 1.0;  ///< projection regulator weights = scale x (Q, R) of the problem
  /// Where the input Hessian R + lambda f_uu falls below newton_blend_high x R, the
  /// second-order terms are faded out, entirely below newton_blend_low x R.
  double newton_blend_low = 0.1;
  double newton_blend_high = 0.5;
  double quadrature_scale = 1e-6;  ///< nominal magnitude of the cost quadratures for their absolute tolerance
  /// Projections (the nonlinear simulations): their accuracy sets the noise floor of the
  /// cost and of the decrement, so it must be well below the stopping tolerance.
  IntegratorOptions integrator{IntegratorOptions::Method::BDF, 1e-10, 1e-10, 1000000, 0.0};
  /// Backward sweeps (Riccati, co-state): they only shape the direction, whose decrement
  /// the next projection measures exactly, so they can be looser.
  IntegratorOptions backward_integrator{IntegratorOptions::Method::BDF, 1e-6, 1e-6, 1000000, 0.0};
  BarrierOptions barrier;
  /// Called after every iteration with a one-line progress report (e.g. print to stderr).
  std::function<void(const std::string&)> progress;
  /// After convergence, one more Newton backward sweep at the solution to return the
  /// second-order LQ problem there (Pronto::Solution::lq): its feedback gain K_o(t), and the
  /// co-state and Riccati matrix at t = 0 — the sensitivities of the optimal trajectory
  /// and cost to the initial state.
  bool solution_lq = false;
  /// Take the last Newton step (the one whose decrement is below the tolerance) even when
  /// the projection's cost does not decrease: that far down the cost difference is
  /// integration noise, and rejecting the step leaves the iterate a full step less
  /// accurate in directions where the cost is flat (e.g. a weakly weighted x(T)).
  bool accept_final_newton_step = false;
};

/// One PRONTO iteration.
struct ProntoIteration {
  int index = 0;           ///< iteration number within the whole solve
  int stage = 0;           ///< barrier continuation stage
  double epsilon = 0.0;    ///< barrier weight of the stage
  double cost = 0.0;       ///< cost after the iteration (including the barrier)
  double decrement = 0.0;  ///< -Dh(xi) zeta of the direction taken
  double step = 0.0;       ///< accepted step length gamma
  bool newton = false;     ///< second-order (Newton) or first-order direction
  std::string fallback;    ///< why the first-order direction was used, if it was
  int projections = 0;     ///< closed-loop simulations used (line search trials)
  double time_s = 0.0;     ///< wall time of the iteration
};

enum class ProntoStatus { Converged, MaxIterations, LineSearchFailed, NoDescent, IntegratorFailed, InvalidProblem };

const char* toString(ProntoStatus s);

/// Why the solver stopped, and how it got there.
/// The Ipopt and NLopt back ends (transcription.hpp, shooting.hpp) report in this shape too;
/// `solver` names the one that ran, and each back end documents what its counters mean.
struct ProntoSummary {
  std::string solver = "PRONTO";  ///< the method that produced the summary
  ProntoStatus status = ProntoStatus::InvalidProblem;
  std::string message;
  std::vector<ProntoIteration> iterations;
  double initial_cost = 0.0;
  double cost = 0.0;        ///< final cost including the barrier
  double objective = 0.0;   ///< final tracking cost (eq. 14) without the barrier
  double decrement = 0.0;   ///< last decrement
  int simulations = 0;      ///< nonlinear closed-loop simulations in all
  int backward_sweeps = 0;  ///< Riccati/co-state sweeps in all
  double time_s = 0.0;
  double time_forward_s = 0.0;   ///< time in the projections
  double time_backward_s = 0.0;  ///< time in the backward sweeps
  /// CVODES counters of all projections, summed (discrete-time PRONTO: steps = fixed steps,
  /// rhs_evals = model evaluations, jac_evals = those with derivatives)
  IntegratorStats forward_stats;
  IntegratorStats backward_stats;  ///< the same for all backward sweeps

  /// The status is Converged.
  bool converged() const { return status == ProntoStatus::Converged; }
  std::string briefReport() const;
  std::string fullReport() const;
};

/// A stretch of time where a constraint is (nearly) active.
struct ActiveConstraint {
  std::string name;
  double t_begin = 0.0, t_end = 0.0;
  double min_slack = 0.0;  ///< smallest normalised slack in the stretch
  /// The approximate barrier is finite beyond the bound, so a bound can be crossed
  /// slightly where the problem asks the impossible; a negative slack says so.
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

/// The barrier continuation of both PRONTOs (BarrierOptions): the weight epsilon and the
/// quadratic-extension threshold delta of the current stage, and the rules that start it and
/// move it on. Without constraints there is one stage, with epsilon = 0.
class BarrierContinuation {
 public:
  BarrierContinuation(const BarrierOptions& o, bool constrained)
      : o_(o), constrained_(constrained), epsilon_(constrained ? o.epsilon0 : 0.0), delta_(o.delta0) {}
  double epsilon() const { return epsilon_; }  ///< barrier weight of the current stage
  double delta() const { return delta_; }      ///< quadratic-extension threshold of the current stage
  int stage() const { return stage_; }         ///< index of the current stage, from 0
  /// The stage just converged was the last one: the problem is solved.
  bool last() const { return !constrained_ || epsilon_ <= o_.epsilon_min * (1 + 1e-12); }
  /// Given the smallest normalised slack of the first projected curve: when it is at least
  /// inactive_slack, the continuation starts at its last stage (still stage 0). Returns true
  /// when the weight changed, so that the first curve's cost must be re-evaluated.
  bool start(double min_slack) {
    if (!constrained_ || last() || !inactive(min_slack)) return false;
    epsilon_ = o_.epsilon_min;
    delta_ = o_.delta_min;
    return true;
  }
  /// To the next stage after one converged on a trajectory whose smallest normalised slack
  /// is `min_slack`. Returns the previous delta.
  double next(double min_slack) {
    const double delta_old = delta_;
    epsilon_ = std::max(o_.epsilon_min, epsilon_ * o_.epsilon_factor);
    delta_ = std::max(o_.delta_min, delta_ * o_.delta_factor);
    if (inactive(min_slack)) {
      epsilon_ = o_.epsilon_min;
      delta_ = o_.delta_min;
    }
    ++stage_;
    return delta_old;
  }
  /// Every slack of a trajectory (smallest `min_slack`) is above both thresholds, the old
  /// `delta_old` and the current one: its barrier is -log s everywhere under both, and its
  /// cost under the new weight is its tracking part + epsilon x the same barrier sum.
  bool barrierUnchanged(double min_slack, double delta_old) const { return min_slack >= std::max(delta_old, delta_); }

 private:
  bool inactive(double min_slack) const { return o_.inactive_slack > 0 && min_slack >= o_.inactive_slack; }
  BarrierOptions o_;
  bool constrained_;
  double epsilon_, delta_;
  int stage_ = 0;
};

}  // namespace shaketraj
