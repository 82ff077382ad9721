// The online trial (problems/online.hpp, online_trial.hpp; docs/online.md): El Centro planned
// on table A and played on the "true" table of the drive-iteration validation (Mt +15 %,
// Kl x 3, Cd -8 %, kappa -20 %, a 5 ms spool lag) with seeded noise: the error against the
// emulated truth, the estimate, the joins at the switches, determinism under pace fast, a slow
// planner that does not delay the loop, the ramp after a fault, and the settings refused.
// These tests also run under ThreadSanitizer (scripts/sanitize.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "shaketraj/control/fixed_rate.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/online.hpp"
#include "shaketraj/problems/online_trial.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

// The validation's true table (docs/identification.md: table A with Mt +15 %, Kl x 3, Cd -8 %,
// kappa -20 % and a 5 ms spool lag), as shipped in data/identify/true_table.yaml.
TableParams trueTable() {
  return loadTableConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/identify/true_table.yaml").params;
}

// El Centro over [w0, w1] with `lead` s of ground at rest before and `settle` after,
// planned on `table`.
struct ElCentro {
  std::unique_ptr<ConsistentMotion> motion;
  SeismicJob job;
};
ElCentro elCentro(double w0, double w1, double lead, double settle, const TableParams& table = referenceTableA()) {
  static const Accelerogram record = [] {
    RecordSpec rs;
    rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv";
    rs.format = RecordFormat::Csv;
    rs.units = AccelUnits::G;
    return readRecord(rs);
  }();
  ElCentro e;
  e.job.motion.q_p = 0.156;
  e.job.motion.q_v = 0.395;
  e.job.motion.r = 1.0;
  e.job.window = std::array<double, 2>{w0, w1};
  e.job.ends.lead_in = lead;
  e.job.ends.settle = settle;
  e.job.ends.taper = std::min(1.0, lead);
  const Accelerogram ground = windowSeismic(e.job, record);
  e.motion = std::make_unique<ConsistentMotion>(ground, e.job.motion);
  SeismicProblemSpec& s = e.job.problem;
  s.table = table;
  s.P1 = areTerminalWeight(table, s.Q, s.R);
  if (table.valve_tau > 0.0) s.P1_valve = valveTerminalWeight(table, s.Q, s.R);
  return e;
}

std::vector<FitUnknown> unknowns(std::initializer_list<const char*> names) {
  std::vector<FitUnknown> u;
  for (const char* n : names) u.push_back(*fitUnknownFromString(n));
  return u;
}

OnlineOptions estimating() {
  OnlineOptions o;
  o.estimate = unknowns({"Mt", "Kl", "Cd", "kappa", "valve_tau"});
  return o;
}

OnlinePlant truthPlant() {
  OnlinePlant p;
  p.table = trueTable();
  p.noise_fraction = 0.01;
  p.seed = 5;
  return p;
}

// The largest step of `y` at the ticks in `at`, and elsewhere.
std::pair<double, double> stepsAt(const std::vector<double>& y, const std::vector<std::size_t>& at) {
  double there = 0.0, elsewhere = 0.0;
  for (std::size_t k = 1; k < y.size(); ++k) {
    const double d = std::abs(y[k] - y[k - 1]);
    if (std::find(at.begin(), at.end(), k) != at.end())
      there = std::max(there, d);
    else
      elsewhere = std::max(elsewhere, d);
  }
  return {there, elsewhere};
}

}  // namespace

