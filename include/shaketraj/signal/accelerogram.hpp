#pragma once
/// \file accelerogram.hpp
/// A uniformly sampled ground acceleration (an accelerogram), the input of every seismic
/// computation. The readers of io/record.hpp fill it from files.

#include <cstddef>
#include <string>
#include <vector>

namespace shaketraj {

/// Standard gravity [m/s^2], the factor of records given in g.
inline constexpr double kStandardGravity = 9.80665;

/// A uniformly sampled ground acceleration, SI units.
struct Accelerogram {
  std::vector<double> a;    ///< ground acceleration samples [m/s^2], a[i] at t0 + i*dt
  double dt = 0.0;          ///< sampling step [s]
  double t0 = 0.0;          ///< time of the first sample [s] (the window start when windowed)
  std::string source;       ///< file it was read from (or the origin of generated data)
  std::string description;  ///< free text: event, station, component (AT2 line 2), or column name

  /// Number of samples.
  std::size_t size() const { return a.size(); }
  /// Time of the last sample [s].
  double endTime() const { return a.empty() ? t0 : t0 + dt * static_cast<double>(a.size() - 1); }
};

/// The samples of `record` with t_begin <= t <= t_end (record time; a window end that falls
/// on a sample up to rounding keeps it). Throws std::invalid_argument, with a message that
/// gives both spans, when t_end <= t_begin, the window is not inside the record, or it holds
/// fewer than two samples.
Accelerogram windowOf(const Accelerogram& record, double t_begin, double t_end);

}  // namespace shaketraj
