#include "shaketraj/signal/spectral_matching.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

#include "shaketraj/signal/ground_motion.hpp"

namespace shaketraj {

void MotionEnvelope::validate() const {
  for (double p : {ramp_up, strong, ramp_down})
    if (!(p > 0.0) || !std::isfinite(p)) throw std::invalid_argument("the ramps and the strong part must be positive");
}

double MotionEnvelope::at(double t) const {
  constexpr double half_pi = 0.5 * std::numbers::pi;
  if (t <= 0.0 || t >= duration()) return 0.0;
  if (t < ramp_up) {
    const double s = std::sin(half_pi * t / ramp_up);
    return s * s;
  }
  if (t <= ramp_up + strong) return 1.0;
  const double c = std::cos(half_pi * (t - ramp_up - strong) / ramp_down);
  return c * c;
}

bool SpectralMatchReport::converged() const { return std::abs(worst_ratio - 1.0) <= tolerance; }

namespace {

std::size_t nextPowerOfTwo(std::size_t n) {
  std::size_t m = 1;
  while (m < n) m *= 2;
  return m;
}

// The ratio r_j at control frequencies f_j, interpolated at f: linear in (log f, log r),
// the end ratios beyond the ends.
double interpolateRatio(const std::vector<double>& f, const std::vector<double>& log_r, double x) {
  if (x <= f.front()) return std::exp(log_r.front());
  if (x >= f.back()) return std::exp(log_r.back());
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), x) - f.begin());
  const double s = std::log(x / f[i - 1]) / std::log(f[i] / f[i - 1]);
  return std::exp(log_r[i - 1] + s * (log_r[i] - log_r[i - 1]));
}

}  // namespace

SpectralMatcher::SpectralMatcher(const SpectralMatchOptions& o, const std::vector<double>& phase_source) : o_(o) {
  o_.envelope.validate();
  if (!(o_.dt > 0.0) || !std::isfinite(o_.dt)) throw std::invalid_argument("spectral matching: the step must be > 0");
  const double nyquist = 0.5 / o_.dt;
  if (!(o_.f_min > 0.0) || !(o_.f_max > o_.f_min) || !(o_.f_max < nyquist))
    throw std::invalid_argument("spectral matching: the content band must satisfy 0 < f_min < f_max < 1/(2 dt)");
  if (o_.max_iterations < 1 || !(o_.tolerance > 0.0))
    throw std::invalid_argument("spectral matching: max_iterations >= 1 and tolerance > 0");
  n_ = static_cast<std::size_t>(std::llround(o_.envelope.duration() / o_.dt)) + 1;
  fft_size_ = nextPowerOfTwo(n_);
  const double df = 1.0 / (static_cast<double>(fft_size_) * o_.dt);
  std::vector<std::complex<double>> source;
  if (!phase_source.empty()) {
    std::vector<double> padded(fft_size_, 0.0);
    std::copy_n(phase_source.begin(), std::min(phase_source.size(), fft_size_), padded.begin());
    Eigen::FFT<double> fft;
    fft.fwd(source, padded);
  }
  std::mt19937_64 rng(o_.seed);
  std::uniform_real_distribution<double> uniform(0.0, 2.0 * std::numbers::pi);
  for (std::size_t k = 1; 2 * k < fft_size_; ++k) {
    const double f = static_cast<double>(k) * df;
    const double random_phase = uniform(rng);  // drawn for every bin: the phases do not depend on the band
    if (f < o_.f_min || f > o_.f_max) continue;
    bins_.push_back(k);
    freq_.push_back(f);
    phase_.push_back(!source.empty() && std::abs(source[k]) > 0.0 ? std::arg(source[k]) : random_phase);
  }
  if (bins_.empty()) throw std::invalid_argument("spectral matching: no harmonic in the content band");
  amplitude_.assign(bins_.size(), 0.0);
}

void SpectralMatcher::synthesize() {
  std::vector<std::complex<double>> X(fft_size_, 0.0), x(fft_size_);
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    X[bins_[i]] = std::polar(amplitude_[i], phase_[i]);
    X[fft_size_ - bins_[i]] = std::conj(X[bins_[i]]);
  }
  Eigen::FFT<double> fft;
  fft.inv(x.data(), X.data(), static_cast<Eigen::Index>(fft_size_));
  motion_.resize(n_);
  for (std::size_t k = 0; k < n_; ++k) motion_[k] = o_.envelope.at(o_.dt * static_cast<double>(k)) * x[k].real();
  // The baseline terms: velocity and displacement zero at the end.
  const double T = o_.dt * static_cast<double>(n_ - 1);
  std::vector<double> b1(n_), b2(n_);
  for (std::size_t k = 0; k < n_; ++k) {
    const double t = o_.dt * static_cast<double>(k);
    b1[k] = std::sin(std::numbers::pi * t / T);
    b2[k] = std::sin(2.0 * std::numbers::pi * t / T);
  }
  b1.back() = b2.back() = 0.0;
  std::vector<double> v, d, v1, d1, v2, d2;
  integrateAcceleration(motion_, o_.dt, v, d);
  integrateAcceleration(b1, o_.dt, v1, d1);
  integrateAcceleration(b2, o_.dt, v2, d2);
  const double det = v1.back() * d2.back() - v2.back() * d1.back();
  const double alpha = (-v.back() * d2.back() + v2.back() * d.back()) / det;
  const double beta = (-v1.back() * d.back() + v.back() * d1.back()) / det;
  for (std::size_t k = 0; k < n_; ++k) motion_[k] += alpha * b1[k] + beta * b2[k];
}

