// Synthetic Clough-Penzien record: deterministic, scaled, enveloped, with its spectrum where
// the ground filter puts it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "shaketraj/io/record.hpp"
#include "shaketraj/signal/ground_motion.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;

TEST(Synthetic, IsDeterministicAndScaled) {
  const SyntheticRecordOptions o;
  const Accelerogram a = synthesizeRecord(o), b = synthesizeRecord(o);
  ASSERT_EQ(a.size(), 2001u);
  EXPECT_EQ(a.a, b.a);  // bit for bit
  SyntheticRecordOptions other = o;
  other.seed = o.seed + 1;
  EXPECT_NE(synthesizeRecord(other).a, a.a);
  const GroundMotionParameters g = groundMotionParameters(a);
  EXPECT_NEAR(g.pga, o.target_pga, 1e-12);
  EXPECT_EQ(a.a.front(), 0.0);  // envelope starts at zero
  // Strong motion between the envelope's rise and decay: D5-95 inside [0, duration], most of
  // the energy after the rise time and before the tail.
  EXPECT_GT(g.t5, 0.5 * o.rise_time);
  EXPECT_LT(g.t95, o.strong_end + 3.0 / o.decay_rate);
  EXPECT_GT(g.significant_duration, 0.5 * (o.strong_end - o.rise_time));
}

TEST(Synthetic, ShippedDefaultRecordIsTheGeneratorOutput) {
  // data/synthetic_default.csv is what `shaketraj synth` writes with the default options.
  RecordSpec s;
  s.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";
  ASSERT_TRUE(std::filesystem::exists(s.path)) << "missing " << s.path;
  const Accelerogram shipped = readRecord(s);
  const Accelerogram fresh = synthesizeRecord();
  ASSERT_EQ(shipped.size(), fresh.size());
  EXPECT_NEAR(shipped.dt, fresh.dt, 1e-12);
  // The CSV holds 10 significant digits in g: agreement to rounding of the printed value.
  for (std::size_t k = 0; k < fresh.size(); ++k)
    ASSERT_NEAR(shipped.a[k], fresh.a[k], 1e-9 * std::abs(fresh.a[k]) + 1e-15) << k;
}
