#pragma once
/// \file barrier.hpp
/// Bounds a'(x, u) <= b enter the tracking cost as a barrier on their normalised slack
/// s = (b - a'y)/scale (docs/algorithms.md#bounds):
///
///   h(xi) = tracking cost + epsilon * sum_j int beta_delta(s_j) dt.
///
/// beta_delta is the approximate log barrier of Hauser & Saccon (2006): -log s above the
/// threshold delta, a quadratic below it (C2 at delta, finite for s <= 0, so a solver may
/// start from, and pass through, trajectories that cross a bound). With delta = 0 it is the
/// exact log barrier, +infinity for s <= 0: no trajectory that crosses a bound can lower
/// the cost, and an iterate that starts strictly inside stays inside.
///
/// Multiplier estimates (BarrierMultipliers): at the optimum of a stage the barrier's force on a
/// bound, z = epsilon / s, is the bound's multiplier; a back end that keeps an estimate z of it at
/// each point of its grid, updated along every step by the primal-dual rule, uses z / s instead of
/// epsilon / s^2 as the barrier's Hessian there (a primal-dual interior-point step). Both have the
/// same stationary points, so every stage ends on the same trajectory; the primal-dual model is
/// the better one away from it: after the weight drops, and where a point lies far nearer the
/// bound than its own optimum.
///
/// BarrierContinuation drives a solve to a trajectory that satisfies every bound: stages
/// of decreasing weight epsilon; a stage that ends outside a bound is solved again with a
/// smaller delta (the quadratic extension steepens: an exterior penalty of weight
/// epsilon/delta^2) until it ends strictly inside; from then on every stage uses the exact
/// barrier. When delta falls below BarrierOptions::infeasible_delta with the stage still
/// outside, no feasible trajectory was found. A warm start near a bound (the optimum of a
/// nearby problem, e.g. the next scale of a search) starts at a small weight with a short
/// extension instead (BarrierOptions::warm_start_epsilon): the heavier first weights would
/// push it off the bounds it lies on only for the later stages to bring it back.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace shaketraj {

/// The approximate log barrier beta_delta(s) (Hauser & Saccon 2006, k = 2); delta = 0 is
/// the exact log barrier.
struct ApproximateBarrier {
  double delta = 0.1;  ///< threshold of the quadratic extension (0: none, exact barrier)
  /// beta_delta(s).
  double value(double s) const {
    if (s >= delta || delta <= 0.0) return s > 0.0 ? -std::log(s) : std::numeric_limits<double>::infinity();
    const double q = (s - 2 * delta) / delta;
    return 0.5 * (q * q - 1.0) - std::log(delta);
  }
  /// d beta_delta / ds.
  double d1(double s) const { return s >= delta || delta <= 0.0 ? -1.0 / s : (s - 2 * delta) / (delta * delta); }
  /// d^2 beta_delta / ds^2.
  double d2(double s) const { return s >= delta || delta <= 0.0 ? 1.0 / (s * s) : 1.0 / (delta * delta); }
  /// The barrier is exact (no quadratic extension).
  bool exact() const { return delta <= 0.0; }
};

