// The `shaketraj qualify` job (io/qualify_config): the shipped example, the RRS forms, the
// defaults, and the errors that name the file, line and key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "shaketraj/io/qualify_config.hpp"

using namespace shaketraj;

namespace {

const std::string kSource = SHAKETRAJ_SOURCE_DIR;
const std::string kOrigin = kSource + "/data/job.yaml";  // beside table_a.yaml

InputError errorOf(const std::string& yaml) {
  try {
    parseQualifyConfig(yaml, kOrigin);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return InputError("", 0, "", "none");
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The error of `rrs` (and `rest`) names `key` and says `what`, at `line` of the job.
void expectError(const std::string& yaml, const std::string& key, const std::string& what, int line) {
  const InputError e = errorOf(yaml);
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_TRUE(contains(e.what(), what)) << e.what();
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_TRUE(contains(e.what(), "job.yaml")) << e.what();
}

}  // namespace

TEST(QualifyConfig, TheShippedExample) {
  const QualifyConfig c = loadQualifyConfig(kSource + "/data/qualify_ac156.yaml");
  EXPECT_EQ(c.spec.rrs.f, (std::vector<double>{1.3, 8.3, 33.3}));
  EXPECT_NEAR(c.spec.rrs.a[0], 0.5 * kStandardGravity, 1e-12);
  EXPECT_NEAR(c.spec.rrs.a[2], 0.2 * kStandardGravity, 1e-12);
  EXPECT_EQ(c.spec.band[0], 1.3);
  EXPECT_EQ(c.spec.band[1], 33.3);
  EXPECT_EQ(c.spec.lower, 0.9);
  EXPECT_EQ(c.spec.upper, 1.3);
  EXPECT_EQ(c.spec.resolution, 6.0);
  EXPECT_EQ(c.spec.duration.strong, 20.0);
  EXPECT_EQ(c.options.dt, kSeismicDiscreteStep);
  EXPECT_EQ(c.job.drive_rate_hz, 1024.0);
  EXPECT_EQ(c.rrs_description, "AC156, S_DS 0.5 g, z/h 0");
}

TEST(QualifyConfig, PointsAndDefaults) {
  const QualifyConfig c =
      parseQualifyConfig("table: table_a.yaml\nrrs: {points: [[1, 2], [10, 4], [20, 1]], units: m/s^2}\n", kOrigin);
  EXPECT_EQ(c.spec.rrs.a, (std::vector<double>{2, 4, 1}));
  EXPECT_EQ(c.spec.band[0], 1.0) << "the band defaults to the first and last corners";
  EXPECT_EQ(c.spec.band[1], 20.0);
  EXPECT_EQ(c.spec.rrs.damping, 0.05);
  EXPECT_EQ(c.spec.duration.ramp_up, 5.0);
  EXPECT_EQ(c.spec.duration.ramp_down, 5.0);
  EXPECT_EQ(c.job.ends.lead_in, QualifyConfig::kDefaultLeadIn);
  EXPECT_EQ(c.job.ends.settle, QualifyConfig::kDefaultSettle);
  EXPECT_EQ(c.job.output_directory, "out/qualify");
  EXPECT_EQ(c.job.drive_rate_hz, QualifyConfig::kDefaultDriveRate);
  EXPECT_EQ(c.job.drive_scaling.u_max, c.job.problem.table.u_max);
  EXPECT_NEAR(c.job.problem.stroke, 0.98 * c.job.problem.table.x0, 1e-15) << "solve's bounds";
  const QualifyConfig g =
      parseQualifyConfig("table: table_a.yaml\nrrs: {points: [[1, 0.5], [10, 0.5]]}\nlevel: 2\nseed: 7\n", kOrigin);
  EXPECT_NEAR(g.spec.rrs.a[0], 0.5 * kStandardGravity, 1e-12) << "points in g by default";
  EXPECT_EQ(g.spec.level, 2.0);
  EXPECT_EQ(g.spec.seed, 7u);
}

TEST(QualifyConfig, BadRrsPointsNameTheirKey) {
  const std::string t = "table: table_a.yaml\n";
  expectError(t + "rrs:\n  points: [[1, 2], [1, 4]]\n", "rrs.points[1][0]", "strictly increasing", 3);
  expectError(t + "rrs:\n  points: [[1, 2], [5, 0]]\n", "rrs.points[1][1]", "must be positive", 3);
  expectError(t + "rrs:\n  points: [[1, 2], [5, -1]]\n", "rrs.points[1][1]", "must be positive", 3);
  expectError(t + "rrs:\n  points: [[1, 2]]\n", "rrs.points", "at least two corner points", 3);
  expectError(t + "rrs:\n  points: [[1, 2], [5, 3]]\n  units: furlongs\n", "rrs.units", "unknown units", 4);
}

TEST(QualifyConfig, BadBandToleranceAndDampingNameTheirKey) {
  const std::string t = "table: table_a.yaml\nrrs:\n  standard: ac156\n  sds: 0.5\n";
  expectError(t + "  band: [1.0, 33.3]\n", "rrs.band", "outside the RRS's corners", 5);
  expectError(t + "  band: [1.3, 40]\n", "rrs.band", "outside the RRS's corners", 5);
  expectError(t + "  band: [8, 2]\n", "rrs.band", "0 < f_lo < f_hi", 5);
  expectError(t + "  tolerance: [1.1, 1.3]\n", "rrs.tolerance", "must bracket 1", 5);
  expectError(t + "  tolerance: [0.9, 1.0]\n", "rrs.tolerance", "must bracket 1", 5);
  expectError(t + "  damping: 0\n", "rrs.damping", "(0, 1)", 5);
  expectError(t + "  damping: 1.0\n", "rrs.damping", "(0, 1)", 5);
  expectError(t + "  colour: red\n", "rrs.colour", "unknown key", 5);
}

TEST(QualifyConfig, BadStandardAndDurationNameTheirKey) {
  const std::string t = "table: table_a.yaml\n";
  expectError(t + "rrs:\n  standard: ieee693\n  sds: 0.5\n", "rrs.standard", "unknown standard", 3);
  expectError(t + "rrs:\n  standard: ac156\n", "rrs", "needs sds", 3);
  expectError(t + "rrs:\n  standard: ac156\n  sds: 0.5\n  points: [[1, 2], [5, 3]]\n", "rrs", "either", 3);
  const std::string r = t + "rrs: {standard: ac156, sds: 0.5}\n";
  expectError(r + "duration: {strong: 4}\n", "duration.strong", "at least 5 s", 3);
  expectError(r + "duration: {ramp_up: 0}\n", "duration.ramp_up", "must be positive", 3);
  expectError(r + "duration: {ramp_down: -1}\n", "duration.ramp_down", "must be positive", 3);
  expectError(r + "record: {path: x.csv}\n", "record", "synthesises its motion", 3);
  expectError(r + "window: [0, 10]\n", "window", "unknown key", 3);
}

TEST(QualifyConfig, ABandTheStepDoesNotResolveSaysWhichStepWould) {
  const InputError e = errorOf(
      "table: table_a.yaml\nrrs:\n  standard: ac156\n  sds: 0.5\n  band: [1.3, 33.3]\n"
      "solver: {discretization: {step: 5.0e-3}}\n");
  EXPECT_EQ(e.key(), "rrs.band") << e.what();
  EXPECT_EQ(e.line(), 5);
  EXPECT_TRUE(contains(e.what(), "needs a solve step of at most 0.003 s")) << e.what();
  EXPECT_TRUE(contains(e.what(), "solver.discretization.step")) << e.what();
}
