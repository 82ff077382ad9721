// prepare configuration and pipeline: strict config parsing, figures that judge the motion.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/signal/prepare.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;

TEST(PrepareConfig, ParsesAllBlocks) {
  const PrepareConfig c = parsePrepareConfig(
      "record: {path: r.at2, units: g}\n"
      "prepare: {corner_frequency: 0.2, damping: 0.8, r: 2.0, rest_tail: 5}\n"
      "limits: {stroke: 0.245, velocity: 0.7, acceleration: 12}\n"
      "spectrum: {damping: 0.02, period_min: 0.05, period_max: 4, count: 30}\n"
      "baseline: {corner_frequency: 0.05, order: 4}\n",
      "/lab/tests/prep.yaml");
  ASSERT_TRUE(c.record.has_value());
  EXPECT_EQ(c.record->path, "/lab/tests/r.at2");
  const ConsistentMotionOptions expect = ConsistentMotionOptions::fromCorner(0.2, 0.8, 2.0);
  EXPECT_DOUBLE_EQ(c.motion.q_p, expect.q_p);
  EXPECT_DOUBLE_EQ(c.motion.q_v, expect.q_v);
  EXPECT_DOUBLE_EQ(c.motion.r, 2.0);
  EXPECT_DOUBLE_EQ(c.motion.rest_tail, 5.0);
  EXPECT_DOUBLE_EQ(*c.limits.stroke, 0.245);
  EXPECT_DOUBLE_EQ(*c.limits.velocity, 0.7);
  EXPECT_DOUBLE_EQ(*c.limits.acceleration, 12.0);
  EXPECT_DOUBLE_EQ(c.spectrum.damping, 0.02);
  EXPECT_EQ(c.spectrum.count, 30);
  EXPECT_EQ(c.baseline.order, 4);
  EXPECT_DOUBLE_EQ(c.baseline.corner_hz, 0.05);
}

TEST(PrepareConfig, RejectsBadKeysAndValuesWithTheirLine) {
  auto err = [](const std::string& yaml) {
    try {
      parsePrepareConfig(yaml, "p.yaml");
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "accepted: " << yaml;
    return InputError("", 0, "", "");
  };
  EXPECT_EQ(err("prepare: {q_p: 1, damping: 0.8}\n").key(), "prepare");
  EXPECT_EQ(err("prepare:\n  damping: 0.5\n").key(), "prepare.damping");
  EXPECT_EQ(err("prepare:\n  damping: 0.5\n").line(), 2);
  EXPECT_EQ(err("limits: {stroke: -0.1}\n").key(), "limits.stroke");
  EXPECT_EQ(err("spectrum: {damping: 1.2}\n").key(), "spectrum.damping");
  EXPECT_EQ(err("baseline: {order: 0}\n").key(), "baseline.order");
  EXPECT_EQ(err("plot: yes\n").key(), "plot");
  EXPECT_EQ(err("intensity: {arias: simpson}\n").key(), "intensity.arias");
  EXPECT_EQ(err("intensity: {husid: 1}\n").key(), "intensity.husid");
}

TEST(PrepareConfig, TheEq13BlockIsPrepareInEveryJob) {
  try {
    parsePrepareConfig("motion: {q_p: 0.1}\n", "p.yaml");
    ADD_FAILURE() << "motion: accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "motion");
    EXPECT_NE(std::string(e.what()).find("the eq. 13 weights are the 'prepare:' block"), std::string::npos) << e.what();
  }
  const std::string table = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/table_a.yaml";
  const std::string rec = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";
  try {
    parseSolveConfig("table: " + table + "\nrecord: {path: " + rec + ", units: g}\nmotion: {q_p: 0.1}\n", "s.yaml");
    ADD_FAILURE() << "motion: accepted in a solve job";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "motion");
    EXPECT_NE(std::string(e.what()).find("'prepare:' block"), std::string::npos) << e.what();
  }
}

