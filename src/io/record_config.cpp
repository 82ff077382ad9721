#include "io/record_config.hpp"

#include <cmath>
#include <filesystem>

namespace shaketraj::detail {

std::string resolveAgainstConfig(const std::string& path, const std::string& config_file) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || config_file.empty()) return path;
  const std::filesystem::path dir = std::filesystem::path(config_file).parent_path();
  if (dir.empty()) return path;
  const std::string beside = (dir / p).lexically_normal().string();
  // A config written for the working directory (paths from the project root, as in the
  // issue examples) keeps working from wherever it is stored.
  std::error_code ec;
  if (!std::filesystem::exists(beside, ec) && std::filesystem::exists(p, ec)) return path;
  return beside;
}

RecordSpec parseRecordSpec(const ConfigNode& node) { return parseRecordSpec(node, {}); }

RecordSpec parseRecordSpec(const ConfigNode& node, const std::vector<const char*>& extra_keys) {
  std::vector<const char*> keys = {"path", "format", "units", "scale", "window", "dt", "max_bytes"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  node.requireMapWithKeys(keys);
  RecordSpec spec;
  spec.path = resolveAgainstConfig(node.string("path"), node.file());
  if (node.has("format")) {
    const ConfigNode f = node.child("format");
    const auto fmt = parseRecordFormat(f.asString());
    if (!fmt) f.fail("unknown format '" + f.asString() + "'; expected one of: auto, csv, at2, column");
    spec.format = *fmt;
  }
  if (node.has("units")) {
    const ConfigNode u = node.child("units");
    const auto units = parseAccelUnits(u.asString());
    if (!units) u.fail("unknown units '" + u.asString() + "'; expected one of: g, m/s^2, cm/s^2");
    spec.units = *units;
  }
  if (node.has("scale")) {
    const ConfigNode s = node.child("scale");
    spec.scale = s.asNumber();
    if (spec.scale == 0.0) s.fail("the scale factor must be nonzero");
  }
  if (node.has("window")) {
    const ConfigNode w = node.child("window");
    if (!w.isSequence() || w.size() != 2) w.fail("expected [t_begin, t_end] in seconds");
    const double t0 = w.at(0).asNumber(), t1 = w.at(1).asNumber();
    if (!(t1 > t0)) w.fail("the window end must be after its start");
    spec.window = std::array<double, 2>{t0, t1};
  }
  if (node.has("dt")) {
    const ConfigNode d = node.child("dt");
    spec.dt = d.asNumber();
    if (!(*spec.dt > 0.0)) d.fail("dt must be positive [s]");
  }
  if (node.has("max_bytes")) {
    const ConfigNode m = node.child("max_bytes");
    const double v = m.asNumber();
    // Whole bytes, at least one, and exactly representable (2^53).
    constexpr double kLargest = 9007199254740992.0;
    if (!(v >= 1.0) || v != std::floor(v) || v > kLargest) m.fail("expected a whole number of bytes >= 1");
    spec.max_bytes = static_cast<std::uint64_t>(v);
  }
  return spec;
}

}  // namespace shaketraj::detail
