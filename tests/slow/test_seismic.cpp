// Paper Example I (eq. 14, docs/problems.md) on El Centro 1940 NS, table A: PRONTO converges, with
// quadratic convergence visible, and the table tracks the consistent motion.
#include <gtest/gtest.h>

#include <cmath>

#include "shaketraj/io/record.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

// PRONTO on its continuous back end (CVODES) at the reference tolerances: these tests look
// at its convergence and its figures at rtol 1e-10.
SeismicSolverOptions continuousPronto() {
  SeismicSolverOptions o;
  o.pronto.backend = ProntoBackend::Continuous;
  o.pronto.continuous = ContinuousBackendOptions::reference();
  return o;
}
std::string elCentro() { return std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv"; }

// El Centro prepared as in the example: prepare {Q: [0.156, 0.395], R: 1}.
ConsistentMotion elCentroMotion() {
  RecordSpec rs;
  rs.path = elCentro();
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  ConsistentMotionOptions mo;
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  return ConsistentMotion(readRecord(rs), mo);
}
}  // namespace

TEST(Seismic, ElCentroFirstTenSecondsConvergesQuadratically) {
  RecordSpec rs;
  rs.path = elCentro();
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  const Accelerogram rec = readRecord(rs);
  ConsistentMotionOptions mo;  // the example: prepare {Q: [0.156, 0.395], R: 1}
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  const ConsistentMotion motion(rec, mo);
  SeismicProblemSpec spec;  // table A, Q = diag(1e4, 1e2, 1e-12, 1e-12), R = 1e6, P1 = are
  spec.table = referenceTableA();
  spec.t_end = 10.0;
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  const SeismicResult r = solveSeismic(motion, spec, continuousPronto());
  const SolverSummary& s = r.solution.summary;
  RecordProperty("report", s.fullReport());
  ASSERT_TRUE(s.converged()) << s.fullReport();
  // Stage 0 (the first barrier weight): Newton steps, each two orders down.
  std::vector<double> d;
  for (const auto& it : s.pronto->log)
    if (it.stage == 0 && it.step > 0) d.push_back(it.decrement);
  ASSERT_GE(d.size(), 3u) << s.fullReport();
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_LT(d[i], 1e-2 * d[i - 1]) << s.fullReport();
  // Tracking: within the valve and the stroke, acceleration error small against the PGA.
  EXPECT_LT(r.max_abs_u, spec.u_max);
  EXPECT_LT(r.max_abs_x, spec.stroke);
  EXPECT_LT(r.window.rms_accel_error, 0.02 * 9.80665 * 0.35);
  EXPECT_LT(r.window.rms_position_error, 1e-3);
  EXPECT_LT(s.objective, s.pronto->initial_cost);
}

// The discrete-time PRONTO (the default of solve, 2 ms) against PRONTO on CVODES on the first
// 10 s: the objective within 1e-5 relative and the drive within 1 % RMS, quadratic convergence to a rounding-level
// decrement.
TEST(Seismic, ElCentroFirstTenSecondsDiscreteAgreesWithCvodes) {
  const ConsistentMotion motion = elCentroMotion();
  SeismicProblemSpec spec;
  spec.table = referenceTableA();
  spec.t_end = 10.0;
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  const SeismicResult rc = solveSeismic(motion, spec, continuousPronto());
  const SeismicResult rd = solveSeismic(motion, spec, SeismicSolverOptions{});
  const SolverSummary& s = rd.solution.summary;
  RecordProperty("report", s.fullReport());
  ASSERT_TRUE(rc.solution.summary.converged()) << rc.solution.summary.fullReport();
  ASSERT_TRUE(s.converged()) << s.fullReport();
  EXPECT_NE(s.solver.find("discrete"), std::string::npos) << s.solver;
  const double J = rc.solution.summary.objective;
  EXPECT_LT(std::abs(s.objective - J), 1e-5 * J) << s.fullReport();
  // The discrete solution on its 2 ms grid, every other point of CVODES's 1 ms output grid.
  ASSERT_EQ(2 * (rd.solution.t.size() - 1), rc.solution.t.size() - 1) << "2 ms against the 1 ms grid";
  double du2 = 0, u2 = 0;
  for (std::size_t k = 0; k < rd.solution.t.size(); ++k) {
    ASSERT_NEAR(rd.solution.t[k], rc.solution.t[2 * k], 1e-9);
    du2 += std::pow(rd.solution.u[k](0) - rc.solution.u[2 * k](0), 2);
    u2 += std::pow(rc.solution.u[2 * k](0), 2);
  }
  EXPECT_LT(std::sqrt(du2 / u2), 1e-2);
  // stage 0 (the first barrier weight): once the decrement is below 10 % of the cost (the
  // quadratic region; the first steps from the record's start are not in it), each step
  // takes at least two orders off it, at a quadratic rate (relative to the cost, the next
  // decrement at most 10 x the square of the last); the last ones are Newton steps
  std::vector<double> d;
  for (const auto& it : s.pronto->log)
    if (it.stage == 0 && it.step > 0) d.push_back(it.decrement);
  ASSERT_GE(d.size(), 3u) << s.fullReport();
  int quadratic = 0;
  for (std::size_t i = 1; i < d.size(); ++i)
    if (d[i - 1] < 0.1 * s.objective) {
      EXPECT_LT(d[i], 1e-2 * d[i - 1]) << s.fullReport();
      EXPECT_LT(d[i] / s.objective, 10.0 * std::pow(d[i - 1] / s.objective, 2)) << s.fullReport();
      ++quadratic;
    }
  EXPECT_GE(quadratic, 1) << s.fullReport();
  EXPECT_TRUE(s.pronto->log.back().newton);
  EXPECT_LT(rd.max_abs_u, spec.u_max);
  EXPECT_LT(rd.max_abs_x, spec.stroke);
  EXPECT_LT(rd.window.rms_accel_error, 0.02 * 9.80665 * 0.35);
}
