#pragma once
/// \file drive_file.hpp
/// Drive files for a table controller (version 2): the spool command in the controller's
/// units, the spool position, and the reference channels of the desired table motion
/// (x_ref, v_ref, a_ref: x_d, v_d, a_c of paper eq. 13, not the achieved motion),
/// resampled at the controller rate (control/drive_signal.hpp).
///
/// Three files, written by the caller (atomically):
///  - `<name>.csv`: `t_s,command_<unit>,u_m,x_ref_m,v_ref_m_s,a_ref_m_s2`, one row per
///    controller sample; `<unit>` is `V`, `percent`, `mA` or `m`;
///  - `<name>.f64`: raw little-endian IEEE-754 float64, interleaved per sample
///    `command, u, x_ref, v_ref, a_ref` (no header);
///  - `<name>.json`: the sidecar: `format` ("shaketraj-drive"), `version` (2), `rate_hz`,
///    `dt_s`, `t0_s`, `samples` (per channel), `channels` (["command", "u", "x_ref",
///    "v_ref", "a_ref"]), `units` (e.g. ["V", "m", "m", "m/s", "m/s^2"]), `scaling`
///    (`unit`, `full_scale`, `offset`, `u_max_m`, `formula`: how the command is made from
///    u), `references` (what x_ref, v_ref, a_ref are), `layout` ("interleaved float64
///    little-endian"), `file` (the .f64 name), `bytes`, `crc32` (of the .f64 bytes, zlib's
///    crc32, hex).

#include <cstdint>
#include <string>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/json.hpp"

namespace shaketraj {

struct SeismicResult;  // problems/seismic.hpp

/// The drive of a solved window: the spool u (with a spool lag, its command,
/// SeismicResult::command), and the desired x_d, v_d, a_c as references, at `rate_hz`, in
/// record time (`t_begin` is the window's start).
DriveSignal seismicDrive(const SeismicResult& result, double rate_hz, double t_begin, const DriveScaling& scaling);

/// The CSV text (header as above, 12 significant digits).
std::string driveCsv(const DriveSignal& d);
/// The raw little-endian float64 bytes, interleaved command, u, x_ref, v_ref, a_ref.
std::string driveBinary(const DriveSignal& d);
/// The sidecar for `binary` stored as `binary_file_name`.
Json driveSidecar(const DriveSignal& d, const std::string& binary, const std::string& binary_file_name);

/// Writes the three drive files of `d`, each atomically: the CSV at `csv_path`, the raw
/// float64 at `binary_path` and its sidecar at `sidecar_path` (naming the binary by its file
/// name, as it lies beside it).
void writeDriveFiles(const DriveSignal& d, const std::string& csv_path, const std::string& binary_path,
                     const std::string& sidecar_path);

/// Reads a drive file back from its sidecar (the .f64 beside it), checking the format,
/// the version, the channels, the byte count and the CRC; any mismatch is an InputError
/// naming the file.
DriveSignal readDriveFile(const std::string& sidecar_path);

/// CRC-32 (IEEE 802.3, reflected) of `bytes`: zlib's crc32.
std::uint32_t crc32(const std::string& bytes);

/// Parses a command unit name: `V` (or `volt`), `%` (or `percent`), `mA`, `m`;
/// case-sensitive symbols, names case-insensitive. False for anything else.
bool parseCommandUnit(const std::string& name, CommandUnit& unit);

}  // namespace shaketraj
