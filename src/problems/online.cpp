#include "shaketraj/problems/online.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <thread>

#include "shaketraj/control/fixed_rate.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/solvers/pronto.hpp"

namespace shaketraj {

const char* toString(OnlineFault f) {
  switch (f) {
    case OnlineFault::None:
      return "none";
    case OnlineFault::Stroke:
      return "stroke";
    case OnlineFault::Pressure:
      return "pressure";
    case OnlineFault::Measurement:
      return "measurement";
    case OnlineFault::FitDiverged:
      return "fit_diverged";
    case OnlineFault::PlanEnded:
      return "plan_ended";
    case OnlineFault::PlantStopped:
      return "plant_stopped";
  }
  return "unknown";
}

const char* toString(OnlinePlanRecord::Outcome o) {
  switch (o) {
    case OnlinePlanRecord::Outcome::FitOnly:
      return "fit_only";
    case OnlinePlanRecord::Outcome::Published:
      return "published";
    case OnlinePlanRecord::Outcome::Late:
      return "late";
    case OnlinePlanRecord::Outcome::SolveFailed:
      return "solve_failed";
    case OnlinePlanRecord::Outcome::Pending:
      return "pending";
  }
  return "unknown";
}

std::string OnlineOptions::validate() const {
  auto bad = [](double v) { return !std::isfinite(v); };
  if (bad(rate_hz) || !(rate_hz > 0.0)) return "rate_hz: must be > 0 [Hz]";
  if (bad(kp) || kp < 0.0) return "kp: must be >= 0";
  if (bad(kv) || kv < 0.0) return "kv: must be >= 0";
  if (bad(replan_every) || !(replan_every > 0.0)) return "replan_every: must be > 0 [s]";
  if (bad(latency) || latency < 0.0) return "latency: must be >= 0 [s]";
  if (effectiveLatency() > replan_every * (1.0 + 1e-9))
    return "latency: must not exceed replan_every (a plan is due before the next re-plan starts)";
  if (effectiveLatency() * rate_hz < 0.5) return "latency: must be at least one tick";
  if (bad(blend) || blend < 0.0) return "blend: must be >= 0 [s]";
  if (bad(horizon) || !(horizon > replan_every + effectiveLatency() + blend))
    return "horizon: must exceed replan_every + latency + blend (each plan lasts until the next takes over)";
  if (bad(estimation_window) || !(estimation_window > 0.0)) return "estimation_window: must be > 0 [s]";
  if (bad(min_estimation_window) || !(min_estimation_window > 0.0) || min_estimation_window > estimation_window)
    return "min_estimation_window: must be in (0, estimation_window] [s]";
  if (bad(valve_lag_steps) || !(valve_lag_steps > 0.0)) return "valve_lag_steps: must be > 0";
  if (bad(ramp_down) || !(ramp_down > 0.0)) return "ramp_down: must be > 0 [s]";
  if (bad(lead_in.seconds) || lead_in.seconds < 0.0) return "lead_in.seconds: must be >= 0 [s]";
  if (lead_in_fit_iterations < 1) return "lead_in.fit_iterations: must be at least 1";
  if (lead_in.seconds > 0.0 && (bad(lead_in.level) || !(lead_in.level > 0.0) || lead_in.level > 1.0))
    return "lead_in.level: must be in (0, 1] (the RMS spool command as a fraction of u_max)";
  for (const FitUnknown& q : estimate)
    if (q.kind != FitUnknown::Kind::TableParameter)
      return "estimate: '" + nameOf(q) + "' is not a table parameter (the window's initial state is always estimated)";
  return {};
}

// A plan as the planner keeps it: the solution in (x, v, dP, sP, spool), the command, on
// the plan's grid (time from t_begin).
struct OnlinePlanner::Plan {
  double t_begin = 0.0;
  std::vector<double> t;
  std::vector<Full> x;
  std::vector<double> command;
  SolverSummary summary;

