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

ResponseSpectrum responseSpectrum(const std::vector<double>& a, double dt, const ResponseSpectrumOptions& options) {
  if (!(options.damping >= 0.0 && options.damping < 1.0))
    throw std::invalid_argument("responseSpectrum: the damping ratio must be in [0, 1)");
  if (!(dt > 0.0) || a.size() < 2) throw std::invalid_argument("responseSpectrum: need two samples and dt > 0");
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
    // (u, u', a, a') with a linear on the step: one exact step is exp(M dt).
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    M(0, 1) = 1.0;
    M(1, 0) = -w * w;
    M(1, 1) = -2.0 * zeta * w;
    M(1, 2) = -1.0;
    M(2, 3) = 1.0;
    const Eigen::Matrix4d E = detail::expm((M * dt).eval());
    const double e00 = E(0, 0), e01 = E(0, 1), e02 = E(0, 2), e03 = E(0, 3);
    const double e10 = E(1, 0), e11 = E(1, 1), e12 = E(1, 2), e13 = E(1, 3);
    const double c_v = 2.0 * zeta * w, c_u = w * w;
    double u = 0.0, v = 0.0, umax = 0.0, amax = 0.0;
    for (std::size_t k = 0; k + 1 < a.size(); ++k) {
      const double slope = (a[k + 1] - a[k]) * inv_dt;
      const double un = e00 * u + e01 * v + e02 * a[k] + e03 * slope;
      const double vn = e10 * u + e11 * v + e12 * a[k] + e13 * slope;
      u = un;
      v = vn;
      umax = std::max(umax, std::abs(u));
      amax = std::max(amax, std::abs(c_v * v + c_u * u));  // |u'' + a| = |2 zeta w u' + w^2 u|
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
