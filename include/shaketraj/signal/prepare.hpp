#pragma once
/// \file prepare.hpp
/// From a record to the desired table motion (what `shaketraj prepare` prints and writes):
/// the consistent motion of paper eq. 13 (the exact filter, or the constrained QP when
/// limits are given), its peaks, the spectra of a and a_c, and the conventional zero-phase
/// Butterworth baseline correction for comparison.

#include <optional>
#include <string>
#include <vector>

#include "shaketraj/signal/butterworth.hpp"
#include "shaketraj/signal/constrained_motion.hpp"
#include "shaketraj/signal/ground_motion.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj {

/// Everything prepareMotion needs besides the record.
struct PrepareOptions {
  ConsistentMotionOptions motion;    ///< weights of eq. 13 (defaults: 0.1 Hz Butterworth-shaped corner)
  MotionLimits limits;               ///< hard limits; none by default (then the exact filter is used)
  ResponseSpectrumOptions spectrum;  ///< spectra of a and a_c
  ButterworthOptions baseline;       ///< the conventional baseline correction shown for comparison
  GroundMotionOptions measures;      ///< how the intensity measures are computed (Arias: trapezoidal by default)
};

/// The desired motion of one record and the figures that judge it.
struct PreparedMotion {
  Accelerogram record;      ///< the input (extended by the rest tail, if any)
  std::vector<double> a_c;  ///< corrected acceleration [m/s^2]
  std::vector<double> v_d;  ///< desired velocity [m/s]
  std::vector<double> x_d;  ///< desired position [m]
  ConsistentMotionOptions weights;
  MotionLimits limits;
  std::optional<ConstrainedMotionSummary> constrained;  ///< present when limits were imposed

  GroundMotionParameters record_measures;            ///< of a (PGV/PGD of the raw double integral)
  GroundMotionParameters corrected_measures;         ///< of a_c
  double peak_x = 0.0, peak_v = 0.0, peak_ac = 0.0;  ///< max |x_d|, |v_d|, |a_c|
  double end_x = 0.0, end_v = 0.0;                   ///< x_d, v_d at the last sample

  ResponseSpectrum spectrum_a, spectrum_ac;        ///< PSA of a and of a_c
  double max_ratio = 0.0, max_ratio_period = 0.0;  ///< largest PSA(a_c)/PSA(a) and its period
  double min_ratio = 0.0, min_ratio_period = 0.0;  ///< smallest ratio (long periods, where drift is removed)

  ButterworthOptions baseline;               ///< the comparison filter
  GroundMotionParameters baseline_measures;  ///< of the Butterworth-corrected record (PGD of its integral)
  double baseline_min_ratio = 0.0;           ///< smallest PSA ratio of the Butterworth-corrected record
};

/// Runs the preparation. Throws std::invalid_argument for bad options and
/// std::runtime_error when the constrained QP does not converge (its report in the message).
PreparedMotion prepareMotion(const Accelerogram& record, const PrepareOptions& options);

/// CSV `t,a,a_c,v_d,x_d` (SI units, 12 significant digits).
std::string preparedMotionCsv(const PreparedMotion& p);

/// The printed summary: peaks, end values, active limits, spectral ratios, the comparison.
std::string formatPrepareSummary(const PreparedMotion& p);

}  // namespace shaketraj
