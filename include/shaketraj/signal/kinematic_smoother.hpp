#pragma once
/// \file kinematic_smoother.hpp
/// The position and velocity of a motion whose position and acceleration are both measured
/// with noise (docs/iteration.md, "The disturbance"): the fixed-interval (Rauch-Tung-Striebel)
/// smoother of the double integrator
///
///   p_k+1 = p_k + h v_k + h^2/6 (2 a_k + a_k+1),   v_k+1 = v_k + h/2 (a_k + a_k+1)
///   (exact for an acceleration linear between samples),
///
/// driven by the measured acceleration a_k (its noise, of standard deviation sigma_a, enters
/// as process noise of covariance sigma_a^2 g g', g = (h^2/2, h)) and observing the measured
/// position z_k = p_k + noise of standard deviation sigma_x. The smoother weighs the two
/// like a zero-phase complementary filter: the position below about
/// sqrt(sigma_a / sigma_x) / (2 pi) Hz, the integrated acceleration above; the velocity,
/// which neither measures, comes out consistent with both.
///
/// The noise levels, when not given, are estimated from the data: sigma_x from the second
/// difference of the position less the acceleration's share, which cancels the motion,
/// var(p_k+1 - 2 p_k + p_k-1 - h^2 (a_k-1 + 10 a_k + a_k+1)/12) ~ 6 sigma_x^2; sigma_a from
/// the second difference of the acceleration, var ~ 6 sigma_a^2 where the acceleration is
/// smooth at the sampling rate (a slight overestimate otherwise).

#include <cstddef>
#include <vector>

namespace shaketraj {

/// Settings of smoothKinematics.
struct KinematicSmootherOptions {
  /// Standard deviation of the position's measurement noise [unit of p]; 0: estimated from
  /// the data (see the file comment). Default 0.
  double position_noise = 0.0;
  /// Standard deviation of the acceleration's measurement noise [unit of p / s^2]; 0:
  /// estimated from the data. Default 0.
  double acceleration_noise = 0.0;
  /// Least noise level, relative to the largest |sample| of its channel, that an estimate
  /// (or a given 0) is raised to, so that noise-free data still give a well-posed filter.
  /// Default 1e-9.
  double noise_floor = 1e-9;
};

/// The smoothed motion.
struct SmoothedKinematics {
  std::vector<double> position;     ///< smoothed p at every sample [unit of p]
  std::vector<double> velocity;     ///< smoothed v [unit of p / s]
  double position_noise = 0.0;      ///< sigma_x used [unit of p]
  double acceleration_noise = 0.0;  ///< sigma_a used [unit of p / s^2]
  /// sqrt(sigma_a / sigma_x) / (2 pi): the frequency where the two measurements weigh alike [Hz].
  double crossover_hz = 0.0;
};

/// Smooths the position `p` and acceleration `a` (same length, at least 3 samples, sampled
/// at `dt` [s]). Throws std::invalid_argument for mismatched or short signals, a non-positive
/// step, a non-finite sample or a negative noise level.
SmoothedKinematics smoothKinematics(const std::vector<double>& p, const std::vector<double>& a, double dt,
                                    const KinematicSmootherOptions& options = {});

}  // namespace shaketraj
