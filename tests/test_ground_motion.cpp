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
  // Arias of a = t: pi/(2g) * 1/3 by the exact integral of the piecewise-linear a(t).
  GroundMotionOptions exact;
  exact.arias = AriasIntegral::PiecewiseLinear;
  const GroundMotionParameters g = groundMotionParameters(a, 0.25, exact);
  EXPECT_NEAR(g.arias_intensity, std::numbers::pi / (2.0 * kStandardGravity) / 3.0, 1e-15);
  EXPECT_EQ(g.arias_integral, AriasIntegral::PiecewiseLinear);
}

TEST(GroundMotion, AriasIntensityByHandBothRules) {
  // a = 0, 1, 2, 1 m/s^2 at dt = 0.5 s.
  //   trapezoidal: 0.5 * ((0 + 1)/2 + (1 + 4)/2 + (4 + 1)/2) = 2.75 m^2/s^3
  //   piecewise linear: 0.5 * ((0 + 0 + 1)/3 + (1 + 2 + 4)/3 + (4 + 2 + 1)/3) = 2.5 m^2/s^3
  const std::vector<double> a = {0.0, 1.0, 2.0, 1.0};
  const double k = std::numbers::pi / (2.0 * kStandardGravity);
  const GroundMotionParameters trap = groundMotionParameters(a, 0.5);
  EXPECT_EQ(trap.arias_integral, AriasIntegral::Trapezoidal) << "the field's convention is the default";
  EXPECT_NEAR(trap.arias_intensity, k * 2.75, 1e-15);
  GroundMotionOptions exact;
  exact.arias = AriasIntegral::PiecewiseLinear;
  EXPECT_NEAR(groundMotionParameters(a, 0.5, exact).arias_intensity, k * 2.5, 1e-15);
  // The Husid curve follows the rule: trapezoidal 0.25, 1.5, 2.75; 5 % (0.1375) in the first
  // step at 0.1375/0.25 of it, 95 % (2.6125) in the last at (2.6125 - 1.5)/1.25.
  EXPECT_NEAR(trap.t5, 0.5 * 0.1375 / 0.25, 1e-12);
  EXPECT_NEAR(trap.t95, 1.0 + 0.5 * (2.6125 - 1.5) / 1.25, 1e-12);
  EXPECT_STREQ(toString(AriasIntegral::Trapezoidal), "trapezoidal");
  EXPECT_STREQ(toString(AriasIntegral::PiecewiseLinear), "piecewise_linear");
}
