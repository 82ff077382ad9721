// The drive iteration validated without hardware (docs/iteration.md): El Centro 0-20 s planned
// on table A, played on the "true" table (Mt +15 %, Kl x 3, Cd -8 %, kappa -20 %, a 5 ms
// spool lag) with 1 % measurement noise, identified from that trial, re-planned, and iterated
// by the model-based and the FRF methods; every error is the true table's, noise-free.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/problems/drive_iteration.hpp"
#include "shaketraj/problems/identification.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

TableParams trueTable() {
  TableParams p = referenceTableA();
  p.Mt *= 1.15;
  p.Kl *= 3.0;
  p.orifice.Cd *= 0.92;
  p.kappa *= 0.8;
  p.valve_tau = 5e-3;
  return p;
}

ConsistentMotion elCentroMotion() {
  RecordSpec rs;
  rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv";
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  ConsistentMotionOptions mo;
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  return ConsistentMotion(readRecord(rs), mo);
}

constexpr double kDt = 1e-3, kT = 20.0;

SeismicProblemSpec specFor(const TableParams& p) {
  SeismicProblemSpec s;
  s.table = p;
  s.t_begin = 0.0;
  s.t_end = kT;
  s.P1 = areTerminalWeight(p, s.Q, s.R);
  if (p.valve_tau > 0.0) s.P1_valve = valveTerminalWeight(p, s.Q, s.R);
  return s;
}

// Example I planned on `p` (with its lag, if any): the drive at 1 kHz as a drive file holds it.
std::vector<double> plan(const ConsistentMotion& motion, const TableParams& p, double* predicted_rms = nullptr) {
  const SeismicResult r = solveSeismic(motion, specFor(p));
  EXPECT_TRUE(r.solution.summary.converged()) << r.solution.summary.fullReport();
  if (predicted_rms) *predicted_rms = r.window.rms_accel_error;
  DriveScaling metres;
  metres.unit = CommandUnit::Metre;
  return seismicDrive(r, 1.0 / kDt, 0.0, metres).u;
}

MeasuredTrial play(const TableParams& truth, const std::vector<double>& u, double noise, std::uint64_t seed) {
  TrialEmulationOptions o;
  o.dt = kDt;
  o.noise_fraction = noise;
  o.seed = seed;
  return emulateTrial(truth, u, {}, o);
}

double trueError(const ConsistentMotion& motion, const TableParams& truth, const std::vector<double>& u,
                 double* position = nullptr) {
  const MeasuredTrial t = play(truth, u, 0.0, 1);
  double s = 0, sx = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const ConsistentMotion::Point q = motion.eval(static_cast<double>(k) * kDt);
    const double e = t.channel(TrialChannel::a)[k] - q.a_c, ex = t.channel(TrialChannel::x)[k] - q.x;
    s += e * e;
    sx += ex * ex;
  }
  if (position) *position = std::sqrt(sx / static_cast<double>(t.size()));
  return std::sqrt(s / static_cast<double>(t.size()));
}

}  // namespace

TEST(DriveIteration, ElCentroOnTheTrueTable) {
  const ConsistentMotion motion = elCentroMotion();
  const TableParams truth = trueTable();
  double floor_predicted = 0;
  const std::vector<double> floor_drive = plan(motion, truth, &floor_predicted);
  double floor_x = 0;
  const double floor = trueError(motion, truth, floor_drive, &floor_x);
  std::printf("floor: true-table optimum, played %.5f (predicted %.5f), position rms %.4f mm\n", floor, floor_predicted,
              1e3 * floor_x);

  double nominal_predicted = 0;
  const std::vector<double> d0 = plan(motion, referenceTableA(), &nominal_predicted);
  const double e0 = trueError(motion, truth, d0);
  std::printf("nominal plan on the true table: %.5f (predicted %.5f)\n", e0, nominal_predicted);
  // the problem: the nominal plan is several times worse on the true table than it predicts
  EXPECT_GT(e0, 4.0 * nominal_predicted);
  EXPECT_GT(e0, 4.0 * floor);
  const MeasuredTrial m0 = play(truth, d0, 0.01, 100);

  // identify from the planned trial
  std::vector<FitUnknown> unknowns;
  for (const char* n : {"Mt", "Kl", "Cd", "kappa", "Rtr", "valve_tau"}) unknowns.push_back(*fitUnknownFromString(n));
  const IdentificationResult id = identifyTable(referenceTableA(), m0, unknowns);
  std::printf("%s\n", id.summary.fullReport().c_str());
  ASSERT_TRUE(id.summary.converged());
  // the parameters the acceleration error is most sensitive to, within 2 % of the truth
  EXPECT_NEAR(id.table.Mt / truth.Mt, 1.0, 0.02);
  EXPECT_NEAR(id.table.orifice.Cd / truth.orifice.Cd, 1.0, 0.02);
  EXPECT_NEAR(id.table.kappa / truth.kappa, 1.0, 0.02);
  EXPECT_NEAR(id.table.valve_tau / truth.valve_tau, 1.0, 0.02);

  // The true table's error after 0..3 iterations of `method` on `model` from the drive `u`.
  auto run = [&](const char* label, const TableParams& model, std::vector<double> u,
                 DriveIterationOptions::Method method, int iterations) {
    std::vector<double> errors{trueError(motion, truth, u)};
    std::printf("%s: it 0 %.5f (%.2f x floor)\n", label, errors[0], errors[0] / floor);
    for (int i = 1; i <= iterations; ++i) {
      const MeasuredTrial m = play(truth, u, 0.01, 200 + static_cast<std::uint64_t>(i));
      DriveIterationOptions o;
      o.method = method;
      const DriveIterationResult r = iterateDrive(motion, specFor(model), m, o);
      EXPECT_TRUE(r.converged()) << r.fullReport();
      std::printf("  %s", r.fullReport().c_str());
      u = r.drive;
      double px = 0;
      errors.push_back(trueError(motion, truth, u, &px));
      std::printf("%s: it %d %.5f (%.2f x floor), position rms %.4f mm\n", label, i, errors.back(),
                  errors.back() / floor, 1e3 * px);
    }
    return errors;
  };
  using M = DriveIterationOptions::Method;
  const std::vector<double> d1 = plan(motion, id.table);
  const std::vector<double> im = run("identified, model", id.table, d1, M::Model, 3);
  const std::vector<double> iff = run("identified, frf", id.table, d1, M::Frf, 3);
  const std::vector<double> nm = run("nominal, model", referenceTableA(), d0, M::Model, 3);
  const std::vector<double> nf = run("nominal, frf", referenceTableA(), d0, M::Frf, 3);
  // the re-plan on the identified table is within 10 % of the floor, and the model-based
  // iterations on it stay there
  for (const double e : im) EXPECT_LT(e, 1.1 * floor);
  // each method's first step removes most of the nominal plan's error
  EXPECT_LT(nm[1], 0.5 * nm[0]);
  EXPECT_LT(nf[1], 0.5 * nf[0]);
  EXPECT_LT(iff[1], iff[0]);
}
