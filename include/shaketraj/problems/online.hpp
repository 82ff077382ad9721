#pragma once
/// \file online.hpp
/// Estimation and re-planning during one trial, beside a real-time loop (docs/online.md).
///
/// Two threads share an OnlinePlanner:
///
/// - the **loop** (the lab's controller, at OnlineOptions::rate_hz): each tick k it calls
///   command(k) for the feed-forward u_ff and the reference x_ref, sends
///   u = clip(u_ff + kp (x_ref - x) - kv v) (servo()), and hands the tick's command and
///   measured channels to observe(k, ...). Neither allocates, locks, throws or waits.
/// - the **planner**: plan() runs one re-plan at each instant t_r = t_k (every
///   replan_every s): (a) fits OnlineOptions::estimate and the state at the window's start
///   to the last estimation_window s of measured data (identifyTable, warm-started from the
///   previous estimate); (b) predicts the state at t_s = t_r + latency by simulating the
///   fitted model from the fit's state at t_r under the plan in force and the servo; (c)
///   solves Example I (paper eq. 14; its reference the record's consistent motion of eq. 13
///   over [t_s, t_r + horizon], the terminal weight the ARE's of the fitted table) on the
///   fitted table from the predicted state, warm-started from the previous plan; (d)
///   publishes the new u_ff and x_ref from the tick of t_s on, blended over `blend` s from
///   the plan in force so that neither jumps at the switch.
///
/// The handoff: two plan buffers, each with its first tick. The planner fills the one not
/// in force and publishes it (a release store of its sequence number and index); the loop,
/// at the plan's first tick, makes it the one in force (acquire). A plan published after
/// its first tick has passed is dropped by the loop and counted (missed_deadlines); the
/// loop goes on with the plan in force. The planner writes a buffer only after the loop
/// has decided on the last plan published, so neither thread ever reads a half-written
/// plan. Measured samples go the other way through a log preallocated for the whole trial:
/// the loop writes tick k, then releases the count k + 1; the planner reads what the
/// count (acquired) covers.
///
/// Faults: a measured |x| beyond the problem's stroke bound, |dP| beyond Ps - Pr, a
/// non-finite measurement, a fit whose simulation diverges, a plan in force that ends
/// before a new one arrives, or abort(): the loop ramps the command from its last value to
/// zero over ramp_down s, then stops (OnlineMode::Stopped); fault() says why.
///
/// Time: tick k is at t_k = t_first + k / rate_hz (record time), t_first the start of the
/// lead-in (spec.t_begin - lead_in.seconds); the record's span [spec.t_begin, spec.t_end]
/// (windowSeismic) follows the lead-in.

#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/models/shaketable_valve.hpp"
#include "shaketraj/problems/identification.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/signal/random_signal.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// The optional lead-in: low-level band-limited random spool command played before the
/// record (as labs run a white-noise test before the main one), from which the estimator
/// learns before the strong motion arrives.
struct OnlineLeadIn {
  double seconds = 0.0;  ///< its length [s]; 0 (the default): none
  double level = 0.05;   ///< RMS spool command as a fraction of u_max [-]. Default 0.05
  /// The band, fades and seed (its `rms` is set from `level`). Default 0.5-40 Hz, 0.5 s fades.
  BandLimitedNoiseOptions noise;
};

/// The fit settings of the online estimator: identifyTable's defaults but at most 3
/// iterations per re-plan (the fit is warm-started from the previous one, on a window that
/// moved by replan_every: once it has converged, the next window moves the estimate by a
/// fraction of its standard errors), Levenberg-Marquardt's damping starting at 1e-9 of the
/// largest diagonal of J'J instead of 1e-4 (warm-started, Gauss-Newton's step is the good
/// one; from 1e-4 the window's state, whose columns dominate J'J, held Mt to 10 kg per
/// re-plan on the way from 1500 to 1725 kg), and one RK4 step per loop tick at 1024 Hz
/// (max_step 1 ms: |lambda h| ~ 0.23 for table A's oil column).
inline IdentificationOptions onlineFitDefaults() {
  IdentificationOptions o;
  o.max_iterations = 3;
  o.initial_damping = 1e-9;
  o.max_step = 1e-3;
  return o;
}