TEST(Online, ReplanningOnTheFittedTableApproachesTheFloor) {
  ElCentro e = elCentro(1.5, 5.5, 0.5, 1.0);
  OnlineOptions o = estimating();
  o.lead_in.seconds = 2.0;
  const OnlineTrialResult r = runOnlineTrial(*e.motion, e.job.problem, o, truthPlant(), OnlinePace::Fast);
  std::printf("%s", r.fullReport().c_str());
  ASSERT_TRUE(r.completed()) << r.message;
  EXPECT_EQ(
      r.ticks,
      static_cast<std::size_t>(std::llround((e.job.problem.t_end - e.job.problem.t_begin + 2.0) * o.rate_hz)) + 1);
  EXPECT_EQ(r.missed_deadlines, 0u);  // pace fast: every plan is in time
  EXPECT_EQ(r.failed_plans, 0u);
  EXPECT_GE(r.replans, 20u);
  // the nominal plan and the floor (the true table's optimum), each played on the true table
  SeismicProblemSpec truth_spec = e.job.problem;
  truth_spec.table = trueTable();
  const double nominal = playPlannedTrial(*e.motion, e.job.problem, o, truthPlant()).rms_accel_error;
  const double floor = playPlannedTrial(*e.motion, truth_spec, o, truthPlant()).rms_accel_error;
  std::printf("nominal plan %.5f, floor %.5f, online %.5f m/s^2 (%.3f x the floor)\n", nominal, floor,
              r.rms_accel_error_true, r.rms_accel_error_true / floor);
  EXPECT_GT(nominal, 2.0 * floor);  // the problem: the nominal plan is far off on the true table
  EXPECT_LT(r.rms_accel_error_true, 1.2 * floor);
  // the estimate near the truth
  for (const char* n : {"Mt", "Cd", "kappa", "valve_tau"}) {
    const TableParameter q = *tableParameterFromString(n);
    EXPECT_NEAR(tableParameter(r.estimate, q) / tableParameter(trueTable(), q), 1.0, 0.1) << n;
  }
  // no jump at the switches: u_ff and x_ref step there no more than the plans do between
  std::vector<std::size_t> switches;
  for (const OnlinePlanRecord& p : r.plans)
    if (p.outcome == OnlinePlanRecord::Outcome::Published)
      switches.push_back(static_cast<std::size_t>(std::llround((p.t_switch - r.t.front()) * o.rate_hz)));
  const auto [u_there, u_elsewhere] = stepsAt(r.u_ff, switches);
  const auto [x_there, x_elsewhere] = stepsAt(r.x_ref, switches);
  EXPECT_LE(u_there, u_elsewhere);
  EXPECT_LE(x_there, x_elsewhere);
}

TEST(Online, PaceFastIsDeterministic) {
  ElCentro e = elCentro(1.5, 3.0, 0.5, 0.5);
  OnlineOptions o = estimating();
  o.min_estimation_window = 0.5;
  const OnlineTrialResult a = runOnlineTrial(*e.motion, e.job.problem, o, truthPlant(), OnlinePace::Fast);
  const OnlineTrialResult b = runOnlineTrial(*e.motion, e.job.problem, o, truthPlant(), OnlinePace::Fast);
  ASSERT_TRUE(a.completed()) << a.message;
  EXPECT_GE(a.replans, 5u);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.a_true, b.a_true);
  ASSERT_EQ(a.plans.size(), b.plans.size());
  for (std::size_t i = 0; i < a.plans.size(); ++i) {
    EXPECT_EQ(a.plans[i].parameters, b.plans[i].parameters) << i;
    EXPECT_EQ(a.plans[i].outcome, b.plans[i].outcome) << i;
  }
}

TEST(Online, ASlowPlannerDoesNotDelayTheLoop) {
  // 1.5 s of trial, shorter than the first plan: every re-plan sleeps past its deadline
  ElCentro e = elCentro(1.5, 2.5, 0.25, 0.25);
  OnlineOptions o = estimating();
  o.min_estimation_window = 0.25;
  const auto sleep = std::chrono::milliseconds(300);
  o.before_publish = [sleep] { std::this_thread::sleep_for(sleep); };
  const OnlineTrialResult r = runOnlineTrial(*e.motion, e.job.problem, o, truthPlant(), OnlinePace::Realtime);
  std::printf("%s", r.fullReport().c_str());
  ASSERT_TRUE(r.completed()) << r.message;
  const double span = e.job.problem.t_end - e.job.problem.t_begin;
  EXPECT_EQ(r.ticks, static_cast<std::size_t>(std::llround(span * o.rate_hz)) + 1);
  EXPECT_GE(r.missed_deadlines, 1u);
  EXPECT_EQ(r.replans, 0u);
  std::size_t late = 0;
  for (const OnlinePlanRecord& p : r.plans) late += p.outcome == OnlinePlanRecord::Outcome::Late;
  EXPECT_EQ(late, r.missed_deadlines);
  // the loop kept the wall clock: it did not wait for the planner's 0.3 s per plan
  EXPECT_LT(r.loop_seconds, span + 0.25);
  EXPECT_GE(r.loop_seconds, span - 0.05);
}

