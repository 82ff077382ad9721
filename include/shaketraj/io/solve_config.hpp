#pragma once
/// \file solve_config.hpp
/// The configuration of `shaketraj solve` (paper Example I) from YAML; the schema is in
/// docs/config.md. In short:
///
///     table: data/table_a.yaml          # a file, or an inline mapping of the SPEC §4 symbols
///     record: {path: ..., format: csv, units: g, scale: 1.0, window: [0, 10]}
///     prepare: {Q: [0.156, 0.395], R: 1.0}         # eq. 13 weights (or corner_frequency)
///     weights: {Q: [1e4, 1e2, 1e-12, 1e-12], R: 1e6, P1: are}   # eq. 14, SI
///     bounds: {u_max: 1.5e-3, stroke: 0.245}
///     initial_state: [0, 0, 0, 0]                  # optional: x [m], v [m/s], dP, sP [Pa]
///                                                  # (default: see windowProblem)
///     solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}   # or ipopt | nlopt
///                                                  # discretization: {scheme: rk4, step: 1.0e-3}
///                                                  # (the default) or continuous (CVODES)
///     output: {directory: out/elcentro}
///     drive: {rate: 1024, command: {unit: V, full_scale: 10}}   # optional: drive files at 1024 Hz
///
/// `table` and `record` are required. The window is applied after eq. 13 has run on the
/// whole record. Relative paths are taken beside the config file, or, when nothing is
/// there, from the working directory. Unknown keys and impossible values are InputErrors
/// naming the file, line and key.

#include <array>
#include <optional>
#include <string>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/solvers/pronto_types.hpp"

namespace shaketraj {

/// A parsed and validated solve job.
struct SolveConfig {
  std::string origin;                           ///< the config file
  TableConfig table;                            ///< the table (also in problem.table)
  RecordSpec record;                            ///< the record, read whole (no window)
  std::optional<std::array<double, 2>> window;  ///< [t_begin, t_end] of record time, if given
  int window_line = 0;                          ///< its line in the config, for messages
  bool initial_state_given = false;             ///< initial_state was in the config
  ConsistentMotionOptions motion;               ///< eq. 13 weights
  /// Weights (resolved for the table), bounds and initial state; t_begin/t_end are set
  /// from the window once the record is read (see windowProblem()).
  SeismicProblemSpec problem;
  std::optional<TableWeightDesign> weight_design;  ///< the pole placement report, when designed
  std::string method = "pronto";                   ///< solver.method: pronto | ipopt | nlopt
  ProntoOptions solver;                            ///< PRONTO on CVODES settings (discretization continuous)
  /// PRONTO's time discretisation (solver.discretization; fixed step unless `continuous`).
  SeismicSolverOptions::Discretization discretization = SeismicSolverOptions{}.discretization;
  DiscreteProntoOptions discrete;  ///< discrete-time PRONTO settings (fixed step)
  TranscriptionOptions ipopt;      ///< Ipopt back end settings (method ipopt)
  ShootingOptions nlopt;           ///< NLopt back end settings (method nlopt)

  /// The method and settings as solveSeismic takes them.
  SeismicSolverOptions solverOptions() const {
    SeismicSolverOptions o;
    o.method = method == "ipopt"   ? SeismicSolverOptions::Method::Ipopt
               : method == "nlopt" ? SeismicSolverOptions::Method::Nlopt
                                   : SeismicSolverOptions::Method::Pronto;
    o.pronto = solver;
    o.discretization = discretization;
    o.discrete = discrete;
    o.ipopt = ipopt;
    o.nlopt = nlopt;
    return o;
  }
  std::string output_directory = "out/solve";  ///< output.directory
  std::optional<double> drive_rate_hz;         ///< drive.rate: write drive files at this rate [Hz]
  /// drive.command: the command channel's unit and scaling (default +-10 V = +-the table's u_max).
  DriveScaling drive_scaling{CommandUnit::Volt, 10.0, 0.0, 0.0};
};

/// Reads and validates a solve configuration file (including the table file it names).
SolveConfig loadSolveConfig(const std::string& path);
/// Parses configuration text; `origin` names it in messages and anchors relative paths.
SolveConfig parseSolveConfig(const std::string& yaml_text, const std::string& origin);

/// Sets problem.t_begin / t_end from the window, or to the whole span of the desired
/// `motion` (the record plus any rest tail); a window not inside that span is an
/// InputError at record.window. Unless `initial_state` was given, the initial state is
/// the equilibrium at rest when the window starts with the record, and the desired state
/// (x_d, v_d, Mt/Ap a_c, 0) at t_begin when it starts later (the table is then already
/// moving; starting it from rest would make the first instants an impossible jump).
void windowProblem(SolveConfig& config, const ConsistentMotion& motion);

}  // namespace shaketraj
