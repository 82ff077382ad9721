#pragma once
/// \file ground_motion.hpp
/// The scalar intensity measures of an accelerogram: PGA, PGV, PGD, Arias intensity and the
/// 5-95 % significant duration. Velocity and displacement are the exact integrals of the
/// piecewise-linear a(t) (no baseline correction: PGD of a raw record includes its drift).
/// The Arias integral follows the field's convention by default (the trapezoidal sum of the
/// squared samples, as eqsig and pystrata compute it); the exact integral of the squared
/// piecewise-linear a(t) is an option. The two differ by dt/6 sum (a_{k+1} - a_k)^2, the
/// exact one the smaller: about 5 % on a record at 0.02 s.

#include <vector>

#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// How the Arias integral int a^2 dt (and the Husid curve behind t5, t95) is evaluated.
enum class AriasIntegral {
  /// dt sum (a_k^2 + a_{k+1}^2) / 2: the trapezoidal rule on the squared samples, the
  /// field's convention (eqsig, pystrata). The default.
  Trapezoidal,
  /// dt sum (a_k^2 + a_k a_{k+1} + a_{k+1}^2) / 3: the exact integral of the square of the
  /// piecewise-linear a(t) through the samples.
  PiecewiseLinear,
};

/// The name written in outputs: `trapezoidal` or `piecewise_linear`.
const char* toString(AriasIntegral rule);

/// Options of groundMotionParameters().
struct GroundMotionOptions {
  AriasIntegral arias = AriasIntegral::Trapezoidal;  ///< the Arias integral's rule; default Trapezoidal
};

/// Intensity measures (SI units).
struct GroundMotionParameters {
  double pga = 0.0;                                           ///< max |a| [m/s^2]
  double pgv = 0.0;                                           ///< max |v| at the samples [m/s]
  double pgd = 0.0;                                           ///< max |d| at the samples [m]
  double arias_intensity = 0.0;                               ///< I_A = pi/(2 g) int a^2 dt [m/s]
  double t5 = 0.0;                                            ///< time at 5 % of I_A, from the first sample [s]
  double t95 = 0.0;                                           ///< time at 95 % of I_A [s]
  double significant_duration = 0.0;                          ///< D5-95 = t95 - t5 [s]
  AriasIntegral arias_integral = AriasIntegral::Trapezoidal;  ///< the rule I_A and the Husid curve used
};

/// Intensity measures of samples `a` [m/s^2] at step `dt` [s]; t5/t95 are interpolated
/// linearly in the Husid curve between samples.
GroundMotionParameters groundMotionParameters(const std::vector<double>& a, double dt,
                                              const GroundMotionOptions& options = {});

/// PGA, PGV, PGD, Arias intensity and significant duration of a record.
inline GroundMotionParameters groundMotionParameters(const Accelerogram& r, const GroundMotionOptions& options = {}) {
  return groundMotionParameters(r.a, r.dt, options);
}

/// Velocity and displacement of the piecewise-linear a(t) from rest, at the samples.
void integrateAcceleration(const std::vector<double>& a, double dt, std::vector<double>& v, std::vector<double>& d);

}  // namespace shaketraj
