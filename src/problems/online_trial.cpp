#include "shaketraj/problems/online_trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

#include "shaketraj/control/fixed_rate.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/shaketable_valve.hpp"
#include "shaketraj/models/table_model.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"

namespace shaketraj {

const char* toString(OnlinePace p) { return p == OnlinePace::Realtime ? "realtime" : "fast"; }

std::optional<OnlinePace> onlinePaceFromString(const std::string& name) {
  for (const OnlinePace p : {OnlinePace::Realtime, OnlinePace::Fast})
    if (name == toString(p)) return p;
  return std::nullopt;
}

namespace {

using Clock = std::chrono::steady_clock;

// Asks for SCHED_FIFO on the calling thread, at `fraction` of the highest priority (the loop
// above the planner); whether it was granted.
bool realtimePriority(double fraction) {
#if defined(__linux__)
  sched_param sp{};
  sp.sched_priority = std::max(1, static_cast<int>(fraction * sched_get_priority_max(SCHED_FIFO)));
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
#else
  (void)fraction;
  return false;
#endif
}
constexpr double kLoopPriority = 0.5, kPlannerPriority = 0.25;

// The loop's figures, written by the loop thread only.
struct LoopStats {
  double tick_sum_us = 0.0, tick_worst_us = 0.0, late_worst_us = 0.0, seconds = 0.0;
  bool priority = false;
};

// The loop of the file comment on the table model M (the table, with its lag, with a specimen).
template <class M>
void runLoop(const M& model, const OnlinePlant& plant, OnlinePlanner& planner, OnlinePace pace,
             const std::array<std::vector<double>, 4>& noise, std::vector<double>& a_true, LoopStats& stats) {
  const std::size_t N = planner.ticks();
  const TableParams& p = plant.table;
  FixedStepPlant<M> table(model, planner.dt() / plant.substeps, M::State::Zero(), planner.time(0));
  {
    typename M::State x0 = M::State::Zero();
    x0.template head<4>() = planner.spec().x0;
    table.reset(x0, planner.time(0));
  }
  if (pace == OnlinePace::Realtime) stats.priority = realtimePriority(kLoopPriority);
  const auto period = std::chrono::duration<double>(planner.dt());
  const Clock::time_point start = Clock::now() + std::chrono::milliseconds(20);
  for (std::size_t k = 0; k < N; ++k) {
    if (pace == OnlinePace::Realtime) {
      const auto due = start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(k));
      std::this_thread::sleep_until(due);
      stats.late_worst_us =
          std::max(stats.late_worst_us, std::chrono::duration<double, std::micro>(Clock::now() - due).count());
    } else {
      while (!planner.readyFor(k)) std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    const Clock::time_point t0 = Clock::now();
    const auto& s = table.state();
    OnlineSample y;
    y.x = s(0) + noise[0][k];
    y.v = s(1) + noise[1][k];
    const double a = tableAccelerationOf(model, s);  // with a specimen: (Ap dP + F) / Mt
    y.a = a + noise[2][k];
    y.dP = s(2) + noise[3][k];
    a_true[k] = a;
    const OnlineCommand c = planner.command(k);
    if (c.mode == OnlineMode::Stopped) break;
    // the servo on the table's own x and v (a controller's filtered feedback, as emulate's
    // servo); the recorded channels, which the estimator sees, carry the noise
    y.u = planner.servo(c, s(0), s(1));
    planner.observe(k, y);
    for (int i = 0; i < plant.substeps; ++i) table.step(typename M::Input(y.u));
    const auto& x = table.state();
    const bool left = !x.allFinite() || !(std::abs(x(0)) < p.x0);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    stats.tick_sum_us += us;
    stats.tick_worst_us = std::max(stats.tick_worst_us, us);
    if (left) {
      planner.abort(OnlineFault::PlantStopped);
      break;
    }
  }
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
}

std::string describeFault(const OnlineTrialResult& r, const OnlinePlanner& planner, std::size_t k) {
  char b[320];
  const SeismicProblemSpec& s = planner.spec();
  const double t = r.fault_time;
  const OnlineSample y = k < planner.samples().size() ? planner.samples()[k] : OnlineSample{};
  switch (r.fault) {
    case OnlineFault::None:
      return {};
    case OnlineFault::Stroke:
      std::snprintf(b, sizeof b, "the measured |x| = %.4g m passed the stroke bound %.4g m at t = %.4f s",
                    std::abs(y.x), s.stroke, t);
      break;
    case OnlineFault::Pressure:
      std::snprintf(b, sizeof b, "the measured |dP| = %.4g Pa passed Ps - Pr = %.4g Pa at t = %.4f s", std::abs(y.dP),
                    s.table.Ps - s.table.Pr, t);
      break;
    case OnlineFault::Measurement:
      std::snprintf(b, sizeof b, "a measured channel or the command is not finite at t = %.4f s", t);
      break;
    case OnlineFault::FitDiverged:
      std::snprintf(b, sizeof b, "the fit's simulation diverged (re-plan at t = %.4f s)", t);
      break;
    case OnlineFault::PlanEnded:
      std::snprintf(b, sizeof b, "the plan in force ended at t = %.4f s before a new one arrived", t);
      break;
    case OnlineFault::PlantStopped:
      std::snprintf(b, sizeof b,
                    "the table left its stroke (|x| >= x0) or its state left the finite numbers at t = %.4f s", t);
      break;
  }
  return b;
}

// The progress line of the first plan.
std::string firstPlanLine(const SolverSummary& s) {
  char b[200];
  std::snprintf(b, sizeof b, "online: first plan on the nominal table: %s, %d iterations, objective %.4g, %.3f s",
                toString(s.status), s.iterations(), s.objective, s.time_s);
  return b;
}

// The progress line of a re-plan as the planner left it (a plan it published last is
// "published": the loop may not have reached its first tick yet).
std::string planLine(const OnlinePlanRecord& p) {
  using O = OnlinePlanRecord::Outcome;
  char b[200];
  const bool switching = p.outcome == O::Pending || p.outcome == O::Published || p.outcome == O::Late;
  std::snprintf(b, sizeof b, "online: re-plan %zu at t = %.4f s: %s", p.index, p.t_replan,
                p.outcome == O::Pending ? "published" : toString(p.outcome));
  std::string line = b;
  if (switching) {
    std::snprintf(b, sizeof b, " for t = %.4f s", p.t_switch);
    line += b;
  }
  if (p.fitted) {
    std::snprintf(b, sizeof b, "; fit %s, %d iterations, %.3f s", toString(p.fit_status), p.fit_iterations,
                  p.fit_time_s);
    line += b;
  }
  if (p.fitted && p.outcome != O::FitOnly) {
    std::snprintf(b, sizeof b, "; solve %s, %d iterations, %.3f s", toString(p.solve_status), p.solve_iterations,
                  p.solve_time_s);
    line += b;
  }
  return line;
}

// The lines the planner thread makes for the calling thread, and how many of the two threads
// still run. The loop thread touches it only after its last tick.
class LineQueue {
 public:
  void push(std::string line) {
    {
      const std::lock_guard<std::mutex> lock(m_);
      lines_.push_back(std::move(line));
    }
    cv_.notify_one();
  }
  void threadEnded() {
    {
      const std::lock_guard<std::mutex> lock(m_);
      --running_;
    }
    cv_.notify_one();
  }
  // Calls `take` with each line until both threads have ended and every line is taken.
  template <class Take>
  void drain(Take&& take) {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      cv_.wait(lock, [&] { return !lines_.empty() || running_ == 0; });
      if (lines_.empty()) return;
      std::string line = std::move(lines_.front());
      lines_.pop_front();
      lock.unlock();
      take(line);
      lock.lock();
    }
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::string> lines_;
  int running_ = 2;
};

}  // namespace

OnlineTrialResult runOnlineTrial(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                 const OnlineOptions& options, const OnlinePlant& plant, OnlinePace pace) {
  if (!plant.table.validate().empty())
    throw std::invalid_argument("online: invalid plant table: " + plant.table.validate()[0]);
  if (plant.table.valve_delay > 0.0)
    throw std::invalid_argument("online: a plant with a valve_delay is not supported (docs/online.md)");
  if (plant.substeps < 1 || !(plant.noise_fraction >= 0.0))
    throw std::invalid_argument("online: the plant needs substeps >= 1 and noise_fraction >= 0");
  OnlinePlanner planner(motion, spec, options);
  OnlineTrialResult r;
  r.pace = pace;
  r.first_plan = planner.prepare();
  if (options.progress) options.progress(firstPlanLine(r.first_plan));
  if (!r.first_plan.converged()) {
    r.fault = OnlineFault::PlanEnded;
    r.message =
        "the first plan, on the nominal table, did not converge: " + std::string(toString(r.first_plan.status)) +
        (r.first_plan.message.empty() ? "" : ": " + r.first_plan.message);
    r.estimate = planner.estimate();
    return r;
  }
  const std::size_t N = planner.ticks();
  // the desired motion at the ticks, and the noise (std: a fraction of each desired channel's peak)
  std::vector<double> a_desired(N, 0.0);
  double peak_x = 0.0, peak_v = 0.0, peak_a = 0.0;
  for (std::size_t k = 0; k < N; ++k) {
    const double t = planner.time(k);
    if (t < spec.t_begin) continue;
    const ConsistentMotion::Point q = motion.eval(t);
    a_desired[k] = q.a_c;
    peak_x = std::max(peak_x, std::abs(q.x));
    peak_v = std::max(peak_v, std::abs(q.v));
    peak_a = std::max(peak_a, std::abs(q.a_c));
  }
  const std::array<double, 4> sigma{plant.noise_fraction * peak_x, plant.noise_fraction * peak_v,
                                    plant.noise_fraction * peak_a,
                                    plant.noise_fraction * peak_a * plant.table.Mt / plant.table.Ap};
  std::array<std::vector<double>, 4> noise;
  {
    std::mt19937_64 rng(plant.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (auto& c : noise) c.resize(N);
    for (std::size_t k = 0; k < N; ++k)
      for (std::size_t c = 0; c < 4; ++c) noise[c][k] = sigma[c] * gauss(rng);
  }
  std::vector<double> a_true(N, 0.0);
  LoopStats stats;
  std::string planner_error;
  bool planner_priority = false;
  LineQueue lines;
  std::exception_ptr stopped;  // what options.progress threw
  {
    std::thread planning([&] {
      if (pace == OnlinePace::Realtime) planner_priority = realtimePriority(kPlannerPriority);
      std::size_t told = 0;
      auto tell = [&] {
        if (!options.progress) return;
        const std::vector<OnlinePlanRecord>& plans = planner.plans();
        for (; told < plans.size(); ++told) lines.push(planLine(plans[told]));
      };
      try {
        while (planner.plan()) tell();
        tell();
      } catch (const std::exception& e) {
        planner_error = e.what();
        planner.abort(OnlineFault::FitDiverged);
        planner.finish();
      }
      lines.threadEnded();
    });
    std::thread loop([&] {
      visitTableModel(plant.table,
                      [&](const auto& model) { runLoop(model, plant, planner, pace, noise, a_true, stats); });
      planner.finish();
      lines.threadEnded();
    });
    // this thread hands the lines on until both threads have ended
    lines.drain([&](const std::string& line) {
      if (stopped) return;
      try {
        options.progress(line);
      } catch (...) {
        stopped = std::current_exception();
        planner.abort(OnlineFault::PlantStopped);
      }
    });
    loop.join();
    planning.join();
  }
  if (stopped) std::rethrow_exception(stopped);

  // the record of the trial
  r.ticks = planner.ticksRun();
  r.fault = planner.fault();
  r.fault_time = planner.time(std::min(planner.faultTick(), N - 1));
  r.message = describeFault(r, planner, planner.faultTick());
  if (!planner_error.empty()) r.message += ": " + planner_error;
  r.tick_mean_us = r.ticks > 0 ? stats.tick_sum_us / static_cast<double>(r.ticks) : 0.0;
  r.tick_worst_us = stats.tick_worst_us;
  r.wake_late_worst_us = stats.late_worst_us;
  r.realtime_priority = stats.priority;
  r.planner_priority = planner_priority;
  r.loop_seconds = stats.seconds;
  const auto& log = planner.samples();
  for (std::size_t k = 0; k < r.ticks; ++k) {
    r.t.push_back(planner.time(k));
    r.u.push_back(log[k].u);
    r.u_ff.push_back(planner.feedForward()[k]);
    r.x_ref.push_back(planner.reference()[k]);
    r.x.push_back(log[k].x);
    r.v.push_back(log[k].v);
    r.a.push_back(log[k].a);
    r.dP.push_back(log[k].dP);
    r.a_desired.push_back(a_desired[k]);
    r.a_true.push_back(a_true[k]);
  }
  r.plans = planner.plans();
  r.missed_deadlines = planner.missedDeadlines();
  double sum = 0.0, fit = 0.0, solve = 0.0;
  std::size_t timed = 0;
  for (const OnlinePlanRecord& p : r.plans) {
    using O = OnlinePlanRecord::Outcome;
    if (p.outcome == O::Published) ++r.replans;
    if (p.outcome == O::SolveFailed) ++r.failed_plans;
    if (p.outcome == O::Published || p.outcome == O::Late || p.outcome == O::Pending) {
      ++timed;
      sum += p.time_s;
      fit += p.fit_time_s;
      solve += p.solve_time_s;
      r.replan_worst_s = std::max(r.replan_worst_s, p.time_s);
    }
  }
  if (timed > 0) {
    r.replan_mean_s = sum / static_cast<double>(timed);
    r.fit_mean_s = fit / static_cast<double>(timed);
    r.solve_mean_s = solve / static_cast<double>(timed);
  }
  // the errors over the record window
  const double w0 = spec.record_window ? (*spec.record_window)[0] : spec.t_begin;
  const double w1 = spec.record_window ? (*spec.record_window)[1] : spec.t_end;
  const double eps = 1e-9 * std::max(1.0, std::abs(w1));
  double se = 0.0, se_true = 0.0;
  for (std::size_t k = 0; k < r.ticks; ++k) {
    if (r.t[k] < w0 - eps || r.t[k] > w1 + eps) continue;
    const double e = r.a[k] - r.a_desired[k], et = r.a_true[k] - r.a_desired[k];
    se += e * e;
    se_true += et * et;
    r.max_accel_error_true = std::max(r.max_accel_error_true, std::abs(et));
    ++r.window_samples;
  }
  if (r.window_samples > 0) {
    r.rms_accel_error = std::sqrt(se / static_cast<double>(r.window_samples));
    r.rms_accel_error_true = std::sqrt(se_true / static_cast<double>(r.window_samples));
  }
  r.estimate = planner.estimate();
  r.last_fit = planner.lastFit();
  return r;
}

PlayedPlan playPlannedTrial(const ConsistentMotion& motion, const SeismicProblemSpec& spec, const OnlineOptions& o,
                            const OnlinePlant& plant) {
  SeismicProblemSpec s = spec;
  s.P1 = areTerminalWeight(s.table, s.Q, s.R);
  if (s.table.valve_tau > 0.0) s.P1_valve = valveTerminalWeight(s.table, s.Q, s.R);
  if (!s.table.specimen.empty()) s.P1_specimen = specimenProblemTerminalWeight(s);  // the floor on a plant's specimen
  SeismicSolverOptions so;
  so.pronto = o.pronto;
  so.valve_lag_steps = o.valve_lag_steps;
  const SeismicResult r = solveSeismic(motion, s, so);
  PlayedPlan out;
  out.plan = r.solution.summary;
  const auto& sol = r.solution;
  if (sol.t.size() < 2) return out;
  const std::size_t n = static_cast<std::size_t>(std::floor((s.t_end - s.t_begin) * o.rate_hz * (1.0 + 1e-12))) + 1;
  std::vector<double> u(n), x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double tau = std::min(static_cast<double>(k) / o.rate_hz, sol.t.back());
    const auto it = std::upper_bound(sol.t.begin(), sol.t.end(), tau);
    const std::size_t i = std::min<std::size_t>(
        sol.t.size() - 2, static_cast<std::size_t>(std::max<std::ptrdiff_t>(1, it - sol.t.begin())) - 1);
    const double w = (tau - sol.t[i]) / (sol.t[i + 1] - sol.t[i]);
    const double c0 = r.command.empty() ? sol.u[i](0) : r.command[i];
    const double c1 = r.command.empty() ? sol.u[i + 1](0) : r.command[i + 1];
    u[k] = (1.0 - w) * c0 + w * c1;
    x[k] = (1.0 - w) * sol.x[i](0) + w * sol.x[i + 1](0);
  }
  TrialEmulationOptions eo;
  eo.dt = 1.0 / o.rate_hz;
  eo.substeps = plant.substeps;
  eo.kp = o.kp;
  eo.kv = o.kv;
  eo.noise_fraction = 0.0;
  eo.t0 = s.t_begin;
  const MeasuredTrial t = emulateTrial(plant.table, u, x, eo);
  const double w0 = s.record_window ? (*s.record_window)[0] : s.t_begin;
  const double w1 = s.record_window ? (*s.record_window)[1] : s.t_end;
  const double eps = 1e-9 * std::max(1.0, std::abs(w1));
  double se = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = s.t_begin + static_cast<double>(k) * eo.dt;
    if (tk < w0 - eps || tk > w1 + eps) continue;
    const double e = t.channel(TrialChannel::a)[k] - motion.eval(tk).a_c;
    se += e * e;
    ++out.samples;
  }
  if (out.samples > 0) out.rms_accel_error = std::sqrt(se / static_cast<double>(out.samples));
  return out;
}