  // Linear interpolation on the grid at time tau from t_begin (held beyond the ends).
  template <class Get>
  double at(double tau, Get&& get) const {
    if (tau <= t.front()) return get(0);
    if (tau >= t.back()) return get(t.size() - 1);
    const auto it = std::upper_bound(t.begin(), t.end(), tau);
    const std::size_t i = static_cast<std::size_t>(it - t.begin()) - 1;
    const double s = (tau - t[i]) / (t[i + 1] - t[i]);
    return (1.0 - s) * get(i) + s * get(i + 1);
  }
};

// One plan buffer of the handoff: the ticks [first, first + count) of u_ff and x_ref.
struct OnlinePlanner::Buffer {
  std::size_t first = 0, count = 0;
  std::vector<double> u_ff, x_ref;
};

namespace {

constexpr std::uint64_t kTaken = std::uint64_t{1} << 63;  // decided_: the plan was taken (not dropped)

std::size_t ticksOf(double seconds, double rate) {
  return static_cast<std::size_t>(std::llround(std::max(0.0, seconds) * rate));
}

double smoothStep(double s) { return s <= 0.0 ? 0.0 : s >= 1.0 ? 1.0 : s * s * (3.0 - 2.0 * s); }

}  // namespace

OnlinePlanner::OnlinePlanner(const ConsistentMotion& motion, const SeismicProblemSpec& spec, OnlineOptions options)
    : motion_(motion), spec_(spec), o_(std::move(options)), table_(spec.table) {
  if (const std::string why = o_.validate(); !why.empty()) throw std::invalid_argument("online: " + why);
  if (!spec.table.validate().empty())
    throw std::invalid_argument("online: invalid planning table: " + spec.table.validate()[0]);
  if (spec.table.valve_delay > 0.0)
    throw std::invalid_argument("online: a table with a valve_delay is not supported (docs/online.md)");
  const double rate = o_.rate_hz;
  const std::size_t lead = ticksOf(o_.lead_in.seconds, rate);
  t_first_ = spec.t_begin - static_cast<double>(lead) / rate;
  record_tick_ = lead;
  const double span = spec.t_end - spec.t_begin;
  if (!(span * rate >= 1.0)) throw std::invalid_argument("online: the problem's span is shorter than two ticks");
  ticks_ = lead + static_cast<std::size_t>(std::floor(span * rate * (1.0 + 1e-12))) + 1;
  latency_ticks_ = std::max<std::size_t>(1, ticksOf(o_.effectiveLatency(), rate));
  every_ticks_ = std::max<std::size_t>(1, ticksOf(o_.replan_every, rate));
  horizon_ticks_ = ticksOf(o_.horizon, rate);
  blend_ticks_ = ticksOf(o_.blend, rate);
  window_ticks_ = std::max<std::size_t>(2, ticksOf(o_.estimation_window, rate));
  min_window_ticks_ = std::max<std::size_t>(2, ticksOf(o_.min_estimation_window, rate));
  ramp_ticks_ = std::max<std::size_t>(1, ticksOf(o_.ramp_down, rate));
  if (lead >= 2) {
    BandLimitedNoiseOptions n = o_.lead_in.noise;
    n.rms = o_.lead_in.level * spec.u_max;
    lead_in_u_ = bandLimitedNoise(lead, 1.0 / rate, n);
  } else {
    lead_in_u_.assign(lead, 0.0);
  }
  stroke_limit_ = spec.stroke;
  dP_limit_ = spec.table.Ps - spec.table.Pr;
  log_.assign(ticks_, OnlineSample{});
  log_u_ff_.assign(ticks_, 0.0);
  log_x_ref_.assign(ticks_, 0.0);
  buffers_ = std::make_unique<Buffer[]>(2);
  for (int b = 0; b < 2; ++b) {
    buffers_[b].u_ff.assign(horizon_ticks_ + 1, 0.0);
    buffers_[b].x_ref.assign(horizon_ticks_ + 1, 0.0);
  }
  // the unknowns, their bounds fixed around the nominal (the starts move with the estimate)
  for (FitUnknown q : o_.estimate) {
    double start = tableParameter(spec.table, q.parameter);
    if (q.parameter == TableParameter::valve_tau && start == 0.0) start = o_.identification.valve_tau_start;
    start = q.initial.value_or(start);
    const double f = o_.identification.default_bound_factor;
    if (!q.lower) q.lower = start / f;
    if (!q.upper) q.upper = q.parameter == TableParameter::Cd ? std::min(start * f, 1.0) : start * f;
    q.initial = start;
    unknowns_.push_back(q);
    if (q.parameter == TableParameter::valve_tau) table_.valve_tau = start;
  }
  // the re-plans: switching in at recordTick() + m every (m >= 1; m <= 0 during the
  // lead-in, where only m = 0 plans), each once enough data is there
  for (long m = -static_cast<long>(record_tick_ / every_ticks_) - 1;; ++m) {
    const long ks = static_cast<long>(record_tick_) + m * static_cast<long>(every_ticks_);
    const long kr = ks - static_cast<long>(latency_ticks_);
    if (ks >= static_cast<long>(ticks_) - static_cast<long>(std::max<std::size_t>(blend_ticks_, 1))) break;
    if (kr < 0 || static_cast<std::size_t>(kr) + 1 < min_window_ticks_) continue;
    replan_ticks_.push_back(static_cast<std::size_t>(kr));
  }
  // the first plan lasts until the first re-plan after the record's start takes over
  for (std::size_t j = 0; j < replan_ticks_.size(); ++j) {
    if (switchTick(j) <= record_tick_) continue;
    if (switchTick(j) + blend_ticks_ > record_tick_ + horizon_ticks_)
      throw std::invalid_argument(
          "online: min_estimation_window: the first plan (horizon s from the record's start) ends before the "
          "first re-plan takes over");
    break;
  }
  planned_through_.store(replan_ticks_.empty() ? std::numeric_limits<std::size_t>::max() : switchTick(0),
                         std::memory_order_relaxed);
}

OnlinePlanner::~OnlinePlanner() = default;

// ---- the plans

std::unique_ptr<OnlinePlanner::Plan> OnlinePlanner::solvePlan(const Full& x0, std::size_t first,
                                                              std::size_t last) const {
  using TableModel = ShaketableModel<double>;
  using ValveModel = ShaketableValveModel<double>;
  SeismicProblemSpec s = spec_;
  s.table = table_;
  s.t_begin = time(first);
  s.t_end = time(last);
  s.x0 = x0.head<4>();
  s.record_window.reset();
  s.end_layer = 0.0;
  // the cost beyond the horizon: the ARE's of the fitted table (eq. 11 linearisation)
  s.P1 = areTerminalWeight(s.table, s.Q, s.R);
  auto plan = std::make_unique<Plan>();
  plan->t_begin = s.t_begin;
  const TableModel table_model(s.table);
  const TrackingProblem<TableModel> tp = seismicProblem(motion_, s, table_model);
  const Plan* w = warm_.get();
  const double shift = w ? w->t_begin - s.t_begin : 0.0;
  // the warm start: the previous plan, time-shifted, and past its end the desired curve (the
  // cold start's first curve: x_d, v_d, Mt/Ap a_c, sP and spool 0; no command), so that the
  // first curve is one a projection can follow to the new horizon's end
  std::vector<double> tail_t;
  std::vector<Full> tail_x;
  if (w && !w->t.empty()) {
    const double h = w->t.size() > 1 ? w->t[1] - w->t[0] : dt();
    const double k = s.table.Mt / s.table.Ap;
    const double T = s.t_end - s.t_begin;
    for (double tau = w->t.back() + shift + h; tau < T + h; tau += h) {
      tau = std::min(tau, T);
      const ConsistentMotion::Point q = motion_.eval(s.t_begin + tau);
      Full f;
      f << q.x, q.v, k * q.a_c, 0.0, 0.0;
      tail_t.push_back(tau);
      tail_x.push_back(f);
    }
  }
  if (s.table.valve_tau > 0.0) {
    const ValveModel valve_model(s.table);
    const TrackingProblem<ValveModel> vp =
        liftToValveModel(tp, valve_model, valveTerminalWeight(s.table, s.Q, s.R), x0(4));
    ProntoSolverOptions po = o_.pronto;
    po.backend = ProntoBackend::Discrete;
    po.discrete.step = std::min(po.discrete.step, s.table.valve_tau / o_.valve_lag_steps);
    Solution<ValveModel> warm;
    if (w) {
      for (std::size_t i = 0; i < w->t.size(); ++i) {
        warm.t.push_back(w->t[i] + shift);
        warm.x.push_back(w->x[i]);
        warm.u.push_back(ValveModel::Input(w->command[i]));
      }
      for (std::size_t i = 0; i < tail_t.size(); ++i) {
        warm.t.push_back(tail_t[i]);
        warm.x.push_back(tail_x[i]);
        warm.u.push_back(ValveModel::Input(0.0));
      }
    }
    const Solution<ValveModel> sol = solveValveProblem(vp, po, w ? &warm : nullptr);
    plan->summary = sol.summary;
    plan->t = sol.t;
    for (std::size_t i = 0; i < sol.t.size(); ++i) {
      plan->x.push_back(sol.x[i]);
      plan->command.push_back(sol.u[i](0));
    }
  } else {
    ProntoSolverOptions po = o_.pronto;
    po.backend = ProntoBackend::Discrete;
    Solution<TableModel> warm;
    if (w) {
      for (std::size_t i = 0; i < w->t.size(); ++i) {
        warm.t.push_back(w->t[i] + shift);
        warm.x.push_back(w->x[i].head<4>());
        warm.u.push_back(TableModel::Input(w->command[i]));
      }
      for (std::size_t i = 0; i < tail_t.size(); ++i) {
        warm.t.push_back(tail_t[i]);
        warm.x.push_back(tail_x[i].head<4>());
        warm.u.push_back(TableModel::Input(0.0));
      }
    }
    const Solution<TableModel> sol = solvePronto(tp, po, w ? &warm : nullptr);
    plan->summary = sol.summary;
    plan->t = sol.t;
    for (std::size_t i = 0; i < sol.t.size(); ++i) {
      Full f;
      f << sol.x[i], sol.u[i](0);
      plan->x.push_back(f);
      plan->command.push_back(sol.u[i](0));
    }
  }
  if (plan->t.size() < 2 && plan->summary.converged()) {
    plan->summary.status = SolverStatus::InvalidProblem;
    plan->summary.message = "the plan has fewer than two grid points";
  }
  return plan;
}

void OnlinePlanner::publish(const Plan& p, std::size_t first, std::size_t last) {
  const int idx = 1 - in_force_;
  Buffer& b = buffers_[idx];
  const Buffer& f = buffers_[in_force_];
  b.first = first;
  b.count = std::min(last - first + 1, b.u_ff.size());
  for (std::size_t i = 0; i < b.count; ++i) {
    const std::size_t k = first + i;
    const double tau = time(k) - p.t_begin;
    double u = p.at(tau, [&](std::size_t j) { return p.command[j]; });
    double x = p.at(tau, [&](std::size_t j) { return p.x[j](0); });
    if (i < blend_ticks_ && f.count > 0 && k >= f.first && k < f.first + f.count) {
      const double w = smoothStep(static_cast<double>(i) / static_cast<double>(blend_ticks_));
      u = (1.0 - w) * f.u_ff[k - f.first] + w * u;
      x = (1.0 - w) * f.x_ref[k - f.first] + w * x;
    }
    b.u_ff[i] = u;
    b.x_ref[i] = x;
  }
  ++sequence_;
  last_published_ = (sequence_ << 1) | static_cast<std::uint64_t>(idx);
  pending_.store(last_published_, std::memory_order_release);
}

const SolverSummary& OnlinePlanner::prepare() {
  const std::size_t last = std::min(record_tick_ + horizon_ticks_, ticks_ - 1);
  Full x0 = Full::Zero();
  x0.head<4>() = spec_.x0;
  const TableParams estimate = table_;
  table_ = spec_.table;  // the first plan is the nominal table's
  std::unique_ptr<Plan> p = solvePlan(x0, record_tick_, last);
  table_ = estimate;
  first_plan_ = p->summary;
  if (!first_plan_.converged()) return first_plan_;
  // straight into buffer 0, in force from recordTick(): no thread runs yet
  in_force_ = 1;
  publish(*p, record_tick_, last);
  in_force_ = 0;
  active_ = 0;
  seen_ = last_published_;
  decided_.store(last_published_ | kTaken, std::memory_order_release);
  last_published_ = 0;
  warm_ = std::move(p);
  return first_plan_;
}

// ---- the real-time side

void OnlinePlanner::raise(OnlineFault f, std::size_t k) noexcept {
  int none = 0;
  if (fault_.compare_exchange_strong(none, static_cast<int>(f), std::memory_order_acq_rel))
    fault_tick_.store(k, std::memory_order_release);
}

void OnlinePlanner::abort(OnlineFault why) noexcept {
  raise(why == OnlineFault::None ? OnlineFault::PlantStopped : why, observed_.load(std::memory_order_acquire));
}

OnlineCommand OnlinePlanner::command(std::size_t k) noexcept {
  OnlineCommand c;
  if (k >= ticks_) {
    c.mode = OnlineMode::Stopped;
    return c;
  }
  auto ramp = [&]() {
    if (!ramping_) {
      ramping_ = true;
      ramp_first_ = k;
      ramp_u0_ = last_u_;
    }
    const std::size_t i = k - ramp_first_ + 1;
    if (i >= ramp_ticks_) {
      c.mode = OnlineMode::Stopped;
      c.u_ff = 0.0;
    } else {
      c.mode = OnlineMode::Ramp;
      c.u_ff = ramp_u0_ * (1.0 - static_cast<double>(i) / static_cast<double>(ramp_ticks_));
    }
    c.x_ref = 0.0;
    log_u_ff_[k] = c.u_ff;
    log_x_ref_[k] = c.x_ref;
    return c;
  };
  if (ramping_ || fault_.load(std::memory_order_acquire) != 0) return ramp();
  // a plan published since the last tick: in force from its first tick, or dropped when late
  const std::uint64_t p = pending_.load(std::memory_order_acquire);
  if (p != seen_) {
    const int b = static_cast<int>(p & 1u);
    const std::size_t first = buffers_[b].first;
    if (first == k) {
      active_ = b;
      seen_ = p;
      taken_.fetch_add(1, std::memory_order_relaxed);
      decided_.store(p | kTaken, std::memory_order_release);
    } else if (first < k) {
      seen_ = p;
      missed_.fetch_add(1, std::memory_order_relaxed);
      decided_.store(p, std::memory_order_release);
    }
  }
  if (k < record_tick_) {
    c.u_ff = lead_in_u_[k];
    c.x_ref = 0.0;
  } else {
    const Buffer& a = buffers_[active_];
    if (k < a.first || k >= a.first + a.count) {
      raise(OnlineFault::PlanEnded, k);
      return ramp();
    }
    c.u_ff = a.u_ff[k - a.first];
    c.x_ref = a.x_ref[k - a.first];
  }
  log_u_ff_[k] = c.u_ff;
  log_x_ref_[k] = c.x_ref;
  return c;
}

double OnlinePlanner::servo(const OnlineCommand& c, double x, double v) const noexcept {
  switch (c.mode) {
    case OnlineMode::Run:
      return DisplacementServo{o_.kp, o_.kv, spec_.u_max}.command(c.u_ff, c.x_ref, x, v);
    case OnlineMode::Ramp:
      return c.u_ff;
    case OnlineMode::Stopped:
      return 0.0;
  }
  return 0.0;
}

void OnlinePlanner::observe(std::size_t k, const OnlineSample& s) noexcept {
  if (k >= ticks_) return;
  log_[k] = s;
  last_u_ = s.u;
  if (!std::isfinite(s.u) || !std::isfinite(s.x) || !std::isfinite(s.v) || !std::isfinite(s.a) || !std::isfinite(s.dP))
    raise(OnlineFault::Measurement, k);
  else if (std::abs(s.x) > stroke_limit_)
    raise(OnlineFault::Stroke, k);
  else if (std::abs(s.dP) > dP_limit_)
    raise(OnlineFault::Pressure, k);
  observed_.store(k + 1, std::memory_order_release);
}

// ---- the planner side

bool OnlinePlanner::readyFor(std::size_t k) const noexcept {
  return k < planned_through_.load(std::memory_order_acquire) || finished_.load(std::memory_order_acquire) ||
         fault_.load(std::memory_order_acquire) != 0;
}

void OnlinePlanner::finish() noexcept {
  finished_.store(true, std::memory_order_release);
  planned_through_.store(std::numeric_limits<std::size_t>::max(), std::memory_order_release);
}

bool OnlinePlanner::waitForData(std::size_t count) {
  while (observed_.load(std::memory_order_acquire) < count) {
    if (finished_.load(std::memory_order_acquire) || fault_.load(std::memory_order_acquire) != 0) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return true;
}

bool OnlinePlanner::waitForDecision() {
  if (last_published_ == 0) return true;
  for (;;) {
    const std::uint64_t d = decided_.load(std::memory_order_acquire);
    if ((d & ~kTaken) == last_published_) {
      const bool taken = (d & kTaken) != 0;
      if (taken) in_force_ = static_cast<int>(last_published_ & 1u);
      plans_[last_record_].outcome = taken ? OnlinePlanRecord::Outcome::Published : OnlinePlanRecord::Outcome::Late;
      last_published_ = 0;
      return true;
    }
    if (finished_.load(std::memory_order_acquire) || fault_.load(std::memory_order_acquire) != 0) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

void OnlinePlanner::settle() {
  if (last_published_ == 0) return;
  const std::uint64_t d = decided_.load(std::memory_order_acquire);
  if ((d & ~kTaken) == last_published_) {
    waitForDecision();
  } else {
    plans_[last_record_].outcome = OnlinePlanRecord::Outcome::Pending;
  }
}

const std::vector<OnlinePlanRecord>& OnlinePlanner::plans() {
  settle();
  return plans_;
}

OnlinePlanner::Full OnlinePlanner::predict(const Full& x_r, std::size_t k_r, std::size_t k_s) const {
  const int nsub = std::max(1, static_cast<int>(std::ceil(dt() / o_.identification.max_step - 1e-9)));
  const DisplacementServo servo{o_.kp, o_.kv, spec_.u_max};
  const Buffer& f = buffers_[in_force_];
  auto run = [&](const auto& model, auto x) {
    using M = std::decay_t<decltype(model)>;
    FixedStepPlant<M> plant(model, dt() / nsub, x);
    for (std::size_t k = k_r; k < k_s; ++k) {
      // the command at k_r was logged; the later ones are predicted (not logged yet)
      double u = k == k_r ? log_[k].u : 0.0;
      if (k > k_r) {
        double u_ff = 0.0, x_ref = 0.0;
        if (k < record_tick_) {
          u_ff = lead_in_u_[k];
        } else if (f.count > 0) {
          const std::size_t i = std::min(k >= f.first ? k - f.first : 0, f.count - 1);
          u_ff = f.u_ff[i];
          x_ref = f.x_ref[i];
        }
        u = servo.command(u_ff, x_ref, plant.state()(0), plant.state()(1));
      }
      for (int s = 0; s < nsub; ++s) plant.step(typename M::Input(u));
    }
    return plant.state();
  };
  Full out;
  if (table_.valve_tau > 0.0) {
    out = run(ShaketableValveModel<double>(table_), Full(x_r));
  } else {
    const Eigen::Vector4d x4 = run(ShaketableModel<double>(table_), Eigen::Vector4d(x_r.head<4>()));
    out << x4, log_[k_r].u;  // no spool state: the last command sent (ticks after k_r are not logged yet)
  }
  return out;
}

bool OnlinePlanner::plan() {
  using Clock = std::chrono::steady_clock;
  if (next_replan_ >= replan_ticks_.size() || finished_.load(std::memory_order_acquire) ||
      fault_.load(std::memory_order_acquire) != 0) {
    finish();
    return false;
  }
  const std::size_t j = next_replan_++;
  const std::size_t k_r = replan_ticks_[j], k_s = switchTick(j);
  const std::size_t next_switch =
      j + 1 < replan_ticks_.size() ? switchTick(j + 1) : std::numeric_limits<std::size_t>::max();
  OnlinePlanRecord rec;
  rec.index = j;
  rec.t_replan = time(k_r);
  rec.t_switch = time(k_s);
  if (!waitForData(k_r + 1) || !waitForDecision()) {
    finish();
    return false;
  }
  const bool fit_only = k_s < record_tick_;
  if (fit_only && j + 1 < replan_ticks_.size() && switchTick(j + 1) < record_tick_ &&
      observed_.load(std::memory_order_acquire) > replan_ticks_[j + 1]) {
    // the planner is behind in the lead-in: the next instant's data are there already
    planned_through_.store(next_switch, std::memory_order_release);
    return true;
  }
  if (!fit_only && observed_.load(std::memory_order_acquire) > k_s) {
    // the loop has passed the switch already: late before it starts, counted and skipped
    rec.outcome = OnlinePlanRecord::Outcome::Late;
    plans_.push_back(rec);
    missed_.fetch_add(1, std::memory_order_relaxed);
    planned_through_.store(next_switch, std::memory_order_release);
    return true;
  }
  const auto t0 = Clock::now();
  auto seconds = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };

  // (a) the fit on the window [first, k_r]
  const std::size_t first = k_r + 1 >= window_ticks_ ? k_r + 1 - window_ticks_ : 0;
  const std::size_t n = k_r + 1 - first;
  MeasuredTrial w;
  w.t0 = time(first);
  w.dt = dt();
  w.u.resize(n);
  for (auto c : {TrialChannel::x, TrialChannel::a, TrialChannel::dP}) w.channel(c).resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const OnlineSample& s = log_[first + i];
    w.u[i] = s.u;
    w.channel(TrialChannel::x)[i] = s.x;
    w.channel(TrialChannel::a)[i] = s.a;
    w.channel(TrialChannel::dP)[i] = s.dP;
  }
  std::vector<FitUnknown> unknowns = unknowns_;
  for (FitUnknown& q : unknowns) q.initial = std::clamp(tableParameter(table_, q.parameter), *q.lower, *q.upper);
  {
    // the state at the window's start: the last fit's there, or the measured channels
    Eigen::Vector4d s0(w.channel(TrialChannel::x)[0], log_[first].v, w.channel(TrialChannel::dP)[0], 0.0);
    if (last_states_.cols() > 0 && first >= last_window_first_ &&
        first - last_window_first_ < static_cast<std::size_t>(last_states_.cols()))
      s0 = last_states_.col(static_cast<Eigen::Index>(first - last_window_first_)).head<4>();
    const Eigen::Vector4d scale = tableStateScale(table_) * o_.identification.default_state_bound;
    for (int i = 0; i < 4; ++i) {
      FitUnknown q = FitUnknown::initialState(i);
      q.lower = -scale(i);
      q.upper = scale(i);
      q.initial = std::clamp(s0(i), -scale(i), scale(i));
      unknowns.push_back(q);
    }
  }
  IdentificationOptions io = o_.identification;
  // until a fit has converged, the estimate is far from the data's: more iterations
  if (fit_only || !fit_converged_) io.max_iterations = std::max(io.max_iterations, o_.lead_in_fit_iterations);
  if (table_.valve_tau > 0.0) {
    // the spool at the window's start: the lag of the commands sent since the start (exact
    // for a command held over each tick)
    const double decay = std::exp(-dt() / table_.valve_tau);
    double spool = 0.0;
    for (std::size_t k = 0; k < first; ++k) spool = log_[k].u + (spool - log_[k].u) * decay;
    io.initial_spool = spool;
  }
  IdentificationResult fit;
  bool diverged = false;
  const auto t_fit = Clock::now();
  try {
    fit = identifyTable(table_, w, unknowns, io);
    diverged = fit.summary.status == IdentificationSummary::Status::IntegratorFailure || !fit.fit.finite ||
               !fit.table.validate().empty() || fit.fit.states.cols() != static_cast<Eigen::Index>(n) ||
               !fit.fit.states.allFinite();
  } catch (const std::exception&) {
    diverged = true;
  }
  rec.fit_time_s = seconds(t_fit);
  rec.fitted = true;
  rec.fit_status = fit.summary.status;
  rec.fit_iterations = fit.summary.iterations;
  rec.fit_cost = fit.summary.cost;
  if (diverged) {
    plans_.push_back(rec);
    raise(OnlineFault::FitDiverged, observed_.load(std::memory_order_acquire));
    finish();
    return false;
  }
  table_ = fit.table;
  if (fit.summary.converged()) fit_converged_ = true;
  last_fit_ = fit.summary;
  last_states_ = fit.fit.states;
  last_window_first_ = first;
  for (const FitUnknown& q : unknowns_) rec.parameters.push_back(tableParameter(table_, q.parameter));
  Full x_r = Full::Zero();
  x_r.head(fit.fit.states.rows()) = fit.fit.states.col(static_cast<Eigen::Index>(n - 1));
  if (fit.fit.states.rows() == 4) x_r(4) = log_[k_r].u;

  if (fit_only) {  // during the lead-in: the estimate only
    rec.outcome = OnlinePlanRecord::Outcome::FitOnly;
    rec.time_s = seconds(t0);
    plans_.push_back(rec);
    planned_through_.store(next_switch, std::memory_order_release);
    return true;
  }

  // (b) the state at the switch, (c) the plan from it
  const Full x_s = predict(x_r, k_r, k_s);
  rec.predicted_state = x_s;
  const std::size_t last = std::min(k_r + horizon_ticks_, ticks_ - 1);
  rec.t_end = time(last);
  const auto t_solve = Clock::now();
  std::unique_ptr<Plan> p;
  try {
    p = solvePlan(x_s, k_s, last);
  } catch (const std::exception& e) {
    p = std::make_unique<Plan>();
    p->summary.status = SolverStatus::InvalidProblem;
    p->summary.message = e.what();
  }
  rec.solve_time_s = seconds(t_solve);
  rec.solve_status = p->summary.status;
  rec.solve_iterations = p->summary.iterations();
  rec.objective = p->summary.objective;
  rec.solve_message = p->summary.message;
  if (!p->summary.converged()) {
    rec.outcome = OnlinePlanRecord::Outcome::SolveFailed;
    rec.time_s = seconds(t0);
    plans_.push_back(rec);
    planned_through_.store(next_switch, std::memory_order_release);
    return true;
  }
  if (o_.before_publish) o_.before_publish();
  // (d) publish
  rec.outcome = OnlinePlanRecord::Outcome::Pending;
  plans_.push_back(rec);
  publish(*p, k_s, last);
  plans_.back().time_s = seconds(t0);
  last_record_ = plans_.size() - 1;
  warm_ = std::move(p);
  planned_through_.store(next_switch, std::memory_order_release);
  return true;
}

void OnlinePlanner::run() {
  while (plan()) {
  }
}

}  // namespace shaketraj
