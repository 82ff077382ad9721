#pragma once
// Internal: the `drive:` block of a solve job (docs/config.md):
//   drive: {rate: 1024, command: {unit: V, full_scale: 10, offset: 0, u_max: 1.5e-3}}
// `rate` is required; `command` and each of its keys are optional.

#include "io/yaml_node.hpp"
#include "shaketraj/control/drive_signal.hpp"

namespace shaketraj::detail {

/// What the `drive:` block asks for.
struct DriveSpec {
  double rate_hz = 0.0;  ///< drive.rate [Hz]
  DriveScaling scaling;  ///< drive.command, with u_max defaulting to the table's
};

/// The default full scale of a command unit: 10 V, 100 %, 10 mA, (m: 1, unused).
double defaultFullScale(CommandUnit unit);

/// Parses a `drive:` mapping; `table_u_max` [m] is the default of command.u_max.
DriveSpec parseDriveBlock(const ConfigNode& node, double table_u_max);

}  // namespace shaketraj::detail
