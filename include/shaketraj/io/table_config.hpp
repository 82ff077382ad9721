#pragma once
/// \file table_config.hpp
/// Table parameters from YAML. The keys are the model's symbols (Mt, Ap, x0, kappa, Kl,
/// Ps, Pr, Cd, rho, nu, Rtr, w, A_leak, delta, alpha, u_max), all required, SI units;
/// optional: `name` (text), `blend_order` (orifice-area smoothness, default 2),
/// `valve_tau` (spool lag time constant [s], default 0) and `valve_delay` (command-to-spool
/// delay [s], default 0).
/// Unknown keys, missing keys and impossible values raise InputError naming the key,
/// the file and the line.

#include <string>

#include "shaketraj/io/errors.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// A table read from YAML.
struct TableConfig {
  std::string name;    ///< free text; empty when not given
  TableParams params;  ///< validated parameters
};

/// Reads and validates a table file.
TableConfig loadTableConfig(const std::string& path);

/// Parses and validates table YAML text; `origin` names it in error messages.
TableConfig parseTableConfig(const std::string& yaml_text, const std::string& origin);

/// Writes a table as YAML text with the table keys (docs/models.md#table-a) and units in comments.
std::string tableConfigToYaml(const TableConfig& t);

}  // namespace shaketraj
