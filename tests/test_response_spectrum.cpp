// Response spectrum by the exact piecewise-linear recurrence, against the closed-form
// response of a damped oscillator to a sine.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "shaketraj/signal/response_spectrum.hpp"
#include "shaketraj/signal/synthetic.hpp"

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

// The largest |u| of the closed-form response over [0, duration]: the largest on a grid of
// T/1000, refined by golden section to 1e-12 s around it.
double exactPeak(double duration, double A, double W, double w, double z, double T) {
  const double h = T / 1000.0;
  double best_t = 0.0, best = 0.0;
  for (double t = 0.0; t <= duration; t += h) {
    const double u = std::abs(sineResponse(t, A, W, w, z));
    if (u > best) best = u, best_t = t;
  }
  double a = std::max(0.0, best_t - h), b = std::min(duration, best_t + h);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  while (b - a > 1e-12) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (std::abs(sineResponse(c, A, W, w, z)) > std::abs(sineResponse(d, A, W, w, z)))
      b = d;
    else
      a = c;
  }
  return std::max(best, std::abs(sineResponse(0.5 * (a + b), A, W, w, z)));
}

double sdError(double dt, double T, double W, double zeta) {
  const double A = 2.0, duration = 12.0;
  const auto n = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  std::vector<double> a(n);
  const double w = 2.0 * std::numbers::pi / T;
  for (std::size_t k = 0; k < n; ++k) a[k] = A * std::sin(W * dt * static_cast<double>(k));
  const double exact = exactPeak(dt * static_cast<double>(n - 1), A, W, w, zeta, T);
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
      // Against the true peak of the closed form: the error is that of the linear
      // interpolation of the sine, O(dt^2): (W dt)^2/12 relative is 2.1e-4 at dt = 4 ms, and
      // halving dt divides it by 4; and that of the cubic peak search, at most
      // (w dt)^4/384 (6.5e-7 at T = 0.2 s).
      const double w = 2.0 * std::numbers::pi / T;
      const double bound = std::pow(W * 0.004, 2) / 12.0 + std::pow(w * 0.004, 4) / 384.0;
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
  // a = sin(9 t) exp(-0.1 t) at 1 ms. A 200 Hz oscillator follows it rigidly: PSA/PGA - 1 is
  // of order (f_input/f_oscillator)^2 ~ 5e-5, plus the ripple each kink of the
  // piecewise-linear input starts, |slope change| / (w PGA) ~ A (9 rad/s)^2 dt / w = 6e-5.
  std::vector<double> a;
  for (int k = 0; k < 20000; ++k) a.push_back(std::sin(0.001 * k * 9.0) * std::exp(-0.0001 * k));
  ResponseSpectrumOptions o;
  o.periods = {0.005};  // 200 Hz oscillator, far above the 1.4 Hz input: rigid
  const ResponseSpectrum s = responseSpectrum(a, 0.001, o);
  double pga = 0.0;
  for (double x : a) pga = std::max(pga, std::abs(x));
  EXPECT_NEAR(s.psa[0], pga, 2e-4 * pga);
  EXPECT_NEAR(s.sa[0], pga, 2e-4 * pga);
  const std::vector<double> p = logSpacedPeriods(0.02, 10.0, 200);
  ASSERT_EQ(p.size(), 200u);
  EXPECT_DOUBLE_EQ(p.front(), 0.02);
  EXPECT_NEAR(p.back(), 10.0, 1e-12);
  EXPECT_NEAR(p[1] / p[0], p[199] / p[198], 1e-12);
}

namespace {
// The same piecewise-linear input on a grid `factor` times finer (its exact response is the
// same function of time).
std::vector<double> refined(const std::vector<double>& a, int factor) {
  std::vector<double> f;
  f.reserve((a.size() - 1) * static_cast<std::size_t>(factor) + 1);
  for (std::size_t k = 0; k + 1 < a.size(); ++k)
    for (int i = 0; i < factor; ++i) f.push_back(a[k] + (a[k + 1] - a[k]) * i / factor);
  f.push_back(a.back());
  return f;
}
}  // namespace

// The peaks between samples: on records at 5, 10 and 20 ms, PSA, PSV and SA at periods down
// to 0.02 s agree within 0.5 % with the peaks taken on a grid 400 times finer (where the
// sampling error is at most 1 - cos(pi dt/400/T) = 3e-5); the peaks at the samples alone do
// not.
TEST(ResponseSpectrum, PeaksBetweenSamplesMatchAFineGridOnACoarseRecord) {
  constexpr int kFactor = 400;
  for (double dt : {0.005, 0.01, 0.02}) {
    SyntheticRecordOptions so;
    so.dt = dt;
    so.duration = 12.0;
    const Accelerogram r = synthesizeRecord(so);
    ResponseSpectrumOptions o;
    o.periods = logSpacedPeriods(0.02, 3.0, 30);
    const ResponseSpectrum coarse = responseSpectrum(r, o);
    ResponseSpectrumOptions fine_o = o;
    fine_o.peak = ResponseSpectrumOptions::Peak::Samples;
    const ResponseSpectrum fine = responseSpectrum(refined(r.a, kFactor), dt / kFactor, fine_o);
    const ResponseSpectrum at_samples = responseSpectrum(r, fine_o);
    double worst = 0.0, worst_samples = 0.0;
    for (std::size_t j = 0; j < o.periods.size(); ++j) {
      const double e = coarse.psa[j] / fine.psa[j] - 1.0;
      worst = std::max(worst, std::abs(e));
      EXPECT_LT(std::abs(e), 0.005) << "dt " << dt << " T " << o.periods[j];
      EXPECT_LT(std::abs(coarse.psv[j] / fine.psv[j] - 1.0), 0.005) << "dt " << dt << " T " << o.periods[j];
      EXPECT_LT(std::abs(coarse.sa[j] / fine.sa[j] - 1.0), 0.005) << "dt " << dt << " T " << o.periods[j];
      worst_samples = std::max(worst_samples, std::abs(at_samples.psa[j] / fine.psa[j] - 1.0));
    }
    // Here the error is that of the cubic peak search, far below the 0.5 % asked.
    EXPECT_LT(worst, 1e-3) << "dt " << dt;
    EXPECT_GT(worst_samples, 0.01) << "dt " << dt << ": the samples alone miss the peaks";
  }
}

TEST(ResponseSpectrum, RejectsAStepFractionOutsideZeroOne) {
  ResponseSpectrumOptions o;
  o.periods = {0.1};
  o.max_step_fraction = 0.0;
  const std::vector<double> a = {0.0, 1.0, 0.0};
  EXPECT_THROW(responseSpectrum(a, 0.01, o), std::invalid_argument);
  o.max_step_fraction = 0.05;
  EXPECT_NO_THROW(responseSpectrum(a, 0.01, o));
}