TEST(Online, AFaultRampsTheCommandToZero) {
  // the lab's loop on the library's API, one thread: the first plan is in force over the
  // whole (short) trial; a non-finite measurement at tick 600 is a fault
  ElCentro e = elCentro(1.5, 2.5, 0.25, 0.25);
  OnlineOptions o;
  o.kp = 0.01;
  o.ramp_down = 0.1;
  OnlinePlanner planner(*e.motion, e.job.problem, o);
  ASSERT_TRUE(planner.prepare().converged());
  const ShaketableModel<double> model(referenceTableA());
  FixedStepPlant<ShaketableModel<double>> table(model, planner.dt() / 8, ShaketableModel<double>::State::Zero());
  const std::size_t fault_at = 600, ramp = static_cast<std::size_t>(std::llround(o.ramp_down * o.rate_hz));
  std::vector<double> sent;
  std::size_t k = 0;
  for (; k < planner.ticks(); ++k) {
    const auto& s = table.state();
    const OnlineCommand c = planner.command(k);
    if (c.mode == OnlineMode::Stopped) break;
    EXPECT_EQ(c.mode, k <= fault_at ? OnlineMode::Run : OnlineMode::Ramp) << k;
    const double u = planner.servo(c, s(0), s(1));
    if (c.mode == OnlineMode::Run) {
      EXPECT_DOUBLE_EQ(u, std::clamp(c.u_ff + o.kp * (c.x_ref - s(0)), -e.job.problem.u_max, e.job.problem.u_max));
    }
    sent.push_back(u);
    OnlineSample y{u, s(0), s(1), referenceTableA().Ap / referenceTableA().Mt * s(2), s(2)};
    if (k == fault_at) y.x = std::nan("");
    planner.observe(k, y);
    for (int i = 0; i < 8; ++i) table.step(ShaketableModel<double>::Input(u));
  }
  EXPECT_EQ(planner.fault(), OnlineFault::Measurement);
  EXPECT_EQ(planner.faultTick(), fault_at);
  EXPECT_EQ(k, fault_at + ramp);  // stopped when the ramp reached zero
  const double u0 = sent[fault_at];
  EXPECT_GT(std::abs(u0), 1e-6);
  for (std::size_t i = 1; i < ramp; ++i)
    EXPECT_NEAR(sent[fault_at + i], u0 * (1.0 - static_cast<double>(i) / static_cast<double>(ramp)), 1e-15) << i;
  EXPECT_EQ(planner.command(k + 1).mode, OnlineMode::Stopped);
  EXPECT_EQ(planner.servo(planner.command(k + 1), 0.0, 0.0), 0.0);
}

TEST(Online, RefusesSettingsThatCannotWork) {
  auto why = [](auto change) {
    OnlineOptions o;
    change(o);
    return o.validate();
  };
  EXPECT_EQ(why([](OnlineOptions&) {}), "");
  EXPECT_EQ(why([](OnlineOptions& o) { o.rate_hz = 0.0; }).rfind("rate_hz:", 0), 0u);
  EXPECT_EQ(why([](OnlineOptions& o) { o.horizon = 0.25; }).rfind("horizon:", 0), 0u);
  EXPECT_EQ(why([](OnlineOptions& o) { o.latency = 0.5; }).rfind("latency:", 0), 0u);
  EXPECT_EQ(why([](OnlineOptions& o) { o.min_estimation_window = 5.0; }).rfind("min_estimation_window:", 0), 0u);
  EXPECT_EQ(why([](OnlineOptions& o) { o.estimate = {FitUnknown::initialState(0)}; }).rfind("estimate:", 0), 0u);
  ElCentro e = elCentro(1.5, 2.5, 0.25, 0.25);
  SeismicProblemSpec delayed = e.job.problem;
  delayed.table.valve_delay = 1e-3;
  EXPECT_THROW(OnlinePlanner(*e.motion, delayed, OnlineOptions{}), std::invalid_argument);
  // the first plan (2 s) would end before the first re-plan (1.9 s of data, 0.25 s later) takes over
  ElCentro longer = elCentro(1.5, 5.5, 0.25, 0.25);
  OnlineOptions late_first;
  late_first.min_estimation_window = 1.9;
  EXPECT_THROW(OnlinePlanner(*longer.motion, longer.job.problem, late_first), std::invalid_argument);
}