SpectralMatchReport SpectralMatcher::match(const std::vector<double>& f, const std::vector<double>& target) {
  if (f.empty() || f.size() != target.size())
    throw std::invalid_argument("spectral matching: one target value per control frequency");
  for (std::size_t j = 0; j < f.size(); ++j)
    if (!(target[j] > 0.0) || !(f[j] > 0.0) || (j > 0 && !(f[j] > f[j - 1])))
      throw std::invalid_argument("spectral matching: increasing positive frequencies and positive targets");
  if (!started_) {
    for (std::size_t i = 0; i < freq_.size(); ++i) {
      const std::size_t j = std::min<std::size_t>(
          static_cast<std::size_t>(std::lower_bound(f.begin(), f.end(), freq_[i]) - f.begin()), f.size() - 1);
      amplitude_[i] = target[j];
    }
    started_ = true;
  }
  SpectralMatchReport rep;
  rep.tolerance = o_.tolerance;
  std::vector<double> best_amplitude, best_motion, best_spectrum, log_r(f.size());
  // The step at each control frequency: log ratio / sensitivity, the sensitivity of its
  // log spectrum to its own log multiplier measured by the last step (a secant), within
  // [kMinSensitivity, 1]: where the spectrum responds weakly (at the top of the band, where
  // it tends to the peak acceleration, set by all the content) the step is larger.
  constexpr double kMinSensitivity = 0.25;
  std::vector<double> step(f.size(), 0.0), sensitivity(f.size(), 1.0), log_s(f.size()), log_s_old(f.size());
  double best = std::numeric_limits<double>::infinity();
  for (int it = 0; it < o_.max_iterations; ++it) {
    synthesize();
    spectrum_ = testResponseSpectrum(motion_, o_.dt, f, o_.spectrum);
    ++rep.iterations;
    for (std::size_t j = 0; j < f.size(); ++j) {
      log_s[j] = std::log(spectrum_[j]);
      if (it > 0 && std::abs(step[j]) > 1e-9)
        sensitivity[j] = std::clamp((log_s[j] - log_s_old[j]) / step[j], kMinSensitivity, 1.0);
    }
    log_s_old = log_s;
    double worst = 0.0;
    std::size_t jw = 0;
    for (std::size_t j = 0; j < f.size(); ++j) {
      log_r[j] = std::log(target[j] / spectrum_[j]);
      if (std::abs(log_r[j]) > worst) {
        worst = std::abs(log_r[j]);
        jw = j;
      }
    }
    if (worst < best) {
      best = worst;
      best_amplitude = amplitude_;
      best_motion = motion_;
      best_spectrum = spectrum_;
      rep.worst_ratio = spectrum_[jw] / target[jw];
      rep.worst_f = f[jw];
    }
    if (rep.converged() || it + 1 == o_.max_iterations) break;
    for (std::size_t j = 0; j < f.size(); ++j) step[j] = log_r[j] / sensitivity[j];
    for (std::size_t i = 0; i < freq_.size(); ++i) amplitude_[i] *= interpolateRatio(f, step, freq_[i]);
  }
  amplitude_ = std::move(best_amplitude);
  motion_ = std::move(best_motion);
  spectrum_ = std::move(best_spectrum);
  return rep;
}

void SpectralMatcher::scale(double k) {
  if (!(k > 0.0) || !std::isfinite(k)) throw std::invalid_argument("spectral matching: the scale must be positive");
  for (double& a : amplitude_) a *= k;
  for (double& a : motion_) a *= k;
  for (double& s : spectrum_) s *= k;
}

std::vector<double> resampleLinear(const Accelerogram& r, double dt) {
  if (!(dt > 0.0) || r.size() < 2 || !(r.dt > 0.0))
    throw std::invalid_argument("resampleLinear: need a step > 0 and a record of two samples or more");
  const double span = r.endTime() - r.t0;
  const std::size_t n = static_cast<std::size_t>(std::floor(span / dt * (1.0 + 1e-12))) + 1;
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = dt * static_cast<double>(k) / r.dt;
    const std::size_t i = std::min(static_cast<std::size_t>(s), r.size() - 2);
    const double w = std::min(1.0, s - static_cast<double>(i));
    out[k] = (1.0 - w) * r.a[i] + w * r.a[i + 1];
  }
  return out;
}

}  // namespace shaketraj
