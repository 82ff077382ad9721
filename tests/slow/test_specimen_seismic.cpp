// Example I on a table carrying a flexible specimen (problems/seismic_specimen.hpp), measured as
// a lab would: each plan's drive played on the project's independent fixed-step simulation of
// the table with its specimen (problems/trial.hpp), the table acceleration compared with the
// record's. The case of docs/problems.md: El Centro 0-20 s on table A with a two-mode specimen
// (1600 kg at 3.0 Hz, 2 %; 400 kg at 11 Hz, 3 %), against the plans that lump the specimen into
// Mt or leave it out; a stiff mode tends to the lumped mass; the back ends agree; identify finds
// a mode from a noisy trial.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/problems/identification.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/signal/random_signal.hpp"

using namespace shaketraj;

namespace {

std::string source(const char* rel) { return std::string(SHAKETRAJ_SOURCE_DIR) + rel; }

Accelerogram elCentro() {
  RecordSpec rs;
  rs.path = source("/data/records/elcentro_1940_ns.csv");
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  return readRecord(rs);
}

TableParams withTwoModes() {
  TableParams p = referenceTableA();
  p.specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}};
  return p;
}

// A solve job on `table` over `window` of `record` as the CLI runs it (prepare {Q: [0.156,
// 0.395], R: 1}, the default ends and weights, P1 = are; with a specimen, the base-shear
// weight `base_shear`), solved.
struct Plan {
  SeismicJob job;
  Accelerogram ground;
  std::unique_ptr<ConsistentMotion> motion;
  SeismicResult result;
};
Plan plan(const Accelerogram& record, const TableParams& table, std::array<double, 2> window,
          const SeismicSolverOptions& solver = {}, double base_shear = 1.0, const RestEnds* ends = nullptr,
          double pressure_weight_scale = 1.0) {
  Plan p;
  if (ends) p.job.ends = *ends;
  p.job.motion.q_p = 0.156;
  p.job.motion.q_v = 0.395;
  p.job.motion.r = 1.0;
  p.job.window = window;
  p.job.problem.table = table;
  p.job.solver = solver;
  p.ground = windowSeismic(p.job, record);
  SeismicProblemSpec& s = p.job.problem;
  s.Q(2, 2) *= pressure_weight_scale;
  s.P1 = areTerminalWeight(table, s.Q, s.R);
  if (table.valve_tau > 0) s.P1_valve = valveTerminalWeight(table, s.Q, s.R);
  s.base_shear_weight = base_shear;
  if (!table.specimen.empty()) s.P1_specimen = specimenTerminalWeight(table, s.Q, s.R, base_shear);
  p.motion = std::make_unique<ConsistentMotion>(p.ground, p.job.motion);
  p.result = solveSeismic(*p.motion, s, p.job.solver);
  return p;
}

// The plan's drive played open loop at `rate` Hz (held over each sample) on `truth`, from
// rest, noise-free; the RMS of its table acceleration against a_c over the record window, and
// against the plan's own prediction of it.
struct Replay {
  double rms_error = 0.0;  // a_played - a_c [m/s^2]
  double max_error = 0.0;
  double rms_vs_plan = 0.0;  // a_played - the plan's a_table [m/s^2]
  double rms_accel = 0.0;    // of a_c
};
Replay replay(const Plan& p, const TableParams& truth, double rate) {
  DriveScaling metres;
  metres.unit = CommandUnit::Metre;
  const SeismicProblemSpec& s = p.job.problem;
  const DriveSignal d = seismicDrive(p.result, rate, s.t_begin, metres);
  TrialEmulationOptions eo;
  eo.dt = d.dt();
  eo.substeps = 4;
  eo.noise_fraction = 0.0;
  eo.t0 = d.t0;
  const MeasuredTrial trial = emulateTrial(truth, d.u, {}, eo);  // d.u: the drive (the command with a lag)
  const auto& a = trial.channel(TrialChannel::a);
  const auto& grid = p.result.solution.t;
  Replay r;
  double se = 0, sp = 0, sa = 0;
  std::size_t n = 0;
  const std::array<double, 2> w = *s.record_window;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double t = d.t0 + static_cast<double>(k) * d.dt();
    if (t < w[0] || t > w[1]) continue;
    const double ac = p.motion->eval(t).a_c;
    // the plan's acceleration, linear between its grid points
    const double tau = t - s.t_begin;
    const auto j = std::min(static_cast<std::size_t>(std::upper_bound(grid.begin(), grid.end(), tau) - grid.begin()),
                            grid.size() - 1);
    const std::size_t i = j == 0 ? 0 : j - 1;
    const double f = grid[j] > grid[i] ? (tau - grid[i]) / (grid[j] - grid[i]) : 0.0;
    const double ap = (1 - f) * p.result.accel_achieved[i] + f * p.result.accel_achieved[j];
    se += (a[k] - ac) * (a[k] - ac);
    sp += (a[k] - ap) * (a[k] - ap);
    sa += ac * ac;
    r.max_error = std::max(r.max_error, std::abs(a[k] - ac));
    ++n;
  }
  r.rms_error = std::sqrt(se / static_cast<double>(n));
  r.rms_vs_plan = std::sqrt(sp / static_cast<double>(n));
  r.rms_accel = std::sqrt(sa / static_cast<double>(n));
  return r;
}

}  // namespace