std::string OnlineTrialResult::briefReport() const {
  char b[400];
  std::snprintf(b, sizeof b,
                "online (%s): %s, %zu ticks, %zu re-plans, %zu missed deadlines; rms accel error %.4g m/s^2 "
                "(measured %.4g)",
                toString(pace), completed() ? "completed" : "aborted", ticks, replans, missed_deadlines,
                rms_accel_error_true, rms_accel_error);
  return b;
}

std::string OnlineTrialResult::fullReport() const {
  std::ostringstream o;
  char b[400];
  o << briefReport() << "\n";
  if (!completed()) o << "aborted     " << message << "\n";
  std::snprintf(b, sizeof b, "loop        tick mean %.2f us, worst %.2f us; woke late by %.1f us at worst%s; %.2f s\n",
                tick_mean_us, tick_worst_us, wake_late_worst_us, realtime_priority ? " (SCHED_FIFO)" : "",
                loop_seconds);
  o << b;
  std::snprintf(b, sizeof b,
                "planner     %zu plans: re-plan mean %.4f s, worst %.4f s (fit %.4f s, solve %.4f s on average); "
                "%zu solves failed\n",
                plans.size(), replan_mean_s, replan_worst_s, fit_mean_s, solve_mean_s, failed_plans);
  o << b;
  std::snprintf(b, sizeof b, "window      %zu ticks: rms accel error %.4g m/s^2 (max %.4g), measured %.4g m/s^2\n",
                window_samples, rms_accel_error_true, max_accel_error_true, rms_accel_error);
  o << b;
  if (last_fit)
    for (const FitEstimate& e : last_fit->estimates) {
      if (e.name.find("_init") != std::string::npos) continue;
      std::snprintf(b, sizeof b, "estimate    %-10s %.6g %s (std error %.3g)\n", e.name.c_str(), e.value,
                    e.unit.c_str(), e.std_error);
      o << b;
    }
  return o.str();
}

}  // namespace shaketraj
