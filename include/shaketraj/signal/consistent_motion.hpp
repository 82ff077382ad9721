#pragma once
/// \file consistent_motion.hpp
/// Position and velocity consistent with an accelerogram: the LQ problem of paper eq. 13
/// (docs/problems.md),
///
///     min 1/2 int_0^T q_p x^2 + q_v v^2 + r u^2 dt + 1/2 [x v](T) P1 [x v](T)'
///     x' = v,  v' = a(t) + u,  x(0) = v(0) = 0,
///
/// with a(t) the piecewise-linear interpolant of the samples and P1 the stabilising ARE
/// solution. Because P1 solves the ARE, the Riccati matrix is P1 on the whole horizon and
/// the solution is an LTI backward filter (the feed-forward co-state s, s(T) = 0) followed by
/// a forward filter:
///
///     u* = -K x - B's/r,  K = B'P1/r,
///     s' = -(A - BK)'s - P1 B a,             s(T) = 0,
///     x' = (A - BK)x - B B's/r + B a,        x(0) = 0.
///
/// Both are discretised exactly for piecewise-linear a(t) (matrix exponential of the system
/// augmented with a and its slope), so the samples are the continuous-time solution, not an
/// approximation of it, and the cost is O(N).
///
/// The weights are a high-pass corner: the steady-state filter from a to the corrected
/// acceleration a_c = a + u* is zero-phase with |H|^2 = w^4 / (w^4 + (q_v/r) w^2 + q_p/r),
/// i.e. corner w_c = (q_p/r)^(1/4); q_v = 0 is a forward-backward 2nd-order Butterworth.

#include <Eigen/Core>
#include <numbers>
#include <vector>

#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

namespace detail {
/// (2 pi f)^4, the position weight per unit r of a corner at f [Hz].
constexpr double fourthPowerOfAngularFrequency(double f_hz) {
  const double w = 2.0 * std::numbers::pi * f_hz;
  return w * w * w * w;
}
}  // namespace detail

/// Weights of paper eq. 13. Defaults: a 0.1 Hz corner (the usual strong-motion high-pass,
/// USGS BAP practice) with Butterworth shape (q_v = 0), r = 1.
struct ConsistentMotionOptions {
  /// Default corner of the equivalent zero-phase high-pass [Hz].
  static constexpr double kDefaultCornerHz = 0.1;

  double r = 1.0;  ///< weight of the correction u^2 [(s^2/m)^2 per s, i.e. any positive scale]
  /// Weight of the position x^2; default (2 pi 0.1 Hz)^4 r.
  double q_p = detail::fourthPowerOfAngularFrequency(kDefaultCornerHz);
  double q_v = 0.0;  ///< weight of the velocity v^2; 0 gives the Butterworth shape
  /// Ground at rest appended after the record [s], default none. The terminal weight P1 is
  /// the cost-to-go of a = 0 after T, so a tail does not change the problem on [0, T] (except
  /// that a(t) ramps to 0 over one step); it lets the table come to rest, as x(T) itself is in
  /// general not zero when the record ends in motion.
  double rest_tail = 0.0;

  /// Weights whose steady-state filter is a zero-phase high-pass with corner `corner_hz`
  /// and the shape of |H|^2 of a 2nd-order high-pass with damping ratio `damping`
  /// (q_v = (4 damping^2 - 2) r w_c^2, so damping >= 1/sqrt(2)).
  static ConsistentMotionOptions fromCorner(double corner_hz, double damping = 0.70710678118654752, double r = 1.0);

  /// Throws std::invalid_argument unless q_p > 0, q_v >= 0, r > 0, rest_tail >= 0 (q_p > 0 keeps the drift of
  /// the position observable, so that the ARE has a stabilising solution).
  void validate() const;
};

/// The exact solution of paper eq. 13 for one record, sampled on the record grid and
/// evaluable exactly at any time in between.
class ConsistentMotion {
 public:
  /// Position, velocity and corrected acceleration at one time.
  struct Point {
    double x;    ///< desired table position x_d [m]
    double v;    ///< desired table velocity v_d [m/s]
    double a_c;  ///< corrected acceleration a_c = a + u* [m/s^2]; v_d' = a_c exactly
  };

  /// Solves eq. 13 for `record` (at least two samples), extended by the rest tail if any. Throws std::invalid_argument
  /// for bad weights or a record too short.
  explicit ConsistentMotion(const Accelerogram& record, const ConsistentMotionOptions& options = {});

  /// The continuous-time solution at time t in [t0, t_end] (record time): propagated from
  /// the sample at or before t with the exact step of the discretisation, never interpolated.
  /// Throws std::out_of_range outside the record.
  Point eval(double t) const;

  /// Number of samples.
  std::size_t size() const { return a_.size(); }
  /// Time of the first sample [s].
  double t0() const { return t0_; }
  /// Sampling step [s].
  double dt() const { return dt_; }
  /// Time of the last sample [s].
  double endTime() const { return t0_ + dt_ * static_cast<double>(a_.size() - 1); }
  /// Time of sample (or knot) k [s].
  double time(std::size_t k) const { return t0_ + dt_ * static_cast<double>(k); }

  const std::vector<double>& acceleration() const { return a_; }            ///< a [m/s^2] (with the tail)
  const std::vector<double>& position() const { return x_; }                ///< x_d on the grid [m]
  const std::vector<double>& velocity() const { return v_; }                ///< v_d on the grid [m/s]
  const std::vector<double>& correctedAcceleration() const { return ac_; }  ///< a_c on the grid [m/s^2]

  /// P1, the stabilising ARE solution used as terminal weight (and Riccati matrix).
  const Eigen::Matrix2d& terminalWeight() const { return P1_; }
  /// Feedback gain K = B'P1/r of the forward filter.
  const Eigen::RowVector2d& gain() const { return K_; }
  /// The eq. 13 weights it was made with.
  const ConsistentMotionOptions& options() const { return options_; }

  /// The filters' state w = (x, v, s1, s2, a, a') at sample k (0 <= k < size() - 1), a' the
  /// slope of the interval [t_k, t_k+1]: the solution inside that interval is exp(M tau) w
  /// (M = generator()), exactly.
  Eigen::Matrix<double, 6, 1> filterState(std::size_t k) const;
  /// The generator M of w on one interval (a linear in time, its slope constant).
  const Eigen::Matrix<double, 6, 6>& generator() const { return M_; }
  /// The row c with a_c = c w (a_c = a - K (x, v)' - s2 / r).
  Eigen::Matrix<double, 1, 6> correctedAccelerationRow() const;

 private:
  ConsistentMotionOptions options_;
  double t0_ = 0.0, dt_ = 0.0;
  Eigen::Matrix2d P1_;
  Eigen::RowVector2d K_;
  Eigen::Matrix<double, 6, 1> propagate(const Eigen::Matrix<double, 6, 1>& w, double tau) const;

  Eigen::Matrix<double, 6, 6> M_;  // generator of (x, v, s1, s2, a, a') on one interval
  double M_norm1_ = 0.0;           // its induced 1-norm
  std::vector<double> a_, x_, v_, ac_, s1_, s2_;
};

}  // namespace shaketraj
