#include "shaketraj/signal/frf.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace shaketraj {

namespace {

std::vector<std::complex<double>> forward(const std::vector<std::complex<double>>& x) {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X(x.size());
  fft.fwd(X.data(), x.data(), static_cast<Eigen::Index>(x.size()));
  return X;
}

std::vector<std::complex<double>> inverse(const std::vector<std::complex<double>>& X) {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> x(X.size());
  fft.inv(x.data(), X.data(), static_cast<Eigen::Index>(X.size()));
  return x;
}

template <class T>
T interpolate(const std::vector<double>& f, const std::vector<T>& v, double at) {
  if (at <= f.front()) return v.front();
  if (at >= f.back()) return v.back();
  const double df = f[1] - f[0];
  const auto i = static_cast<std::size_t>(at / df);
  const std::size_t j = std::min(i + 1, f.size() - 1);
  const double w = (at - f[i]) / df;
  return (1.0 - w) * v[i] + w * v[j];
}

void checkFinite(const std::vector<double>& v, const char* what) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      throw std::invalid_argument(std::string("frf: ") + what + " is not finite at sample " + std::to_string(k));
}

}  // namespace

std::complex<double> FrfEstimate::responseAt(double f) const { return interpolate(frequency, H, f); }
double FrfEstimate::coherenceAt(double f) const { return interpolate(frequency, coherence, f); }

FrfEstimate estimateFrfH1(const std::vector<double>& u, const std::vector<double>& y, double dt,
                          const FrfEstimateOptions& o) {
  const std::size_t L = o.segment_length;
  if (u.size() != y.size()) throw std::invalid_argument("estimateFrfH1: the drive and the response differ in length");
  if (L < 4) throw std::invalid_argument("estimateFrfH1: segment_length must be at least 4");
  if (u.size() < L) throw std::invalid_argument("estimateFrfH1: the signals are shorter than one segment");
  if (!(o.overlap >= 0.0 && o.overlap < 1.0)) throw std::invalid_argument("estimateFrfH1: overlap must be in [0, 1)");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("estimateFrfH1: the step must be > 0");
  checkFinite(u, "the drive");
  checkFinite(y, "the response");
  const std::size_t hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround((1.0 - o.overlap) * L)));
  std::vector<double> w(L);
  double w2 = 0.0;
  for (std::size_t k = 0; k < L; ++k) {
    w[k] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(L)));
    w2 += w[k] * w[k];
  }
  const std::size_t nb = L / 2 + 1;
  std::vector<double> Guu(nb, 0.0), Gyy(nb, 0.0);
  std::vector<std::complex<double>> Guy(nb, 0.0);
  int segments = 0;
  std::vector<std::complex<double>> xs(L), ys(L);
  for (std::size_t start = 0; start + L <= u.size(); start += hop) {
    double mu = 0.0, my = 0.0;
    for (std::size_t k = 0; k < L; ++k) {
      mu += u[start + k];
      my += y[start + k];
    }
    mu /= static_cast<double>(L);
    my /= static_cast<double>(L);
    for (std::size_t k = 0; k < L; ++k) {
      xs[k] = w[k] * (u[start + k] - mu);
      ys[k] = w[k] * (y[start + k] - my);
    }
    const auto X = forward(xs), Y = forward(ys);
    for (std::size_t k = 0; k < nb; ++k) {
      Guu[k] += std::norm(X[k]);
      Gyy[k] += std::norm(Y[k]);
      Guy[k] += std::conj(X[k]) * Y[k];
    }
    ++segments;
  }
  FrfEstimate e;
  e.dt = dt;
  e.segments = segments;
  e.frequency.resize(nb);
  e.H.resize(nb);
  e.coherence.resize(nb);
  e.G_uu.resize(nb);
  e.G_yy.resize(nb);
  // one-sided densities: 2 |X|^2 dt / (sum w^2), averaged over the segments (DC and Nyquist once)
  const double density = dt / (w2 * segments);
  for (std::size_t k = 0; k < nb; ++k) {
    e.frequency[k] = static_cast<double>(k) / (static_cast<double>(L) * dt);
    const double one_sided = (k == 0 || 2 * k == L) ? 1.0 : 2.0;
    e.G_uu[k] = one_sided * density * Guu[k];
    e.G_yy[k] = one_sided * density * Gyy[k];
    e.H[k] = Guu[k] > 0.0 ? Guy[k] / Guu[k] : std::complex<double>(0.0);
    e.coherence[k] = (Guu[k] > 0.0 && Gyy[k] > 0.0) ? std::min(1.0, std::norm(Guy[k]) / (Guu[k] * Gyy[k])) : 0.0;
  }
  return e;
}

FrfUpdate frfDriveUpdate(const std::vector<double>& drive, const std::vector<double>& error, const FrfEstimate& H,
                         const FrfUpdateOptions& o) {
  if (drive.empty() || drive.size() != error.size())
    throw std::invalid_argument("frfDriveUpdate: the drive and the error must have the same, non-zero length");
  if (H.frequency.size() < 2 || !(H.dt > 0.0)) throw std::invalid_argument("frfDriveUpdate: no frequency response");
  if (!(o.gain > 0.0) || !(o.regularization >= 0.0) ||
      !(o.coherence_threshold >= 0.0 && o.coherence_threshold <= 1.0) || !(o.f_min >= 0.0) || !(o.f_max > o.f_min))
    throw std::invalid_argument(
        "frfDriveUpdate: gain > 0, regularization >= 0, coherence_threshold in [0, 1] and 0 <= f_min < f_max required");
  checkFinite(drive, "the drive");
  checkFinite(error, "the error");
  const std::size_t N = drive.size();
  const double df = 1.0 / (static_cast<double>(N) * H.dt);
  // the regularisation's reference: the peak of |H|^2 over the bins that can be corrected,
  // in the band and coherent (the DC bin never is: every segment's mean is removed, so H
  // there is a ratio of leftovers, and an incoherent bin's H is noise)
  double peak = 0.0;
  for (std::size_t k = 1; k < H.frequency.size(); ++k)
    if (H.frequency[k] >= o.f_min && H.frequency[k] <= o.f_max && H.coherence[k] >= o.coherence_threshold)
      peak = std::max(peak, std::norm(H.H[k]));
  const double eps = o.regularization * peak;
  std::vector<std::complex<double>> E(N);
  for (std::size_t k = 0; k < N; ++k) E[k] = error[k];
  E = forward(E);
  std::vector<std::complex<double>> dU(N, 0.0);
  FrfUpdate out;
  for (std::size_t k = 1; 2 * k <= N; ++k) {  // positive frequencies; the negative ones mirror them
    const double f = static_cast<double>(k) * df;
    if (f < o.f_min || f > o.f_max) continue;
    ++out.bins_in_band;
    if (H.coherenceAt(f) < o.coherence_threshold) continue;
    const std::complex<double> h = H.responseAt(f);
    const double den = std::norm(h) + eps;
    if (!(den > 0.0)) continue;
    dU[k] = o.gain * std::conj(h) / den * E[k];
    if (2 * k == N)
      dU[k] = dU[k].real();  // the Nyquist bin of an even length is real
    else
      dU[N - k] = std::conj(dU[k]);
    ++out.bins_corrected;
  }
  const auto du = inverse(dU);
  out.drive.resize(N);
  out.correction.resize(N);
  for (std::size_t k = 0; k < N; ++k) {
    out.correction[k] = du[k].real();
    out.drive[k] = drive[k] + out.correction[k];
  }
  return out;
}

}  // namespace shaketraj