// The case. The drive of the specimen's plan, played on the table with that specimen,
// reproduces what the plan predicts, and beats the plan that lumps the specimen into Mt by
// at least 3x and the plan that leaves it out by at least 1.5x in RMS table-acceleration error.
TEST(SpecimenSeismic, ElCentroWithATwoModeSpecimenBeatsLumpingAndLeavingItOut) {
  const Accelerogram record = elCentro();
  const TableParams truth = withTwoModes();
  TableParams lumped = referenceTableA(), left_out = referenceTableA();
  lumped.Mt = truth.Mt + truth.specimen.totalMass();
  const std::array<double, 2> window{0.0, 20.0};
  const Plan with = plan(record, truth, window), lump = plan(record, lumped, window),
             free = plan(record, left_out, window);
  for (const Plan* p : {&with, &lump, &free})
    ASSERT_TRUE(p->result.solution.summary.converged()) << p->result.solution.summary.fullReport();
  // played at 4096 Hz: the controller's hold adds a quarter of a 1024 Hz sample's lag
  constexpr double kRate = 4096.0;
  const Replay rw = replay(with, truth, kRate), rl = replay(lump, truth, kRate), rf = replay(free, truth, kRate);
  std::printf(
      "RMS table-acceleration error on the table with the specimen [m/s^2]:\n"
      "  specimen plan %.4g (max %.3g; it predicts %.4g; played against predicted %.3g)\n"
      "  lumped (Mt = %.0f kg) %.4g (max %.3g; it predicts %.4g)\n"
      "  left out (Mt = %.0f kg) %.4g (max %.3g; it predicts %.4g)\n"
      "  RMS a_c %.4g; solve times %.3g, %.3g, %.3g s\n",
      rw.rms_error, rw.max_error, with.result.window.rms_accel_error, rw.rms_vs_plan, lumped.Mt, rl.rms_error,
      rl.max_error, lump.result.window.rms_accel_error, left_out.Mt, rf.rms_error, rf.max_error,
      free.result.window.rms_accel_error, rw.rms_accel, with.result.solution.summary.time_s,
      lump.result.solution.summary.time_s, free.result.solution.summary.time_s);
  // the drive reproduces the plan's prediction (to the hold of the played drive and the
  // independent simulation's step)
  EXPECT_LT(rw.rms_vs_plan, 0.02 * rw.rms_accel);
  EXPECT_LT(rw.rms_error, 1.5 * with.result.window.rms_accel_error + 0.01 * rw.rms_accel);
  // the plans that do not model the specimen are wrong exactly where it matters
  EXPECT_GT(rl.rms_error, 3.0 * rw.rms_error);
  EXPECT_GT(rf.rms_error, 1.5 * rw.rms_error);
  // the specimen's response is reported, and carries most of the actuator's force
  ASSERT_EQ(with.result.specimen.modes(), 2);
  double shear = 0, actuator = 0;
  for (const double f : with.result.specimen.base_shear) shear = std::max(shear, std::abs(f));
  for (const auto& x : with.result.solution.x) actuator = std::max(actuator, std::abs(truth.Ap * x(2)));
  std::printf("peak base shear %.4g kN, peak actuator force %.4g kN\n", shear * 1e-3, actuator * 1e-3);
  EXPECT_GT(shear, 0.5 * actuator);
}

