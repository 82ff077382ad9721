#pragma once
/// \file solve_config.hpp
/// The configuration of `shaketraj solve` (paper Example I) from YAML; the schema is in
/// docs/config.md. In short:
///
///     table: data/table_a.yaml          # a file, or an inline mapping of the table keys (docs/models.md#table-a)
///     record: {path: ..., format: csv, units: g, scale: 1.0, window: [0, 10]}
///     prepare: {Q: [0.156, 0.395], R: 1.0}         # eq. 13 weights (or corner_frequency)
///     weights: {Q: [1e4, 1e2, 1e-12, 1e-12], R: 1e6, P1: are}   # eq. 14, SI
///     bounds: {u_max: 1.5e-3, stroke: 0.245}
///     ends: {lead_in: 2, settle: 12, taper: 1, end_layer: 0.1}   # ground at rest around the window [s]
///     initial_state: [0, 0, 0, 0]                  # optional: x [m], v [m/s], dP, sP [Pa]
///                                                  # (default: the equilibrium at rest)
///     solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}   # or ipopt | nlopt
///                                                  # discretization: {scheme: rk4, step: 1.0e-3}
///                                                  # (the default) or continuous (CVODES)
///     output: {directory: out/elcentro}
///     drive: {rate: 1024, command: {unit: V, full_scale: 10}}   # optional: drive files at 1024 Hz
///
/// `table` and `record` are required. Eq. 13 runs on the window with the ground at rest
/// around it (`ends`), so the problem starts and ends at rest. Relative paths are taken beside the config file, or,
/// when nothing is there, from the working directory. Unknown keys and impossible values are InputErrors naming the
/// file, line and key.

#include <array>
#include <optional>
#include <string>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/signal/consistent_motion.hpp"

namespace shaketraj {

/// A parsed and validated solve job: the library's SeismicJob (problems/seismic.hpp: the
/// eq. 13 weights, the problem, the window, the initial state and the solver) and what only
/// the command needs (where the table and record came from, where the results go).
struct SolveConfig : SeismicJob {
  std::string origin;                              ///< the config file
  TableConfig table;                               ///< the table (also in problem.table)
  RecordSpec record;                               ///< the record, read whole (no window)
  int window_line = 0;                             ///< the window's line in the config, for messages
  std::optional<TableWeightDesign> weight_design;  ///< the pole placement report, when designed
  std::string output_directory = "out/solve";      ///< output.directory
  std::optional<double> drive_rate_hz;             ///< drive.rate: write drive files at this rate [Hz]
  /// drive.command: the command channel's unit and scaling (default +-10 V = +-the table's u_max).
  DriveScaling drive_scaling{CommandUnit::Volt, 10.0, 0.0, 0.0};
};

/// Reads and validates a solve configuration file (including the table file it names).
SolveConfig loadSolveConfig(const std::string& path);
/// Parses configuration text; `origin` names it in messages and anchors relative paths.
SolveConfig parseSolveConfig(const std::string& yaml_text, const std::string& origin);

/// windowSeismic (problems/seismic.hpp): the ground the job plays (eq. 13 runs on it) and
/// the problem's span, with a window outside the record as an InputError at record.window.
Accelerogram windowProblem(SolveConfig& config, const Accelerogram& record);

}  // namespace shaketraj
