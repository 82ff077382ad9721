#include "shaketraj/io/drive_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "io/yaml_node.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/problems/seismic.hpp"

namespace shaketraj {

namespace {

constexpr const char* kFormat = "shaketraj-drive";
constexpr int kVersion = 2;
constexpr const char* kLayout = "interleaved float64 little-endian";
constexpr const char* kChannels[] = {"command", "u", "x_ref", "v_ref", "a_ref"};
constexpr std::size_t kChannelCount = std::size(kChannels);
constexpr const char* kReferences = "desired table motion of paper eq. 13: x_ref = x_d, v_ref = v_d, a_ref = a_c";

void putLittleEndian(std::string& out, double v) {
  std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) {
    out.push_back(static_cast<char>(bits & 0xffu));
    bits >>= 8;
  }
}

double getLittleEndian(const char* p) {
  std::uint64_t bits = 0;
  for (int i = 7; i >= 0; --i) bits = (bits << 8) | static_cast<unsigned char>(p[i]);
  return std::bit_cast<double>(bits);
}

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}

/// The command column's name in the CSV: letters only.
std::string commandColumn(CommandUnit unit) {
  return unit == CommandUnit::Percent ? "command_percent" : std::string("command_") + unitSymbol(unit);
}

/// The channels of a signal, in file order.
std::array<const std::vector<double>*, kChannelCount> channelsOf(const DriveSignal& d) {
  return {&d.command, &d.u, &d.x_ref, &d.v_ref, &d.a_ref};
}

}  // namespace

std::uint32_t crc32(const std::string& bytes) {
  // zlib's crc32 takes a uInt length: the bytes go in chunks that fit.
  constexpr std::size_t kChunk = std::size_t{1} << 30;
  uLong c = ::crc32(0L, Z_NULL, 0);
  for (std::size_t pos = 0; pos < bytes.size(); pos += kChunk) {
    const std::size_t n = std::min(kChunk, bytes.size() - pos);
    c = ::crc32(c, reinterpret_cast<const Bytef*>(bytes.data() + pos), static_cast<uInt>(n));
  }
  return static_cast<std::uint32_t>(c);
}

bool parseCommandUnit(const std::string& name, CommandUnit& unit) {
  std::string n;
  for (char c : name) n.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (name == "V" || n == "volt" || n == "volts")
    unit = CommandUnit::Volt;
  else if (name == "%" || n == "percent")
    unit = CommandUnit::Percent;
  else if (name == "mA" || n == "milliampere" || n == "milliamperes")
    unit = CommandUnit::MilliAmpere;
  else if (name == "m" || n == "metre" || n == "meter")
    unit = CommandUnit::Metre;
  else
    return false;
  return true;
}

DriveSignal seismicDrive(const SeismicResult& r, double rate_hz, double t_begin, const DriveScaling& scaling) {
  const auto& sol = r.solution;
  DriveSource src;
  src.t = sol.t;
  // the drive is the spool's command: with a spool lag the command, else the spool itself
  const bool lag = !r.command.empty();
  for (std::size_t i = 0; i < sol.t.size(); ++i) {
    src.u.push_back(lag ? r.command[i] : sol.u[i](0));
    src.x_ref.push_back(sol.x_desired[i](0));
    src.v_ref.push_back(sol.x_desired[i](1));
    src.a_ref.push_back(r.accel_desired[i]);
  }
  return resampleDrive(src, rate_hz, t_begin, scaling);
}

std::string driveCsv(const DriveSignal& d) {
  std::string out = "t_s," + commandColumn(d.scaling.unit) + ",u_m,x_ref_m,v_ref_m_s,a_ref_m_s2\n";
  char b[256];
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::snprintf(b, sizeof b, "%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", d.t0 + static_cast<double>(i) / d.rate_hz,
                  d.command[i], d.u[i], d.x_ref[i], d.v_ref[i], d.a_ref[i]);
    out += b;
  }
  return out;
}

std::string driveBinary(const DriveSignal& d) {
  std::string out;
  out.reserve(d.size() * 8 * kChannelCount);
  const auto ch = channelsOf(d);
  for (const std::vector<double>* c : ch)
    if (c->size() != d.size())
      throw std::invalid_argument("driveBinary: every channel needs " + std::to_string(d.size()) +
                                  " samples (the spool drive's), one has " + std::to_string(c->size()));
  for (std::size_t i = 0; i < d.size(); ++i)
    for (const std::vector<double>* c : ch) putLittleEndian(out, (*c)[i]);
  return out;
}

void writeDriveFiles(const DriveSignal& d, const std::string& csv_path, const std::string& binary_path,
                     const std::string& sidecar_path) {
  const std::string bin = driveBinary(d);
  writeFileAtomically(csv_path, driveCsv(d));
  writeFileAtomically(binary_path, bin);
  writeFileAtomically(sidecar_path,
                      driveSidecar(d, bin, std::filesystem::path(binary_path).filename().string()).dump());
}

