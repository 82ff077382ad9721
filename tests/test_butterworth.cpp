// Zero-phase Butterworth high-pass: gain 1/2 at the corner, no phase, order of the roll-off.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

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

TEST(ZeroPhaseLowPass, GainOfTheButterworthAndTheTrendKept) {
  // Three sines on a linear trend, 20 s at 1 kHz: in the middle of the record each sine comes
  // out with the gain 1/(1 + (f/fc)^8) and no phase (a least-squares fit of sin and cos of
  // the three), and a trend alone passes exactly.
  const double dt = 1e-3, fc = 20.0;
  const std::size_t n = 20001;
  const double w = 2.0 * std::numbers::pi;
  const double f[3] = {5.0, 20.0, 60.0};
  std::vector<double> y(n), trend(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    trend[k] = 0.3 + 0.7 * t;
    y[k] = trend[k];
    for (const double fi : f) y[k] += std::sin(w * fi * t);
  }
  const std::vector<double> out = zeroPhaseLowPass(y, dt, fc);
  ASSERT_EQ(out.size(), n);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n / 2), 6);
  Eigen::VectorXd b(A.rows());
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    const std::size_t k = n / 4 + static_cast<std::size_t>(r);
    const double t = dt * static_cast<double>(k);
    for (int i = 0; i < 3; ++i) {
      A(r, 2 * i) = std::sin(w * f[i] * t);
      A(r, 2 * i + 1) = std::cos(w * f[i] * t);
    }
    b(r) = out[k] - trend[k];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c(2 * i), 1.0 / (1.0 + std::pow(f[i] / fc, 8)), 1e-3) << f[i];
    EXPECT_NEAR(c(2 * i + 1), 0.0, 1e-3) << f[i];
  }
  const std::vector<double> ft = zeroPhaseLowPass(trend, dt, fc);
  for (std::size_t k = 0; k < n; k += 7) EXPECT_NEAR(ft[k], trend[k], 1e-12);
  EXPECT_THROW(zeroPhaseLowPass({1.0}, dt, fc), std::invalid_argument);
  EXPECT_THROW(zeroPhaseLowPass(y, 0.0, fc), std::invalid_argument);
  EXPECT_THROW(zeroPhaseLowPass(y, dt, 0.0), std::invalid_argument);
  EXPECT_THROW(zeroPhaseLowPass(y, dt, fc, 0), std::invalid_argument);
}
