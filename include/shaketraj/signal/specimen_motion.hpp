#pragma once
/// \file specimen_motion.hpp
/// The specimen's desired motion (docs/problems.md, "Example I with a specimen"): each mode
/// of the specimen driven by the desired table acceleration, the corrected acceleration a_c
/// of the consistent motion (paper eq. 13),
///
///     y_i'' + 2 zeta_i w_i y_i' + w_i^2 y_i = -a_c(t),   y_i = y_i' = 0 at the motion's start,
///
/// solved exactly: on each sample interval a_c = c exp(M tau) w_k (ConsistentMotion's filter
/// state and generator), so mode i and w together obey the linear system of generator
/// G_i = [M 0; -e c  L_i] (L_i the mode's own matrix), whose exponential is exact. The samples
/// are propagated by exp(G_i dt); a time inside an interval by exp(G_i tau_j) from a table of
/// sub-interval offsets tau_j and a short Taylor series for the rest, so every time costs a few
/// small matrix-vector products (PRONTO samples the reference at every stage of every step).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "shaketraj/models/table_params.hpp"
#include "shaketraj/signal/consistent_motion.hpp"

namespace shaketraj {

/// The specimen modes driven by a consistent motion (see the file comment).
class SpecimenMotion {
 public:
  /// The modes of `specimen` (which must be valid) driven by `motion` (which must outlive
  /// this). Throws std::invalid_argument for an invalid specimen.
  SpecimenMotion(const ConsistentMotion& motion, const SpecimenParams& specimen);

  /// Number of modes.
  int modes() const { return static_cast<int>(modes_.size()); }
  /// The consistent motion it follows.
  const ConsistentMotion& motion() const { return *motion_; }

  /// The table's consistent motion at t and each mode's relative displacement y[i] [m] and
  /// velocity z[i] [m/s] (arrays of modes() entries), exactly (the same propagation rule as
  /// ConsistentMotion::eval). Throws std::out_of_range outside the record.
  ConsistentMotion::Point eval(double t, double* y, double* z) const;

  /// The specimen's force on the table at the desired motion, F = sum_i k_i y_i + c_i z_i [N],
  /// for the y, z of eval().
  double force(const double* y, const double* z) const;

  /// Mode i's relative displacement on the record grid [m].
  const std::vector<double>& displacement(int i) const { return modes_[static_cast<std::size_t>(i)].y; }
  /// Mode i's relative velocity on the record grid [m/s].
  const std::vector<double>& velocity(int i) const { return modes_[static_cast<std::size_t>(i)].z; }

 private:
  using Mat8 = Eigen::Matrix<double, 8, 8>;
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  struct Mode {
    double omega = 0, zeta = 0, k = 0, c = 0;
    Mat8 G;                    // generator of (w, omega y, z)
    double G_norm1 = 0;        // its induced 1-norm
    int sub = 1;               // S: sub-intervals of one sample interval in `table`
    std::vector<Mat8> table;   // exp(G j dt / S), j = 0..S
    std::vector<double> y, z;  // on the record grid
  };
  Vec8 propagate(const Mode& m, const Vec8& v, double tau) const;

  const ConsistentMotion* motion_;
  std::vector<Mode> modes_;
};

}  // namespace shaketraj