/// PRONTO's settings for the online plans: Example I's, with the decrement tolerance 1e-6
/// (cost units, s): a 1.75 s plan of El Centro costs 0.02-0.1, so the plan is solved to
/// 1e-5-1e-4 of its cost, far below what the next re-plan, 0.25 s later, changes.
inline ProntoSolverOptions onlineProntoDefaults() {
  ProntoSolverOptions o = seismicProntoDefaults();
  o.driver.tolerance = 1e-6;
  return o;
}

/// Settings of the online trial. Every field has a default.
struct OnlineOptions {
  double rate_hz = 1024.0;  ///< loop rate [Hz]. Default 1024
  double kp = 0.0;          ///< displacement servo gain [m of spool per m]. Default 0 (open loop)
  double kv = 0.0;          ///< velocity damping gain [m of spool per m/s]. Default 0
  /// The re-plan at t_r plans up to t_r + horizon [s]. Default 2; must exceed
  /// replan_every + latency + blend.
  double horizon = 2.0;
  double replan_every = 0.25;  ///< interval between re-plans [s]. Default 0.25
  /// The re-plan at t_r takes effect at t_r + latency [s], its deadline: the planner's time
  /// for the fit and the solve. 0 (the default): replan_every. At most replan_every.
  double latency = 0.0;
  /// Length over which a new plan takes over from the plan in force [s] (a smooth step of
  /// the weight, so that u_ff and x_ref are continuous at the switch). Default 0.05.
  double blend = 0.05;
  double estimation_window = 4.0;  ///< the fit's window: the last this many seconds [s]. Default 4
  /// The first fit waits for this much data [s]; until then the first plan (on spec.table)
  /// is in force. Default 1.
  double min_estimation_window = 1.0;
  /// Table parameters to estimate (FitUnknown::table; their `initial` and bounds as in
  /// identify). The state at the window's start (x, v, dP, sP) is always estimated with
  /// them. Empty: the state alone.
  std::vector<FitUnknown> estimate;
  IdentificationOptions identification = onlineFitDefaults();  ///< the fit's settings
  /// The fit's iteration limit during the lead-in, where no plan waits for it, and until a
  /// fit has converged (the first fits start from the nominal table, several iterations
  /// away; a re-plan whose fit takes longer than its latency is late). Default 20.
  int lead_in_fit_iterations = 20;
  ProntoSolverOptions pronto = onlineProntoDefaults();  ///< each plan's PRONTO (discrete back end)
  /// With a spool lag, each plan's discrete step is at most valve_tau / this. Default 5: a
  /// 5 ms lag is planned on 1 ms steps, about one per loop tick at 1024 Hz, half the cost of
  /// SeismicSolverOptions::valve_lag_steps' 10 (the loop holds each tick's command anyway).
  double valve_lag_steps = 5.0;
  double ramp_down = 0.5;  ///< after a fault, the command goes linearly to zero over this [s]. Default 0.5
  OnlineLeadIn lead_in;    ///< none by default
  /// Called on the planner thread after each solve, before its plan is published (a lab
  /// may log there; the tests slow the planner with it). None by default.
  std::function<void()> before_publish;
  /// The lines of runOnlineTrial (problems/online_trial.hpp): the first plan, then one per
  /// re-plan, on the thread that called runOnlineTrial, never the loop's or the planner's.
  /// It may throw to stop the trial: the loop ramps the command down (abort()), both threads
  /// end, and the exception reaches runOnlineTrial's caller. OnlinePlanner does not call it.
  /// None by default.
  ProgressFn progress;

