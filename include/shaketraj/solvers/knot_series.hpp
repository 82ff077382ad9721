#pragma once
/// \file knot_series.hpp
/// A time series on non-uniform knots (the integrator's own steps), evaluable at any t by
/// piecewise cubic Hermite interpolation, C1 everywhere. Slopes are either given (a state
/// with its exact derivative f(x, u)) or estimated as the chord over the two neighbouring
/// intervals (Catmull-Rom on non-uniform knots). The chord, not the three-point parabola,
/// because integrator steps can be 1e-6 of their neighbours: the parabola then carries
/// the slope of the tiny interval into the large one and the cubic overshoots.
///
/// PRONTO stores trajectories, gains and feed-forward on the steps CVODES took, so that
/// boundary layers (the gain of an LQ problem whose terminal weight does not match the
/// local dynamics changes within microseconds of T) are represented wherever the
/// integrator resolved them; a uniform grid cannot.

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace shaketraj {

template <class Value>
/// A piecewise cubic Hermite curve on knots (time, value, slope), evaluable at any t.
class KnotSeries {
 public:
  KnotSeries() = default;

  /// Room for n knots.
  void reserve(std::size_t n) {
    t_.reserve(n);
    v_.reserve(n);
  }
  /// Appends a knot; times must be strictly monotone (increasing or decreasing) — a
  /// decreasing series (a backward sweep) is reversed by finalize().
  void push(double t, const Value& v) {
    if (!t_.empty() && t == t_.back()) {
      v_.back() = v;  // the same instant twice: keep the last value
      return;
    }
    t_.push_back(t);
    v_.push_back(v);
  }
  /// Appends a knot (t after the last one) with its value and slope.
  void push(double t, const Value& v, const Value& slope) {
    if (!t_.empty() && t == t_.back()) {
      v_.back() = v;
      d_.back() = slope;
      return;
    }
    t_.push_back(t);
    v_.push_back(v);
    d_.push_back(slope);
  }

  /// Orders the knots by increasing time and estimates missing slopes.
  void finalize() {
    if (t_.size() >= 2 && t_.front() > t_.back()) {
      std::reverse(t_.begin(), t_.end());
      std::reverse(v_.begin(), v_.end());
      std::reverse(d_.begin(), d_.end());
    }
    if (d_.size() == v_.size()) return;
    const std::size_t n = v_.size();
    d_.assign(n, v_.empty() ? Value() : Value(v_[0] * 0.0));
    if (n < 2) return;
    for (std::size_t k = 0; k < n; ++k) {
      if (k == 0) {
        d_[k] = (v_[1] - v_[0]) / (t_[1] - t_[0]);
      } else if (k == n - 1) {
        d_[k] = (v_[k] - v_[k - 1]) / (t_[k] - t_[k - 1]);
      } else {
        d_[k] = (v_[k + 1] - v_[k - 1]) / (t_[k + 1] - t_[k - 1]);
      }
    }
  }

  /// Number of knots.
  std::size_t size() const { return t_.size(); }
  /// Time of sample (or knot) k [s].
  double time(std::size_t k) const { return t_[k]; }
  const Value& operator[](std::size_t k) const { return v_[k]; }
  Value& operator[](std::size_t k) { return v_[k]; }
  /// The knot times [s].
  const std::vector<double>& times() const { return t_; }

  /// Interpolated value at t (clamped to the knots). Not for concurrent use of one
  /// object (it keeps a search hint).
  Value operator()(double t) const {
    const std::size_t n = t_.size();
    if (n == 1) return v_[0];
    const std::size_t k = locate(t);
    const double h = t_[k + 1] - t_[k];
    const double r = std::clamp((t - t_[k]) / h, 0.0, 1.0);
    const double r2 = r * r, r3 = r2 * r;
    const double h00 = 2 * r3 - 3 * r2 + 1, h10 = r3 - 2 * r2 + r, h01 = -2 * r3 + 3 * r2, h11 = r3 - r2;
    return h00 * v_[k] + h01 * v_[k + 1] + (h10 * h) * d_[k] + (h11 * h) * d_[k + 1];
  }

 private:
  // Index k with t_[k] <= t < t_[k+1], starting from the last answer (queries are
  // mostly monotone in time), else by bisection.
  std::size_t locate(double t) const {
    const std::size_t n = t_.size();
    std::size_t k = std::min(hint_, n - 2);
    if (t >= t_[k] && t <= t_[k + 1]) return k;
    if (k + 2 < n && t >= t_[k + 1] && t <= t_[k + 2]) return hint_ = k + 1;
    if (k >= 1 && t >= t_[k - 1] && t <= t_[k]) return hint_ = k - 1;
    if (t <= t_.front()) return hint_ = 0;
    if (t >= t_.back()) return hint_ = n - 2;
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    hint_ = static_cast<std::size_t>(it - t_.begin()) - 1;
    return hint_ = std::min(hint_, n - 2);
  }

  std::vector<double> t_;
  std::vector<Value> v_;
  std::vector<Value> d_;
  mutable std::size_t hint_ = 0;
};

}  // namespace shaketraj