/// The barrier continuation. Units: epsilon in cost units per second (the barrier is
/// integrated over time), delta and the slacks normalised (dimensionless).
struct BarrierOptions {
  double epsilon0 = 1e-3;       ///< first barrier weight
  double epsilon_factor = 0.1;  ///< epsilon <- factor * epsilon between stages
  double epsilon_min = 1e-6;    ///< last barrier weight
  /// First quadratic-extension threshold. Default 1e-3: with epsilon0 the extension's
  /// curvature epsilon0 / delta0^2 is 1e3, so the first stage's optimum already presses on the
  /// bounds it crosses (El Centro x 2.5, 10 s: 1.5 % across the spool bound); at 0.1 it was the
  /// unconstrained optimum again (15 % across), and a re-solve more followed
  /// (docs/algorithms.md#bounds).
  double delta0 = 1e-3;
  double delta_factor = 0.1;  ///< delta <- factor * delta between stages
  double delta_min = 1e-4;    ///< smallest delta of the stages that move epsilon on
  /// delta <- factor * delta for the re-solve of a stage that ended outside a bound. Default
  /// 0.1: each re-solve stiffens the extension 100-fold. At 0.01 (10^4-fold) the re-solve's
  /// first steps, exact for the stiffer quadratic model but taken through the nonlinear
  /// projection, missed by that stiffness times the model's error, and the line search cut
  /// them to 0.01-0.06 (docs/algorithms.md#bounds).
  double infeasible_delta_factor = 0.1;
  double infeasible_delta = 1e-9;  ///< a stage still outside a bound with delta below this: no feasible trajectory
  /// A stage before the last weight ends when the decrement is below this fraction of the
  /// cost (the last stage stops on ProntoOptions' tolerances) [-].
  double stage_relative_tolerance = 1e-6;
  /// On a back end with primal-dual Hessians (primal_dual), a stage strictly inside every
  /// bound before the last weight also ends when the decrement is below this times its weight
  /// epsilon [s]: the next stage's first step moves the cost by about epsilon per second of
  /// active bound, so solving the stage further is lost work. Default 1 s; 0: off. A stage
  /// outside a bound is solved to stage_relative_tolerance: the next extension is chosen by
  /// its optimum's slack, and one ended early crosses by more than its optimum would, so that
  /// the chain of re-solves steepens further than needed (El Centro x 3 on 200 mm of stroke:
  /// to delta 1e-8 instead of 1e-6, and the exact stages then start 1.8e-8 from the bound
  /// instead of 3.9e-7 and take 58 iterations instead of 20; docs/algorithms.md#bounds). The
  /// primal steps of the continuous back end need the stages solved: there it does not apply.
  double stage_epsilon_tolerance = 1.0;
  /// Primal-dual barrier Hessian on a back end that keeps multiplier estimates (the discrete
  /// one; see BarrierMultipliers). Off: the primal Hessian epsilon / s^2 everywhere.
  bool primal_dual = true;
  /// A multiplier estimate falls to no less than this fraction of its value in one step (the
  /// primal-dual fraction to the boundary of the multipliers) [-].
  double multiplier_floor = 0.1;
  /// A multiplier estimate stays within this factor of the primal value epsilon / s, both ways [-].
  double multiplier_ratio_max = 1e10;
  /// Estimates are kept only at the points whose normalised slack is below this; a point
  /// further from every bound has the primal Hessian epsilon / s^2, at most epsilon / 0.01 there
  /// with the default 0.1 (a small term beside the tracking weights). So the estimates take the
  /// memory of the points near a bound, not of the whole grid [-].
  double multiplier_slack = 0.1;
  double active_threshold = 1e-2;  ///< a bound is reported active where its normalised slack is below this
  /// When every normalised slack of the first projected curve, or of the trajectory a stage
  /// converged to, is at least this, the barrier is a small smooth term there and the
  /// continuation goes straight to its last weight (epsilon_min): the intermediate stages
  /// would only confirm convergence. 0 or less keeps every stage.
  double inactive_slack = 0.25;
  /// A warm start whose first projected curve comes nearer a bound than inactive_slack
  /// starts at this weight, with the threshold delta_min (it may cross the bounds it lies
  /// on: a scaled optimum does), the later stages as usual, the last one exact. Default
  /// 1e-5, one stage before epsilon_min: on El Centro x 2.5 (10 s), a start from the optimum
  /// at 1 % less or more takes 12-13 iterations, 14-15 through the stages of a cold start (with
  /// the primal Hessian and exact stages 17 against 25; docs/algorithms.md#bounds). 0: a warm start
  /// runs the stages of a cold one.
  double warm_start_epsilon = 1e-5;
  /// On a primal-dual back end, a stage of a warm-started solve that ends outside a bound
  /// (before the last weight) also ends once the decrement is below this times its weight
  /// epsilon [s]. A scaled neighbouring optimum starts each such stage next to the stage's
  /// optimum, so a step or two decide how far the extension must steepen, and the re-solve
  /// that follows starts from there. Default 1000 s: on the search of `check
  /// data/elcentro.yaml` the six solves near the limit take 45 iterations against 62 (the
  /// same optima to 1e-9), `qualify`'s level search on data/qualify_ac156.yaml 9.6 s against
  /// 10.9 s (docs/algorithms.md#bounds, "Inexact stages"). A cold start's outside stages are
  /// solved to stage_relative_tolerance (see stage_epsilon_tolerance). 0: off.
  double warm_outside_stage_tolerance = 1000.0;
  /// A stage at the last weight (epsilon_min) whose iterate lies outside a bound, with an
  /// extension that can still steepen, is not the last stage: a steeper one follows it. On, it
  /// ends as the outside stages before the last weight do (stage_relative_tolerance, and
  /// warm_outside_stage_tolerance for a warm start); off, it is solved to ProntoOptions'
  /// tolerances. A first curve at least inactive_slack inside every bound starts at the last
  /// weight (BarrierContinuation::start), and when the optimum lies on a bound all the same
  /// (a warm start from the optimum of a larger motion scaled down: `qualify`'s level search
  /// starting level 5.657 from level 8) each of its stages ends outside: El Centro x 2.5
  /// (10 s) from its own optimum scaled by 0.6 takes 9 iterations against 19, the same optimum
  /// to 1e-8 (docs/algorithms.md#bounds, "Inexact stages").
  bool last_weight_outside_inexact = true;
};