// A very stiff mode moves with the platen: the plan tends to the bare table's with the mode's
// mass lumped into Mt, the closer the stiffer (the mode's force -m (a + y'') - c y' tends to
// -m a: its inertia as (f_content / f_mode)^2, its damping c = 2 zeta m w only as
// f_content / f_mode). The problems compared weigh the same things: the specimen's without
// the base-shear weight, which the lumped problem does not have, and the lumped one with its
// pressure weight scaled by (Mt / (Mt + m))^2, since the specimen's problem weighs
// Mt a / Ap where the lumped one weighs (Mt + m) a / Ap. From 50 to 100 Hz the difference
// falls as the inertia's (f_content / f_mode)^2 (0.85 % to 0.17 %); from 100 to 200 Hz it
// stays at 0.13-0.17 %, a part that does not depend on the mode (the same without damping),
// not yet explained: candidates are the two AREs' terminal weights and the state scaling.
TEST(SpecimenSeismic, AStiffModeTendsToTheLumpedRigidMass) {
  RecordSpec rs;
  rs.path = source("/data/synthetic_default.csv");
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  const Accelerogram record = readRecord(rs);
  const double m = 500.0;
  TableParams lumped = referenceTableA();
  const double Mt = lumped.Mt;
  lumped.Mt += m;
  SeismicSolverOptions fine;
  fine.pronto.discrete.step = 2.5e-4;  // resolves 200 Hz with 20 steps per period
  const Plan ref = plan(record, lumped, {2.0, 4.0}, fine, 1.0, nullptr, std::pow(Mt / (Mt + m), 2));
  ASSERT_TRUE(ref.result.solution.summary.converged());
  std::vector<double> rels;
  for (const double f : {50.0, 100.0, 200.0}) {
    TableParams p = referenceTableA();
    p.specimen.modes = {{m, f, 0.02}};
    const Plan s = plan(record, p, {2.0, 4.0}, fine, 0.0);
    ASSERT_TRUE(s.result.solution.summary.converged()) << f << ": " << s.result.solution.summary.fullReport();
    ASSERT_EQ(s.result.solution.t.size(), ref.result.solution.t.size());
    double du = 0, nu = 0;
    for (std::size_t k = 0; k < s.result.solution.t.size(); ++k) {
      du += std::pow(s.result.solution.u[k](0) - ref.result.solution.u[k](0), 2);
      nu += std::pow(ref.result.solution.u[k](0), 2);
    }
    const double rel = std::sqrt(du / nu);
    std::printf("mode at %5.0f Hz: drive differs from the lumped plan's by %.3g (RMS, relative)\n", f, rel);
    rels.push_back(rel);
  }
  EXPECT_LT(rels[1], 0.25 * rels[0]);  // 50 to 100 Hz: the inertia's (f_content / f_mode)^2
  EXPECT_LE(rels[2], rels[1]);
  EXPECT_LT(rels[2], 0.002);
}

