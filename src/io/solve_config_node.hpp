#pragma once
// Internal: the solve job read from a node, for job kinds that extend it (check, batch).
#include <vector>

#include "io/yaml_node.hpp"
#include "shaketraj/io/solve_config.hpp"

namespace shaketraj::detail {

/// The blocks a job on the table shares with a solve job, read into `c`: `table` (required),
/// `specimen` (inline or a file), `prepare`, `ends`, `bounds` (checked against the table; default: the table's spool
/// limit and 98 % of its half stroke), `weights` (default: SeismicProblemSpec's, P1 from the ARE), `initial_state`,
/// `solver`, `output`, `drive`. The caller checks the keys at the top. `check_specimen_step`: a specimen's modes must
/// be resolved by the solver's step (SeismicSolverOptions::steps_per_mode_period); false for a job whose step comes
/// from elsewhere (iterate's is the trial's).
void tableJobFromNode(const ConfigNode& root, SolveConfig& c, bool check_specimen_step = true);

/// The solve keys plus `extra_keys` (which the caller reads) are allowed at the top.
/// With `record` set, the record is read from that node (a suite's entry) and the root
/// must not have a `record:` key of its own. `check_specimen_step`: as tableJobFromNode's.
SolveConfig solveConfigFromNode(const ConfigNode& root, const std::vector<const char*>& extra_keys = {},
                                const ConfigNode* record = nullptr, bool check_specimen_step = true);

}  // namespace shaketraj::detail
