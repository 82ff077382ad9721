#pragma once
/// \file random_signal.hpp
/// Band-limited random drives, the white-noise characterisation runs a lab plays before a
/// test (docs/identification.md): a flat amplitude spectrum on [f_min, f_max] with random
/// phases, nothing outside (no mean), faded in and out so that the table starts and ends at
/// rest.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shaketraj {

/// Settings of bandLimitedNoise.
struct BandLimitedNoiseOptions {
  double f_min = 0.5;      ///< lowest frequency [Hz] (> 0). Default 0.5
  double f_max = 40.0;     ///< highest frequency [Hz] (< the Nyquist frequency). Default 40
  double rms = 1.0;        ///< RMS of the signal before the fades [unit of the signal]. Default 1
  double fade = 0.5;       ///< length of the cosine fade-in and fade-out [s] (0: none). Default 0.5
  std::uint64_t seed = 1;  ///< seed of the phases (std::mt19937_64). Default 1
};

/// `n` samples at step `dt` [s] of band-limited noise. Throws std::invalid_argument for
/// n < 2, a non-positive step, or a band outside (0, 1/(2 dt)) that holds no frequency bin.
std::vector<double> bandLimitedNoise(std::size_t n, double dt, const BandLimitedNoiseOptions& options = {});

}  // namespace shaketraj
