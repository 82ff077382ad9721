#include "shaketraj/signal/consistent_motion.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "shaketraj/core/riccati.hpp"
#include "signal/matrix_exponential.hpp"

namespace shaketraj {

ConsistentMotionOptions ConsistentMotionOptions::fromCorner(double corner_hz, double damping, double r) {
  if (!(corner_hz > 0.0) || !(r > 0.0) || !(damping >= 1.0 / std::sqrt(2.0) - 1e-12))
    throw std::invalid_argument("ConsistentMotionOptions::fromCorner: need corner_hz > 0, r > 0, damping >= 1/sqrt(2)");
  ConsistentMotionOptions o;
  const double wc = 2.0 * std::numbers::pi * corner_hz;
  o.r = r;
  o.q_p = r * wc * wc * wc * wc;
  o.q_v = std::max(0.0, (4.0 * damping * damping - 2.0) * r * wc * wc);
  return o;
}

void ConsistentMotionOptions::validate() const {
  if (!(q_p > 0.0) || !(q_v >= 0.0) || !(r > 0.0) || !(rest_tail >= 0.0) || !std::isfinite(rest_tail) ||
      !std::isfinite(q_p) || !std::isfinite(q_v) || !std::isfinite(r))
    throw std::invalid_argument(
        "ConsistentMotionOptions: need q_p > 0, q_v >= 0, r > 0 (got q_p = " + std::to_string(q_p) +
        ", q_v = " + std::to_string(q_v) + ", r = " + std::to_string(r) + ")");
}

ConsistentMotion::ConsistentMotion(const Accelerogram& record, const ConsistentMotionOptions& options)
    : options_(options), t0_(record.t0), dt_(record.dt), a_(record.a) {
  options_.validate();
  if (a_.size() < 2 || !(dt_ > 0.0)) throw std::invalid_argument("ConsistentMotion: need two samples and dt > 0");
  if (options_.rest_tail > 0.0)
    a_.resize(a_.size() + static_cast<std::size_t>(std::ceil(options_.rest_tail / dt_)), 0.0);
  const double r = options_.r;
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << options_.q_p, 0, 0, options_.q_v;
  R << r;
  P1_ = solveContinuousAre(A, B, Q, R);
  K_ = P1_.row(1) / r;  // B'P1/r with B = [0; 1]
  const Eigen::Matrix2d Acl = A - B * K_;

  // Generator of w = (x, v, s1, s2, a, a') on one interval, where a(t) is linear.
  M_.setZero();
  M_.block<2, 2>(0, 0) = Acl;
  M_(1, 3) = -1.0 / r;  // -B B's / r
  M_(1, 4) = 1.0;       // + B a
  M_.block<2, 2>(2, 2) = -Acl.transpose();
  M_.block<2, 1>(2, 4) = -P1_.col(1);  // -P1 B a
  M_(4, 5) = 1.0;                      // a' = slope, slope' = 0
  M_norm1_ = M_.cwiseAbs().colwise().sum().maxCoeff();

  // The co-state runs backward: exp(-M h) is the stable direction for s (the eigenvalues of
  // -(A-BK)' have positive real part), exp(M h) the stable one for x.
  const Eigen::Matrix<double, 6, 6> E = detail::expm((M_ * dt_).eval());
  const Eigen::Matrix<double, 6, 6> F = detail::expm((-M_ * dt_).eval());
  const std::size_t n = a_.size();
  s1_.assign(n, 0.0);
  s2_.assign(n, 0.0);
  x_.assign(n, 0.0);
  v_.assign(n, 0.0);
  ac_.assign(n, 0.0);
  const double Fss00 = F(2, 2), Fss01 = F(2, 3), Fss10 = F(3, 2), Fss11 = F(3, 3);
  const double Fsa0 = F(2, 4), Fsa1 = F(3, 4), Fsb0 = F(2, 5), Fsb1 = F(3, 5);
  const double inv_dt = 1.0 / dt_;
  for (std::size_t k = n - 1; k-- > 0;) {  // s(T) = 0
    const double slope = (a_[k + 1] - a_[k]) * inv_dt;
    const double s1 = s1_[k + 1], s2 = s2_[k + 1];
    s1_[k] = Fss00 * s1 + Fss01 * s2 + Fsa0 * a_[k + 1] + Fsb0 * slope;
    s2_[k] = Fss10 * s1 + Fss11 * s2 + Fsa1 * a_[k + 1] + Fsb1 * slope;
  }
  const Eigen::Matrix<double, 2, 6> Ex = E.topRows<2>();
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double slope = (a_[k + 1] - a_[k]) * inv_dt;
    const double x = x_[k], v = v_[k], s1 = s1_[k], s2 = s2_[k], a = a_[k];
    x_[k + 1] = Ex(0, 0) * x + Ex(0, 1) * v + Ex(0, 2) * s1 + Ex(0, 3) * s2 + Ex(0, 4) * a + Ex(0, 5) * slope;
    v_[k + 1] = Ex(1, 0) * x + Ex(1, 1) * v + Ex(1, 2) * s1 + Ex(1, 3) * s2 + Ex(1, 4) * a + Ex(1, 5) * slope;
  }
  const double k0 = K_(0), k1 = K_(1);
  for (std::size_t k = 0; k < n; ++k) ac_[k] = a_[k] - k0 * x_[k] - k1 * v_[k] - s2_[k] / r;
}

