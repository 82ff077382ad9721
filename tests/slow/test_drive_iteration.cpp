// The drive iteration validated without hardware (docs/iteration.md): El Centro 0-20 s planned
// on table A, played on the "true" table (Mt +15 %, Kl x 3, Cd -8 %, kappa -20 %, a 5 ms
// spool lag) with 1 % measurement noise, identified from that trial, re-planned, and iterated
// by the model-based (with and without a fit to each trial) and the FRF methods; every score
// is the true table's, noise-free: the objective J of Example I and the RMS acceleration error.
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
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/drive_iteration.hpp"
#include "shaketraj/problems/identification.hpp"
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

// The true table's noise-free response to a drive, scored: the RMS acceleration and position
// errors against the desired motion, and the objective J of Example I on the true table.
struct Score {
  double accel = 0.0, position = 0.0, objective = 0.0;
};
Score trueScore(const ConsistentMotion& motion, const TableParams& truth, const std::vector<double>& u) {
  const MeasuredTrial t = play(truth, u, 0.0, 1);
  double s = 0, sx = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const ConsistentMotion::Point q = motion.eval(static_cast<double>(k) * kDt);
    const double e = t.channel(TrialChannel::a)[k] - q.a_c, ex = t.channel(TrialChannel::x)[k] - q.x;
    s += e * e;
    sx += ex * ex;
  }
  Score sc;
  sc.accel = std::sqrt(s / static_cast<double>(t.size()));
  sc.position = std::sqrt(sx / static_cast<double>(t.size()));
  sc.objective = heldDriveObjective(motion, specFor(truth), u, kDt);
  return sc;
}

std::vector<FitUnknown> tableUnknowns() {
  std::vector<FitUnknown> unknowns;
  for (const char* n : {"Mt", "Kl", "Cd", "kappa", "Rtr", "valve_tau"}) unknowns.push_back(*fitUnknownFromString(n));
  return unknowns;
}

}  // namespace

TEST(DriveIteration, ElCentroOnTheTrueTable) {
  const ConsistentMotion motion = elCentroMotion();
  const TableParams truth = trueTable();
  double floor_predicted = 0;
  const Score floor = trueScore(motion, truth, plan(motion, truth, &floor_predicted));
  std::printf("floor: true-table optimum, played: J %.6f, accel %.5f (predicted %.5f), position rms %.4f mm\n",
              floor.objective, floor.accel, floor_predicted, 1e3 * floor.position);

  double nominal_predicted = 0;
  const std::vector<double> d0 = plan(motion, referenceTableA(), &nominal_predicted);
  const Score s0 = trueScore(motion, truth, d0);
  std::printf("nominal plan on the true table: J %.6f, accel %.5f (predicted %.5f)\n", s0.objective, s0.accel,
              nominal_predicted);
  // the problem: the nominal plan is several times worse on the true table than it predicts
  EXPECT_GT(s0.accel, 4.0 * nominal_predicted);
  EXPECT_GT(s0.accel, 4.0 * floor.accel);
  EXPECT_GT(s0.objective, 2.0 * floor.objective);
  const MeasuredTrial m0 = play(truth, d0, 0.01, 100);

  // identify from the planned trial: every parameter within 2 % and 3 standard errors
  const IdentificationResult id = identifyTable(referenceTableA(), m0, tableUnknowns());
  std::printf("%s\n", id.summary.fullReport().c_str());
  ASSERT_TRUE(id.summary.converged());
  for (const FitEstimate& e : id.summary.estimates) {
    const double t = tableParameter(truth, *tableParameterFromString(e.name));
    EXPECT_TRUE(e.identifiable) << e.name << ": " << e.note;
    EXPECT_NEAR(e.value / t, 1.0, 0.02) << e.name;
    EXPECT_LT(std::abs(e.value - t), 3.0 * e.std_error) << e.name << ": " << e.value << " +- " << e.std_error;
  }
  EXPECT_TRUE(id.summary.residualsWhite());

  // The true table's scores after 0..3 iterations of `o` on `model` from the drive `u`.
  auto run = [&](const char* label, const TableParams& model, std::vector<double> u, const DriveIterationOptions& o,
                 int iterations) {
    std::vector<Score> scores{trueScore(motion, truth, u)};
    auto line = [&](int i) {
      const Score& c = scores.back();
      std::printf("%s: it %d: J %.6f (%.3f x floor), accel %.5f (%.2f x floor), position rms %.4f mm\n", label, i,
                  c.objective, c.objective / floor.objective, c.accel, c.accel / floor.accel, 1e3 * c.position);
    };
    line(0);
    for (int i = 1; i <= iterations; ++i) {
      const MeasuredTrial m = play(truth, u, 0.01, 200 + static_cast<std::uint64_t>(i));
      const DriveIterationResult r = iterateDrive(motion, specFor(model), m, o);
      EXPECT_TRUE(r.converged()) << r.fullReport();
      std::printf("  %s", r.fullReport().c_str());
      u = r.drive;
      scores.push_back(trueScore(motion, truth, u));
      line(i);
    }
    return scores;
  };
  using M = DriveIterationOptions::Method;
  DriveIterationOptions model_method, frf_method, refit;
  frf_method.method = M::Frf;
  refit.identify = tableUnknowns();
  const std::vector<double> d1 = plan(motion, id.table);
  const std::vector<Score> im = run("identified, model", id.table, d1, model_method, 3);
  const std::vector<Score> iff = run("identified, frf", id.table, d1, frf_method, 3);
  const std::vector<Score> rm = run("nominal, model + identify", referenceTableA(), d0, refit, 3);
  const std::vector<Score> nm = run("nominal, model", referenceTableA(), d0, model_method, 3);
  const std::vector<Score> nf = run("nominal, frf", referenceTableA(), d0, frf_method, 3);
  // the goal: within 10 % of the floor after at most 2 model-based iterations, in J and in the
  // acceleration error, from the nominal plan, by fitting each trial; the FRF iteration does
  // not get there in 3
  for (std::size_t i = 1; i < rm.size(); ++i) {
    EXPECT_LT(rm[i].objective, 1.1 * floor.objective) << i;
    EXPECT_LT(rm[i].accel, 1.1 * floor.accel) << i;
  }
  for (std::size_t i = 1; i < nf.size(); ++i) EXPECT_GT(nf[i].objective, 1.1 * floor.objective) << i;
  // the FRF from the identified re-plan trades J for acceleration: it corrects the
  // acceleration alone, with no weight on the drive or the position
  EXPECT_LT(iff[1].accel, 0.8 * floor.accel);
  EXPECT_GT(iff[1].objective, im[1].objective);
  // the re-plan on the identified table is within 10 % of the floor, and the model-based
  // iterations on it stay there
  for (const Score& c : im) {
    EXPECT_LT(c.objective, 1.1 * floor.objective);
    EXPECT_LT(c.accel, 1.1 * floor.accel);
  }
  // on the nominal model without a fit, J comes within 10 % but the acceleration error
  // stays above twice the floor's: J weighs the drive most, and the model's own optimum
  // trades acceleration for it differently from the table's
  EXPECT_LT(nm[2].objective, 1.1 * floor.objective);
  EXPECT_GT(nm[2].accel, 2.0 * floor.accel);
  // each method's first step removes most of the nominal plan's acceleration error
  EXPECT_LT(nm[1].accel, 0.5 * nm[0].accel);
  EXPECT_LT(nf[1].accel, 0.5 * nf[0].accel);
}