TEST(Online, AWindowOfATrialStartsWhereTheSpoolIs) {
  // the sliding-window fit simulates a window cut from the trial: with the spool's state at
  // the cut (IdentificationOptions::initial_spool) it is the trial's own response there
  const TableParams p = trueTable();
  TrialEmulationOptions eo;
  eo.dt = 1e-3;
  eo.substeps = 1;
  eo.noise_fraction = 0.0;
  std::vector<double> u(3000);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = 3e-4 * std::sin(2.0 * M_PI * 3.0 * 1e-3 * static_cast<double>(k));
  const MeasuredTrial whole = emulateTrial(p, u, {}, eo);
  IdentificationOptions o;
  o.max_step = eo.dt;
  const TrialSimulation full = simulateTrial(p, whole, Eigen::Vector4d::Zero(), {}, o);
  const std::size_t cut = 1234;
  MeasuredTrial tail;
  tail.dt = whole.dt;
  tail.u.assign(whole.u.begin() + cut, whole.u.end());
  tail.channel(TrialChannel::x).assign(tail.u.size(), 0.0);
  const Eigen::Vector4d s0 = full.states.col(cut).head<4>();
  const TrialSimulation at_rest = simulateTrial(p, tail, s0, {}, o);
  o.initial_spool = full.states(4, cut);
  const TrialSimulation spool = simulateTrial(p, tail, s0, {}, o);
  double worst = 0.0, worst_rest = 0.0;
  for (Eigen::Index k = 0; k < spool.y.cols(); ++k) {
    worst = std::max(worst, std::abs(spool.y(1, k) - full.y(1, k + cut)));
    worst_rest = std::max(worst_rest, std::abs(at_rest.y(1, k) - full.y(1, k + cut)));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(worst_rest, 1e-2);
}

// A plant carrying a specimen is the loaded table: the loop's noise-free acceleration is that of
// the same commands played by emulate on the table with the specimen (the same RK4 steps), and
// not the bare table's; the planner, which plans the bare table, still completes the trial.
TEST(Online, APlantWithASpecimenIsTheLoadedTable) {
  ElCentro e = elCentro(1.5, 3.0, 0.5, 0.5);
  OnlineOptions o = estimating();
  o.min_estimation_window = 0.5;
  OnlinePlant plant = truthPlant();
  plant.noise_fraction = 0.0;
  plant.table.specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}};
  const OnlineTrialResult r = runOnlineTrial(*e.motion, e.job.problem, o, plant, OnlinePace::Fast);
  ASSERT_TRUE(r.completed()) << r.message;
  EXPECT_GE(r.replans, 5u);
  TrialEmulationOptions eo;
  eo.dt = 1.0 / o.rate_hz;
  eo.substeps = plant.substeps;
  eo.kp = o.kp;
  eo.kv = o.kv;
  eo.noise_fraction = 0.0;
  eo.t0 = r.t.front();
  const MeasuredTrial loaded = emulateTrial(plant.table, r.u, {}, eo);
  TableParams bare_table = plant.table;
  bare_table.specimen.modes.clear();
  const MeasuredTrial bare = emulateTrial(bare_table, r.u, {}, eo);
  ASSERT_EQ(loaded.channel(TrialChannel::a).size(), r.a_true.size());
  double peak = 0.0, d_loaded = 0.0, d_bare = 0.0;
  for (std::size_t k = 0; k < r.a_true.size(); ++k) {
    peak = std::max(peak, std::abs(r.a_true[k]));
    d_loaded = std::max(d_loaded, std::abs(r.a_true[k] - loaded.channel(TrialChannel::a)[k]));
    d_bare = std::max(d_bare, std::abs(r.a_true[k] - bare.channel(TrialChannel::a)[k]));
  }
  EXPECT_LT(d_loaded, 1e-9 * peak);
  EXPECT_GT(d_bare, 0.05 * peak) << "the specimen loads the table";
}

TEST(Online, ProgressLinesComeOnTheCallingThreadAndAThrowStopsTheTrial) {
  ElCentro e = elCentro(1.5, 3.0, 0.5, 0.5);
  OnlineOptions o = estimating();
  o.min_estimation_window = 0.5;
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::string> lines;
  bool elsewhere = false;
  o.progress = [&](const std::string& line) {
    elsewhere = elsewhere || std::this_thread::get_id() != caller;
    lines.push_back(line);
  };
  const OnlineTrialResult r = runOnlineTrial(*e.motion, e.job.problem, o, truthPlant(), OnlinePace::Fast);
  ASSERT_TRUE(r.completed()) << r.message;
  EXPECT_FALSE(elsewhere);
  ASSERT_EQ(lines.size(), r.plans.size() + 1) << "the first plan's line, then one per re-plan";
  EXPECT_EQ(lines[0].rfind("online: first plan on the nominal table: converged", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("online: re-plan 0 at t = 1.5000 s: published for t = 1.7500 s; fit ", 0), 0u) << lines[1];

  // the second re-plan's line throws: the trial stops there, its threads ended, the exception rethrown
  struct Stop {};
  std::size_t calls = 0;
  o.progress = [&](const std::string&) {
    if (++calls == 3) throw Stop{};
  };
  std::atomic<std::size_t> published{0};
  o.before_publish = [&] { ++published; };
  EXPECT_THROW(runOnlineTrial(*e.motion, e.job.problem, o, truthPlant(), OnlinePace::Fast), Stop);
  EXPECT_EQ(calls, 3u) << "no line after the throw";
  // the planner stopped with the trial: at most a plan or two after the line that threw
  EXPECT_LE(published.load(), 4u);
  EXPECT_GE(r.plans.size(), 6u);
}
