#pragma once
/// \file drive_signal.hpp
/// A drive for a table controller: the spool drive u(t) and the matching displacement
/// reference at the controller rate, resampled from a solution grid. io/drive_file.hpp
/// writes and reads it; control/fixed_rate.hpp plays it.
///
/// Resampling: cubic Hermite on the solution grid with the slopes of local parabolas
/// (centred inside, one-sided at the ends), exact for quadratics; the solution grid (1 ms by
/// default) is finer than any controller's need, so the resampling error is far below the
/// trajectory's accuracy.

#include <cstddef>
#include <vector>

namespace shaketraj {

/// A drive signal at a fixed rate.
struct DriveSignal {
  double rate_hz = 0.0;       ///< controller rate
  double t0 = 0.0;            ///< time of the first sample [s] (record time)
  std::vector<double> u;      ///< spool drive [m]
  std::vector<double> x_ref;  ///< table displacement reference [m]
  /// Number of samples per channel.
  std::size_t size() const { return u.size(); }
  /// Sample period [s].
  double dt() const { return 1.0 / rate_hz; }
};

/// Resamples (t, u, x) (a solution grid, t increasing, at least two points) at `rate_hz`
/// from t.front() up to t.back(); `t_offset` is added to the sample times (record time).
/// Throws std::invalid_argument for a non-positive rate or mismatched sizes.
DriveSignal resampleDrive(const std::vector<double>& t, const std::vector<double>& u, const std::vector<double>& x,
                          double rate_hz, double t_offset = 0.0);

}  // namespace shaketraj