/// The slack `s` of one constraint at one point of a back end's grid; `index` numbers the
/// (point, constraint) pairs in the back end's order (BarrierMultipliers).
struct PointSlack {
  std::size_t index;
  double s;
};

/// Multiplier estimates z_i of the bounds at the points i of a back end's grid (see the file
/// comment), kept at the points nearer a bound than BarrierOptions::multiplier_slack: the
/// primal-dual rule of the log barrier's complementarity z s = epsilon, linearised along the
/// step from s_i to s_i+ taken with length gamma,
///
///     z_i+ = z_i + gamma (epsilon / s_i - z_i) - (z_i / s_i) (s_i+ - s_i),
///
/// at least multiplier_floor x z_i and within multiplier_ratio_max of epsilon / s_i+. A point in
/// the quadratic extension (s < delta) has the exact Hessian epsilon / delta^2; its estimate is
/// the extension's force there, epsilon |beta_delta'(s)|, and a point that enters the log region
/// from it, or comes nearer than multiplier_slack, starts at the primal value epsilon / s. A
/// re-projection of the same trajectory under a new barrier (gamma = 0) keeps every estimate:
/// after the weight drops, z / s is then the last stage's Hessian, and the first step is the
/// first-order prediction of the new stage's optimum along epsilon.
class BarrierMultipliers {
 public:
  /// Forget the estimates (a new solve).
  void reset() {
    e_.clear();
    have_ = false;
  }
  /// Estimates have been made (update() ran since the last reset()).
  bool ready() const { return have_; }
  /// The number of points with an estimate.
  std::size_t kept() const { return e_.size(); }
  /// The estimates of the points first .. first + n - 1 into z[0 .. n-1]; NaN where none is
  /// kept (the point is at least multiplier_slack from its bound: the primal Hessian).
  void gather(std::size_t first, std::size_t n, double* z) const {
    std::fill(z, z + n, std::numeric_limits<double>::quiet_NaN());
    auto it = std::lower_bound(e_.begin(), e_.end(), first, [](const Entry& e, std::size_t i) { return e.index < i; });
    for (; it != e_.end() && it->index < first + n; ++it) z[it->index - first] = it->z;
  }
  /// After the iterate moved by a step of length `gamma` (0: a re-projection of the same
  /// trajectory) under weight `epsilon` and barrier `barrier` to a trajectory whose points
  /// nearer a bound than multiplier_slack have the slacks `after` (in increasing index; points
  /// further away may be included, and are dropped). The slacks before are the ones the
  /// estimates were last updated to. Without estimates (the first iterate) every point gets its
  /// primal value.
  void update(const std::vector<PointSlack>& after, double gamma, double epsilon, const ApproximateBarrier& barrier,
              const BarrierOptions& o) {
    const double delta = barrier.delta;
    next_.clear();
    auto old = e_.begin();
    for (const PointSlack& p : after) {
      const double s = p.s;
      if (!(s < o.multiplier_slack)) continue;
      while (old != e_.end() && old->index < p.index) ++old;
      const bool kept = have_ && old != e_.end() && old->index == p.index;
      double z;
      if (!(s > 0.0) || s < delta) {  // the quadratic extension (or outside): its force
        z = epsilon * std::abs(barrier.d1(s));
      } else {
        const double primal = epsilon / s;
        if (!kept) {
          z = primal;  // the first iterate, or a point that came near
        } else if (gamma > 0.0) {
          const double s0 = old->s;
          z = old->z;
          if (s0 > 0.0 && s0 >= delta_)
            z = std::max(z + gamma * (epsilon / s0 - z) - (z / s0) * (s - s0), o.multiplier_floor * z);
          else
            z = primal;  // entered the log region from the extension
        } else {
          z = old->z;
        }
        z = std::clamp(z, primal / o.multiplier_ratio_max, primal * o.multiplier_ratio_max);
      }
      next_.push_back(Entry{p.index, s, z});
    }
    std::swap(e_, next_);
    have_ = true;
    delta_ = delta;
  }

 private:
  struct Entry {
    std::size_t index;
    double s;  // the slack the estimate was last updated to
    double z;
  };
  std::vector<Entry> e_, next_;
  bool have_ = false;
  double delta_ = 0.0;  // the threshold of the last update: which points were in the log region
};

