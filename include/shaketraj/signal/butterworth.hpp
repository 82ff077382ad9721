#pragma once
/// \file butterworth.hpp
/// Zero-phase (forward-backward) Butterworth high-pass: the conventional baseline
/// correction of strong-motion practice (USGS BAP, PEER NGA), kept as the alternative to
/// the LQ filter of paper eq. 13 for comparison. The record is padded with zeros at both
/// ends before filtering (Boore 2005, "On pads and filters"), so that the filter transients
/// are not cut off.

#include <vector>

#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// Filter design and padding.
struct ButterworthOptions {
  double corner_hz = 0.1;  ///< corner frequency f_c [Hz]; the forward-backward gain there is 1/2
  int order = 2;           ///< order of the one-way filter (2 = BAP practice); the zero-phase result has 2*order
  /// Zero pad at each end [s]; negative means Boore's (Converse & Brady) rule, half of
  /// 1.5 * order / corner_hz at each end.
  double pad = -1.0;
  /// Keep the padded sections in the result (Boore recommends it when integrating); when
  /// false the result is cut back to the record's own samples.
  bool keep_padding = false;
};

/// One biquad section b0 + b1 z^-1 + b2 z^-2 over 1 + a1 z^-1 + a2 z^-2.
struct Biquad {
  double b0, b1, b2, a1, a2;
};

/// Digital Butterworth high-pass sections (bilinear transform with the corner prewarped, so
/// that the digital gain at corner_hz is exactly 1/sqrt(2)). Throws std::invalid_argument
/// unless 0 < corner_hz < Nyquist and order >= 1.
std::vector<Biquad> butterworthHighPass(double corner_hz, int order, double dt);

/// Forward-backward (zero-phase) high-pass of a record, padded as in `options`.
Accelerogram zeroPhaseHighPass(const Accelerogram& record, const ButterworthOptions& options = {});

/// Zero-phase low-pass of the samples `y` at step `dt` [s]: the gain of the forward-backward
/// Butterworth filter of `order`, 1 / (1 + (f / corner_hz)^(2 order)) (1/2 at the corner),
/// applied to the spectrum of the whole signal (FFT) after its end-to-end linear trend is
/// taken out, so that the periodic extension has no jump, and put back. Throws
/// std::invalid_argument for fewer than 2 samples, dt <= 0, corner_hz <= 0 or order < 1.
std::vector<double> zeroPhaseLowPass(const std::vector<double>& y, double dt, double corner_hz, int order = 4);

}  // namespace shaketraj
