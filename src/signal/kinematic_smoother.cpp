#include "shaketraj/signal/kinematic_smoother.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shaketraj {

namespace {

double largestMagnitude(const std::vector<double>& y) {
  double m = 0.0;
  for (const double v : y) m = std::max(m, std::abs(v));
  return m;
}

// sqrt(mean(r_k^2) / 6) over the interior samples of a second-difference residual r.
template <class Residual>
double secondDifferenceNoise(std::size_t n, Residual&& r) {
  double s = 0.0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double v = r(k);
    s += v * v;
  }
  return std::sqrt(s / (6.0 * static_cast<double>(n - 2)));
}

}  // namespace

SmoothedKinematics smoothKinematics(const std::vector<double>& p, const std::vector<double>& a, double dt,
                                    const KinematicSmootherOptions& o) {
  const std::size_t n = p.size();
  if (a.size() != n || n < 3) throw std::invalid_argument("smoothKinematics: p and a need the same length, at least 3");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("smoothKinematics: the step must be positive");
  if (!(o.position_noise >= 0.0) || !(o.acceleration_noise >= 0.0) || !(o.noise_floor >= 0.0))
    throw std::invalid_argument("smoothKinematics: noise levels must be >= 0");
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(p[k]) || !std::isfinite(a[k]))
      throw std::invalid_argument("smoothKinematics: sample " + std::to_string(k) + " is not finite");
  const double h = dt, h2 = h * h;

  SmoothedKinematics out;
  double sx = o.position_noise, sa = o.acceleration_noise;
  if (sx == 0.0)
    sx = secondDifferenceNoise(n, [&](std::size_t k) {
      return p[k + 1] - 2.0 * p[k] + p[k - 1] - h2 * (a[k - 1] + 10.0 * a[k] + a[k + 1]) / 12.0;
    });
  if (sa == 0.0) sa = secondDifferenceNoise(n, [&](std::size_t k) { return a[k + 1] - 2.0 * a[k] + a[k - 1]; });
  // A floor keeps the filter well posed on noise-free data (a zero variance on both sides
  // of an update is 0/0); the scale of the floor is each channel's own.
  const double px = largestMagnitude(p), pa = largestMagnitude(a);
  sx = std::max(sx, o.noise_floor * std::max(px, h2 * pa));
  sa = std::max(sa, o.noise_floor * std::max(pa, px / h2));
  if (!(sx > 0.0)) sx = std::numeric_limits<double>::min();
  if (!(sa > 0.0)) sa = std::numeric_limits<double>::min();
  out.position_noise = sx;
  out.acceleration_noise = sa;
  out.crossover_hz = std::sqrt(sa / sx) / (2.0 * std::numbers::pi);

  using V2 = Eigen::Vector2d;
  using M2 = Eigen::Matrix2d;
  M2 F;
  F << 1.0, h, 0.0, 1.0;
  const V2 g(0.5 * h2, h);
  const M2 W = sa * sa * g * g.transpose();
  const double R = sx * sx;

  // Forward: the Kalman filter, from the first position and a diffuse velocity (its
  // variance: the data's span crossed in one step).
  std::vector<V2> xf(n), xp(n);
  std::vector<M2> Pf(n), Pp(n);
  double lo = p[0], hi = p[0];
  for (const double v : p) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const double v_spread = (hi - lo + sx) / h;
  xp[0] = V2(p[0], 0.0);
  Pp[0] << R, 0.0, 0.0, v_spread * v_spread;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      const V2 drive(h2 / 6.0 * (2.0 * a[k - 1] + a[k]), 0.5 * h * (a[k - 1] + a[k]));
      xp[k] = F * xf[k - 1] + drive;
      Pp[k] = F * Pf[k - 1] * F.transpose() + W;
    }
    const double S = Pp[k](0, 0) + R;
    const V2 K = Pp[k].col(0) / S;
    xf[k] = xp[k] + K * (p[k] - xp[k](0));
    Pf[k] = Pp[k] - K * Pp[k].row(0);
    Pf[k] = 0.5 * (Pf[k] + Pf[k].transpose()).eval();
  }
  // Backward: Rauch-Tung-Striebel.
  std::vector<V2> xs(n);
  xs[n - 1] = xf[n - 1];
  for (std::size_t k = n - 1; k-- > 0;) {
    const M2 C = Pf[k] * F.transpose() * Pp[k + 1].inverse();
    xs[k] = xf[k] + C * (xs[k + 1] - xp[k + 1]);
  }
  out.position.resize(n);
  out.velocity.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.position[k] = xs[k](0);
    out.velocity[k] = xs[k](1);
  }
  return out;
}

}  // namespace shaketraj
