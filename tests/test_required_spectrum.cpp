// Required and test response spectra (signal/required_spectrum.hpp): the TRS against the
// steady-state response of a damped oscillator to a long sine, the AC156 preset against its
// formulas, the fractional-octave grid and the RRS interpolation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/required_spectrum.hpp"

using namespace shaketraj;

namespace {

// A sine of amplitude A at f_in [Hz], its amplitude raised smoothly over `ramp` seconds and
// then held for `hold` seconds: the oscillators reach their steady state without a start
// transient.
std::vector<double> rampedSine(double A, double f_in, double dt, double ramp, double hold) {
  const std::size_t n = static_cast<std::size_t>(std::llround((ramp + hold) / dt)) + 1;
  std::vector<double> a(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    const double r = t < ramp ? std::pow(std::sin(0.5 * std::numbers::pi * t / ramp), 2) : 1.0;
    a[k] = A * r * std::sin(2.0 * std::numbers::pi * f_in * t);
  }
  return a;
}

}  // namespace

// Steady state of u'' + 2 zeta w u' + w^2 u = -A sin(W t): |u| = A / |w^2 - W^2 + 2i zeta w W|,
// the absolute acceleration |u'' + a| = |2 zeta w u' + w^2 u| = |u| |w^2 + 2i zeta w W|.
TEST(TestResponseSpectrum, MatchesTheSteadyStateOfALongSineWithinHalfAPercent) {
  const double A = 1.7, f_in = 4.0, dt = 2e-3, zeta = 0.05;
  const std::vector<double> a = rampedSine(A, f_in, dt, 20.0, 40.0);
  const std::vector<double> f = {2.0, 3.6, 4.0, 4.4, 8.0, 30.0};
  TestSpectrumOptions abs_opts;
  abs_opts.damping = zeta;
  TestSpectrumOptions pseudo_opts = abs_opts;
  pseudo_opts.ordinate = SpectralOrdinate::Pseudo;
  const std::vector<double> sa = testResponseSpectrum(a, dt, f, abs_opts);
  const std::vector<double> psa = testResponseSpectrum(a, dt, f, pseudo_opts);
  const double W = 2 * std::numbers::pi * f_in;
  for (std::size_t j = 0; j < f.size(); ++j) {
    const double w = 2 * std::numbers::pi * f[j];
    const double u = A / std::hypot(w * w - W * W, 2 * zeta * w * W);
    const double abs_accel = u * std::hypot(w * w, 2 * zeta * w * W);
    EXPECT_NEAR(sa[j] / abs_accel, 1.0, 5e-3) << f[j] << " Hz";
    EXPECT_NEAR(psa[j] / (w * w * u), 1.0, 5e-3) << f[j] << " Hz";
  }
  // at resonance the amplification is about 1 / (2 zeta) = 10
  EXPECT_GT(sa[2] / A, 9.5);
}

TEST(Ac156, TheRrsFollowsTheFormulasAndTheirCaps) {
  const double g = kStandardGravity;
  const RequiredSpectrum grade = ac156Spectrum(0.5, 0.0);
  ASSERT_EQ(grade.f, (std::vector<double>{1.3, 8.3, 33.3}));
  EXPECT_DOUBLE_EQ(grade.a[0], 0.5 * g);  // A_FLX = S_DS (1 + 0)
  EXPECT_DOUBLE_EQ(grade.a[1], 0.5 * g);
  EXPECT_DOUBLE_EQ(grade.a[2], 0.2 * g);  // A_RIG = 0.4 S_DS
  EXPECT_EQ(grade.damping, 0.05);
  // mid height: 1 + 2 z/h = 1.5, below both caps
  const RequiredSpectrum mid = ac156Spectrum(1.0, 0.25);
  EXPECT_DOUBLE_EQ(mid.a[0], 1.5 * g);
  EXPECT_DOUBLE_EQ(mid.a[2], 0.6 * g);
  // roof: 1 + 2 z/h = 3, capped at 1.6 S_DS and 1.2 S_DS
  const RequiredSpectrum roof = ac156Spectrum(1.0, 1.0);
  EXPECT_DOUBLE_EQ(roof.a[0], 1.6 * g);
  EXPECT_DOUBLE_EQ(roof.a[2], 1.2 * g);
  // between 8.3 and 33.3 Hz, linear in log f and log a
  const double at20 = 0.5 * g * std::pow(0.4, std::log(20.0 / 8.3) / std::log(33.3 / 8.3));
  EXPECT_NEAR(grade.at(20.0), at20, 1e-12 * at20);
  EXPECT_DOUBLE_EQ(grade.at(5.0), 0.5 * g);
  EXPECT_DOUBLE_EQ(grade.at(50.0), 0.2 * g) << "the end value beyond the last corner";
  EXPECT_THROW(ac156Spectrum(0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(ac156Spectrum(0.5, 1.5), std::invalid_argument);
}

TEST(FractionalOctave, SixthOctaveGridIncludesBothEnds) {
  const std::vector<double> f = fractionalOctaveFrequencies(1.3, 33.3, 6);
  // log2(33.3 / 1.3) = 4.68 octaves: 29 intervals of 0.161 octave
  ASSERT_EQ(f.size(), 30u);
  EXPECT_EQ(f.front(), 1.3);
  EXPECT_EQ(f.back(), 33.3);
  for (std::size_t i = 1; i < f.size(); ++i) {
    EXPECT_LE(std::log2(f[i] / f[i - 1]), 1.0 / 6 + 1e-12);
    EXPECT_NEAR(std::log2(f[i] / f[i - 1]), std::log2(33.3 / 1.3) / 29, 1e-12);
  }
  // a whole number of sixths takes exactly that many intervals
  EXPECT_EQ(fractionalOctaveFrequencies(1.0, 4.0, 6).size(), 13u);
  EXPECT_THROW(fractionalOctaveFrequencies(2.0, 1.0, 6), std::invalid_argument);
}

TEST(RequiredSpectrum, ValidatesItsCorners) {
  RequiredSpectrum r;
  r.f = {1.0, 10.0};
  r.a = {1.0, 2.0};
  EXPECT_NO_THROW(r.validate());
  EXPECT_NEAR(r.at(std::sqrt(10.0)), std::sqrt(2.0), 1e-12);
  r.f = {10.0, 1.0};
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r.f = {1.0, 10.0};
  r.a = {1.0, 0.0};
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r.a = {1.0, 2.0};
  r.damping = 1.0;
  EXPECT_THROW(r.validate(), std::invalid_argument);
}