  /// The latency in effect: latency, or replan_every when it is 0 [s].
  double effectiveLatency() const { return latency > 0.0 ? latency : replan_every; }
  /// The first invalid setting as "key: what is expected" (keys as in docs/online.md:
  /// rate_hz, horizon, ...); empty when every setting is usable.
  std::string validate() const;
};

/// What command() tells the loop to do.
enum class OnlineMode {
  Run,      ///< servo on u_ff and x_ref
  Ramp,     ///< a fault: send u_ff (the ramp to zero) without the servo
  Stopped,  ///< the trial is over (its end, or the ramp's): send 0
};

/// The loop's input for one tick.
struct OnlineCommand {
  double u_ff = 0.0;   ///< feed-forward spool command [m] (the ramp's value in Ramp)
  double x_ref = 0.0;  ///< displacement reference [m]
  OnlineMode mode = OnlineMode::Run;
};

/// One tick's record: the command as sent and the measured channels.
struct OnlineSample {
  double u = 0.0;   ///< spool command as sent [m]
  double x = 0.0;   ///< table displacement [m]
  double v = 0.0;   ///< table velocity [m/s] (the servo's; not fitted)
  double a = 0.0;   ///< table acceleration [m/s^2]
  double dP = 0.0;  ///< load pressure [Pa]
};

/// Why a trial stopped before its end.
enum class OnlineFault : int {
  None,
  Stroke,        ///< the measured |x| passed the problem's stroke bound
  Pressure,      ///< the measured |dP| passed Ps - Pr (a chamber outside [Pr, Ps])
  Measurement,   ///< a measured channel or the command was not finite
  FitDiverged,   ///< the fit's simulation left the finite numbers
  PlanEnded,     ///< the plan in force ended before a new one arrived
  PlantStopped,  ///< the table (or its emulator) stopped: abort()
};
/// "none", "stroke", "pressure", "measurement", "fit_diverged", "plan_ended", "plant_stopped".
const char* toString(OnlineFault f);

/// One re-plan, as plans.csv lists it.
struct OnlinePlanRecord {
  /// What became of it.
  enum class Outcome {
    FitOnly,      ///< during the lead-in: the estimate only (no plan switches in before the record)
    Published,    ///< published in time and in force from its first tick
    Late,         ///< published after its first tick: dropped by the loop
    SolveFailed,  ///< the solve did not converge: nothing published
    Pending,      ///< published; the loop had not reached its first tick when the trial ended
  };
  std::size_t index = 0;  ///< re-plan number, from 0
  double t_replan = 0.0;  ///< its instant t_r: the last measured sample [s, record time]
  double t_switch = 0.0;  ///< its first tick's time t_s [s]
  double t_end = 0.0;     ///< the end of its plan [s]
  Outcome outcome = Outcome::FitOnly;
  bool fitted = false;  ///< a fit ran (enough data)
  IdentificationSummary::Status fit_status = IdentificationSummary::Status::MaxIterations;
  int fit_iterations = 0;
  double fit_time_s = 0.0;
  double fit_cost = 0.0;  ///< the fit's cost at its estimate [-]
  SolverStatus solve_status = SolverStatus::InvalidProblem;
  int solve_iterations = 0;
  double solve_time_s = 0.0;
  double objective = 0.0;          ///< the plan's objective [cost units]
  std::string solve_message;       ///< the solver's message (why it stopped short, if it did)
  double time_s = 0.0;             ///< from its data being there to its publication (fit, prediction, solve) [s]
  std::vector<double> parameters;  ///< the estimate after it, in the order of OnlineOptions::estimate [SI]
  Eigen::Matrix<double, 5, 1> predicted_state = Eigen::Matrix<double, 5, 1>::Zero();  ///< at t_s: x, v, dP, sP, spool
};
/// "fit_only", "published", "late", "solve_failed", "pending".
const char* toString(OnlinePlanRecord::Outcome o);

