#pragma once
// Internal: the check job read from a node, for job kinds that extend it (batch).
#include <vector>

#include "io/yaml_node.hpp"
#include "shaketraj/io/check_config.hpp"

namespace shaketraj::detail {

/// The check keys (the solve keys and `check`) plus `extra_keys` are allowed at the top;
/// with `record` set, the record comes from that node (see solveConfigFromNode).
CheckConfig checkConfigFromNode(const ConfigNode& root, const std::vector<const char*>& extra_keys = {},
                                const ConfigNode* record = nullptr);

}  // namespace shaketraj::detail
