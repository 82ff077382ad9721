#pragma once
/// \file frf.hpp
/// The linear drive iteration labs use between trials (docs/identification.md, "The FRF
/// drive iteration"): a frequency response H(f) from the drive u to the measured table
/// acceleration, estimated from a trial by the H1 estimator, and the next drive
///   u_next = u + gain IFFT( Hinv(f) E(f) ),   E = FFT(desired - measured acceleration),
/// with the regularised inverse Hinv = conj(H) / (|H|^2 + epsilon max|H|^2) on the bins whose
/// coherence is at least a threshold (no correction elsewhere).
///
/// H1 (Welch): the record is cut into segments of `segment_length` samples overlapping by
/// `overlap`, each (mean removed) multiplied by a Hann window and transformed; with X_s, Y_s
/// the transforms of segment s, G_uu = sum |X_s|^2, G_yy = sum |Y_s|^2, G_uy = sum conj(X_s) Y_s,
///   H1 = G_uy / G_uu,   coherence gamma^2 = |G_uy|^2 / (G_uu G_yy)  (in [0, 1]).
/// H1 is unbiased by noise on the output; noise on the drive biases it low. The FFTs are
/// Eigen's (unsupported/Eigen/FFT).

#include <complex>
#include <cstddef>
#include <limits>
#include <vector>

namespace shaketraj {

/// Settings of estimateFrfH1.
struct FrfEstimateOptions {
  /// Samples per Welch segment; the frequency resolution is 1/(segment_length dt). Default
  /// 2048 (0.49 Hz at 1 kHz).
  std::size_t segment_length = 2048;
  /// Fraction of a segment shared with the next, in [0, 1). Default 0.5 (Hann windows
  /// overlapping by half weight every sample equally).
  double overlap = 0.5;
};

/// A frequency response estimated from a trial.
struct FrfEstimate {
  double dt = 0.0;                      ///< sample step of the trial [s]
  std::vector<double> frequency;        ///< bins 0 .. Nyquist [Hz] (segment_length/2 + 1)
  std::vector<std::complex<double>> H;  ///< H1 = G_uy/G_uu [unit of y per unit of u]
  std::vector<double> coherence;        ///< gamma^2 in [0, 1] (0 where G_uu or G_yy vanish)
  std::vector<double> G_uu, G_yy;       ///< one-sided auto spectral densities [unit^2/Hz]
  int segments = 0;                     ///< segments averaged

  /// H at frequency f [Hz] (linear interpolation of the real and imaginary parts; the end
  /// bins outside [0, Nyquist]).
  std::complex<double> responseAt(double f) const;
  /// The coherence at f, interpolated alike.
  double coherenceAt(double f) const;
};

/// H1 estimate of the response from `u` to `y` (same length, at least one segment), sampled
/// at `dt` [s]. Throws std::invalid_argument for mismatched or short signals, a non-finite
/// sample, segment_length < 4 or an overlap outside [0, 1).
FrfEstimate estimateFrfH1(const std::vector<double>& u, const std::vector<double>& y, double dt,
                          const FrfEstimateOptions& options = {});

/// Settings of frfDriveUpdate.
struct FrfUpdateOptions {
  /// Relaxation of the correction (1: the full inverse; below 1 for a cautious step).
  /// Default 1.
  double gain = 1.0;
  /// Tikhonov regularisation epsilon of the inverse, relative to max |H|^2 over the bins that
  /// can be corrected (above DC, in [f_min, f_max], coherence at least coherence_threshold):
  /// Hinv = conj(H)/(|H|^2 + epsilon max|H|^2). It bounds |Hinv| by 1/(2 sqrt(epsilon)
  /// max|H|) where the table barely responds (antiresonances, the valve roll-off), instead of
  /// amplifying the noise there. A bin with |H|^2 = epsilon max|H|^2 gets half its inverse.
  /// Default 1e-4 (bins 40 dB below the peak get half the correction, deeper ones less).
  double regularization = 1e-4;
  /// Bins whose coherence is below this get no correction (the trial does not determine H
  /// there). Default 0.8.
  double coherence_threshold = 0.8;
  double f_min = 0.0;                                      ///< lowest corrected frequency [Hz]. Default 0
  double f_max = std::numeric_limits<double>::infinity();  ///< highest corrected frequency [Hz]. Default: Nyquist
};

/// What frfDriveUpdate did.
struct FrfUpdate {
  std::vector<double> drive;       ///< the next drive u_next [unit of u]
  std::vector<double> correction;  ///< u_next - u
  std::size_t bins_corrected = 0;  ///< frequency bins (of the whole signal) with a correction
  std::size_t bins_in_band = 0;    ///< bins in [f_min, f_max]
};

/// The next drive from the played `drive` and the acceleration `error` = desired - measured
/// (same length, sampled at H.dt), by the regularised inverse of `H`. The correction is
/// computed on the whole record at once (its FFT; the record should start and end at rest).
/// Throws std::invalid_argument for mismatched or empty signals or invalid options.
FrfUpdate frfDriveUpdate(const std::vector<double>& drive, const std::vector<double>& error, const FrfEstimate& H,
                         const FrfUpdateOptions& options = {});

}  // namespace shaketraj
