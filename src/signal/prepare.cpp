#include "shaketraj/signal/prepare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "shaketraj/signal/butterworth.hpp"

namespace shaketraj {

namespace {
double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Smallest and largest PSA ratio b/a over the periods.
void ratios(const ResponseSpectrum& a, const ResponseSpectrum& b, double& lo, double& lo_T, double& hi, double& hi_T) {
  lo = INFINITY;
  hi = -INFINITY;
  for (std::size_t j = 0; j < a.period.size(); ++j) {
    if (!(a.psa[j] > 0.0)) continue;
    const double r = b.psa[j] / a.psa[j];
    if (r < lo) lo = r, lo_T = a.period[j];
    if (r > hi) hi = r, hi_T = a.period[j];
  }
}
}  // namespace

PreparedMotion prepareMotion(const Accelerogram& input, const PrepareOptions& config) {
  PreparedMotion p;
  p.weights = config.motion;
  p.limits = config.limits;
  p.baseline = config.baseline;
  p.record = input;
  // The tail is part of the record for both solvers (and for the CSV), so apply it here once.
  if (config.motion.rest_tail > 0.0)
    p.record.a.resize(p.record.size() + static_cast<std::size_t>(std::ceil(config.motion.rest_tail / input.dt)), 0.0);
  ConsistentMotionOptions w = config.motion;
  w.rest_tail = 0.0;
  if (config.limits.any()) {
    ConstrainedMotionOptions co;
    co.weights = w;
    co.limits = config.limits;
    const ConstrainedMotion m = solveConstrainedMotion(p.record, co);
    if (!m.summary().converged()) throw std::runtime_error(m.summary().fullReport());
    p.constrained = m.summary();
    p.a_c = m.correctedAcceleration();
    p.v_d = m.velocity();
    p.x_d = m.position();
  } else {
    const ConsistentMotion m(p.record, w);
    p.a_c = m.correctedAcceleration();
    p.v_d = m.velocity();
    p.x_d = m.position();
  }
  p.record_measures = groundMotionParameters(p.record, config.measures);
  p.corrected_measures = groundMotionParameters(p.a_c, p.record.dt, config.measures);
  p.peak_x = maxAbs(p.x_d);
  p.peak_v = maxAbs(p.v_d);
  p.peak_ac = maxAbs(p.a_c);
  p.end_x = p.x_d.back();
  p.end_v = p.v_d.back();
  p.spectrum_a = responseSpectrum(p.record, config.spectrum);
  p.spectrum_ac = responseSpectrum(p.a_c, p.record.dt, config.spectrum);
  ratios(p.spectrum_a, p.spectrum_ac, p.min_ratio, p.min_ratio_period, p.max_ratio, p.max_ratio_period);
  // Boore (2005): keep the pads when integrating and computing spectra of the filtered record.
  ButterworthOptions bopt = config.baseline;
  bopt.keep_padding = true;
  const Accelerogram bw = zeroPhaseHighPass(p.record, bopt);
  p.baseline_measures = groundMotionParameters(bw, config.measures);
  double hi = 0, hi_T = 0, lo_T = 0;
  ratios(p.spectrum_a, responseSpectrum(bw, config.spectrum), p.baseline_min_ratio, lo_T, hi, hi_T);
  return p;
}

std::string preparedMotionCsv(const PreparedMotion& p) {
  std::string out = "t,a,a_c,v_d,x_d\n";
  char buf[160];
  for (std::size_t k = 0; k < p.record.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.10g,%.12g,%.12g,%.12g,%.12g\n",
                  p.record.t0 + p.record.dt * static_cast<double>(k), p.record.a[k], p.a_c[k], p.v_d[k], p.x_d[k]);
    out += buf;
  }
  return out;
}

std::string formatPrepareSummary(const PreparedMotion& p) {
  std::ostringstream s;
  char buf[256];
  const Accelerogram& r = p.record;
  std::snprintf(buf, sizeof buf, "record     %s: %zu samples at %g s (%.2f s)%s\n", r.source.c_str(), r.size(), r.dt,
                r.endTime() - r.t0, p.weights.rest_tail > 0 ? ", rest tail included" : "");
  s << buf;
  const double wc = std::pow(p.weights.q_p / p.weights.r, 0.25);
  std::snprintf(buf, sizeof buf, "weights    q_p %.6g, q_v %.6g, r %.6g (high-pass corner %.4g Hz)\n", p.weights.q_p,
                p.weights.q_v, p.weights.r, wc / (2.0 * 3.14159265358979323846));
  s << buf;
  const GroundMotionParameters& g = p.record_measures;
  std::snprintf(buf, sizeof buf,
                "record     PGA %.4f m/s^2 (%.4f g), raw PGV %.4f m/s, raw PGD %.4f m, Arias %.4f m/s (%s), D5-95 "
                "%.2f s\n",
                g.pga, g.pga / kStandardGravity, g.pgv, g.pgd, g.arias_intensity, toString(g.arias_integral),
                g.significant_duration);
  s << buf;
  std::snprintf(buf, sizeof buf, "desired    max|x_d| %.4f m, max|v_d| %.4f m/s, max|a_c| %.4f m/s^2\n", p.peak_x,
                p.peak_v, p.peak_ac);
  s << buf;
  std::snprintf(buf, sizeof buf, "end        x_d %.3e m, v_d %.3e m/s\n", p.end_x, p.end_v);
  s << buf;
  if (p.constrained) {
    s << "limits     " << p.constrained->briefReport() << "\n";
    for (const ActiveLimit& a : p.constrained->active) {
      std::snprintf(buf, sizeof buf, "  active   %-12s at %+.4g from %8.3f s to %8.3f s\n", a.limit.c_str(), a.bound,
                    a.t_begin, a.t_end);
      s << buf;
    }
  } else {
    s << "limits     none imposed (exact backward-forward filter)\n";
  }
  std::snprintf(buf, sizeof buf,
                "spectra    %.0f%% damped PSA(a_c)/PSA(a): largest %.4f at T = %.3g s, smallest %.4f at T = %.3g s\n",
                100.0 * p.spectrum_a.damping, p.max_ratio, p.max_ratio_period, p.min_ratio, p.min_ratio_period);
  s << buf;
  // A few rows of both spectra, spread over the period range.
  const std::size_t np = p.spectrum_a.period.size();
  constexpr std::size_t kRows = 8;
  s << "           T [s]     PSA(a) [g]  PSA(a_c) [g]  ratio\n";
  for (std::size_t i = 0; i < std::min(kRows, np); ++i) {
    const std::size_t j = np == 1 ? 0 : i * (np - 1) / (std::min(kRows, np) - 1);
    const double pa = p.spectrum_a.psa[j], pc = p.spectrum_ac.psa[j];
    std::snprintf(buf, sizeof buf, "           %8.3f  %11.4f  %12.4f  %6.4f\n", p.spectrum_a.period[j],
                  pa / kStandardGravity, pc / kStandardGravity, pa > 0.0 ? pc / pa : 0.0);
    s << buf;
  }
  std::snprintf(buf, sizeof buf,
                "compare    zero-phase Butterworth HP (order %d, %.3g Hz): PGD %.4f m, PGV %.4f m/s, smallest PSA "
                "ratio %.4f\n",
                p.baseline.order, p.baseline.corner_hz, p.baseline_measures.pgd, p.baseline_measures.pgv,
                p.baseline_min_ratio);
  s << buf;
  return s.str();
}

}  // namespace shaketraj
