#pragma once
/// \file constrained_motion.hpp
/// Paper eq. 13 with the table's hard limits (the extension the paper suggests, docs/problems.md):
/// |x_d| <= stroke, |v_d| <= velocity, |a_c| <= acceleration. With inequality constraints
/// the backward-forward filter no longer applies; the problem is discretised with the
/// corrected acceleration a_c piecewise linear between samples (so v_d and x_d are its exact
/// integrals, and the acceleration limit at the samples holds everywhere), its cost
/// integrated exactly (Van Loan), and solved as a sparse banded convex QP by Ipopt.
/// Position and velocity limits are imposed at the samples.

#include <optional>
#include <string>
#include <vector>

#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/consistent_motion.hpp"

namespace shaketraj {

/// Symmetric hard limits of the table; absent = no limit. SI units.
struct MotionLimits {
  std::optional<double> stroke;        ///< |x_d| <= stroke [m] (half stroke minus a margin)
  std::optional<double> velocity;      ///< |v_d| <= velocity [m/s] (valve flow capacity / Ap)
  std::optional<double> acceleration;  ///< |a_c| <= acceleration [m/s^2] (force capacity / Mt)
  /// Some limit was active.
  bool any() const { return stroke || velocity || acceleration; }
};

/// Options of the constrained solve.
struct ConstrainedMotionOptions {
  ConsistentMotionOptions weights;  ///< the weights of eq. 13 (same meaning as for the filter)
  MotionLimits limits;              ///< the hard limits
  double tolerance = 1e-10;         ///< Ipopt's convergence tolerance (scaled KKT error, and complementarity)
  /// Largest violation of the discretised dynamics accepted [m, m/s]: so small that x_d, v_d
  /// are the integrals of a_c to rounding (Ipopt's default, 1e-4, would allow 0.1 mm).
  double dynamics_tolerance = 1e-12;
  int max_iterations = 300;  ///< Ipopt iterations at most
  /// A limit counts as active at a sample when within this fraction of it (the interior
  /// point solution reaches a bound only up to its tolerance).
  double active_tolerance = 1e-6;
  int print_level = 0;  ///< Ipopt's print_level (0 silent, 5 the full log)
};

/// A time span during which one limit is active (contiguous samples at the bound).
struct ActiveLimit {
  std::string limit;     ///< "stroke", "velocity" or "acceleration"
  double t_begin = 0.0;  ///< first sample at the bound [s]
  double t_end = 0.0;    ///< last sample at the bound [s]
  double bound = 0.0;    ///< the signed bound reached (+limit or -limit)
};

/// How the constrained solve ended.
enum class ConstrainedMotionStatus {
  Optimal,  ///< Ipopt reported an optimal solution
  Failed,   ///< Ipopt stopped otherwise (the summary's `message` says how)
};

/// Why the solver stopped and what it found.
struct ConstrainedMotionSummary {
  ConstrainedMotionStatus status = ConstrainedMotionStatus::Failed;
  std::string message;  ///< Ipopt's return status in words
  int iterations = 0;
  double cost = 0.0;                  ///< discretised cost of eq. 13 at the solution
  std::vector<ActiveLimit> active;    ///< where the limits bind, in time order per limit
  double max_kkt_stationarity = 0.0;  ///< max |grad f + J'lambda - z_L + z_U| recomputed here
  /// Ipopt reported an optimal solution.
  bool converged() const { return status == ConstrainedMotionStatus::Optimal; }
  std::string briefReport() const;  ///< one line
  std::string fullReport() const;   ///< the line plus every active span
};

/// Solution of the constrained problem on the record grid, evaluable at any t.
class ConstrainedMotion {
 public:
  using Point = ConsistentMotion::Point;
  /// The piecewise-cubic x_d (piecewise-linear a_c) between samples, exactly.
  Point eval(double t) const;

  /// Number of samples.
  std::size_t size() const { return a_.size(); }
  /// Time of the first sample [s].
  double t0() const { return t0_; }
  /// Sampling step [s].
  double dt() const { return dt_; }
  /// Time of sample (or knot) k [s].
  double time(std::size_t k) const { return t0_ + dt_ * static_cast<double>(k); }
  /// a [m/s^2] on the grid.
  const std::vector<double>& acceleration() const { return a_; }
  /// x_d [m] on the grid.
  const std::vector<double>& position() const { return x_; }
  /// v_d [m/s] on the grid.
  const std::vector<double>& velocity() const { return v_; }
  /// a_c [m/s^2] on the grid.
  const std::vector<double>& correctedAcceleration() const { return ac_; }
  /// Bound multipliers of the stroke constraint per sample (upper minus lower; > 0 pushes down).
  const std::vector<double>& strokeMultiplier() const { return z_stroke_; }
  /// Which limits were active, and where.
  const ConstrainedMotionSummary& summary() const { return summary_; }

 private:
  friend ConstrainedMotion solveConstrainedMotion(const Accelerogram&, const ConstrainedMotionOptions&);
  double t0_ = 0.0, dt_ = 0.0;
  std::vector<double> a_, x_, v_, ac_, z_stroke_;
  ConstrainedMotionSummary summary_;
};

/// Solves the constrained problem. Throws std::invalid_argument for bad weights/limits
/// (limits must be positive); a solver failure is reported in the summary, not thrown.
ConstrainedMotion solveConstrainedMotion(const Accelerogram& record, const ConstrainedMotionOptions& options);

/// The discretised cost the constrained solve minimises (piecewise-linear a_c, exact
/// integral, terminal weight P1), for any trajectory on the record grid: lets callers compare
/// alternatives (scaling, a higher corner) on the same footing. Samples must satisfy the
/// discretised dynamics (integrateAcceleration of ground_motion.hpp applied to a_c) for the
/// number to mean the cost of a feasible trajectory.
double discretisedMotionCost(const Accelerogram& record, const std::vector<double>& x, const std::vector<double>& v,
                             const std::vector<double>& a_c, const ConsistentMotionOptions& weights);

}  // namespace shaketraj
