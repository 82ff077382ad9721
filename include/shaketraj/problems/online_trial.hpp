#pragma once
/// \file online_trial.hpp
/// One online trial on an emulated table (docs/online.md): the OnlinePlanner of
/// problems/online.hpp with its two threads, the loop playing on a table model that stands
/// for the real one (its parameters, the truth, unknown to the planner), its measured
/// channels with seeded noise. What `shaketraj online` runs.
///
/// Each tick k the loop thread: measures the table (x, v, a = (Ap/Mt) dP, dP, each with
/// Gaussian noise of `noise_fraction` of the peak of its desired channel over the trial:
/// x_d, v_d, a_c and Mt/Ap a_c of eq. 13), takes command(k), sends servo() on the table's own
/// x and v (a controller's filtered feedback, as emulate's servo), logs the tick and the
/// noisy channels with observe(), and steps the table `substeps` RK4 steps with the command held (the
/// FixedStepPlant of control/fixed_rate.hpp, ShaketableValveModel with a spool lag). Paced by
/// the wall clock (OnlinePace::Realtime: tick k starts at k / rate_hz after the start, the
/// thread sleeping until then; both threads ask for SCHED_FIFO, the loop above the planner,
/// as a lab's controller PC runs them) or by the planner (Fast: tick k waits until every plan due by
/// then is published, so a run is deterministic). The planner thread runs
/// OnlinePlanner::run(). A table that leaves its stroke (|x| >= x0 or a non-finite state)
/// stops the trial at once (OnlineFault::PlantStopped).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/models/table_params.hpp"
#include "shaketraj/problems/online.hpp"

namespace shaketraj {

/// The emulated table the trial is played on.
struct OnlinePlant {
  TableParams table;             ///< the truth (its valve_tau a spool lag; no valve_delay)
  double noise_fraction = 0.01;  ///< measurement noise std / the peak of the desired channel [-]. Default 0.01
  std::uint64_t seed = 1;        ///< seed of the noise (std::mt19937_64). Default 1
  int substeps = 16;             ///< RK4 steps of the table per tick. Default 16
};

/// How the loop is paced.
enum class OnlinePace {
  Realtime,  ///< by the wall clock, one tick per 1 / rate_hz
  Fast,      ///< as fast as the planner lets it: each plan is in force from its first tick (tests)
};
/// "realtime", "fast".
const char* toString(OnlinePace p);
/// The pace named `name` ("realtime" or "fast"); none for another name.
std::optional<OnlinePace> onlinePaceFromString(const std::string& name);

/// What an online trial returns.
struct OnlineTrialResult {
  OnlinePace pace = OnlinePace::Fast;
  OnlineFault fault = OnlineFault::None;  ///< why it stopped early (None: it ran to its end)
  std::string message;                    ///< the fault in words (empty without one)
  double fault_time = 0.0;                ///< where the fault was raised [s, record time]
  SolverSummary first_plan;               ///< the plan on the nominal table in force at the record's start
  // the trial, one entry per tick run
  std::vector<double> t;                ///< [s], record time (negative in a lead-in before a record starting at 0)
  std::vector<double> u;                ///< spool command as sent [m]
  std::vector<double> u_ff;             ///< feed-forward [m]
  std::vector<double> x_ref;            ///< displacement reference [m]
  std::vector<double> x, v, a, dP;      ///< measured [m, m/s, m/s^2, Pa]
  std::vector<double> a_desired;        ///< a_c of eq. 13 [m/s^2] (0 in the lead-in)
  std::vector<double> a_true;           ///< the emulated table's acceleration, noise-free [m/s^2]
  std::vector<OnlinePlanRecord> plans;  ///< every re-plan
  // the loop
  std::size_t ticks = 0;            ///< ticks run
  double tick_mean_us = 0.0;        ///< mean tick (measure, command, servo, log, the table's step) [us]
  double tick_worst_us = 0.0;       ///< the worst tick [us]
  double wake_late_worst_us = 0.0;  ///< Realtime: the latest start of a tick after its due time [us]
  bool realtime_priority = false;   ///< Realtime: the loop thread runs under SCHED_FIFO
  bool planner_priority = false;    ///< Realtime: the planner thread runs under SCHED_FIFO, below the loop
  double loop_seconds = 0.0;        ///< wall time from the first tick to the last [s]
  // the planner
  std::size_t replans = 0;                           ///< plans published in time and taken
  std::size_t missed_deadlines = 0;                  ///< plans published late and dropped
  std::size_t failed_plans = 0;                      ///< solves that did not converge (nothing published)
  double replan_mean_s = 0.0, replan_worst_s = 0.0;  ///< over the published plans: data to publication [s]
  double fit_mean_s = 0.0, solve_mean_s = 0.0;       ///< the same split [s]
  // the figures, over the record window (record_window of the spec) of the ticks run
  double rms_accel_error = 0.0;                   ///< measured a - a_c [m/s^2]
  double rms_accel_error_true = 0.0;              ///< the table's noise-free a - a_c [m/s^2]
  double max_accel_error_true = 0.0;              ///< [m/s^2]
  std::size_t window_samples = 0;                 ///< ticks in the window
  TableParams estimate;                           ///< the planner's table at the end
  std::optional<IdentificationSummary> last_fit;  ///< the last fit (estimates with standard errors)

  /// The trial ran to its end without a fault.
  bool completed() const { return fault == OnlineFault::None; }
  /// One line: status, ticks, re-plans, misses, the errors.
  std::string briefReport() const;
  /// Several lines: the brief report, the loop's and the planner's times, the estimate.
  std::string fullReport() const;
};

/// An offline plan played on the emulated table, for comparison with an online trial.
struct PlayedPlan {
  SolverSummary plan;          ///< Example I's solve
  double rms_accel_error = 0;  ///< the table's noise-free a - a_c over the record window [m/s^2]
  std::size_t samples = 0;     ///< ticks in the window
};

/// Example I of `motion` solved over spec's span on `spec.table` (spec's weights and bounds;
/// the ARE terminal weights of that table, with its spool lag if any), its command sampled
/// at the loop's ticks (linear between the plan's grid points) and played on `plant` in the
/// loop of runOnlineTrial (options.rate_hz, kp, kv, x_ref the plan's x; noise-free). With
/// spec.table = plant.table it is the **floor** of an online trial: the optimum planned
/// with the true parameters, played on the same table; with the nominal table, the nominal
/// plan. Throws std::invalid_argument as emulateTrial does.
PlayedPlan playPlannedTrial(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                            const OnlineOptions& options, const OnlinePlant& plant);

/// Plays the online trial of `motion` (its consistent motion over spec's span) planned on
/// `spec` (problems/online.hpp) with `options` on `plant`. Throws std::invalid_argument for
/// what OnlinePlanner refuses, or a plant table that is invalid or has a valve_delay. When
/// the first plan does not converge the trial does not start: the result has no ticks and
/// its fault is PlanEnded, first_plan says why. The calling thread waits for the two threads
/// and passes options.progress their lines (the first plan's, then each re-plan's as the
/// planner finishes it); an exception of options.progress aborts the trial (the ramp down),
/// and is rethrown once both threads have ended.
OnlineTrialResult runOnlineTrial(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                 const OnlineOptions& options, const OnlinePlant& plant, OnlinePace pace);

}  // namespace shaketraj
