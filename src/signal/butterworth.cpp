#include "shaketraj/signal/butterworth.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/FFT>
#include <vector>

namespace shaketraj {

std::vector<Biquad> butterworthHighPass(double corner_hz, int order, double dt) {
  if (!(dt > 0.0) || !(corner_hz > 0.0) || !(corner_hz < 0.5 / dt) || order < 1)
    throw std::invalid_argument("butterworthHighPass: need order >= 1 and 0 < corner_hz < Nyquist");
  const double K = 2.0 / dt;
  const double wa = K * std::tan(std::numbers::pi * corner_hz * dt);  // prewarped analog corner
  std::vector<Biquad> sections;
  // Low-pass prototype poles exp(i pi (2k + n - 1) / (2n)), k = 1..n: pairs, and -1 for odd n.
  // With s -> wa/s each pair gives s^2 / (s^2 + c wa s + wa^2), c = -2 Re(p).
  for (int k = 1; k <= order / 2; ++k) {
    const double theta = std::numbers::pi * (2.0 * k + order - 1.0) / (2.0 * order);
    const double c = -2.0 * std::cos(theta);
    const double d0 = wa * wa + c * wa * K + K * K;
    sections.push_back({K * K / d0, -2.0 * K * K / d0, K * K / d0, (2.0 * wa * wa - 2.0 * K * K) / d0,
                        (wa * wa - c * wa * K + K * K) / d0});
  }
  if (order % 2 == 1) {  // s / (s + wa)
    const double d0 = wa + K;
    sections.push_back({K / d0, -K / d0, 0.0, (wa - K) / d0, 0.0});
  }
  return sections;
}

namespace {
enum class Direction { Forward, Backward };

void runSections(const std::vector<Biquad>& sections, std::vector<double>& x, Direction direction) {
  const bool backward = direction == Direction::Backward;
  for (const Biquad& s : sections) {
    double z1 = 0.0, z2 = 0.0;  // transposed direct form II, starting at rest (the pad is zeros)
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) {
      double& xi = x[backward ? n - 1 - i : i];
      const double y = s.b0 * xi + z1;
      z1 = s.b1 * xi - s.a1 * y + z2;
      z2 = s.b2 * xi - s.a2 * y;
      xi = y;
    }
  }
}
}  // namespace

Accelerogram zeroPhaseHighPass(const Accelerogram& record, const ButterworthOptions& options) {
  const std::vector<Biquad> sections = butterworthHighPass(options.corner_hz, options.order, record.dt);
  const double pad_s = options.pad >= 0.0 ? options.pad : 0.75 * options.order / options.corner_hz;
  const auto pad = static_cast<std::size_t>(std::ceil(pad_s / record.dt));
  std::vector<double> x(record.size() + 2 * pad, 0.0);
  std::copy(record.a.begin(), record.a.end(), x.begin() + static_cast<std::ptrdiff_t>(pad));
  runSections(sections, x, Direction::Forward);
  runSections(sections, x, Direction::Backward);
  Accelerogram out = record;
  out.description = record.description.empty() ? "zero-phase Butterworth high-pass"
                                               : record.description + " (zero-phase Butterworth high-pass)";
  if (options.keep_padding) {
    out.a = std::move(x);
    out.t0 = record.t0 - record.dt * static_cast<double>(pad);
  } else {
    out.a.assign(x.begin() + static_cast<std::ptrdiff_t>(pad),
                 x.begin() + static_cast<std::ptrdiff_t>(pad + record.size()));
  }
  return out;
}

std::vector<double> zeroPhaseLowPass(const std::vector<double>& y, double dt, double corner_hz, int order) {
  const std::size_t n = y.size();
  if (n < 2) throw std::invalid_argument("zeroPhaseLowPass: needs at least 2 samples");
  if (!(dt > 0.0) || !(corner_hz > 0.0) || order < 1)
    throw std::invalid_argument("zeroPhaseLowPass: dt > 0, corner_hz > 0 and order >= 1 required");
  const double first = y.front(), slope = (y.back() - y.front()) / static_cast<double>(n - 1);
  std::vector<std::complex<double>> x(n), X(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = y[k] - (first + slope * static_cast<double>(k));
  Eigen::FFT<double> fft;
  fft.fwd(X.data(), x.data(), static_cast<Eigen::Index>(n));
  const double df = 1.0 / (static_cast<double>(n) * dt);
  for (std::size_t k = 1; k < n; ++k) {
    const double f = static_cast<double>(std::min(k, n - k)) * df;  // the negative frequencies mirror
    X[k] *= 1.0 / (1.0 + std::pow(f / corner_hz, 2 * order));
  }
  fft.inv(x.data(), X.data(), static_cast<Eigen::Index>(n));
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = x[k].real() + first + slope * static_cast<double>(k);
  return out;
}

}  // namespace shaketraj
