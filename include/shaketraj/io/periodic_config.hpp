#pragma once
/// \file periodic_config.hpp
/// The configuration of `shaketraj periodic` (paper Example II) from YAML; the schema is
/// in docs/hybrid.md. In short:
///
///     table: data/table_a.yaml
///     building: {m1: 1000, m2: 500, k1: 1.0e6, k2: 5.0e5, c1: 600, c2: 300}
///     excitation: {w0: 2000, Omega: 12.566370614359172}   # rad/s (or frequency_hz)
///     weights: {Q: [1.0e-12, 1.0e-12], R: 1.0e6, P1: are} # on (dP, sP); or 2x2 matrices
///     bounds: {u_max: 1.5e-3, pressures: true}
///     periodic: {method: newton, tolerance: 1.0e-8, initial: [2.0e5, 0.0], max_iterations: 100}
///                                                      # newton | picard | optimum
///                                                      # optimum also: stationarity_tolerance
///     solver: {tolerance: 1.0e-8, grid_dt: 1.0e-3}      # PRONTO, as in solve
///     sweep: {from_hz: 0.5, to_hz: 8, count: 16}       # optional frequency sweep
///     output: {directory: out/hybrid}
///
/// `table` is required. Unknown keys and impossible values are InputErrors naming the
/// file, line and key.

#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/hybrid.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"

namespace shaketraj {

/// The most frequencies a sweep takes (each is a periodic solve, about 0.05-0.1 s on
/// data/hybrid.yaml): a larger `count` or `frequencies_hz` is an InputError, not an
/// allocation of the count's size.
inline constexpr int kMaxSweepFrequencies = 1000;

/// A frequency sweep of the excitation.
struct PeriodicSweepSpec {
  std::vector<double> frequencies_hz;  ///< excitation frequencies Omega / (2 pi) [Hz], increasing
};

/// A parsed and validated periodic job: the library's options for solvePeriodic
/// (problems/hybrid.hpp: method, initial, pronto, fixed_point, optimum) and the rest of the job.
struct PeriodicConfig : PeriodicSolveOptions {
  std::string origin;                             ///< the config file
  TableConfig table;                              ///< the table (also in problem.table)
  HybridProblemSpec problem;                      ///< building, excitation, weights (P1 unset: are), bounds
  bool P1_are = true;                             ///< weights.P1 was `are` (or absent)
  std::optional<PeriodicSweepSpec> sweep;         ///< sweep:, when given
  std::string output_directory = "out/periodic";  ///< output.directory
};

/// Reads and validates a periodic configuration file (including the table file it names).
PeriodicConfig loadPeriodicConfig(const std::string& path);
/// Parses configuration text; `origin` names it in messages and anchors relative paths.
PeriodicConfig parsePeriodicConfig(const std::string& yaml_text, const std::string& origin);

}  // namespace shaketraj
