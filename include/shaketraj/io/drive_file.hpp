#pragma once
/// \file drive_file.hpp
/// Drive files for a table controller: the optimal spool drive u(t) and the matching
/// displacement reference x(t) (the achieved table position of the compatible
/// trajectory), resampled at the controller rate.
///
/// Three files, written by the caller (atomically):
///  - `<name>.csv`: `t,u,x_ref` (s, m, m), one row per controller sample;
///  - `<name>.f64`: raw little-endian IEEE-754 float64, interleaved per sample
///    `u[0], x_ref[0], u[1], x_ref[1], ...` (no header);
///  - `<name>.json`: the sidecar: `format` ("shaketraj-drive"), `version` (1), `rate_hz`,
///    `dt_s`, `t0_s`, `samples` (per channel), `channels` (["u", "x_ref"]), `units`
///    (["m", "m"]), `layout` ("interleaved float64 little-endian"), `file` (the .f64 name),
///    `bytes`, `crc32` (of the .f64 bytes, IEEE 802.3 polynomial as zlib's crc32, hex).
///
/// Resampling: cubic Hermite on the solution grid with the slopes of local parabolas
/// (centred inside, one-sided at the ends), exact for quadratics; the solution grid (1 ms by default) is finer than
/// any controller's need, so the resampling error is far below the trajectory's accuracy.

#include <cstdint>
#include <string>
#include <vector>

#include "shaketraj/io/json.hpp"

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

/// The CSV text (`t,u,x_ref`, 12 significant digits).
std::string driveCsv(const DriveSignal& d);
/// The raw little-endian float64 bytes, interleaved u, x_ref.
std::string driveBinary(const DriveSignal& d);
/// The sidecar for `binary` stored as `binary_file_name`.
Json driveSidecar(const DriveSignal& d, const std::string& binary, const std::string& binary_file_name);

/// Reads a drive file back from its sidecar (the .f64 beside it), checking the format,
/// the byte count and the CRC; any mismatch is an InputError naming the file.
DriveSignal readDriveFile(const std::string& sidecar_path);

/// CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of `bytes`.
std::uint32_t crc32(const std::string& bytes);

}  // namespace shaketraj
