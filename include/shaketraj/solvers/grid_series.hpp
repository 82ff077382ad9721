#pragma once
/// \file grid_series.hpp
/// A time series on a uniform grid t_k = t0 + k h, evaluable at any t in [t0, t_end] by
/// piecewise cubic Hermite interpolation: C1 everywhere. Slopes are either given (a state
/// with its exact derivative f(x, u), interpolation error O(h^4)) or central differences
/// (Catmull-Rom; one-sided at the ends, error O(h^3)). A C1 signal matters: CVODES steps
/// on every kink of its right-hand side (RESEARCH §9), so the solvers feed it C1 inputs.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

namespace shaketraj {

template <class Value>
class GridSeries {
 public:
  GridSeries() = default;
  GridSeries(double t0, double h, std::size_t n, const Value& fill = Value::Zero())
      : t0_(t0), h_(h), values_(n, fill) {}

  std::size_t size() const { return values_.size(); }
  double t0() const { return t0_; }
  double step() const { return h_; }
  double time(std::size_t k) const { return t0_ + static_cast<double>(k) * h_; }
  Value& operator[](std::size_t k) { return values_[k]; }
  const Value& operator[](std::size_t k) const { return values_[k]; }
  std::vector<Value>& values() { return values_; }
  const std::vector<Value>& values() const { return values_; }

  /// Uses exact slopes (same size as the values) instead of central differences.
  void setSlopes(std::vector<Value> slopes) { slopes_ = std::move(slopes); }
  void clearSlopes() { slopes_.clear(); }
  bool hasSlopes() const { return !slopes_.empty(); }

  /// Interpolated value at t (clamped to the grid).
  Value operator()(double t) const {
    const std::size_t n = values_.size();
    if (n == 1) return values_[0];
    double s = (t - t0_) / h_;
    s = std::clamp(s, 0.0, static_cast<double>(n - 1));
    std::size_t k = static_cast<std::size_t>(s);
    if (k >= n - 1) k = n - 2;
    const double r = s - static_cast<double>(k);
    const double r2 = r * r, r3 = r2 * r;
    const double h00 = 2 * r3 - 3 * r2 + 1, h10 = r3 - 2 * r2 + r, h01 = -2 * r3 + 3 * r2, h11 = r3 - r2;
    return h00 * values_[k] + h01 * values_[k + 1] + (h10 * h_) * slope(k) + (h11 * h_) * slope(k + 1);
  }

 private:
  Value slope(std::size_t k) const {
    if (!slopes_.empty()) return slopes_[k];
    const std::size_t n = values_.size();
    if (k == 0) return (values_[1] - values_[0]) / h_;
    if (k == n - 1) return (values_[n - 1] - values_[n - 2]) / h_;
    return (values_[k + 1] - values_[k - 1]) / (2 * h_);
  }

  double t0_ = 0.0, h_ = 1.0;
  std::vector<Value> values_;
  std::vector<Value> slopes_;
};

}  // namespace shaketraj
