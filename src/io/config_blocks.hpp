#pragma once
// Internal: the blocks that the job configurations (`solve`, `periodic`, ...) share, read
// strictly with ConfigNode. Every error is an InputError naming the file, line and key.
//
//   table: data/table_a.yaml            # a table file, or an inline mapping of the table keys
//   solver:                             # PRONTO settings (all optional)
//     method: pronto
//     tolerance: 1.0e-8                 # absolute stop on the decrement [cost units]
//     relative_tolerance: 1.0e-12       # ... or relative to the cost
//     max_iterations: 100               # Newton iterations per barrier stage
//     newton: true                      # false: first-order (Gauss-Newton) directions only
//     discretization: {scheme: rk4, step: 1.0e-3}   # the discrete back end (default), or
//                                       # continuous (CVODES), which takes:
//     grid_dt: 1.0e-3                   #   output grid [s]
//     rtol: 1.0e-10                     #   projections' relative tolerance
//     backward_rtol: 1.0e-6             #   backward sweeps' relative tolerance
//   output: {directory: out/job}        # where the results go (relative to the working directory)
//   bounds: {u_max: 1.5e-3, stroke: 0.245, pressures: true}
//   ends: {lead_in: 2, settle: 12, taper: 1, end_layer: 0.1}   # [s], ground at rest around the window

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/yaml_node.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj::detail {

/// Validates a table mapping (the keys of docs/models.md#table-a).
TableConfig tableFromNode(const ConfigNode& n);

/// `table:` as a file name (resolved like every config path) or an inline mapping.
TableConfig parseTableBlock(const ConfigNode& n);

/// A specimen mapping (io/table_config.hpp's SpecimenConfig) with where each mode's
/// frequency was given, for the checks that need the solver's step.
struct SpecimenBlock {
  SpecimenConfig config;
  std::vector<ConfigLocation> frequency_at;  ///< modes[i].frequency
};
/// Validates a specimen mapping {name:, modes: [...]}.
SpecimenBlock specimenFromNode(const ConfigNode& n);
/// `specimen:` as a file name (resolved like every config path) or an inline mapping.
SpecimenBlock parseSpecimenBlock(const ConfigNode& n);
/// The job's `specimen:` block, when `root` has one, put into `table` (params.specimen and
/// specimen_name); none otherwise.
std::optional<SpecimenBlock> readJobSpecimen(const ConfigNode& root, TableConfig& table);
/// Each mode's period must span at least `steps_per_period` steps of `step` [s]: an
/// InputError at the mode's frequency otherwise, naming the step (`step_key`, e.g.
/// "solver.discretization.step") and the largest that would resolve the mode.
void checkSpecimenResolved(const SpecimenBlock& b, double step, double steps_per_period, const std::string& step_key);

/// The `solver:` block for jobs that PRONTO alone solves (method: pronto, if given): the
/// keys given replace the values of `base`.
ProntoSolverOptions parseProntoSolverBlock(const ConfigNode& n, const ProntoSolverOptions& base);

/// The `solver:` block of Example I (`solve`), where `method` is pronto, ipopt or nlopt:
///   method: ipopt   -> grid_dt (collocation interval h [s], default 2e-3), tolerance (Ipopt
///                      tol, default 1e-9), max_iterations (default 1000),
///                      hessian: exact | limited-memory;
///   method: nlopt   -> grid_dt (output grid [s]), node_dt (input nodes [s], default 2e-3),
///                      tolerance (ftol_rel, default 1e-10), max_iterations (evaluations,
///                      default 3000), rtol (CVODES of cost and gradient, default 1e-9),
///                      algorithm: lbfgs | mma;
///   method: pronto  -> the keys of parseSolverBlock.
/// A key of another method is an error naming the method it belongs to.
SeismicSolverOptions parseSeismicSolverBlock(const ConfigNode& n, std::string& method);

/// The `output:` block: its directory.
std::string parseOutputBlock(const ConfigNode& n);

/// The `bounds:` block. Absent keys keep the given defaults; `stroke` must not exceed
/// the table's half stroke x0 and `u_max` must not exceed the table's u_max (checked by
/// the caller, who knows the table: see checkBoundsAgainstTable).
struct BoundsSpec {
  std::optional<double> u_max;   ///< spool bound [m]
  std::optional<double> stroke;  ///< table displacement bound [m]
  bool pressures = true;         ///< keep both chamber pressures within [Pr, Ps]
  ConfigLocation at;             ///< the block, for errors found later
};
BoundsSpec parseBoundsBlock(const ConfigNode& n);

/// The `ends:` block of a solve job (docs/config.md): `{lead_in:, settle:, taper:, end_layer:}`,
/// each a length of time >= 0 [s]; absent keys keep `ends` and `end_layer` as given.
void parseEndsBlock(const ConfigNode& n, RestEnds& ends, double& end_layer);

/// The `seed` key of `n`: a non-negative whole number (a noise's seed).
std::uint64_t parseSeed(const ConfigNode& n);

/// Eq. 13 weights: `{Q: [q_p, q_v], R: r}` or `{q_p:, q_v:, r:}` or
/// `{corner_frequency: Hz, damping: zeta, r:}`, optionally with `rest_tail` [s].
ConsistentMotionOptions parseMotionWeights(const ConfigNode& m);

}  // namespace shaketraj::detail
