#include "shaketraj/signal/response_spectrum.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "signal/matrix_exponential.hpp"

namespace shaketraj {

std::vector<double> logSpacedPeriods(double period_min, double period_max, int count) {
  if (!(period_min > 0.0) || !(period_max >= period_min) || count < 1)
    throw std::invalid_argument("logSpacedPeriods: need 0 < period_min <= period_max and count >= 1");
  std::vector<double> p(static_cast<std::size_t>(count));
  const double l0 = std::log(period_min), l1 = std::log(period_max);
  for (int i = 0; i < count; ++i)
    p[static_cast<std::size_t>(i)] = count == 1 ? period_min : std::exp(l0 + (l1 - l0) * i / (count - 1));
  return p;
}

namespace {

// Largest |p(s)| at the turning points inside (0, 1) of the cubic Hermite p with p(0) = y0,
// p(1) = y1, p'(0) = d0, p'(1) = d1 (slopes per unit s); 0 when p does not turn inside.
double hermiteTurningPeak(double y0, double y1, double d0, double d1) {
  // p'(s) = A s^2 + B s + C
  const double A = 6.0 * (y0 - y1) + 3.0 * (d0 + d1), B = 6.0 * (y1 - y0) - 4.0 * d0 - 2.0 * d1, C = d0;
  double roots[2];
  int n = 0;
  const double scale = std::abs(A) + std::abs(B) + std::abs(C);
  if (!(scale > 0.0)) return 0.0;
  constexpr double kRelativeZero = 1e-14;  // A vanishes up to rounding: p' is linear
  if (std::abs(A) <= kRelativeZero * scale) {
    if (B != 0.0) roots[n++] = -C / B;
  } else {
    const double disc = B * B - 4.0 * A * C;
    if (disc < 0.0) return 0.0;
    // The stable pair: q = -(B + sign(B) sqrt(disc)) / 2, roots q/A and C/q.
    const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
    roots[n++] = q / A;
    if (q != 0.0) roots[n++] = C / q;
  }
  double peak = 0.0;
  for (int i = 0; i < n; ++i) {
    const double s = roots[i];
    if (!(s > 0.0 && s < 1.0)) continue;
    const double s2 = s * s, s3 = s2 * s;
    const double p = (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * d1;
    peak = std::max(peak, std::abs(p));
  }
  return peak;
}

}  // namespace

ResponseSpectrum responseSpectrum(const std::vector<double>& a, double dt, const ResponseSpectrumOptions& options) {
  if (!(options.damping >= 0.0 && options.damping < 1.0))
    throw std::invalid_argument("responseSpectrum: the damping ratio must be in [0, 1)");
  if (!(dt > 0.0) || a.size() < 2) throw std::invalid_argument("responseSpectrum: need two samples and dt > 0");
  const bool exact = options.peak == ResponseSpectrumOptions::Peak::Exact;
  if (exact && !(options.max_step_fraction > 0.0 && options.max_step_fraction <= 1.0))
    throw std::invalid_argument("responseSpectrum: max_step_fraction must be in (0, 1]");
  ResponseSpectrum out;
  out.damping = options.damping;
  out.period = options.periods.empty() ? logSpacedPeriods(options.period_min, options.period_max, options.count)
                                       : options.periods;
  const std::size_t m = out.period.size();
  out.sd.resize(m);
  out.psv.resize(m);
  out.psa.resize(m);
  out.sa.resize(m);
  const double zeta = options.damping;
  const double inv_dt = 1.0 / dt;
  for (std::size_t j = 0; j < m; ++j) {
    const double T = out.period[j];
    if (!(T > 0.0)) throw std::invalid_argument("responseSpectrum: periods must be positive");
    const double w = 2.0 * std::numbers::pi / T;
    // Sub-steps of the record step (Peak::Exact): at most max_step_fraction T each.
    // (A ratio that is a whole number up to rounding takes that many, not one more.)
    constexpr double kRatioRounding = 1e-12;
    const double steps = exact ? std::ceil(dt / (options.max_step_fraction * T) * (1.0 - kRatioRounding)) : 1.0;
    const int sub = static_cast<int>(std::max(1.0, steps));
    const double h = dt / sub;
    // (u, u', a, a') with a linear on the step: one exact step is exp(M h).
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    M(0, 1) = 1.0;
    M(1, 0) = -w * w;
    M(1, 1) = -2.0 * zeta * w;
    M(1, 2) = -1.0;
    M(2, 3) = 1.0;
    const Eigen::Matrix4d E = detail::expm((M * h).eval());
    const double e00 = E(0, 0), e01 = E(0, 1), e02 = E(0, 2), e03 = E(0, 3);
    const double e10 = E(1, 0), e11 = E(1, 1), e12 = E(1, 2), e13 = E(1, 3);
    const double c_v = 2.0 * zeta * w, c_u = w * w;
    double u = 0.0, v = 0.0, umax = 0.0, amax = 0.0;
    // Absolute acceleration y = u'' + a = -(c_v u' + c_u u) and its slope y' = -(c_v u'' + c_u u').
    double y = 0.0, dy = c_v * a[0];
    for (std::size_t k = 0; k + 1 < a.size(); ++k) {
      const double slope = (a[k + 1] - a[k]) * inv_dt;
      for (int i = 0; i < sub; ++i) {
        const double ai = a[k] + slope * (h * i);  // the input at the sub-step's start
        const double un = e00 * u + e01 * v + e02 * ai + e03 * slope;
        const double vn = e10 * u + e11 * v + e12 * ai + e13 * slope;
        if (exact) {
          const double an = i + 1 == sub ? a[k + 1] : a[k] + slope * (h * (i + 1));
          const double yn = -(c_v * vn + c_u * un);
          const double accn = -an - c_v * vn - c_u * un;  // u''
          const double dyn = -(c_v * accn + c_u * vn);
          if (v * vn < 0.0) umax = std::max(umax, hermiteTurningPeak(u, un, h * v, h * vn));
          if (dy * dyn < 0.0) amax = std::max(amax, hermiteTurningPeak(y, yn, h * dy, h * dyn));
          y = yn;
          dy = dyn;
        }
        u = un;
        v = vn;
        if (exact || i + 1 == sub) {
          umax = std::max(umax, std::abs(u));
          amax = std::max(amax, std::abs(c_v * v + c_u * u));  // |u'' + a| = |2 zeta w u' + w^2 u|
        }
      }
    }
    out.sd[j] = umax;
    out.psv[j] = w * umax;
    out.psa[j] = w * w * umax;
    out.sa[j] = amax;
  }
  return out;
}

std::string spectrumCsv(const ResponseSpectrum& a, const ResponseSpectrum* ac) {
  std::string out = ac ? "period_s,psa_a_m_s2,psa_ac_m_s2\n" : "period_s,psa_m_s2,psv_m_s,sd_m\n";
  char buf[160];
  for (std::size_t j = 0; j < a.period.size(); ++j) {
    if (ac)
      std::snprintf(buf, sizeof buf, "%.8g,%.10g,%.10g\n", a.period[j], a.psa[j], ac->psa[j]);
    else
      std::snprintf(buf, sizeof buf, "%.8g,%.10g,%.10g,%.10g\n", a.period[j], a.psa[j], a.psv[j], a.sd[j]);
    out += buf;
  }
  return out;
}

}  // namespace shaketraj
