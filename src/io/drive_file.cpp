#include "shaketraj/io/drive_file.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/yaml_node.hpp"

namespace shaketraj {

namespace {

constexpr const char* kFormat = "shaketraj-drive";
constexpr int kVersion = 1;
constexpr const char* kLayout = "interleaved float64 little-endian";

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

}  // namespace

std::uint32_t crc32(const std::string& bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : bytes) c = table[(c ^ static_cast<unsigned char>(ch)) & 0xffu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string driveCsv(const DriveSignal& d) {
  std::string out = "t,u,x_ref\n";
  char b[128];
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::snprintf(b, sizeof b, "%.12g,%.12g,%.12g\n", d.t0 + static_cast<double>(i) / d.rate_hz, d.u[i], d.x_ref[i]);
    out += b;
  }
  return out;
}

std::string driveBinary(const DriveSignal& d) {
  std::string out;
  out.reserve(d.size() * 16);
  for (std::size_t i = 0; i < d.size(); ++i) {
    putLittleEndian(out, d.u[i]);
    putLittleEndian(out, d.x_ref[i]);
  }
  return out;
}

Json driveSidecar(const DriveSignal& d, const std::string& binary, const std::string& binary_file_name) {
  Json j = Json::object();
  j.set("format", kFormat)
      .set("version", kVersion)
      .set("rate_hz", d.rate_hz)
      .set("dt_s", d.dt())
      .set("t0_s", d.t0)
      .set("samples", static_cast<unsigned long>(d.size()))
      .set("channels", Json::array().push("u").push("x_ref"))
      .set("units", Json::array().push("m").push("m"))
      .set("layout", kLayout)
      .set("file", binary_file_name)
      .set("bytes", static_cast<unsigned long>(binary.size()))
      .set("crc32", hex32(crc32(binary)));
  return j;
}

DriveSignal readDriveFile(const std::string& sidecar_path) {
  const detail::ConfigNode j = detail::ConfigNode::loadFile(sidecar_path);
  j.requireMapWithKeys({"format", "version", "rate_hz", "dt_s", "t0_s", "samples", "channels", "units", "layout",
                        "file", "bytes", "crc32"});
  if (j.string("format") != kFormat) j.child("format").fail(std::string("not a drive file: expected ") + kFormat);
  if (j.child("version").asInt() != kVersion) j.child("version").fail("unsupported version");
  if (j.string("layout") != kLayout) j.child("layout").fail(std::string("expected '") + kLayout + "'");
  DriveSignal d;
  d.rate_hz = j.number("rate_hz");
  if (!(d.rate_hz > 0)) j.child("rate_hz").fail("must be positive");
  d.t0 = j.number("t0_s");
  const double samples = j.number("samples");
  const std::filesystem::path bin =
      std::filesystem::path(sidecar_path).parent_path() / std::filesystem::path(j.string("file"));
  std::ifstream in(bin, std::ios::binary);
  if (!in) throw InputError(bin.string(), 0, "", "cannot open the drive data named by " + sidecar_path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string bytes = s.str();
  if (static_cast<double>(bytes.size()) != j.number("bytes") || static_cast<double>(bytes.size()) != 16.0 * samples)
    throw InputError(bin.string(), 0, "",
                     "has " + std::to_string(bytes.size()) + " bytes; the sidecar says " + j.child("bytes").asString() +
                         " (" + j.child("samples").asString() + " samples x 2 channels x 8 bytes)");
  if (hex32(crc32(bytes)) != j.string("crc32"))
    throw InputError(bin.string(), 0, "", "CRC-32 mismatch: the data is not what the sidecar describes");
  const auto n = bytes.size() / 16;
  d.u.resize(n);
  d.x_ref.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    d.u[i] = getLittleEndian(bytes.data() + 16 * i);
    d.x_ref[i] = getLittleEndian(bytes.data() + 16 * i + 8);
  }
  return d;
}

}  // namespace shaketraj