// The four methods on the specimen's problem (1 mode, 1 s of El Centro between 0.5 s of rest): the discrete PRONTO,
// PRONTO on CVODES, Ipopt and NLopt reach the same optimum; with a spool lag, both PRONTO back
// ends.
TEST(SpecimenSeismic, EveryMethodAndBackEndReachesTheSameOptimum) {
  const Accelerogram record = elCentro();
  TableParams p = referenceTableA();
  p.specimen.modes = {{1600.0, 3.0, 0.02}};
  RestEnds ends;  // 0.5 s of rest on each side: 2 s in all
  ends.lead_in = 0.5;
  ends.settle = 0.5;
  ends.taper = 0.5;
  auto solveWith = [&](const TableParams& t, SeismicSolverOptions::Method m, ProntoBackend b) {
    SeismicSolverOptions o;
    o.method = m;
    o.pronto.backend = b;
    o.pronto.discrete.step = 5e-4;
    o.ipopt.grid_dt = 5e-4;
    return plan(record, t, {1.0, 2.0}, o, 1.0, &ends);
  };
  using Method = SeismicSolverOptions::Method;
  const Plan d = solveWith(p, Method::Pronto, ProntoBackend::Discrete);
  const Plan c = solveWith(p, Method::Pronto, ProntoBackend::Continuous);
  const Plan i = solveWith(p, Method::Ipopt, ProntoBackend::Discrete);
  const Plan n = solveWith(p, Method::Nlopt, ProntoBackend::Discrete);
  for (const Plan* q : {&d, &c, &i, &n})
    ASSERT_TRUE(q->result.solution.summary.converged()) << q->result.solution.summary.fullReport();
  const double J = d.result.solution.summary.objective;
  std::printf("objective: discrete %.9g, CVODES %.9g, Ipopt %.9g, NLopt %.9g\n", J, c.result.solution.summary.objective,
              i.result.solution.summary.objective, n.result.solution.summary.objective);
  EXPECT_NEAR(c.result.solution.summary.objective, J, 1e-4 * J);
  EXPECT_NEAR(i.result.solution.summary.objective, J, 1e-4 * J);
  EXPECT_NEAR(n.result.solution.summary.objective, J, 1e-3 * J);
  TableParams lag = p;
  lag.valve_tau = 5e-3;
  const Plan dl = solveWith(lag, Method::Pronto, ProntoBackend::Discrete);
  const Plan cl = solveWith(lag, Method::Pronto, ProntoBackend::Continuous);
  ASSERT_TRUE(dl.result.solution.summary.converged()) << dl.result.solution.summary.fullReport();
  ASSERT_TRUE(cl.result.solution.summary.converged()) << cl.result.solution.summary.fullReport();
  EXPECT_NEAR(cl.result.solution.summary.objective, dl.result.solution.summary.objective,
              1e-4 * dl.result.solution.summary.objective);
  EXPECT_EQ(dl.result.command.size(), dl.result.solution.t.size());
}

// identify recovers one mode from an emulated noisy trial (docs/identification.md, "A
// specimen"): band-limited noise under a displacement servo on table A with 800 kg at 6 Hz,
// 4 %, 1 % measurement noise; the fit from 1000 kg, 6.5 Hz, 2 %.
TEST(SpecimenSeismic, IdentifyRecoversAModeFromANoisyTrial) {
  TableParams truth = referenceTableA();
  truth.specimen.modes = {{800.0, 6.0, 0.04}};
  BandLimitedNoiseOptions bo;
  bo.f_min = 0.5;
  bo.f_max = 40.0;
  bo.rms = 2.25e-4;
  bo.fade = 0.5;
  bo.seed = 21;
  TrialEmulationOptions eo;
  eo.dt = 1e-3;
  eo.kp = 0.0133;
  eo.noise_fraction = 0.01;
  eo.seed = 22;
  const std::vector<double> u = bandLimitedNoise(20001, eo.dt, bo);
  const MeasuredTrial trial = emulateTrial(truth, u, {}, eo);
  TableParams guess = truth;  // a lab's first guess (from describe or an FRF): within 10-25 %
  guess.specimen.modes = {{1000.0, 6.5, 0.02}};
  std::vector<FitUnknown> unknowns;
  for (int a = 0; a < kSpecimenParameterCount; ++a)
    unknowns.push_back(FitUnknown::specimen(0, static_cast<SpecimenParameter>(a)));
  const IdentificationResult r = identifyTable(guess, trial, unknowns);
  std::printf("%s", r.summary.fullReport().c_str());
  ASSERT_TRUE(r.summary.converged()) << r.summary.fullReport();
  const double tol[3] = {0.10, 0.02, 0.30};  // mass, frequency, damping
  for (int a = 0; a < kSpecimenParameterCount; ++a) {
    const FitEstimate& e = r.summary.estimates[static_cast<std::size_t>(a)];
    const double v = specimenParameter(truth, 0, static_cast<SpecimenParameter>(a));
    EXPECT_NEAR(e.value, v, tol[a] * v) << e.name;
    EXPECT_LT(std::abs(e.value - v), 3.0 * e.std_error) << e.name << " std error " << e.std_error;
    EXPECT_TRUE(e.identifiable) << e.name << ": " << e.note;
  }
  EXPECT_EQ(r.table.specimen.size(), 1);
}
