#pragma once
/// \file prepare_config.hpp
/// Configuration of `shaketraj prepare` / prepareMotion() from YAML. Every block is
/// optional; unknown keys are errors naming file, line and key:
///
///     record:   {path: elcentro.csv, format: csv, units: g, scale: 1.0, window: [0, 10], dt: 0.02}
///     prepare:  {corner_frequency: 0.1, damping: 0.7071, r: 1.0, rest_tail: 0}   # or {Q: [q_p, q_v], R:}
///     limits:   {stroke: 0.245, velocity: 0.7, acceleration: 10.0}               # SI, symmetric
///     spectrum: {damping: 0.05, period_min: 0.02, period_max: 10, count: 200}
///     baseline: {corner_frequency: 0.1, order: 2}                                 # Butterworth comparison
///     intensity: {arias: trapezoidal}   # or piecewise_linear (the exact integral of a(t)^2)
///
/// Relative record paths are resolved against the directory of the config file.
///
/// The eq. 13 weights are the `prepare:` block in every job (solve, check, batch, prepare);
/// `motion:` is an error that names it. A solve or check job (one with `table:`) is a
/// prepare job too: its `record` and `prepare` blocks are read, its solve-only blocks
/// (`table`, `weights`, `bounds`, `initial_state`, `solver`, `output`, `drive`, `check`)
/// ignored. Its `record.window` and `ends` are kept in `solve_window` and `solve_ends`, not
/// applied to the record as read: the caller plays what the solve plays, windowAtRest
/// (signal/accelerogram.hpp) of the record over the window with those ends.

#include <array>
#include <optional>
#include <string>

#include "shaketraj/io/record.hpp"
#include "shaketraj/signal/prepare.hpp"

namespace shaketraj {

/// A prepare job: the library's options (signal/prepare.hpp) and the record it names.
struct PrepareConfig : PrepareOptions {
  std::optional<RecordSpec> record;                   ///< the record, when the config names one
  bool solve_job = false;                             ///< the config is a solve or check job (it has `table:`)
  std::optional<std::array<double, 2>> solve_window;  ///< a solve job's record.window [s], not applied
  std::optional<RestEnds> solve_ends;                 ///< a solve job's `ends` (the defaults when absent)
};

/// Reads a prepare configuration file.
PrepareConfig loadPrepareConfig(const std::string& path);
/// Parses configuration text; `origin` names it in messages and anchors relative paths.
PrepareConfig parsePrepareConfig(const std::string& yaml_text, const std::string& origin);

}  // namespace shaketraj
