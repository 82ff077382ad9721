#pragma once
// Internal: the solve job read from a node, for job kinds that extend it (check, batch).
#include <initializer_list>

#include "io/yaml_node.hpp"
#include "shaketraj/io/solve_config.hpp"

namespace shaketraj::detail {

/// The solve keys plus `extra_keys` (which the caller reads) are allowed at the top.
SolveConfig solveConfigFromNode(const ConfigNode& root, std::initializer_list<const char*> extra_keys = {});

}  // namespace shaketraj::detail
