#pragma once
/// \file record.hpp
/// Ground-motion records (accelerograms) read from the formats laboratories use:
/// PEER NGA `.AT2`, CSV with a header, and plain whitespace-separated text.
/// Everything returned is in SI units (m/s^2, s); every malformed input raises an
/// InputError that names the file and the line.
///
/// Input is bounded: a path that is not a regular file (a device, a FIFO, a directory) is
/// refused before it is opened, a file above `RecordSpec::max_bytes` is refused with its
/// size, and the readers take the file a block and a line at a time, stopping at the first
/// line that cannot be a record line (a control byte, a line longer than
/// `RecordReadOptions::max_line_length`, a value that is not a number): a binary file is an
/// error after its first block (64 KiB).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/errors.hpp"
#include "shaketraj/signal/accelerogram.hpp"

namespace shaketraj {

/// File layouts understood by the readers.
enum class RecordFormat {
  Auto,    ///< from the file name: `.at2` -> At2, `.csv` -> Csv, anything else -> Column
  Csv,     ///< comma-separated with a header row: a time column and an acceleration column
  At2,     ///< PEER NGA `.AT2`: 4 header lines (NGA-West2 `NPTS=, DT=` or older `n dt NPTS, DT`)
  Column,  ///< whitespace-separated text: one column (acceleration, `dt` required) or two (time, acceleration)
};

/// Units of the acceleration values in a file.
enum class AccelUnits {
  G,        ///< standard gravity, 9.80665 m/s^2
  MPerS2,   ///< m/s^2
  CmPerS2,  ///< cm/s^2 (gal)
};

/// Factor from the given units to m/s^2.
double toMetersPerSecondSquared(AccelUnits units);

/// Parses a units name: `g`; `m/s^2`, `m/s2`, `m/s/s`, `mps2`, `ms^-2`; `cm/s^2`, `cm/s2`, `cm/s/s`, `gal`,
/// `cmps2`, `cms^-2` (case-insensitive). Returns nullopt for anything else. CSV column names
/// carry them after an underscore or in brackets: `accel_g`, `accel_m_s2`, `accel_cm_s2`,
/// `acc [g]`, `a [cm/s^2]`, `a (m/s2)`.
std::optional<AccelUnits> parseAccelUnits(const std::string& name);

/// A record whose PGA is outside these bounds was probably read in the wrong units.
struct RecordPlausibility {
  double max_pga_g = 5.0;   ///< above this PGA [g] (the largest recorded are about 3 to 4 g); default 5
  double min_pga_g = 1e-4;  ///< below this PGA [g] (below the noise of strong-motion instruments); default 1e-4
};

/// A warning naming the record's file and its PGA when it is outside `limits` (the units
/// may be wrong); empty when the PGA is plausible. The CLI prints it; nothing stops.
std::string recordUnitsWarning(const Accelerogram& record, const RecordPlausibility& limits = {});

/// Parses a format name: `auto`, `csv`, `at2`, `column`. Returns nullopt for anything else.
std::optional<RecordFormat> parseRecordFormat(const std::string& name);

/// Default largest record file [bytes]: 1 GiB (El Centro at 0.02 s in CSV is 60 kB; a
/// day of 200 Hz samples about 0.3 GB).
inline constexpr std::uint64_t kDefaultMaxRecordBytes = std::uint64_t{1} << 30;

/// What to read and how: the `record:` block of a configuration.
struct RecordSpec {
  std::string path;                                  ///< the file (relative paths are the caller's business)
  RecordFormat format = RecordFormat::Auto;          ///< layout; Auto decides by the file extension
  std::optional<AccelUnits> units;                   ///< units of the values; when absent, from the file header
  double scale = 1.0;                                ///< factor applied after the unit conversion [-]
  std::optional<std::array<double, 2>> window;       ///< keep only samples with t0 <= t <= t1 [s] (record time)
  std::optional<double> dt;                          ///< sampling step [s]; required for one-column text
  std::uint64_t max_bytes = kDefaultMaxRecordBytes;  ///< larger files are refused [bytes]; default 1 GiB
};

/// Tolerances of the readers.
struct RecordReadOptions {
  /// Largest accepted deviation of a time step from the mean step, relative to the mean step.
  /// Times printed with a few decimals deviate by ~1e-12; a dropped or repeated sample by 1.
  double time_step_tolerance = 1e-6;
  /// Longest line accepted [characters]; a longer one is not a record line (PEER and CSV
  /// lines are under 200). Default 65536.
  std::size_t max_line_length = 65536;
};

/// Checks that `path` is a regular file of at most `max_bytes` bytes, without opening it,
/// and returns its size; otherwise an InputError naming the file (what it is instead, or its
/// size and the limit).
std::uintmax_t checkRecordFile(const std::string& path, std::uint64_t max_bytes = kDefaultMaxRecordBytes);

/// Reads the record described by `spec` from its file (checked by checkRecordFile first).
Accelerogram readRecord(const RecordSpec& spec, const RecordReadOptions& options = {});

/// Parses record text; `spec.path` names it in messages and decides the format when Auto.
Accelerogram parseRecordText(const std::string& text, const RecordSpec& spec, const RecordReadOptions& options = {});

/// windowOf (signal/accelerogram.hpp) with its errors as an InputError naming `origin` and
/// the key `window`.
Accelerogram applyWindow(const Accelerogram& record, double t_begin, double t_end, const std::string& origin);

/// The record as CSV text with header `time_s,accel_g` (readable back by the CSV reader),
/// values with 10 significant digits; `comment` lines, if any, are written first after `# `.
std::string recordToCsv(const Accelerogram& record, const std::string& comment = {});

}  // namespace shaketraj
