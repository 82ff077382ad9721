#pragma once
// Internal: the check job read from a node, for job kinds that extend it (batch).
#include <vector>

#include "io/yaml_node.hpp"
#include "shaketraj/io/check_config.hpp"

namespace shaketraj::detail {

/// The key names of a search block: `check`'s scale_search (max_scale, min_scale,
/// max_solves) or `qualify`'s level_search (max_level, min_level, max_levels).
struct ScaleSearchKeys {
  const char* max;
  const char* min;
  const char* count;
  const char* noun;  ///< what is searched, for messages: "scale", "level"
};
/// A search block `{enabled, <max>, <min>, growth, relative_width, <count>}` over `base`:
/// max >= 1 >= min > 0, growth > 1, relative_width > 0, count >= 1.
ScaleSearchOptions parseScaleSearchBlock(const ConfigNode& node, const ScaleSearchKeys& keys, ScaleSearchOptions base);

/// One verdict of a search as JSON (check's and qualify's trials): scale, pass, limiting
/// factor, reason, solver status, iterations, time, the figures of a converged solve, the
/// active constraints.
Json verdictJson(const Verdict& verdict);

/// The check keys (the solve keys and `check`) plus `extra_keys` are allowed at the top;
/// with `record` set, the record comes from that node (see solveConfigFromNode).
CheckConfig checkConfigFromNode(const ConfigNode& root, const std::vector<const char*>& extra_keys = {},
                                const ConfigNode* record = nullptr);

}  // namespace shaketraj::detail
