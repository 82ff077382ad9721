// Response spectrum by the exact piecewise-linear recurrence, against the closed-form
// response of a damped oscillator to a sine.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "shaketraj/signal/response_spectrum.hpp"

using namespace shaketraj;

namespace {
// u'' + 2 z w u' + w^2 u = -A sin(W t), u(0) = u'(0) = 0: steady state plus free decay.
double sineResponse(double t, double A, double W, double w, double z) {
  const double k = w * w - W * W, c = 2.0 * z * w * W, det = k * k + c * c;
  const double C = -A * k / det, D = A * c / det;  // u_p = C sin + D cos
  const double wd = w * std::sqrt(1.0 - z * z);
  const double E = -D, F = (z * w * E - W * C) / wd;
  return C * std::sin(W * t) + D * std::cos(W * t) +
         std::exp(-z * w * t) * (E * std::cos(wd * t) + F * std::sin(wd * t));
}

double sdError(double dt, double T, double W, double zeta) {
  const double A = 2.0, duration = 12.0;
  const auto n = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  std::vector<double> a(n);
  double exact = 0.0;
  const double w = 2.0 * std::numbers::pi / T;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    a[k] = A * std::sin(W * t);
    exact = std::max(exact, std::abs(sineResponse(t, A, W, w, zeta)));
  }
  ResponseSpectrumOptions o;
  o.damping = zeta;
  o.periods = {T};
  const ResponseSpectrum s = responseSpectrum(a, dt, o);
  EXPECT_DOUBLE_EQ(s.psa[0], w * w * s.sd[0]);
  return (s.sd[0] - exact) / exact;
}
}  // namespace

TEST(ResponseSpectrum, MatchesClosedFormSineResponse) {
  // Periods below, near and above the forcing period 0.5 s; damping 5 % and 2 %.
  for (double T : {0.2, 0.5, 1.3})
    for (double zeta : {0.05, 0.02}) {
      const double W = 2.0 * std::numbers::pi / 0.5;
      const double e1 = sdError(0.004, T, W, zeta), e2 = sdError(0.002, T, W, zeta);
      // The only error is that of the linear interpolation of the sine, O(dt^2): (W dt)^2/12
      // relative is 2.6e-5 at dt = 4 ms; halving dt divides it by 4.
      const double bound = std::pow(W * 0.004, 2) / 12.0;
      EXPECT_LT(std::abs(e1), bound) << "T " << T << " zeta " << zeta;
      EXPECT_NEAR(e1 / e2, 4.0, 0.2) << "T " << T << " zeta " << zeta;
    }
}

TEST(ResponseSpectrum, IsExactForPiecewiseLinearInput) {
  // A ramp a = c t is reproduced exactly at any step: u = -c (t - 2 z/w)/w^2 + free decay.
  const double c = 3.0, zeta = 0.05, T = 0.7, w = 2.0 * std::numbers::pi / T, dt = 0.05;
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  std::vector<double> a;
  double exact = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double t = dt * k;
    a.push_back(c * t);
    const double E = -2.0 * zeta * c / (w * w * w);      // u(0) = 0
    const double F = (zeta * w * E + c / (w * w)) / wd;  // u'(0) = 0
    const double u =
        -c * (t - 2.0 * zeta / w) / (w * w) + std::exp(-zeta * w * t) * (E * std::cos(wd * t) + F * std::sin(wd * t));
    exact = std::max(exact, std::abs(u));
  }
  ResponseSpectrumOptions o;
  o.periods = {T};
  EXPECT_NEAR(responseSpectrum(a, dt, o).sd[0], exact, 1e-12 * exact);
}

TEST(ResponseSpectrum, ShortPeriodPseudoAccelerationIsThePga) {
  std::vector<double> a;
  for (int k = 0; k < 2000; ++k) a.push_back(std::sin(0.01 * k * 9.0) * std::exp(-0.001 * k));
  ResponseSpectrumOptions o;
  o.periods = {0.005};  // 200 Hz oscillator, far above the 1.4 Hz input: rigid
  const ResponseSpectrum s = responseSpectrum(a, 0.01, o);
  double pga = 0.0;
  for (double x : a) pga = std::max(pga, std::abs(x));
  // Quasi-static: PSA/PGA - 1 is of order (f_input/f_oscillator)^2 ~ 5e-5.
  EXPECT_NEAR(s.psa[0], pga, 2e-4 * pga);
  EXPECT_NEAR(s.sa[0], pga, 2e-4 * pga);
  const std::vector<double> p = logSpacedPeriods(0.02, 10.0, 200);
  ASSERT_EQ(p.size(), 200u);
  EXPECT_DOUBLE_EQ(p.front(), 0.02);
  EXPECT_NEAR(p.back(), 10.0, 1e-12);
  EXPECT_NEAR(p[1] / p[0], p[199] / p[198], 1e-12);
}
