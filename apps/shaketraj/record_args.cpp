#include "record_args.hpp"

#include <cstdio>

namespace shaketraj::cli {

void warnAboutUnits(const Accelerogram& record) {
  const std::string w = recordUnitsWarning(record);
  if (!w.empty()) std::fprintf(stderr, "shaketraj: warning: %s\n", w.c_str());
}

void RecordArgs::add(CLI::App* cmd) {
  cmd->add_option("record", path, "record file (.AT2, .csv, or text); or give it in the config");
  cmd->add_option("-c,--config", config,
                  "YAML configuration (record, prepare, limits, spectrum, baseline, intensity blocks), or a solve job");
  cmd->add_option("--format", format, "record format: auto, csv, at2, column");
  cmd->add_option("--units", units, "acceleration units of the file: g, m/s^2, cm/s^2");
  cmd->add_option("--dt", dt, "sampling step [s] (one-column text)");
  cmd->add_option("--scale", scale, "scale factor applied to the record");
  cmd->add_option("--window", window, "time window t_begin t_end [s]")->expected(2);
  cmd->add_option("--max-bytes", max_bytes, "refuse a record file larger than this [bytes] (default 1 GiB)")
      ->check(CLI::PositiveNumber);
}

RecordSpec RecordArgs::spec(const std::optional<RecordSpec>& from_config) const {
  RecordSpec s = from_config.value_or(RecordSpec{});
  if (!path.empty()) s.path = path;
  if (s.path.empty()) throw InputError(config, 0, "record", "no record: give a file or a record: block in the config");
  if (!format.empty()) {
    const auto f = parseRecordFormat(format);
    if (!f) throw InputError("", 0, "--format", "unknown format '" + format + "'; expected auto, csv, at2 or column");
    s.format = *f;
  }
  if (!units.empty()) {
    const auto u = parseAccelUnits(units);
    if (!u) throw InputError("", 0, "--units", "unknown units '" + units + "'; expected g, m/s^2 or cm/s^2");
    s.units = *u;
  }
  if (dt) {
    if (!(*dt > 0.0)) throw InputError("", 0, "--dt", "dt must be positive");
    s.dt = *dt;
  }
  if (scale) s.scale = *scale;
  if (window.size() == 2) s.window = std::array<double, 2>{window[0], window[1]};
  if (max_bytes) s.max_bytes = *max_bytes;
  return s;
}

}  // namespace shaketraj::cli
