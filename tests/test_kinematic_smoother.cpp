// The fixed-interval smoother of a motion measured in position and acceleration
// (signal/kinematic_smoother.hpp): exact on noise-free data, the velocity of noisy data far
// better than a difference of the position, the noise levels estimated.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "shaketraj/signal/kinematic_smoother.hpp"

using namespace shaketraj;

namespace {

struct Motion {
  std::vector<double> p, v, a;
};

// p = sum of two sines, on n samples at dt.
Motion sines(std::size_t n, double dt) {
  Motion m;
  const double w1 = 2 * std::numbers::pi * 0.7, w2 = 2 * std::numbers::pi * 3.1;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    m.p.push_back(0.01 * std::sin(w1 * t) + 0.002 * std::cos(w2 * t));
    m.v.push_back(0.01 * w1 * std::cos(w1 * t) - 0.002 * w2 * std::sin(w2 * t));
    m.a.push_back(-0.01 * w1 * w1 * std::sin(w1 * t) - 0.002 * w2 * w2 * std::cos(w2 * t));
  }
  return m;
}

double rmsDiff(const std::vector<double>& x, const std::vector<double>& y, std::size_t skip) {
  double s = 0;
  for (std::size_t k = skip; k + skip < x.size(); ++k) s += (x[k] - y[k]) * (x[k] - y[k]);
  return std::sqrt(s / static_cast<double>(x.size() - 2 * skip));
}

}  // namespace

TEST(KinematicSmoother, NoiseFreeMotionIsKept) {
  const double dt = 1e-3;
  const Motion m = sines(5000, dt);
  const SmoothedKinematics s = smoothKinematics(m.p, m.a, dt);
  ASSERT_EQ(s.position.size(), m.p.size());
  // the double integrator's step is exact for an acceleration linear between samples: the
  // sines' curvature leaves O(h^3) per step in the prediction, the measured position pins it
  EXPECT_LT(rmsDiff(s.position, m.p, 0), 1e-9);
  EXPECT_LT(rmsDiff(s.velocity, m.v, 0), 1e-6 * 0.05);
}

TEST(KinematicSmoother, NoisyVelocityAndTheNoiseLevels) {
  const double dt = 1e-3, sx = 1e-4, sa = 0.02;  // 1 % of the position's peak, ~5 % of the acceleration's
  Motion m = sines(20000, dt);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> pn = m.p, an = m.a;
  for (std::size_t k = 0; k < pn.size(); ++k) {
    pn[k] += sx * g(rng);
    an[k] += sa * g(rng);
  }
  const SmoothedKinematics s = smoothKinematics(pn, an, dt);
  EXPECT_NEAR(s.position_noise / sx, 1.0, 0.1);
  EXPECT_NEAR(s.acceleration_noise / sa, 1.0, 0.1);
  EXPECT_NEAR(s.crossover_hz, std::sqrt(sa / sx) / (2 * std::numbers::pi), 0.1 * s.crossover_hz);
  // the central difference of the noisy position has a velocity noise of sx / (sqrt(2) dt) ~ 0.07 m/s
  std::vector<double> vd(pn.size(), 0.0);
  for (std::size_t k = 1; k + 1 < pn.size(); ++k) vd[k] = (pn[k + 1] - pn[k - 1]) / (2 * dt);
  const double e_smooth = rmsDiff(s.velocity, m.v, 100), e_diff = rmsDiff(vd, m.v, 100);
  EXPECT_LT(e_smooth, 0.02 * e_diff) << e_smooth << " vs " << e_diff;
  // and the position is better than the measurement
  EXPECT_LT(rmsDiff(s.position, m.p, 100), 0.5 * sx);
}

TEST(KinematicSmoother, RejectsBadInput) {
  const std::vector<double> p{0, 1, 2}, a{0, 0, 0};
  EXPECT_THROW(smoothKinematics({0, 1}, {0, 0}, 1e-3), std::invalid_argument);
  EXPECT_THROW(smoothKinematics(p, {0, 0}, 1e-3), std::invalid_argument);
  EXPECT_THROW(smoothKinematics(p, a, 0.0), std::invalid_argument);
  EXPECT_THROW(smoothKinematics({0, NAN, 2}, a, 1e-3), std::invalid_argument);
  KinematicSmootherOptions o;
  o.position_noise = -1;
  EXPECT_THROW(smoothKinematics(p, a, 1e-3, o), std::invalid_argument);
}
