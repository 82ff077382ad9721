// PGA/PGV/PGD, Arias intensity and significant duration on signals with exact answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shaketraj/signal/ground_motion.hpp"

using namespace shaketraj;

TEST(GroundMotion, ConstantAccelerationHasExactMeasures) {
  const double c = -1.5, dt = 0.01;
  const std::vector<double> a(1001, c);  // 10 s
  const GroundMotionParameters g = groundMotionParameters(a, dt);
  const double T = 10.0;
  EXPECT_DOUBLE_EQ(g.pga, 1.5);
  EXPECT_NEAR(g.pgv, 1.5 * T, 1e-12);
  EXPECT_NEAR(g.pgd, 0.5 * 1.5 * T * T, 1e-10);
  EXPECT_NEAR(g.arias_intensity, std::numbers::pi / (2.0 * kStandardGravity) * c * c * T, 1e-12);
  EXPECT_NEAR(g.t5, 0.5, 1e-10);
  EXPECT_NEAR(g.t95, 9.5, 1e-10);
  EXPECT_NEAR(g.significant_duration, 9.0, 1e-10);
}

TEST(GroundMotion, IntegralsAreExactForPiecewiseLinearAcceleration) {
  // a = t on [0, 1]: v = t^2/2, d = t^3/6 exactly, whatever the step.
  std::vector<double> a;
  for (int k = 0; k <= 4; ++k) a.push_back(0.25 * k);
  std::vector<double> v, d;
  integrateAcceleration(a, 0.25, v, d);
  EXPECT_NEAR(v.back(), 0.5, 1e-15);
  EXPECT_NEAR(d.back(), 1.0 / 6.0, 1e-15);
  // Arias of a = t: pi/(2g) * 1/3.
  EXPECT_NEAR(groundMotionParameters(a, 0.25).arias_intensity, std::numbers::pi / (2.0 * kStandardGravity) / 3.0,
              1e-15);
}
