#pragma once
/// \file synthetic.hpp
/// Synthetic accelerograms: Clough-Penzien filtered white noise (a Kanai-Tajimi ground
/// filter followed by a high-pass that removes the non-physical low-frequency content),
/// uniformly modulated by a trapezoidal-exponential envelope (Jennings, Housner & Tsai
/// 1968) and scaled to a target PGA. Deterministic: the noise comes from std::mt19937_64 with
/// a fixed seed through our own Box-Muller transform (std::normal_distribution is not
/// specified bit for bit, so it would differ between standard libraries).

#include <cstdint>
#include <numbers>

#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// Parameters of the generator (SI units; frequencies in rad/s).
struct SyntheticRecordOptions {
  double duration = 20.0;                            ///< record length [s]
  double dt = 0.01;                                  ///< sampling step [s]
  std::uint64_t seed = 19400519;                     ///< seed of std::mt19937_64
  double target_pga = 0.3 * kStandardGravity;        ///< PGA the record is scaled to [m/s^2]
  double ground_frequency = 5.0 * std::numbers::pi;  ///< Kanai-Tajimi w_g [rad/s] (2.5 Hz, firm soil)
  double ground_damping = 0.6;                       ///< Kanai-Tajimi zeta_g [-]
  /// Clough-Penzien high-pass w_f [rad/s] (0.25 Hz, a tenth of w_g: keeps the peak table
  /// displacement of a 0.3 g record near 0.1 m, inside a medium table's stroke).
  double filter_frequency = 0.5 * std::numbers::pi;
  double filter_damping = 0.6;  ///< Clough-Penzien zeta_f [-]; filter_frequency 0 gives pure Kanai-Tajimi
  double rise_time = 2.0;       ///< envelope (t/t1)^2 up to t1 [s]
  double strong_end = 8.0;      ///< envelope 1 from t1 to t2 [s]
  double decay_rate = 0.35;     ///< envelope exp(-c (t - t2)) after t2 [1/s]
};

/// Generates a synthetic record (t0 = 0, `duration/dt + 1` samples). Throws
/// std::invalid_argument for inconsistent options.
Accelerogram synthesizeRecord(const SyntheticRecordOptions& options = {});

}  // namespace shaketraj
