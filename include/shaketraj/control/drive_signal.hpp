#pragma once
/// \file drive_signal.hpp
/// A drive for a table controller at the controller rate, resampled from a solution grid:
/// the spool drive u(t), the same command in the controller's units (volts, percent or
/// milliamperes: DriveScaling), and the reference channels of the desired table motion
/// (paper eq. 13: x_d, v_d, a_c; the motion asked for, not the one achieved).
/// io/drive_file.hpp writes and reads it; control/fixed_rate.hpp plays it.
///
/// Resampling: cubic Hermite on the solution grid with the slopes of local parabolas
/// (centred inside, one-sided at the ends), exact for quadratics; the solution grid (1 ms by
/// default) is finer than any controller's need, so the resampling error is far below the
/// trajectory's accuracy.

#include <cstddef>
#include <vector>

namespace shaketraj {

/// The unit of the command channel.
enum class CommandUnit {
  Metre,        ///< the spool position itself [m]
  Volt,         ///< a servo-valve voltage command [V] (the default: +-10 V is the usual full scale)
  Percent,      ///< percent of the valve's rated opening [%]
  MilliAmpere,  ///< a servo-valve current command [mA] (e.g. +-10 mA, +-40 mA, or 4-20 mA with an offset)
};

/// The unit's symbol as written in the files: `m`, `V`, `%`, `mA`.
const char* unitSymbol(CommandUnit unit);

/// The command in controller units: `offset + full_scale * u / u_max` (Metre: u itself).
struct DriveScaling {
  CommandUnit unit = CommandUnit::Volt;  ///< default volts
  /// The command at u = +u_max, in `unit` (-full_scale + 2 offset at -u_max). Default 10 (V);
  /// 100 is the natural value for percent; for mA the valve's rated current.
  double full_scale = 10.0;
  double offset = 0.0;  ///< the command at u = 0, in `unit` (12 mA for a 4-20 mA loop); default 0
  /// The spool opening that maps to full scale [m]: the valve's rated opening, usually the
  /// table's u_max. Must be positive unless `unit` is Metre.
  double u_max = 0.0;

  /// The command for a spool position u [m].
  double command(double u) const { return unit == CommandUnit::Metre ? u : offset + full_scale * u / u_max; }
  /// The spool position [m] for a command.
  double spool(double command) const {
    return unit == CommandUnit::Metre ? command : (command - offset) * u_max / full_scale;
  }
};

/// A drive signal at a fixed rate. Every channel has size() samples.
struct DriveSignal {
  double rate_hz = 0.0;         ///< controller rate
  double t0 = 0.0;              ///< time of the first sample [s] (record time)
  DriveScaling scaling;         ///< how `command` is made from `u`
  std::vector<double> command;  ///< the spool drive in controller units (scaling.unit)
  std::vector<double> u;        ///< spool drive [m]
  std::vector<double> x_ref;    ///< desired table displacement [m] (x_d of eq. 13)
  std::vector<double> v_ref;    ///< desired table velocity [m/s] (v_d)
  std::vector<double> a_ref;    ///< desired table acceleration [m/s^2] (a_c)
  /// Number of samples per channel.
  std::size_t size() const { return u.size(); }
  /// Sample period [s].
  double dt() const { return 1.0 / rate_hz; }
};

/// The channels of a drive on a solution grid.
struct DriveSource {
  std::vector<double> t;      ///< solution grid [s], increasing, at least two points
  std::vector<double> u;      ///< spool drive [m]
  std::vector<double> x_ref;  ///< desired table displacement [m]
  std::vector<double> v_ref;  ///< desired table velocity [m/s]
  std::vector<double> a_ref;  ///< desired table acceleration [m/s^2]
};

/// Resamples `source` at `rate_hz` from t.front() up to t.back(); `t_offset` is added to the
/// sample times (record time); the command is `scaling.command(u)`. Throws
/// std::invalid_argument for a non-positive rate, mismatched sizes, or a scaling with
/// u_max <= 0 or full_scale == 0 in a unit other than Metre.
DriveSignal resampleDrive(const DriveSource& source, double rate_hz, double t_offset = 0.0,
                          const DriveScaling& scaling = {CommandUnit::Metre, 1.0, 0.0, 0.0});

}  // namespace shaketraj
