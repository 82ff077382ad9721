#pragma once
// Record options shared by `prepare` and `spectrum`: a positional file and overrides of the
// config's record block.
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "shaketraj/io/record.hpp"

namespace shaketraj::cli {

/// Prints recordUnitsWarning(record) to stderr, if any ("shaketraj: warning: ...").
void warnAboutUnits(const Accelerogram& record);

struct RecordArgs {
  std::string path, format, units, config;
  std::optional<double> dt, scale;
  std::optional<std::uint64_t> max_bytes;
  std::vector<double> window;
  /// Adds `record` (positional), --config, --format, --units, --dt, --scale, --window, --max-bytes.
  void add(CLI::App* cmd);
  /// The spec from the config's record block (if any) overridden by the command line.
  RecordSpec spec(const std::optional<RecordSpec>& from_config) const;
};

}  // namespace shaketraj::cli
