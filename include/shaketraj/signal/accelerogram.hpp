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

/// Ground at rest around a window of a record (docs/config.md, `ends:`): what a solve plays
/// so that the table starts and ends at rest.
struct RestEnds {
  /// Ground at rest before the window [s], default 2: the lead-in holds the taper and lets
  /// the anti-causal start of the eq. 13 motion decay to rest.
  double lead_in = 2.0;
  /// Ground at rest after the window [s], default 12: the time the eq. 13 motion of the
  /// shipped weights (0.1 Hz corner) takes to return from its drift to within 0.1 mm of rest.
  double settle = 12.0;
  /// Cosine taper [s], default 1: where the window cuts the record mid-motion, the record's
  /// own samples beyond the window edge are faded in (before it) and out (after it) over this
  /// long, inside the lead-in and the settle; shortened to what the record and they hold.
  double taper = 1.0;
  /// Throws std::invalid_argument unless every length is finite and >= 0.
  void validate() const;
};

/// The record over [t_begin, t_end] with `ends` around it, on the record's own sampling grid:
/// zeros for at least ends.lead_in before t_begin and ends.settle after t_end (rounded up to
/// whole samples), and over the taper lengths next to the window the record's samples times
/// a half cosine (1 at the window edge, 0 at the taper's far end). Inside the window the
/// samples are the record's. t0 of the result is the start of the lead-in. Throws
/// std::invalid_argument as windowOf does, or for invalid ends.
Accelerogram windowAtRest(const Accelerogram& record, double t_begin, double t_end, const RestEnds& ends);

}  // namespace shaketraj
