#pragma once
/// \file spectral_matching.hpp
/// A motion whose response spectrum matches a target: spectral matching in the frequency
/// domain (docs/qualify.md; the iteration of SIMQKE, Gasparini & Vanmarcke 1976). The motion
/// is a stationary signal, a sum of harmonics on an FFT grid over a content band with random
/// (seeded) phases or the phases of a record, times an envelope (ramp up, strong part, ramp
/// down), with a baseline correction that ends it at rest:
///
///     a(t) = e(t) s(t) + alpha sin(pi t / T) + beta sin(2 pi t / T),
///     s(t) = sum_k A_k cos(2 pi f_k t + phi_k),  f_min <= f_k <= f_max,
///
/// alpha and beta set so that the velocity and the displacement of the piecewise-linear a(t)
/// are zero at T (the two terms are zero at both ends, so the motion starts and ends at rest
/// with zero acceleration). Each iteration computes the spectrum S_j of a(t) at the control
/// frequencies f_j, and multiplies every A_k by the ratio target_j / S_j interpolated at f_k
/// (linear in log f and log ratio, the end ratios beyond the ends); the iterate with the
/// smallest largest |log(S_j / target_j)| is kept. Deterministic: the phases come from
/// std::mt19937_64 with the seed, uniform on [0, 2 pi).

#include <cstdint>
#include <vector>

#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/required_spectrum.hpp"

namespace shaketraj {

/// The time envelope of a test motion: a ramp up, the strong part, a ramp down [s]. The
/// amplitude rises as sin^2(pi t / (2 ramp_up)), is 1 over the strong part and falls as
/// cos^2 over the ramp down, so the motion starts and ends at zero.
struct MotionEnvelope {
  double ramp_up = 5.0;                                             ///< [s], > 0; default 5
  double strong = 20.0;                                             ///< [s], > 0; default 20
  double ramp_down = 5.0;                                           ///< [s], > 0; default 5
  double duration() const { return ramp_up + strong + ramp_down; }  ///< [s]
  double at(double t) const;                                        ///< the amplitude at t in [0, duration()]
  /// Throws std::invalid_argument unless every part is positive and finite.
  void validate() const;
};

/// Settings of SpectralMatcher.
struct SpectralMatchOptions {
  double dt = 2e-3;  ///< sampling step of the motion [s]; default 2 ms (Example I's discrete step)
  MotionEnvelope envelope;
  std::uint64_t seed = 1;        ///< seed of the random phases; default 1
  double f_min = 0.9;            ///< lowest harmonic [Hz] (> 0); default 0.9
  double f_max = 33.3;           ///< highest harmonic [Hz] (below the Nyquist frequency 1/(2 dt)); default 33.3
  TestSpectrumOptions spectrum;  ///< the spectrum matched (damping, ordinate)
  int max_iterations = 30;       ///< iterations per match() (>= 1); default 30
  /// A match stops when |S_j / target_j - 1| <= tolerance at every control frequency [-];
  /// default 0.03.
  double tolerance = 0.03;
};

/// What one match() did.
struct SpectralMatchReport {
  int iterations = 0;        ///< spectra computed
  double worst_ratio = 0.0;  ///< S_j / target_j farthest from 1 (in log) of the kept iterate
  double worst_f = 0.0;      ///< its frequency [Hz]
  /// Every ratio within the tolerance.
  bool converged() const;
  double tolerance = 0.0;  ///< the tolerance it was judged by
};

/// The synthesis and its state (amplitudes and phases), so that a match can continue from
/// the previous one with a corrected target.
class SpectralMatcher {
 public:
  /// The phases: random from the seed, or, when `phase_source` is not empty, those of its
  /// discrete Fourier transform (samples at options.dt, zero-padded or cut to the FFT
  /// length), a random one where its transform vanishes. Throws std::invalid_argument for
  /// bad options (a content band outside (0, 1/(2 dt)) or holding no harmonic).
  explicit SpectralMatcher(const SpectralMatchOptions& options, const std::vector<double>& phase_source = {});

  /// Iterates the amplitudes (from the current ones; the first call starts from the target
  /// interpolated at the harmonics) until the spectrum of the motion at `f_hz` is within the
  /// tolerance of `target` [m/s^2], or max_iterations; keeps the best iterate. Throws
  /// std::invalid_argument for sizes that differ, fewer than one frequency, or a value <= 0.
  SpectralMatchReport match(const std::vector<double>& f_hz, const std::vector<double>& target);
  /// Multiplies the motion by k > 0 (every amplitude; the spectrum scales by k).
  void scale(double k);

  /// The motion [m/s^2] at options().dt from t = 0, duration() / dt + 1 samples.
  const std::vector<double>& motion() const { return motion_; }
  /// Its spectrum at the frequencies of the last match() [m/s^2].
  const std::vector<double>& spectrum() const { return spectrum_; }
  const SpectralMatchOptions& options() const { return o_; }
  /// Harmonics in the content band.
  std::size_t harmonics() const { return bins_.size(); }

 private:
  void synthesize();  // motion_ from amplitude_ and phase_
  SpectralMatchOptions o_;
  std::size_t n_ = 0, fft_size_ = 0;
  std::vector<std::size_t> bins_;  // FFT bins in the content band
  std::vector<double> freq_, phase_, amplitude_;
  std::vector<double> motion_, spectrum_;
  bool started_ = false;
};

/// The piecewise-linear `record` sampled at step `dt` [s] from its first sample to its last
/// (e.g. a record's samples at a motion's step, for SpectralMatcher's phases). Throws
/// std::invalid_argument for dt <= 0 or a record of fewer than two samples.
std::vector<double> resampleLinear(const Accelerogram& record, double dt);

}  // namespace shaketraj
