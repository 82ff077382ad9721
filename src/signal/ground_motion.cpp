#include "shaketraj/signal/ground_motion.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace shaketraj {

void integrateAcceleration(const std::vector<double>& a, double dt, std::vector<double>& v, std::vector<double>& d) {
  const std::size_t n = a.size();
  v.assign(n, 0.0);
  d.assign(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    v[k + 1] = v[k] + 0.5 * dt * (a[k] + a[k + 1]);
    d[k + 1] = d[k] + dt * v[k] + dt * dt * (2.0 * a[k] + a[k + 1]) / 6.0;
  }
}

const char* toString(AriasIntegral rule) {
  switch (rule) {
    case AriasIntegral::Trapezoidal:
      return "trapezoidal";
    case AriasIntegral::PiecewiseLinear:
      return "piecewise_linear";
  }
  return "?";
}

GroundMotionParameters groundMotionParameters(const std::vector<double>& a, double dt,
                                              const GroundMotionOptions& options) {
  if (a.size() < 2 || !(dt > 0.0)) throw std::invalid_argument("groundMotionParameters: need two samples and dt > 0");
  GroundMotionParameters g;
  g.arias_integral = options.arias;
  const bool trapezoidal = options.arias == AriasIntegral::Trapezoidal;
  std::vector<double> v, d;
  integrateAcceleration(a, dt, v, d);
  const std::size_t n = a.size();
  std::vector<double> husid(n, 0.0);  // int_0^t a^2 by the chosen rule
  for (std::size_t k = 0; k < n; ++k) {
    g.pga = std::max(g.pga, std::abs(a[k]));
    g.pgv = std::max(g.pgv, std::abs(v[k]));
    g.pgd = std::max(g.pgd, std::abs(d[k]));
    if (k + 1 < n) {
      const double a0 = a[k], a1 = a[k + 1];
      husid[k + 1] =
          husid[k] + (trapezoidal ? 0.5 * dt * (a0 * a0 + a1 * a1) : dt * (a0 * a0 + a0 * a1 + a1 * a1) / 3.0);
    }
  }
  g.arias_intensity = std::numbers::pi / (2.0 * kStandardGravity) * husid.back();
  auto crossing = [&](double fraction) {
    const double level = fraction * husid.back();
    for (std::size_t k = 0; k + 1 < n; ++k)
      if (husid[k + 1] >= level && husid[k + 1] > husid[k])
        return dt * (static_cast<double>(k) + (level - husid[k]) / (husid[k + 1] - husid[k]));
    return dt * static_cast<double>(n - 1);
  };
  if (husid.back() > 0.0) {
    g.t5 = crossing(0.05);
    g.t95 = crossing(0.95);
    g.significant_duration = g.t95 - g.t5;
  }
  return g;
}

}  // namespace shaketraj
