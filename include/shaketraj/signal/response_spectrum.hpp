#pragma once
/// \file response_spectrum.hpp
/// Elastic response spectra of an accelerogram: peak response of damped single-degree-of-
/// freedom oscillators u'' + 2 zeta w u' + w^2 u = -a(t), computed by the exact recurrence
/// for piecewise-linear a(t) (Nigam & Jennings 1969). The recurrence matrices come from the
/// matrix exponential of the oscillator augmented with a and its slope, which is the same
/// closed form without its long formulas.
///
/// The peak of an oscillator falls between samples: on a record sampled at 0.02 s a 0.05 s
/// oscillator has 2.5 samples per cycle, and a peak taken at the samples can be as much as
/// 1 - cos(pi dt / T) = 69 % low. By default (ResponseSpectrumOptions::Peak::Exact) a record
/// step longer than `max_step_fraction` T is divided into equal sub-steps of the same
/// piecewise-linear input (the recurrence is exact at any step), and on every sub-step where
/// the response turns, the peak is that of the cubic Hermite interpolant of the exact end
/// values and slopes (relative error at most (2 pi max_step_fraction)^4 / 384, 4e-4 at the
/// default 0.1). `Peak::Samples` takes the peaks at the record's samples only.

#include <string>
#include <vector>

#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// Periods and damping of a response spectrum.
struct ResponseSpectrumOptions {
  double damping = 0.05;     ///< damping ratio zeta of every oscillator [-] (5 %, the design-code convention)
  double period_min = 0.02;  ///< shortest period [s] (PSA there is close to the PGA)
  double period_max = 10.0;  ///< longest period [s]
  int count = 200;           ///< number of periods, logarithmically spaced
  /// Explicit periods [s]; when non-empty they replace period_min/period_max/count.
  std::vector<double> periods;

  /// Where the peak response is looked for.
  enum class Peak {
    Exact,    ///< between samples too: sub-steps and the turning points of each step (the default)
    Samples,  ///< at the record's samples only (low at periods below about 10 dt)
  };
  Peak peak = Peak::Exact;  ///< default Exact
  /// With Peak::Exact, the longest step of the recurrence relative to the oscillator period
  /// [-]: a record step dt > max_step_fraction T is divided into ceil(dt / (max_step_fraction
  /// T)) sub-steps. Default 0.1 (PSA within 4e-4 of the exact peak); must be in (0, 1].
  double max_step_fraction = 0.1;
};

/// Peak responses per period (SI units).
struct ResponseSpectrum {
  double damping = 0.05;       ///< damping ratio used
  std::vector<double> period;  ///< oscillator periods [s]
  std::vector<double> sd;      ///< spectral displacement max |u| [m]
  std::vector<double> psv;     ///< pseudo-velocity w SD [m/s]
  std::vector<double> psa;     ///< pseudo-acceleration w^2 SD [m/s^2]
  std::vector<double> sa;      ///< peak absolute acceleration max |u'' + a| [m/s^2]
};

/// `count` periods from `period_min` to `period_max`, equally spaced in log(T).
std::vector<double> logSpacedPeriods(double period_min, double period_max, int count);

/// Response spectrum of uniformly sampled ground acceleration `a` [m/s^2] at step `dt` [s].
/// Throws std::invalid_argument for bad options (damping outside [0, 1), periods <= 0).
ResponseSpectrum responseSpectrum(const std::vector<double>& a, double dt, const ResponseSpectrumOptions& options = {});

/// Same, for a record.
inline ResponseSpectrum responseSpectrum(const Accelerogram& record, const ResponseSpectrumOptions& options = {}) {
  return responseSpectrum(record.a, record.dt, options);
}

/// CSV text: `period_s,psa_m_s2,psv_m_s,sd_m` of one spectrum, or, with `other`,
/// `period_s,psa_a_m_s2,psa_ac_m_s2` of two on the same periods.
std::string spectrumCsv(const ResponseSpectrum& s, const ResponseSpectrum* other = nullptr);

}  // namespace shaketraj
