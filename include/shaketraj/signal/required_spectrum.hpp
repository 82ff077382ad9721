#pragma once
/// \file required_spectrum.hpp
/// The spectra of a qualification test (docs/qualify.md): the required response spectrum
/// (RRS) a motion must envelop, given by corner points or by the ICC-ES AC156 formulas, the
/// fractional-octave frequencies it is checked at, and the test response spectrum (TRS) of
/// a motion at those frequencies: the peak response of damped single-degree-of-freedom
/// oscillators (signal/response_spectrum.hpp, exact for piecewise-linear input).

#include <vector>

namespace shaketraj {

/// A required response spectrum: corner points, interpolated linearly in log f and log a.
struct RequiredSpectrum {
  std::vector<double> f;  ///< corner frequencies [Hz], strictly increasing, > 0
  std::vector<double> a;  ///< spectral acceleration at each corner [m/s^2], > 0
  double damping = 0.05;  ///< damping ratio of the oscillators it is stated for [-]; default 5 %

  /// The RRS at `f_hz`: linear in (log f, log a) between corners, the end values beyond them.
  double at(double f_hz) const;
  /// The RRS at each of `f_hz`.
  std::vector<double> at(const std::vector<double>& f_hz) const;
  /// Throws std::invalid_argument unless there are at least two corners, f strictly
  /// increasing and positive, every a positive and finite, and damping in (0, 1).
  void validate() const;
};

/// The corner frequencies of the AC156 spectrum [Hz]: flexible plateau from 1.3 to 8.3 Hz,
/// rigid value at 33.3 Hz and above.
inline constexpr double kAc156FlexibleLow = 1.3;
inline constexpr double kAc156FlexibleHigh = 8.3;
inline constexpr double kAc156Rigid = 33.3;

/// The horizontal RRS of ICC-ES AC156 for the design spectral acceleration `sds_g` [g] at
/// the relative height `z_over_h` [-] of the attachment in the building (0: grade, 1: roof):
/// A_FLX-H = S_DS (1 + 2 z/h), at most 1.6 S_DS, flat from 1.3 to 8.3 Hz; A_RIG-H = 0.4 S_DS
/// (1 + 2 z/h), at most 1.2 S_DS, at 33.3 Hz; linear in (log f, log a) between 8.3 and
/// 33.3 Hz. Corners (1.3, A_FLX), (8.3, A_FLX), (33.3, A_RIG), in m/s^2, 5 % damped. Throws
/// std::invalid_argument unless sds_g > 0 and z_over_h is in [0, 1].
RequiredSpectrum ac156Spectrum(double sds_g, double z_over_h);

/// Frequencies from f_lo to f_hi [Hz] equally spaced in log f, both ends included, with
/// ceil(per_octave log2(f_hi / f_lo)) intervals: at least `per_octave` points per octave
/// (a 1/6-octave grid for per_octave = 6). Throws std::invalid_argument unless
/// 0 < f_lo < f_hi and per_octave > 0.
std::vector<double> fractionalOctaveFrequencies(double f_lo, double f_hi, double per_octave);

/// Which peak response a TRS gives.
enum class SpectralOrdinate {
  Absolute,  ///< the peak absolute acceleration max |u'' + a| (what an accelerometer on the oscillator reads; the
             ///< default)
  Pseudo,    ///< the pseudo-acceleration w^2 max |u|
};
/// `absolute` or `pseudo`.
const char* toString(SpectralOrdinate o);

/// Settings of testResponseSpectrum.
struct TestSpectrumOptions {
  double damping = 0.05;                                   ///< oscillator damping ratio [-], in (0, 1); default 5 %
  SpectralOrdinate ordinate = SpectralOrdinate::Absolute;  ///< default Absolute
  /// The longest recurrence step relative to the oscillator period (ResponseSpectrumOptions,
  /// Peak::Exact); default 0.1 (the peak within 4e-4).
  double max_step_fraction = 0.1;
};

/// The TRS of samples `a` [m/s^2] at step `dt` [s] (piecewise linear between samples) at
/// the frequencies `f_hz`: one value per frequency [m/s^2]. Throws std::invalid_argument as
/// responseSpectrum does.
std::vector<double> testResponseSpectrum(const std::vector<double>& a, double dt, const std::vector<double>& f_hz,
                                         const TestSpectrumOptions& options = {});

}  // namespace shaketraj