/// The estimator and planner of one online trial, and the loop's side of the handoff.
/// Construct it, prepare() the first plan, then run the loop (command, servo, observe)
/// on one thread and plan() (or run()) on another; both may start once prepare() returned.
class OnlinePlanner {
 public:
  using Full = Eigen::Matrix<double, 5, 1>;  ///< x, v, dP, sP, spool

  /// `motion` (the record's consistent motion over spec's span) must outlive the planner.
  /// spec: the planning table (the nominal), weights, bounds, the span [t_begin, t_end]
  /// and record_window (windowSeismic), x0. Throws std::invalid_argument for invalid
  /// options (OnlineOptions::validate), a table with a valve_delay, an estimate that is not
  /// a table parameter, or a span shorter than two ticks.
  OnlinePlanner(const ConsistentMotion& motion, const SeismicProblemSpec& spec, OnlineOptions options);
  ~OnlinePlanner();
  OnlinePlanner(const OnlinePlanner&) = delete;
  OnlinePlanner& operator=(const OnlinePlanner&) = delete;

  // ---- the time line
  std::size_t ticks() const { return ticks_; }             ///< ticks of the trial (lead-in included)
  std::size_t recordTick() const { return record_tick_; }  ///< first tick of the record's span (spec.t_begin)
  double time(std::size_t k) const { return t_first_ + static_cast<double>(k) / o_.rate_hz; }  ///< t_k [s]
  double dt() const { return 1.0 / o_.rate_hz; }                                               ///< the tick [s]
  const OnlineOptions& options() const { return o_; }
  const SeismicProblemSpec& spec() const { return spec_; }

  // ---- set-up (before the threads)
  /// Solves the first plan, on spec.table from spec.x0 over [t_begin, t_begin + horizon],
  /// and puts it in force from recordTick(). Returns its summary: when it did not
  /// converge, no trial can start (the loop would only ramp down).
  const SolverSummary& prepare();

  // ---- the real-time side (the loop thread): no allocation, lock, exception or wait
  /// The feed-forward and reference of tick k (ticks in increasing order); at a published
  /// plan's first tick, that plan takes over.
  OnlineCommand command(std::size_t k) noexcept;
  /// The spool command to send: the servo on u_ff and x_ref with the measured x and v,
  /// clipped to +-u_max (Run); u_ff (Ramp); 0 (Stopped).
  double servo(const OnlineCommand& c, double x, double v) const noexcept;
  /// Logs tick k (the command as sent and the measured channels) for the planner and checks
  /// them against the limits (a fault starts the ramp at the next command()).
  void observe(std::size_t k, const OnlineSample& s) noexcept;
  /// Stops the trial with `why` (any thread): the ramp from the next command() on.
  void abort(OnlineFault why) noexcept;

  // ---- the planner side (one thread)
  /// Runs the next re-plan: waits for its data, fits, predicts, solves, publishes. Returns
  /// false when there is none left, or the loop stopped.
  bool plan();
  /// plan() until it returns false.
  void run();
  /// Ends plan()'s waits (any thread): the trial is over.
  void finish() noexcept;
  /// The planner has finished with every re-plan whose plan would switch in at or before
  /// tick k (for a loop paced by the planner: pace fast).
  bool readyFor(std::size_t k) const noexcept;

  // ---- results (after both threads stopped)
  OnlineFault fault() const noexcept { return static_cast<OnlineFault>(fault_.load(std::memory_order_acquire)); }
  std::size_t faultTick() const noexcept { return fault_tick_.load(std::memory_order_acquire); }
  /// Ticks the loop ran (its last command() was for tick ticksRun() - 1).
  std::size_t ticksRun() const noexcept { return observed_.load(std::memory_order_acquire); }
  std::size_t missedDeadlines() const noexcept { return missed_.load(std::memory_order_acquire); }
  std::size_t plansTaken() const noexcept { return taken_.load(std::memory_order_acquire); }
  /// Every re-plan, with its outcome settled.
  const std::vector<OnlinePlanRecord>& plans();
  /// The log: tick k's command as sent and measured channels, for k < ticksRun().
  const std::vector<OnlineSample>& samples() const { return log_; }
  const std::vector<double>& feedForward() const { return log_u_ff_; }  ///< u_ff played at each tick [m]
  const std::vector<double>& reference() const { return log_x_ref_; }   ///< x_ref played at each tick [m]
  /// The table estimate in force now (spec.table with the fitted parameters).
  const TableParams& estimate() const { return table_; }
  /// The last fit's summary (standard errors of its estimates); none before the first fit.
  const std::optional<IdentificationSummary>& lastFit() const { return last_fit_; }
  const SolverSummary& firstPlan() const { return first_plan_; }

