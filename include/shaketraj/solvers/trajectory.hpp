#pragma once
/// \file trajectory.hpp
/// Stored trajectories: curves x(t) kept as knots (t_k, x_k, x'_k) and evaluated at any t
/// by piecewise cubic Hermite interpolation.
///
/// The interpolant. On [t_k, t_k+1], with h = t_k+1 - t_k and s = (t - t_k)/h,
///   x(t) = h00(s) x_k + h h10(s) x'_k + h01(s) x_k+1 + h h11(s) x'_k+1,
///   h00 = 2s^3 - 3s^2 + 1, h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2.
/// It is C1, matches value and slope at every knot, and has error h^4 max|x''''|/384 on
/// each piece. The integrators of this library record x_k at their own steps with the
/// exact slope x'_k = f(x_k, u_k, t_k), so the stored curve is as accurate as the steps
/// the error control chose (cap IntegratorOptions::max_step for denser knots).
/// Sampled signals without known slopes (e.g. an input u(t, x(t))) take the slopes of
/// the parabola through each knot and its two neighbours (Bessel slopes; one-sided at the
/// ends), which keeps the O(h^3) accuracy of that parabola.
///
/// Locating the interval of t is a binary search (O(log n)); a Cursor remembers the last
/// interval so that monotone sweeps (forward or backward) cost amortised O(1). A const
/// HermiteTrajectory is safe to read from several threads, each with its own Cursor.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace shaketraj {

/// A C1 piecewise cubic Hermite curve in R^n on strictly increasing knots.
class HermiteTrajectory {
 public:
  /// Remembers the interval of the last evaluation (amortised O(1) monotone queries).
  struct Cursor {
    std::size_t interval = 0;
  };

  HermiteTrajectory() = default;
  /// An empty curve of dimension `dimension`.
  explicit HermiteTrajectory(int dimension) : n_(dimension) {}

  /// Builds the curve through samples `values` (one column per time) with Bessel slopes.
  /// Needs at least two strictly increasing times.
  static HermiteTrajectory fromSamples(const std::vector<double>& times,
                                       const Eigen::Ref<const Eigen::MatrixXd>& values);

  /// Appends a knot with its value and slope; `t` must exceed the last knot's time.
  void append(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot);
  /// Reserves room for `knots` knots.
  void reserve(std::size_t knots);

  /// Dimension of the values.
  int dimension() const { return n_; }
  /// Number of knots.
  std::size_t size() const { return t_.size(); }
  /// No knots yet.
  bool empty() const { return t_.empty(); }
  /// First time [s].
  double initialTime() const { return t_.front(); }
  /// Last time [s].
  double finalTime() const { return t_.back(); }
  /// The knot times [s].
  const std::vector<double>& times() const { return t_; }
  /// Value and slope stored at knot k.
  Eigen::Map<const Eigen::VectorXd> knotValue(std::size_t k) const { return {x_.data() + k * n_, n_}; }
  /// The slope at knot k.
  Eigen::Map<const Eigen::VectorXd> knotSlope(std::size_t k) const { return {xd_.data() + k * n_, n_}; }

  /// Index k of the piece [t_k, t_k+1] that holds t (the last piece for t = t_N).
  /// Throws std::out_of_range outside [t_0, t_N] beyond rounding (a few ulps of the
  /// times, because integrators compute knot times as sums of steps).
  std::size_t locate(double t, Cursor* cursor = nullptr) const;

  /// x(t).
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Cursor* cursor = nullptr) const;
  /// x(t) and x'(t).
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xdot,
                Cursor* cursor = nullptr) const;
  /// x(t), allocating.
  Eigen::VectorXd operator()(double t) const;

  /// Values at the knots, one column per knot.
  Eigen::MatrixXd knotValues() const;

 private:
  int n_ = 0;
  std::vector<double> t_;
  std::vector<double> x_;   // n_ values per knot, knot-major
  std::vector<double> xd_;  // n_ slopes per knot, knot-major
};

/// A trajectory of a controlled system: states and inputs on the same knots.
/// `input` carries Bessel slopes (an input need not be differentiable in a known way).
struct Trajectory {
  HermiteTrajectory state;
  HermiteTrajectory input;
};

}  // namespace shaketraj
