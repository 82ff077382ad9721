#include "shaketraj/signal/required_spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj {

void RequiredSpectrum::validate() const {
  if (f.size() < 2 || f.size() != a.size())
    throw std::invalid_argument("the required spectrum needs at least two corner points, one value per frequency");
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!(f[i] > 0.0) || !std::isfinite(f[i])) throw std::invalid_argument("the corner frequencies must be positive");
    if (i > 0 && !(f[i] > f[i - 1])) throw std::invalid_argument("the corner frequencies must be strictly increasing");
    if (!(a[i] > 0.0) || !std::isfinite(a[i]))
      throw std::invalid_argument("the spectral accelerations must be positive");
  }
  if (!(damping > 0.0 && damping < 1.0)) throw std::invalid_argument("the damping ratio must be in (0, 1)");
}

double RequiredSpectrum::at(double f_hz) const {
  if (f_hz <= f.front()) return a.front();
  if (f_hz >= f.back()) return a.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), f_hz) - f.begin());
  const double s = std::log(f_hz / f[i - 1]) / std::log(f[i] / f[i - 1]);
  return a[i - 1] * std::pow(a[i] / a[i - 1], s);
}

std::vector<double> RequiredSpectrum::at(const std::vector<double>& f_hz) const {
  std::vector<double> out;
  out.reserve(f_hz.size());
  for (double x : f_hz) out.push_back(at(x));
  return out;
}

RequiredSpectrum ac156Spectrum(double sds_g, double z_over_h) {
  if (!(sds_g > 0.0) || !std::isfinite(sds_g)) throw std::invalid_argument("AC156: S_DS must be positive");
  if (!(z_over_h >= 0.0 && z_over_h <= 1.0)) throw std::invalid_argument("AC156: z/h must be in [0, 1]");
  const double amplification = 1.0 + 2.0 * z_over_h;
  const double flexible = std::min(sds_g * amplification, 1.6 * sds_g) * kStandardGravity;
  const double rigid = std::min(0.4 * sds_g * amplification, 1.2 * sds_g) * kStandardGravity;
  RequiredSpectrum r;
  r.f = {kAc156FlexibleLow, kAc156FlexibleHigh, kAc156Rigid};
  r.a = {flexible, flexible, rigid};
  r.damping = 0.05;
  return r;
}

std::vector<double> fractionalOctaveFrequencies(double f_lo, double f_hi, double per_octave) {
  if (!(f_lo > 0.0) || !(f_hi > f_lo) || !std::isfinite(f_hi) || !(per_octave > 0.0))
    throw std::invalid_argument("fractionalOctaveFrequencies: need 0 < f_lo < f_hi and per_octave > 0");
  // A ratio that is a whole number of intervals up to rounding takes that many.
  constexpr double kRounding = 1e-9;
  const double octaves = std::log2(f_hi / f_lo);
  const int n = std::max(1, static_cast<int>(std::ceil(per_octave * octaves * (1.0 - kRounding))));
  std::vector<double> out(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) out[static_cast<std::size_t>(i)] = f_lo * std::exp2(octaves * i / n);
  out.front() = f_lo;
  out.back() = f_hi;
  return out;
}

const char* toString(SpectralOrdinate o) { return o == SpectralOrdinate::Absolute ? "absolute" : "pseudo"; }

std::vector<double> testResponseSpectrum(const std::vector<double>& a, double dt, const std::vector<double>& f_hz,
                                         const TestSpectrumOptions& o) {
  if (!(o.damping > 0.0 && o.damping < 1.0))
    throw std::invalid_argument("testResponseSpectrum: the damping ratio must be in (0, 1)");
  ResponseSpectrumOptions ro;
  ro.damping = o.damping;
  ro.max_step_fraction = o.max_step_fraction;
  ro.periods.reserve(f_hz.size());
  for (double f : f_hz) {
    if (!(f > 0.0)) throw std::invalid_argument("testResponseSpectrum: frequencies must be positive");
    ro.periods.push_back(1.0 / f);
  }
  ResponseSpectrum s = responseSpectrum(a, dt, ro);
  return o.ordinate == SpectralOrdinate::Absolute ? std::move(s.sa) : std::move(s.psa);
}

}  // namespace shaketraj
