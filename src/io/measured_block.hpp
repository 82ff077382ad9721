#pragma once
// Internal: the `measured:` block of a job (identify; also the drive iteration's), read
// strictly with ConfigNode:
//   measured: {path: trial.csv, columns: {t: time, u: cmd}, scale: {u: 1.5e-4},
//              command_hold: zero_order}
// Errors are InputErrors naming the file, line and key.

#include "io/yaml_node.hpp"
#include "shaketraj/io/identify_config.hpp"

namespace shaketraj::detail {

/// Parses a `measured:` mapping (keys path, columns, scale, command_hold). `dP_required`: a
/// job that weights dP needs the column. The hold goes to `hold` when the key is present.
MeasuredSpec parseMeasuredBlock(const ConfigNode& n, bool dP_required, CommandHold& hold);

}  // namespace shaketraj::detail
