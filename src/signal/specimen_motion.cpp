#include "shaketraj/signal/specimen_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "signal/matrix_exponential.hpp"

namespace shaketraj {

namespace {
// The sub-intervals make ||G dt / S||_1 at most this, so the Taylor series from the nearest
// table entry converges in a handful of terms.
constexpr double kSubNorm = 0.5;
// A Taylor term below this fraction of the sum ends the series (as ConsistentMotion's).
constexpr double kTaylorStop = 1e-18;
}  // namespace

SpecimenMotion::SpecimenMotion(const ConsistentMotion& motion, const SpecimenParams& specimen) : motion_(&motion) {
  const std::vector<std::string> bad = specimen.validate();
  if (!bad.empty()) throw std::invalid_argument("SpecimenMotion: " + bad.front());
  const double dt = motion.dt();
  const std::size_t n = motion.size();
  const Eigen::Matrix<double, 1, 6> c = motion.correctedAccelerationRow();
  for (const SpecimenMode& q : specimen.modes) {
    Mode m;
    m.omega = q.omega();
    m.zeta = q.damping;
    m.k = q.stiffness();
    m.c = q.dampingCoefficient();
    // (w, q = omega y, z): w' = M w, q' = omega z, z' = -omega q - 2 zeta omega z - c w
    m.G.setZero();
    m.G.topLeftCorner<6, 6>() = motion.generator();
    m.G(6, 7) = m.omega;
    m.G(7, 6) = -m.omega;
    m.G(7, 7) = -2.0 * m.zeta * m.omega;
    m.G.block<1, 6>(7, 0) = -c;
    m.G_norm1 = m.G.cwiseAbs().colwise().sum().maxCoeff();
    m.sub = std::max(1, static_cast<int>(std::ceil(m.G_norm1 * dt / kSubNorm)));
    m.table.resize(static_cast<std::size_t>(m.sub) + 1);
    m.table[0].setIdentity();
    for (std::size_t j = 1; j < m.table.size(); ++j) m.table[j] = detail::expm((m.G * (dt * j / m.sub)).eval());
    m.y.assign(n, 0.0);
    m.z.assign(n, 0.0);
    const Mat8& E = m.table.back();  // exp(G dt)
    for (std::size_t k = 0; k + 1 < n; ++k) {
      Vec8 v;
      v << motion.filterState(k), m.omega * m.y[k], m.z[k];
      const Vec8 e = E.lazyProduct(v);
      m.y[k + 1] = e(6) / m.omega;
      m.z[k + 1] = e(7);
    }
    modes_.push_back(std::move(m));
  }
}

SpecimenMotion::Vec8 SpecimenMotion::propagate(const Mode& m, const Vec8& v, double tau) const {
  // exp(G tau) v: the table entry at or below tau, then the Taylor series for the remainder
  // (lazy products: Eigen's GEMV kernel costs more than these 8 x 8 products)
  const double dt = motion_->dt();
  const double h = dt / m.sub;
  const int j = std::clamp(static_cast<int>(std::floor(tau / h)), 0, m.sub);
  double rest = tau - j * h;
  if (std::abs(rest) <= 1e-12 * dt) rest = 0.0;
  Vec8 sum = m.table[static_cast<std::size_t>(j)].lazyProduct(v);
  if (rest == 0.0) return sum;
  Vec8 term = sum;
  for (int i = 1; i <= 40; ++i) {
    term = (m.G.lazyProduct(term) * (rest / i)).eval();
    sum += term;
    if (term.lpNorm<1>() <= kTaylorStop * sum.lpNorm<1>()) break;
  }
  return sum;
}

ConsistentMotion::Point SpecimenMotion::eval(double t, double* y, double* z) const {
  const ConsistentMotion& mo = *motion_;
  const ConsistentMotion::Point p = mo.eval(t);  // the range check and the table's motion
  if (modes_.empty()) return p;
  const double dt = mo.dt(), tau_total = t - mo.t0();
  const std::size_t n = mo.size();
  const double eps = 1e-9 * dt;
  const double nearest = std::round(tau_total / dt);
  if (std::abs(tau_total - nearest * dt) <= eps) {
    const auto k = static_cast<std::size_t>(std::clamp(nearest, 0.0, static_cast<double>(n - 1)));
    for (std::size_t i = 0; i < modes_.size(); ++i) {
      y[i] = modes_[i].y[k];
      z[i] = modes_[i].z[k];
    }
    return p;
  }
  const double kf = std::clamp(std::floor(tau_total / dt), 0.0, static_cast<double>(n - 2));
  const auto k = static_cast<std::size_t>(kf);
  const double tau = tau_total - dt * kf;
  const Eigen::Matrix<double, 6, 1> w = mo.filterState(k);
  for (std::size_t i = 0; i < modes_.size(); ++i) {
    const Mode& m = modes_[i];
    Vec8 v;
    v << w, m.omega * m.y[k], m.z[k];
    const Vec8 e = propagate(m, v, tau);
    y[i] = e(6) / m.omega;
    z[i] = e(7);
  }
  return p;
}

double SpecimenMotion::force(const double* y, const double* z) const {
  double F = 0.0;
  for (std::size_t i = 0; i < modes_.size(); ++i) F += modes_[i].k * y[i] + modes_[i].c * z[i];
  return F;
}

}  // namespace shaketraj
