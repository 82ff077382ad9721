#include "shaketraj/signal/random_signal.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace shaketraj {

std::vector<double> bandLimitedNoise(std::size_t n, double dt, const BandLimitedNoiseOptions& o) {
  if (n < 2) throw std::invalid_argument("bandLimitedNoise: needs at least two samples");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("bandLimitedNoise: the step must be > 0");
  const double nyquist = 0.5 / dt;
  if (!(o.f_min > 0.0) || !(o.f_max > o.f_min) || !(o.f_max < nyquist))
    throw std::invalid_argument("bandLimitedNoise: the band must satisfy 0 < f_min < f_max < 1/(2 dt)");
  if (!(o.rms > 0.0) || !(o.fade >= 0.0)) throw std::invalid_argument("bandLimitedNoise: rms > 0 and fade >= 0");
  const double df = 1.0 / (static_cast<double>(n) * dt);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  std::vector<std::complex<double>> X(n, 0.0);
  bool any = false;
  for (std::size_t k = 1; 2 * k < n; ++k) {
    const double f = static_cast<double>(k) * df;
    const double ph = phase(rng);  // drawn for every bin: the phases do not depend on the band
    if (f < o.f_min || f > o.f_max) continue;
    X[k] = std::polar(1.0, ph);
    X[n - k] = std::conj(X[k]);
    any = true;
  }
  if (!any) throw std::invalid_argument("bandLimitedNoise: no frequency bin in the band (a longer signal is needed)");
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> x(n);
  fft.inv(x.data(), X.data(), static_cast<Eigen::Index>(n));
  std::vector<double> out(n);
  double ss = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    out[k] = x[k].real();
    ss += out[k] * out[k];
  }
  const double scale = o.rms / std::sqrt(ss / static_cast<double>(n));
  const double nfade = o.fade / dt;
  for (std::size_t k = 0; k < n; ++k) {
    double w = 1.0;
    const double from_start = static_cast<double>(k), from_end = static_cast<double>(n - 1 - k);
    const double m = std::min(from_start, from_end);
    if (m < nfade) w = 0.5 * (1.0 - std::cos(std::numbers::pi * m / nfade));
    out[k] *= scale * w;
  }
  return out;
}

}  // namespace shaketraj