TEST(PrepareConfig, ReadsASolveJobsRecordAndWeightsAndIgnoresTheRest) {
  // data/synthetic.yaml as it ships: record, prepare, and solve-only blocks.
  const PrepareConfig c = loadPrepareConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic.yaml");
  EXPECT_TRUE(c.solve_job);
  ASSERT_TRUE(c.record.has_value());
  EXPECT_NE(c.record->path.find("synthetic_default.csv"), std::string::npos);
  const SolveConfig solve = loadSolveConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic.yaml");
  EXPECT_DOUBLE_EQ(c.motion.q_p, solve.motion.q_p);
  EXPECT_DOUBLE_EQ(c.motion.q_v, solve.motion.q_v);
  EXPECT_DOUBLE_EQ(c.motion.r, solve.motion.r);
  // The window is the solve's: eq. 13 runs on the whole record.
  const PrepareConfig w = parsePrepareConfig(
      "table: t.yaml\nrecord: {path: r.csv, window: [2, 5]}\nweights: {R: 1.0e6}\nsolver: {method: pronto}\n"
      "check: {band: [-0.1, 0.3]}\n",
      "job.yaml");
  EXPECT_FALSE(w.record->window.has_value());
  ASSERT_TRUE(w.solve_window.has_value());
  EXPECT_EQ((*w.solve_window)[1], 5.0);
  ASSERT_TRUE(w.solve_ends.has_value()) << "a solve job plays its window with the default ends";
  EXPECT_EQ(w.solve_ends->settle, RestEnds{}.settle);
  EXPECT_EQ(
      parsePrepareConfig("table: t.yaml\nrecord: {path: r.csv}\nends: {settle: 4}\n", "job.yaml").solve_ends->settle,
      4.0);
  EXPECT_FALSE(parsePrepareConfig("record: {path: r.csv}\n", "p.yaml").solve_ends.has_value());
  // A prepare job keeps its window.
  EXPECT_TRUE(parsePrepareConfig("record: {path: r.csv, window: [2, 5]}\n", "p.yaml").record->window.has_value());
}

TEST(PrepareConfig, AriasRuleIsTrapezoidalUnlessAsked) {
  EXPECT_EQ(parsePrepareConfig("spectrum: {count: 3}\n", "p.yaml").measures.arias, AriasIntegral::Trapezoidal);
  EXPECT_EQ(parsePrepareConfig("intensity: {arias: piecewise_linear}\n", "p.yaml").measures.arias,
            AriasIntegral::PiecewiseLinear);
}

TEST(Prepare, SummarySaysWhichAriasRule) {
  const Accelerogram rec = synthesizeRecord();
  PrepareConfig c;
  c.spectrum.count = 4;
  const PreparedMotion trap = prepareMotion(rec, c);
  EXPECT_NE(formatPrepareSummary(trap).find("m/s (trapezoidal)"), std::string::npos) << formatPrepareSummary(trap);
  c.measures.arias = AriasIntegral::PiecewiseLinear;
  const PreparedMotion exact = prepareMotion(rec, c);
  EXPECT_NE(formatPrepareSummary(exact).find("m/s (piecewise_linear)"), std::string::npos);
  // The exact integral is the smaller by dt/6 sum (a_{k+1} - a_k)^2.
  double d = 0.0;
  for (std::size_t k = 0; k + 1 < rec.size(); ++k) d += std::pow(rec.a[k + 1] - rec.a[k], 2);
  EXPECT_NEAR(trap.record_measures.arias_intensity - exact.record_measures.arias_intensity,
              std::numbers::pi / (2.0 * kStandardGravity) * rec.dt / 6.0 * d,
              1e-12 * trap.record_measures.arias_intensity);
}

TEST(Prepare, FiguresOfTheSyntheticRecord) {
  const Accelerogram rec = synthesizeRecord();
  PrepareConfig c;
  c.spectrum.count = 40;
  const PreparedMotion p = prepareMotion(rec, c);
  ASSERT_EQ(p.x_d.size(), rec.size());
  EXPECT_FALSE(p.constrained.has_value());
  // The LQ correction is a high-pass at 0.1 Hz: spectra equal at short periods, lower at 10 s,
  // and it keeps the motion bounded where the raw double integral drifts.
  EXPECT_NEAR(p.spectrum_ac.psa.front() / p.spectrum_a.psa.front(), 1.0, 1e-2);
  EXPECT_LT(p.min_ratio, 0.9);
  EXPECT_NEAR(p.min_ratio_period, 10.0, 2.0);
  EXPECT_GE(p.max_ratio, p.min_ratio);
  EXPECT_LT(p.peak_x, 0.5 * p.record_measures.pgd);
  // The conventional filter at the same corner lands in the same place (docs/problems.md: the
  // LQ filter of eq. 13 is a zero-phase high-pass); its PGD within 20 % of ours.
  EXPECT_NEAR(p.baseline_measures.pgd, p.peak_x, 0.2 * p.peak_x);
  const std::string summary = formatPrepareSummary(p);
  EXPECT_NE(summary.find("max|x_d|"), std::string::npos);
  const std::string csv = preparedMotionCsv(p);
  EXPECT_EQ(csv.substr(0, 16), "t,a,a_c,v_d,x_d\n");
}
