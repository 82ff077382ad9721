// Band-limited random drives (signal/random_signal.hpp): band, RMS, fades, seeding.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <unsupported/Eigen/FFT>

#include "shaketraj/signal/random_signal.hpp"

using namespace shaketraj;

TEST(BandLimitedNoise, HasItsBandItsRmsAndRestsAtTheEnds) {
  BandLimitedNoiseOptions o;
  o.f_min = 2.0;
  o.f_max = 30.0;
  o.rms = 3.0;
  o.fade = 0.0;
  const std::size_t n = 10000;
  const double dt = 1e-3;
  const std::vector<double> u = bandLimitedNoise(n, dt, o);
  ASSERT_EQ(u.size(), n);
  double ss = 0.0, mean = 0.0;
  for (const double v : u) {
    ss += v * v;
    mean += v;
  }
  EXPECT_NEAR(std::sqrt(ss / n), 3.0, 1e-12);
  EXPECT_NEAR(mean / n, 0.0, 1e-12);
  // all of the power inside [f_min, f_max], flat there
  std::vector<std::complex<double>> x(u.begin(), u.end()), X(n);
  Eigen::FFT<double> fft;
  fft.fwd(X.data(), x.data(), static_cast<Eigen::Index>(n));
  double inside = 0.0, outside = 0.0, lo = 1e300, hi = 0.0;
  for (std::size_t k = 1; 2 * k < n; ++k) {
    const double f = k / (n * dt), p = std::norm(X[k]);
    if (f >= o.f_min && f <= o.f_max) {
      inside += p;
      lo = std::min(lo, p);
      hi = std::max(hi, p);
    } else {
      outside += p;
    }
  }
  EXPECT_LT(outside, 1e-20 * inside);
  EXPECT_NEAR(lo / hi, 1.0, 1e-9);
  // with fades, the first and last samples are zero
  o.fade = 0.5;
  const std::vector<double> f = bandLimitedNoise(n, dt, o);
  EXPECT_EQ(f.front(), 0.0);
  EXPECT_EQ(f.back(), 0.0);
  EXPECT_EQ(f[5000], u[5000]);  // the middle is untouched
}

TEST(BandLimitedNoise, IsSeededAndDeterministic) {
  BandLimitedNoiseOptions o;
  const std::vector<double> a = bandLimitedNoise(4000, 1e-3, o), b = bandLimitedNoise(4000, 1e-3, o);
  EXPECT_EQ(a, b);
  o.seed = 2;
  EXPECT_NE(bandLimitedNoise(4000, 1e-3, o), a);
}

TEST(BandLimitedNoise, RejectsImpossibleBands) {
  BandLimitedNoiseOptions o;
  o.f_max = 600.0;  // above Nyquist at 1 kHz
  EXPECT_THROW(bandLimitedNoise(1000, 1e-3, o), std::invalid_argument);
  o = {};
  o.f_min = 0.0;
  EXPECT_THROW(bandLimitedNoise(1000, 1e-3, o), std::invalid_argument);
  o = {};
  o.f_min = 0.51;
  o.f_max = 0.52;  // no bin of a 1 s signal (1 Hz apart) in the band
  EXPECT_THROW(bandLimitedNoise(1000, 1e-3, o), std::invalid_argument);
  EXPECT_THROW(bandLimitedNoise(1, 1e-3, {}), std::invalid_argument);
}
