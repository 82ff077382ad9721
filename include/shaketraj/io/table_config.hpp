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
  std::string name;           ///< free text; empty when not given
  TableParams params;         ///< validated parameters (with the job's specimen, when it has one)
  std::string specimen_name;  ///< the job's specimen's `name`, when it has one
};

/// A specimen read from YAML (docs/config.md, "specimen"):
///
///     name: two-storey frame            # optional
///     modes:                            # any number of modes, each with all three keys
///       - {mass: 1600, frequency: 3.0, damping: 0.02}   # kg, Hz, fraction of critical
///       - {mass: 400, frequency: 11.0, damping: 0.03}
///
/// A job's `specimen:` key holds this mapping or the name of a file that does. Unknown keys
/// and impossible values (mass <= 0, frequency <= 0, damping < 0 or >= 1) raise InputError
/// naming the file, line and key.
struct SpecimenConfig {
  std::string name;       ///< free text; empty when not given
  SpecimenParams params;  ///< validated modes
};

/// Reads a table file, or a job file's table and specimen (its `table:` and `specimen:` blocks;
/// a file with a `table:` key is a job), validated.
TableConfig loadTableOfFile(const std::string& path);

/// Reads and validates a specimen file.
SpecimenConfig loadSpecimenConfig(const std::string& path);
/// Parses and validates specimen YAML text; `origin` names it in error messages.
SpecimenConfig parseSpecimenConfig(const std::string& yaml_text, const std::string& origin);
/// Writes a specimen as YAML text (the keys above, units in comments).
std::string specimenConfigToYaml(const SpecimenConfig& s);

/// Reads and validates a table file.
TableConfig loadTableConfig(const std::string& path);

/// Parses and validates table YAML text; `origin` names it in error messages.
TableConfig parseTableConfig(const std::string& yaml_text, const std::string& origin);

/// Writes a table as YAML text with the table keys (docs/models.md#table-a) and units in comments.
std::string tableConfigToYaml(const TableConfig& t);

}  // namespace shaketraj