Eigen::Matrix<double, 6, 1> ConsistentMotion::propagate(const Eigen::Matrix<double, 6, 1>& w, double tau) const {
  // exp(M tau) w by its Taylor series, summed term by term: PRONTO calls eval() at every
  // right-hand-side evaluation, and a Pade exp(M tau) of the 6 x 6 generator was a sixth of
  // a solve. With ||M tau||_1 <= 1 the terms fall at least as fast as 1/j!, so stopping when
  // one is below 1e-18 of the sum leaves a truncation error under the rounding of the sum.
  const double x = M_norm1_ * std::abs(tau);
  if (!(x <= 1.0)) return detail::expm((M_ * tau).eval()) * w;
  Eigen::Matrix<double, 6, 1> term = w, sum = w;
  for (int j = 1; j <= 40; ++j) {
    term = (M_ * term) * (tau / j);
    sum += term;
    if (term.lpNorm<1>() <= 1e-18 * sum.lpNorm<1>()) break;
  }
  return sum;
}

Eigen::Matrix<double, 6, 1> ConsistentMotion::filterState(std::size_t k) const {
  if (k + 1 >= a_.size()) throw std::out_of_range("ConsistentMotion::filterState: no interval after sample k");
  Eigen::Matrix<double, 6, 1> w;
  w << x_[k], v_[k], s1_[k], s2_[k], a_[k], (a_[k + 1] - a_[k]) / dt_;
  return w;
}

Eigen::Matrix<double, 1, 6> ConsistentMotion::correctedAccelerationRow() const {
  Eigen::Matrix<double, 1, 6> c;
  c << -K_(0), -K_(1), 0.0, -1.0 / options_.r, 1.0, 0.0;
  return c;
}

ConsistentMotion::Point ConsistentMotion::eval(double t) const {
  const double tau_total = t - t0_;
  const double span = endTime() - t0_;
  // Times that are a rounding error outside the record belong to its ends.
  const double eps = 1e-9 * dt_;
  if (!(tau_total >= -eps && tau_total <= span + eps))
    throw std::out_of_range("ConsistentMotion::eval: t = " + std::to_string(t) + " s is outside the record [" +
                            std::to_string(t0_) + ", " + std::to_string(endTime()) + "] s");
  const std::size_t n = a_.size();
  // At a sample time (up to rounding) the answer is the sample itself.
  const double nearest = std::round(tau_total / dt_);
  if (std::abs(tau_total - nearest * dt_) <= eps) {
    const auto j = static_cast<std::size_t>(std::clamp(nearest, 0.0, static_cast<double>(n - 1)));
    return {x_[j], v_[j], ac_[j]};
  }
  double kf = std::floor(tau_total / dt_);
  kf = std::clamp(kf, 0.0, static_cast<double>(n - 2));
  const auto k = static_cast<std::size_t>(kf);
  const double tau = tau_total - dt_ * kf;
  Eigen::Matrix<double, 6, 1> w;
  w << x_[k], v_[k], s1_[k], s2_[k], a_[k], (a_[k + 1] - a_[k]) / dt_;
  const Eigen::Matrix<double, 6, 1> wt = propagate(w, tau);
  return {wt(0), wt(1), wt(4) - K_(0) * wt(0) - K_(1) * wt(1) - wt(3) / options_.r};
}

}  // namespace shaketraj