 private:
  struct Buffer;
  struct Plan;
  void publish(const Plan& p, std::size_t first, std::size_t last);
  bool waitForData(std::size_t count);
  bool waitForDecision();
  void settle();
  void raise(OnlineFault f, std::size_t k) noexcept;
  std::unique_ptr<Plan> solvePlan(const Full& x0, std::size_t first, std::size_t last) const;
  Full predict(const Full& x_r, std::size_t k_r, std::size_t k_s) const;
  std::size_t switchTick(std::size_t j) const { return replan_ticks_[j] + latency_ticks_; }

  const ConsistentMotion& motion_;
  SeismicProblemSpec spec_;
  OnlineOptions o_;
  double t_first_ = 0.0;
  std::size_t ticks_ = 0, record_tick_ = 0, latency_ticks_ = 0, every_ticks_ = 0, horizon_ticks_ = 0, blend_ticks_ = 0,
              window_ticks_ = 0, min_window_ticks_ = 0, ramp_ticks_ = 0;
  std::vector<double> lead_in_u_;  ///< the lead-in's spool command, one per tick before recordTick()
  double stroke_limit_ = 0.0, dP_limit_ = 0.0;

  // the log (loop writes tick k, then releases observed_ = k + 1)
  std::vector<OnlineSample> log_;
  std::vector<double> log_u_ff_, log_x_ref_;
  std::atomic<std::size_t> observed_{0};

  // the handoff
  std::unique_ptr<Buffer[]> buffers_;
  std::atomic<std::uint64_t> pending_{0};  ///< (sequence << 1) | buffer of the last plan published; 0: none
  std::atomic<std::uint64_t> decided_{0};  ///< the last `pending_` value the loop decided on
  std::atomic<std::size_t> missed_{0}, taken_{0};
  std::atomic<int> fault_{0};
  std::atomic<std::size_t> fault_tick_{0};
  std::atomic<bool> finished_{false};
  std::atomic<std::size_t> planned_through_{0};  ///< re-plans with a switch before this tick are finished
  // the loop's own
  int active_ = 0;
  std::uint64_t seen_ = 0;
  bool ramping_ = false;
  std::size_t ramp_first_ = 0;
  double ramp_u0_ = 0.0, last_u_ = 0.0;

  // the planner's own
  std::size_t next_replan_ = 0;  ///< index j of the next re-plan
  int in_force_ = 0;             ///< the buffer in force, as the planner last learnt
  std::uint64_t sequence_ = 0;
  std::uint64_t last_published_ = 0;
  std::size_t last_record_ = 0;  ///< the plans_ entry of the last plan published
  TableParams table_;            ///< the estimate
  std::vector<FitUnknown> unknowns_;
  bool fit_converged_ = false;             ///< a fit has converged
  std::unique_ptr<Plan> warm_;             ///< the newest plan solved: the next one's warm start
  std::vector<std::size_t> replan_ticks_;  ///< the instant t_r of each re-plan, as a tick
  std::optional<IdentificationSummary> last_fit_;
  Eigen::MatrixXd last_states_;  ///< the last fit's states over its window
  std::size_t last_window_first_ = 0;
  std::vector<OnlinePlanRecord> plans_;
  SolverSummary first_plan_;
};

}  // namespace shaketraj
