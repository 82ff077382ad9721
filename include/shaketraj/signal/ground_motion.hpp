#pragma once
/// \file ground_motion.hpp
/// The scalar intensity measures of an accelerogram: PGA, PGV, PGD, Arias intensity and the
/// 5-95 % significant duration. Velocity and displacement are the exact integrals of the
/// piecewise-linear a(t) (no baseline correction: PGD of a raw record includes its drift).

#include <vector>

#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// Intensity measures (SI units).
struct GroundMotionParameters {
  double pga = 0.0;                   ///< max |a| [m/s^2]
  double pgv = 0.0;                   ///< max |v| at the samples [m/s]
  double pgd = 0.0;                   ///< max |d| at the samples [m]
  double arias_intensity = 0.0;       ///< I_A = pi/(2 g) int a^2 dt [m/s]
  double t5 = 0.0;                    ///< time at 5 % of I_A, from the first sample [s]
  double t95 = 0.0;                   ///< time at 95 % of I_A [s]
  double significant_duration = 0.0;  ///< D5-95 = t95 - t5 [s]
};

/// Intensity measures of samples `a` [m/s^2] at step `dt` [s]; t5/t95 are interpolated
/// linearly in the Husid curve between samples.
GroundMotionParameters groundMotionParameters(const std::vector<double>& a, double dt);

/// PGA, PGV, PGD, Arias intensity and significant duration of a record.
inline GroundMotionParameters groundMotionParameters(const Accelerogram& r) {
  return groundMotionParameters(r.a, r.dt);
}

/// Velocity and displacement of the piecewise-linear a(t) from rest, at the samples.
void integrateAcceleration(const std::vector<double>& a, double dt, std::vector<double>& v, std::vector<double>& d);

}  // namespace shaketraj
