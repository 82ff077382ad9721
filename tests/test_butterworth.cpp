// Zero-phase Butterworth high-pass: gain 1/2 at the corner, no phase, order of the roll-off.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "shaketraj/signal/butterworth.hpp"

using namespace shaketraj;

namespace {
// Gain and in-phase/quadrature ratio of the filtered sine at f, fitted in the middle.
Eigen::Vector2d steadyResponse(double f, const ButterworthOptions& o) {
  Accelerogram r;
  r.dt = 0.01;
  const std::size_t n = 60001;
  const double w = 2.0 * std::numbers::pi * f;
  for (std::size_t k = 0; k < n; ++k) r.a.push_back(std::sin(w * r.dt * static_cast<double>(k)));
  const Accelerogram y = zeroPhaseHighPass(r, o);
  EXPECT_EQ(y.size(), r.size());
  Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (std::size_t k = n / 4; k < 3 * n / 4; ++k) {
    const double t = r.dt * static_cast<double>(k);
    const Eigen::Vector2d phi(std::sin(w * t), std::cos(w * t));
    N += phi * phi.transpose();
    b += phi * y.a[k];
  }
  return N.ldlt().solve(b);
}
}  // namespace

TEST(Butterworth, ZeroPhaseGainIsHalfAtTheCorner) {
  for (int order : {1, 2, 3, 4}) {
    ButterworthOptions o;
    o.order = order;
    o.corner_hz = 0.2;
    const Eigen::Vector2d at_corner = steadyResponse(0.2, o);
    EXPECT_NEAR(at_corner(0), 0.5, 1e-6) << order;
    EXPECT_NEAR(at_corner(1), 0.0, 1e-6) << order;
    // Elsewhere |H|^2 = 1/(1 + (tan(pi f_c dt)/tan(pi f dt))^(2n)): the Butterworth magnitude
    // in the frequency warped by the bilinear transform.
    for (double f : {0.02, 0.1, 0.5, 5.0}) {
      const double ratio = std::tan(std::numbers::pi * 0.2 * 0.01) / std::tan(std::numbers::pi * f * 0.01);
      const double expected = 1.0 / (1.0 + std::pow(ratio, 2 * order));
      EXPECT_NEAR(steadyResponse(f, o)(0), expected, 1e-4 * expected + 1e-9) << order << " f " << f;
    }
  }
}

TEST(Butterworth, RejectsCornerAboveNyquist) {
  EXPECT_THROW(butterworthHighPass(60.0, 2, 0.01), std::invalid_argument);
  EXPECT_THROW(butterworthHighPass(0.1, 0, 0.01), std::invalid_argument);
  EXPECT_EQ(butterworthHighPass(0.1, 5, 0.01).size(), 3u);
}