/// The stages of the barrier (see the file comment): the weight epsilon and threshold
/// delta of the current stage, and the rules that start it and move it on. Without
/// constraints there is one stage, with epsilon = 0.
class BarrierContinuation {
 public:
  /// What the next stage is.
  enum class Next {
    Stage,       ///< a new stage: solve again with the new epsilon and delta
    Done,        ///< the last stage ended strictly inside every bound: solved
    Infeasible,  ///< a stage ended outside a bound and delta cannot shrink further
  };

  BarrierContinuation(const BarrierOptions& o, bool constrained)
      : o_(o), constrained_(constrained), epsilon_(constrained ? o.epsilon0 : 0.0), delta_(o.delta0) {}
  double epsilon() const { return epsilon_; }  ///< barrier weight of the current stage
  double delta() const { return delta_; }      ///< quadratic-extension threshold of the current stage (0: exact)
  int stage() const { return stage_; }         ///< index of the current stage, from 0
  /// The current stage solves the last one again with a steeper extension (that one ended
  /// outside a bound): its first curve is the last stage's optimum, inside the extension.
  bool steepened() const { return steepened_; }
  /// The current stage has the last weight (epsilon_min), or there are no constraints.
  bool lastWeight() const { return !constrained_ || epsilon_ <= o_.epsilon_min * (1 + 1e-12); }
  bool exact() const { return delta_ <= 0.0; }  ///< the current stage uses the exact log barrier
  /// A stage that ends outside a bound can be solved again with a steeper extension (next()
  /// would not say Infeasible).
  bool canSteepen() const {
    return constrained_ && !exact() && delta_ * o_.infeasible_delta_factor >= o_.infeasible_delta * (1 - 1e-9);
  }
  /// Given the smallest normalised slack of the first projected curve: when it is at least
  /// inactive_slack, the continuation starts at its last weight (still stage 0). Returns
  /// true when the weight changed, so that the first curve's cost must be re-evaluated.
  bool start(double min_slack) {
    if (!constrained_ || lastWeight() || !inactive(min_slack)) return false;
    epsilon_ = o_.epsilon_min;
    delta_ = o_.delta_min;
    return true;
  }
  /// Given the smallest normalised slack of a warm start's first projected curve, after
  /// start(): when the weight is still the first and warm_start_epsilon > 0, the
  /// continuation starts at warm_start_epsilon (within [epsilon_min, epsilon0]) with delta
  /// min(delta_min, delta0) (still stage 0). Returns true when the weight changed.
  bool startWarm(double min_slack) {
    if (!constrained_ || lastWeight() || !(o_.warm_start_epsilon > 0.0) || inactive(min_slack)) return false;
    epsilon_ = std::clamp(o_.warm_start_epsilon, o_.epsilon_min, o_.epsilon0);
    delta_ = std::min(o_.delta_min, o_.delta0);
    return true;
  }
  /// After a stage converged on a trajectory whose smallest normalised slack is
  /// `min_slack`: moves to the next stage (returning Stage), or says the solve is Done or
  /// Infeasible. `delta_old` receives the threshold of the stage that ended.
  Next next(double min_slack, double& delta_old) {
    delta_old = delta_;
    steepened_ = false;
    if (!constrained_) return Next::Done;
    if (!(min_slack > 0.0)) {  // ended outside a bound (or on it): steepen the extension
      if (!canSteepen()) return Next::Infeasible;
      delta_ *= o_.infeasible_delta_factor;
      ++stage_;
      steepened_ = true;
      return Next::Stage;
    }
    if (lastWeight()) return Next::Done;
    epsilon_ = inactive(min_slack) ? o_.epsilon_min : std::max(o_.epsilon_min, epsilon_ * o_.epsilon_factor);
    // Strictly inside: from here on the exact barrier, which keeps every later iterate inside.
    delta_ = 0.0;
    ++stage_;
    return Next::Stage;
  }
  /// Every slack of a trajectory (smallest `min_slack`) is at or above both thresholds,
  /// `delta_old` and the current one: its barrier is -log s everywhere under both, and its
  /// cost under the new weight is its tracking part + epsilon x the same barrier sum.
  bool barrierUnchanged(double min_slack, double delta_old) const {
    return min_slack > 0.0 && min_slack >= std::max(delta_old, delta_);
  }

 private:
  bool inactive(double min_slack) const { return o_.inactive_slack > 0 && min_slack >= o_.inactive_slack; }
  BarrierOptions o_;
  bool constrained_;
  double epsilon_, delta_;
  int stage_ = 0;
  bool steepened_ = false;
};

}  // namespace shaketraj
