#pragma once
// Internal: the `record:` block of a configuration, read strictly with ConfigNode.
//   record: {path: elcentro.csv, format: csv, units: g, scale: 1.0, window: [0, 10], dt: 0.02,
//            max_bytes: 1073741824}
// Only `path` is required. A relative path is resolved against the directory of the
// configuration file, so a config and its record can move together (or, when nothing is
// there, against the working directory).

#include <vector>

#include "io/yaml_node.hpp"
#include "shaketraj/io/record.hpp"

namespace shaketraj::detail {

/// Parses a `record:` mapping (keys exactly path, format, units, scale, window, dt, max_bytes).
RecordSpec parseRecordSpec(const ConfigNode& node);
/// The same, with `extra_keys` (read by the caller, e.g. a suite entry's `name`) allowed.
RecordSpec parseRecordSpec(const ConfigNode& node, const std::vector<const char*>& extra_keys);

/// `path` relative to the directory of `config_file` (unchanged when absolute or when
/// the config has no directory part). When nothing is there but `path` exists relative
/// to the working directory, that one is taken (configs written from the project root).
std::string resolveAgainstConfig(const std::string& path, const std::string& config_file);

}  // namespace shaketraj::detail
