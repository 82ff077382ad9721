#pragma once
/// \file response_spectrum.hpp
/// Elastic response spectra of an accelerogram: peak response of damped single-degree-of-
/// freedom oscillators u'' + 2 zeta w u' + w^2 u = -a(t), computed by the exact recurrence
/// for piecewise-linear a(t) (Nigam & Jennings 1969). The recurrence matrices come from the
/// matrix exponential of the oscillator augmented with a and its slope, which is the same
/// closed form without its long formulas. Peaks are taken at the samples.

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
