#include "shaketraj/solvers/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace shaketraj {

namespace {

// Bessel slopes: derivative at t_k of the parabola through knots k-1, k, k+1 (one-sided
// parabola through the first or last three knots at the ends; the chord with two knots).
Eigen::MatrixXd besselSlopes(const std::vector<double>& t, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  const Eigen::Index N = X.cols();
  Eigen::MatrixXd S(X.rows(), N);
  if (N == 2) {
    const Eigen::VectorXd chord = (X.col(1) - X.col(0)) / (t[1] - t[0]);
    S.col(0) = chord;
    S.col(1) = chord;
    return S;
  }
  auto h = [&](Eigen::Index k) { return t[static_cast<std::size_t>(k + 1)] - t[static_cast<std::size_t>(k)]; };
  auto delta = [&](Eigen::Index k) -> Eigen::VectorXd { return (X.col(k + 1) - X.col(k)) / h(k); };
  for (Eigen::Index k = 1; k + 1 < N; ++k) {
    const double hl = h(k - 1), hr = h(k);
    S.col(k) = (hr * delta(k - 1) + hl * delta(k)) / (hl + hr);
  }
  {
    const double h0 = h(0), h1 = h(1);
    S.col(0) = delta(0) + (delta(0) - delta(1)) * (h0 / (h0 + h1));
  }
  {
    const double hl = h(N - 3), hr = h(N - 2);
    S.col(N - 1) = delta(N - 2) + (delta(N - 2) - delta(N - 3)) * (hr / (hl + hr));
  }
  return S;
}

}  // namespace

HermiteTrajectory HermiteTrajectory::fromSamples(const std::vector<double>& times,
                                                 const Eigen::Ref<const Eigen::MatrixXd>& values) {
  if (times.size() < 2 || static_cast<Eigen::Index>(times.size()) != values.cols())
    throw std::invalid_argument("HermiteTrajectory::fromSamples: need >= 2 times, one column of values per time");
  const Eigen::MatrixXd S = besselSlopes(times, values);
  HermiteTrajectory out(static_cast<int>(values.rows()));
  out.reserve(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    out.append(times[k], values.col(c), S.col(c));
  }
  return out;
}

void HermiteTrajectory::append(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& xdot) {
  if (x.size() != n_ || xdot.size() != n_) throw std::invalid_argument("HermiteTrajectory::append: wrong dimension");
  if (!t_.empty() && !(t > t_.back())) {
    std::ostringstream s;
    s.precision(17);
    s << "HermiteTrajectory::append: knot times must increase strictly (" << t << " after " << t_.back() << ")";
    throw std::invalid_argument(s.str());
  }
  t_.push_back(t);
  x_.insert(x_.end(), x.data(), x.data() + n_);
  xd_.insert(xd_.end(), xdot.data(), xdot.data() + n_);
}

void HermiteTrajectory::reserve(std::size_t knots) {
  t_.reserve(knots);
  x_.reserve(knots * static_cast<std::size_t>(n_));
  xd_.reserve(knots * static_cast<std::size_t>(n_));
}

std::size_t HermiteTrajectory::locate(double t, Cursor* cursor) const {
  if (t_.size() < 2) throw std::out_of_range("HermiteTrajectory: fewer than two knots");
  const std::size_t last = t_.size() - 2;  // index of the last piece
  // Knot times are sums of integrator steps: allow their rounding at the ends.
  const double slack = 8.0 * std::numeric_limits<double>::epsilon() *
                       std::max({std::abs(t_.front()), std::abs(t_.back()), t_.back() - t_.front()});
  if (t < t_.front() - slack || t > t_.back() + slack) {
    std::ostringstream s;
    s.precision(17);
    s << "HermiteTrajectory: t = " << t << " outside [" << t_.front() << ", " << t_.back() << "]";
    throw std::out_of_range(s.str());
  }
  std::size_t k = 0;
  if (cursor && cursor->interval <= last) {
    const std::size_t c = cursor->interval;
    // The remembered piece and its neighbours first: monotone sweeps hit them.
    if (t >= t_[c] && t <= t_[c + 1]) {
      return c;
    } else if (c < last && t >= t_[c + 1] && t <= t_[c + 2]) {
      k = c + 1;
      cursor->interval = k;
      return k;
    } else if (c > 0 && t >= t_[c - 1] && t <= t_[c]) {
      k = c - 1;
      cursor->interval = k;
      return k;
    }
  }
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const std::size_t idx = static_cast<std::size_t>(it - t_.begin());
  k = idx == 0 ? 0 : std::min(idx - 1, last);
  if (cursor) cursor->interval = k;
  return k;
}

void HermiteTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Cursor* cursor) const {
  const std::size_t k = locate(t, cursor);
  const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  x = h00 * knotValue(k) + (h * h10) * knotSlope(k) + h01 * knotValue(k + 1) + (h * h11) * knotSlope(k + 1);
}

void HermiteTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xdot,
                                 Cursor* cursor) const {
  const std::size_t k = locate(t, cursor);
  const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  x = h00 * knotValue(k) + (h * h10) * knotSlope(k) + h01 * knotValue(k + 1) + (h * h11) * knotSlope(k + 1);
  // d/dt of the basis: (dh/ds)/h.
  const double d00 = (6 * s2 - 6 * s) / h, d10 = 3 * s2 - 4 * s + 1, d01 = (-6 * s2 + 6 * s) / h, d11 = 3 * s2 - 2 * s;
  xdot = d00 * knotValue(k) + d10 * knotSlope(k) + d01 * knotValue(k + 1) + d11 * knotSlope(k + 1);
}

Eigen::VectorXd HermiteTrajectory::operator()(double t) const {
  Eigen::VectorXd x(n_);
  evaluate(t, x);
  return x;
}

Eigen::MatrixXd HermiteTrajectory::knotValues() const {
  return Eigen::Map<const Eigen::MatrixXd>(x_.data(), n_, static_cast<Eigen::Index>(t_.size()));
}

}  // namespace shaketraj
