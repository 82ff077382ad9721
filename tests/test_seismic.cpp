// Paper Example I (SPEC §2.2) on El Centro 1940 NS, table A: PRONTO converges, with
// quadratic convergence visible, and the table tracks the consistent motion.
#include <gtest/gtest.h>

#include <filesystem>

#include "shaketraj/io/record.hpp"
#include "shaketraj/ocp/seismic.hpp"
#include "shaketraj/ocp/weights_design.hpp"

using namespace shaketraj;

namespace {
std::string elCentro() { return std::string(SHAKETRAJ_SHARED_DATA_DIR) + "/elcentro_1940_ns/elcentro_1940_ns.csv"; }
}  // namespace

TEST(Seismic, ElCentroFirstTenSecondsConvergesQuadratically) {
  if (!std::filesystem::exists(elCentro())) GTEST_SKIP() << "El Centro record not present";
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
  const SeismicResult r = solveSeismic(motion, spec, ProntoOptions{});
  const ProntoSummary& s = r.solution.summary;
  RecordProperty("report", s.fullReport());
  ASSERT_TRUE(s.converged()) << s.fullReport();
  // Stage 0 (the first barrier weight): Newton steps, each two orders down.
  std::vector<double> d;
  for (const auto& it : s.iterations)
    if (it.stage == 0 && it.step > 0) d.push_back(it.decrement);
  ASSERT_GE(d.size(), 3u) << s.fullReport();
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_LT(d[i], 1e-2 * d[i - 1]) << s.fullReport();
  // Tracking: within the valve and the stroke, acceleration error small against the PGA.
  EXPECT_LT(r.max_abs_u, spec.u_max);
  EXPECT_LT(r.max_abs_x, spec.stroke);
  EXPECT_LT(r.rms_accel_error, 0.02 * 9.80665 * 0.35);
  EXPECT_LT(r.rms_position_error, 1e-3);
  EXPECT_LT(s.objective, s.initial_cost);
}
