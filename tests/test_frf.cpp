// The FRF drive iteration (signal/frf.hpp): the H1 estimate of a known linear system, and the
// drive update on a linear plant.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "shaketraj/signal/frf.hpp"
#include "shaketraj/signal/random_signal.hpp"

using namespace shaketraj;
using cplx = std::complex<double>;

namespace {

// A discrete resonator y_k = b0 u_k + b1 u_k-1 + b2 u_k-2 - a1 y_k-1 - a2 y_k-2: the bilinear
// transform of w s / (s^2 + 2 zeta w s + w^2), like a table's spool-to-acceleration response
// (rising with f below the oil column's resonance, falling above).
struct Biquad {
  double b0, b1, b2, a1, a2, dt;
  Biquad(double f_hz, double zeta, double step) : dt(step) {
    const double w = 2 * std::numbers::pi * f_hz, K = 2 / dt;
    const double d = K * K + 2 * zeta * w * K + w * w;
    b0 = w * K / d;
    b1 = 0.0;
    b2 = -w * K / d;
    a1 = (2 * w * w - 2 * K * K) / d;
    a2 = (K * K - 2 * zeta * w * K + w * w) / d;
  }
  cplx exact(double f) const {
    const cplx z1 = std::polar(1.0, -2 * std::numbers::pi * f * dt);  // z^-1
    return (b0 + b1 * z1 + b2 * z1 * z1) / (1.0 + a1 * z1 + a2 * z1 * z1);
  }
  std::vector<double> filter(const std::vector<double>& u) const {
    std::vector<double> y(u.size(), 0.0);
    for (std::size_t k = 0; k < u.size(); ++k) {
      const double u1 = k >= 1 ? u[k - 1] : 0, u2 = k >= 2 ? u[k - 2] : 0;
      const double y1 = k >= 1 ? y[k - 1] : 0, y2 = k >= 2 ? y[k - 2] : 0;
      y[k] = b0 * u[k] + b1 * u1 + b2 * u2 - a1 * y1 - a2 * y2;
    }
    return y;
  }
};

std::vector<double> whiteNoise(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v) x = g(rng);
  return v;
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) d[k] = a[k] - b[k];
  return d;
}

}  // namespace

TEST(FrfH1, RecoversAKnownResonator) {
  // 240 s of white noise through a 20 Hz, 10 % damped resonator at 1 kHz, noise-free, in
  // segments of 8192 samples (0.12 Hz: 32 bins across the resonance's half-power band, so
  // that the Hann window's resolution bias at the peak stays well below 1 %). What remains
  // is the random error of the segments' edges (the response to input before a segment),
  // largest at the resonance, where the response lasts longest.
  const Biquad G(20.0, 0.1, 1e-3);
  const std::vector<double> u = whiteNoise(240000, 5);
  const std::vector<double> y = G.filter(u);
  FrfEstimateOptions o;
  o.segment_length = 8192;
  const FrfEstimate e = estimateFrfH1(u, y, G.dt, o);
  EXPECT_EQ(e.frequency.size(), 4097u);
  EXPECT_EQ(e.segments, 57);
  double worst = 0, worst_coherence = 1;
  cplx mean = 0;
  int bins = 0;
  for (std::size_t k = 0; k < e.frequency.size(); ++k) {
    const double f = e.frequency[k];
    if (f < 2.0 || f > 200.0) continue;
    const cplx h = G.exact(f);
    worst = std::max(worst, std::abs(e.H[k] - h) / std::abs(h));
    worst_coherence = std::min(worst_coherence, e.coherence[k]);
    mean += e.H[k] / h;
    ++bins;
  }
  mean /= static_cast<double>(bins);
  RecordProperty("worst_relative_error", std::to_string(worst));
  EXPECT_LT(worst, 0.02);                  // every bin of 2-200 Hz within 2 %
  EXPECT_LT(std::abs(mean - 1.0), 0.002);  // no bias
  EXPECT_GT(worst_coherence, 0.99);
}

TEST(FrfH1, OutputNoiseLowersTheCoherenceNotTheEstimate) {
  // The same with output noise of the response's RMS, in segments of 2048 (233 averages): H1
  // stays unbiased, every bin of 5-100 Hz within 4 of its random errors
  // sqrt((1 - gamma^2) / (gamma^2 n)) (the RMS of |H1 - H| / |H| over n averages).
  const Biquad G(20.0, 0.1, 1e-3);
  const std::vector<double> u = whiteNoise(240000, 5);
  std::vector<double> y = G.filter(u);
  const double s = rms(y);
  const std::vector<double> n = whiteNoise(y.size(), 6);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += s * n[k];
  const FrfEstimate e = estimateFrfH1(u, y, G.dt);
  EXPECT_EQ(e.segments, 233);
  double worst = 0, mean_coherence = 0;
  cplx mean = 0;
  int bins = 0;
  for (std::size_t k = 0; k < e.frequency.size(); ++k) {
    const double f = e.frequency[k];
    if (f < 5.0 || f > 100.0) continue;
    const cplx h = G.exact(f);
    const double g2 = e.coherence[k];
    const double random_error = std::sqrt((1.0 - g2) / (g2 * e.segments));
    worst = std::max(worst, std::abs(e.H[k] - h) / std::abs(h) / random_error);
    mean += e.H[k] / h;
    mean_coherence += g2;
    ++bins;
  }
  mean /= static_cast<double>(bins);
  mean_coherence /= bins;
  RecordProperty("worst_error_in_random_errors", std::to_string(worst));
  EXPECT_LT(worst, 4.0);
  EXPECT_LT(std::abs(mean - 1.0), 0.01);
  EXPECT_LT(mean_coherence, 0.6);  // the noise is there
  EXPECT_GT(mean_coherence, 0.3);
}