Json driveSidecar(const DriveSignal& d, const std::string& binary, const std::string& binary_file_name) {
  Json channels = Json::array(), units = Json::array();
  for (const char* c : kChannels) channels.push(c);
  for (const char* u : {unitSymbol(d.scaling.unit), "m", "m", "m/s", "m/s^2"}) units.push(u);
  Json scaling = Json::object();
  scaling.set("unit", unitSymbol(d.scaling.unit));
  if (d.scaling.unit == CommandUnit::Metre) {
    scaling.set("formula", "command = u");
  } else {
    scaling.set("full_scale", d.scaling.full_scale)
        .set("offset", d.scaling.offset)
        .set("u_max_m", d.scaling.u_max)
        .set("formula", "command = offset + full_scale * u / u_max_m");
  }
  Json j = Json::object();
  j.set("format", kFormat)
      .set("version", kVersion)
      .set("rate_hz", d.rate_hz)
      .set("dt_s", d.dt())
      .set("t0_s", d.t0)
      .set("samples", static_cast<unsigned long>(d.size()))
      .set("channels", std::move(channels))
      .set("units", std::move(units))
      .set("scaling", std::move(scaling))
      .set("references", kReferences)
      .set("layout", kLayout)
      .set("file", binary_file_name)
      .set("bytes", static_cast<unsigned long>(binary.size()))
      .set("crc32", hex32(crc32(binary)));
  return j;
}

DriveSignal readDriveFile(const std::string& sidecar_path) {
  const detail::ConfigNode j = detail::ConfigNode::loadFile(sidecar_path);
  j.requireMapWithKeys({"format", "version", "rate_hz", "dt_s", "t0_s", "samples", "channels", "units", "scaling",
                        "references", "layout", "file", "bytes", "crc32"});
  if (j.string("format") != kFormat) j.child("format").fail(std::string("not a drive file: expected ") + kFormat);
  if (j.child("version").asInt() != kVersion)
    j.child("version").fail("unsupported version " + j.child("version").asString() + ": this reader reads version " +
                            std::to_string(kVersion) + " (write the drive again with shaketraj solve)");
  if (j.string("layout") != kLayout) j.child("layout").fail(std::string("expected '") + kLayout + "'");
  const detail::ConfigNode ch = j.child("channels");
  if (!ch.isSequence() || ch.size() != kChannelCount) ch.fail("expected the channels command, u, x_ref, v_ref, a_ref");
  for (std::size_t i = 0; i < kChannelCount; ++i)
    if (ch.at(i).asString() != kChannels[i]) ch.at(i).fail(std::string("expected '") + kChannels[i] + "'");
  DriveSignal d;
  d.rate_hz = j.number("rate_hz");
  if (!(d.rate_hz > 0)) j.child("rate_hz").fail("must be positive");
  d.t0 = j.number("t0_s");
  const detail::ConfigNode sc = j.child("scaling");
  sc.requireMapWithKeys({"unit", "full_scale", "offset", "u_max_m", "formula"});
  if (!parseCommandUnit(sc.string("unit"), d.scaling.unit)) sc.child("unit").fail("expected V, %, mA or m");
  if (d.scaling.unit != CommandUnit::Metre) {
    d.scaling.full_scale = sc.number("full_scale");
    d.scaling.offset = sc.number("offset");
    d.scaling.u_max = sc.number("u_max_m");
    if (!(d.scaling.u_max > 0.0) || d.scaling.full_scale == 0.0) sc.fail("needs u_max_m > 0 and a nonzero full_scale");
  }
  const double samples = j.number("samples");
  const std::filesystem::path bin =
      std::filesystem::path(sidecar_path).parent_path() / std::filesystem::path(j.string("file"));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(bin, ec))
    throw InputError(bin.string(), 0, "", "not a regular file: the drive data named by " + sidecar_path);
  std::ifstream in(bin, std::ios::binary);
  if (!in) throw InputError(bin.string(), 0, "", "cannot open the drive data named by " + sidecar_path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string bytes = s.str();
  const double record_bytes = 8.0 * static_cast<double>(kChannelCount);
  if (static_cast<double>(bytes.size()) != j.number("bytes") ||
      static_cast<double>(bytes.size()) != record_bytes * samples)
    throw InputError(bin.string(), 0, "",
                     "has " + std::to_string(bytes.size()) + " bytes; the sidecar says " + j.child("bytes").asString() +
                         " (" + j.child("samples").asString() + " samples x " + std::to_string(kChannelCount) +
                         " channels x 8 bytes)");
  if (hex32(crc32(bytes)) != j.string("crc32"))
    throw InputError(bin.string(), 0, "", "CRC-32 mismatch: the data is not what the sidecar describes");
  const std::size_t n = bytes.size() / (8 * kChannelCount);
  const std::array<std::vector<double>*, kChannelCount> out = {&d.command, &d.u, &d.x_ref, &d.v_ref, &d.a_ref};
  for (std::vector<double>* c : out) c->resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < kChannelCount; ++c)
      (*out[c])[i] = getLittleEndian(bytes.data() + 8 * (kChannelCount * i + c));
  return d;
}

}  // namespace shaketraj
