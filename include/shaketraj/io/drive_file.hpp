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
/// The signal itself, and its resampling from a solution grid, are control/drive_signal.hpp.

#include <cstdint>
#include <string>
#include <vector>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/json.hpp"

namespace shaketraj {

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