TEST(FrfH1, RejectsBadSignals) {
  const std::vector<double> u(4096, 1.0), y(4095, 1.0);
  EXPECT_THROW(estimateFrfH1(u, y, 1e-3), std::invalid_argument);
  EXPECT_THROW(estimateFrfH1(std::vector<double>(100, 1.0), std::vector<double>(100, 1.0), 1e-3),
               std::invalid_argument);
  std::vector<double> bad(4096, 0.0);
  bad[7] = std::nan("");
  EXPECT_THROW(estimateFrfH1(u, bad, 1e-3), std::invalid_argument);
}

TEST(FrfDriveUpdate, ShrinksTheErrorOfALinearPlant) {
  // Desired response: the plant's response to a band-limited drive u*; the first trial plays
  // u0 = 0.5 u* + 0.2 noise (a poor drive); H is estimated from that trial. The first update
  // removes 98 % of the error, the second most of the rest; later ones approach the floor set
  // by the record's ends (the correction is periodic, the plant is not), never growing.
  const Biquad G(20.0, 0.1, 1e-3);
  BandLimitedNoiseOptions b;
  b.f_min = 1.0;
  b.f_max = 60.0;
  b.seed = 3;
  const std::size_t N = 30000;
  const std::vector<double> u_star = bandLimitedNoise(N, G.dt, b);
  const std::vector<double> y_d = G.filter(u_star);
  b.seed = 4;
  b.rms = 0.2;
  const std::vector<double> extra = bandLimitedNoise(N, G.dt, b);
  std::vector<double> u(N);
  for (std::size_t k = 0; k < N; ++k) u[k] = 0.5 * u_star[k] + extra[k];
  FrfUpdateOptions o;
  o.f_min = 1.0;
  o.f_max = 60.0;
  const FrfEstimate H = estimateFrfH1(u, G.filter(u), G.dt);
  std::vector<double> errors{rms(minus(y_d, G.filter(u)))};
  for (int it = 0; it < 4; ++it) {
    const FrfUpdate up = frfDriveUpdate(u, minus(y_d, G.filter(u)), H, o);
    EXPECT_EQ(up.bins_corrected, up.bins_in_band);
    u = up.drive;
    errors.push_back(rms(minus(y_d, G.filter(u))));
    EXPECT_LE(errors.back(), errors[errors.size() - 2]) << "iteration " << it + 1;
  }
  RecordProperty("errors", std::to_string(errors[0]) + " " + std::to_string(errors[1]) + " " +
                               std::to_string(errors[2]) + " " + std::to_string(errors[4]));
  EXPECT_LT(errors[1], 0.05 * errors[0]);
  EXPECT_LT(errors[2], 0.3 * errors[1]);
  EXPECT_LT(errors[4], 0.002 * errors[0]);
}

TEST(FrfDriveUpdate, LowCoherenceBinsAreLeftAlone) {
  // A threshold above every bin's coherence: no correction at all.
  const Biquad G(20.0, 0.1, 1e-3);
  std::vector<double> u = whiteNoise(8192, 9), y = G.filter(u);
  const std::vector<double> n = whiteNoise(y.size(), 10);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += 10 * rms(y) * n[k];
  const FrfEstimate H = estimateFrfH1(u, y, G.dt);
  FrfUpdateOptions o;
  o.coherence_threshold = 0.99;
  const FrfUpdate up = frfDriveUpdate(u, y, H, o);
  EXPECT_EQ(up.bins_corrected, 0u);
  EXPECT_LT(rms(up.correction), 1e-12);
}

TEST(FrfDriveUpdate, OnlyCorrectableBinsSetTheRegularisation) {
  // The regularisation's reference is the peak |H|^2 over the bins that are corrected: a
  // huge H at DC (a ratio of leftovers: every segment's mean is removed) or at an incoherent
  // bin changes nothing.
  const Biquad G(20.0, 0.1, 1e-3);
  const std::vector<double> u = whiteNoise(16384, 11);
  const FrfEstimate H = estimateFrfH1(u, G.filter(u), G.dt);
  const std::vector<double> error = whiteNoise(u.size(), 12);
  const FrfUpdate clean = frfDriveUpdate(u, error, H);
  FrfEstimate spiked = H;
  spiked.H[0] = 1e6 * std::abs(G.exact(20.0));
  spiked.H[1] = 1e6 * std::abs(G.exact(20.0));
  spiked.coherence[1] = 0.0;  // below the threshold: not corrected
  const FrfUpdate up = frfDriveUpdate(u, error, spiked);
  ASSERT_GT(clean.bins_corrected, 0u);
  std::vector<double> d(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) d[k] = up.correction[k] - clean.correction[k];
  // only the DC bin's own correction differs (the spike there is divided through)
  EXPECT_LT(rms(d), 1e-3 * rms(clean.correction));
  EXPECT_GT(rms(up.correction), 0.5 * rms(clean.correction));
}
