#pragma once
/// \file identify_config.hpp
/// The `identify` job (docs/identification.md) and its measured trial.
///
///   table: ../data/table_a.yaml          # the nominal table: a file or a mapping
///   measured:
///     path: trial.csv                    # CSV with a header row (relative to this file)
///     columns: {t: time, u: cmd, x: disp, a: acc, dP: dp}   # optional: other column names
///     scale: {u: 1.5e-4}                 # optional: factors to SI per column (a number: u's)
///     command_hold: zero_order           # or linear: the command between samples
///   drive: drive.json                    # optional: the command from a drive file of this tool
///   estimate: [Mt, Kl, Cd, kappa, valve_tau]   # any of Mt Kl Cd kappa Rtr valve_tau,
///                                        # x_init v_init dP_init sP_init, initial_state (the four)
///   initial: {valve_tau: 2.0e-3}         # optional: starting values [SI]
///   bounds: {Kl: [1.0e-12, 1.0e-9]}      # optional: [lower, upper] per unknown [SI]
///   weights: {x: 1, a: 1, dP: 1}         # optional: per channel (0 leaves it out)
///   fit: {max_iterations: 100, max_step: 2.5e-4}   # optional: IdentificationOptions
///   output: {directory: out/identify}
///
/// Every error is an InputError naming the file, the line and the key (or the column).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/errors.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/identification.hpp"

namespace shaketraj {

/// The columns of a measured trial file.
enum class MeasuredColumn : int { t, u, x, a, dP };
/// Number of MeasuredColumn values.
inline constexpr int kMeasuredColumnCount = 5;
/// The column's key ("t", "u", "x", "a", "dP").
const char* toString(MeasuredColumn c);

/// Where and how to read a measured trial.
struct MeasuredSpec {
  std::string path;  ///< the CSV file (resolved against the job's directory)
  /// Header name of each column, indexed by MeasuredColumn (default: the keys themselves).
  std::array<std::string, kMeasuredColumnCount> columns{"t", "u", "x", "a", "dP"};
  /// Factor to SI of each column (default 1): e.g. metres of spool per volt of command.
  std::array<double, kMeasuredColumnCount> scale{1.0, 1.0, 1.0, 1.0, 1.0};
  /// The columns that must be present: t and x and a always; u unless a drive file gives the
  /// command; dP when it is named in `columns` or weighted in `weights`.
  std::array<bool, kMeasuredColumnCount> required{true, true, true, true, false};
  /// Largest deviation of a time step from the mean step, relative to the mean step. Default
  /// 1e-6 (times printed with 9 digits; a dropped or repeated sample deviates by 1).
  double time_step_tolerance = 1e-6;
};

/// An identify job read from YAML.
struct IdentifyConfig {
  std::string source;                ///< the job file (or the origin of its text)
  TableConfig table;                 ///< the nominal table
  MeasuredSpec measured;             ///< the trial file
  std::optional<std::string> drive;  ///< the drive file's sidecar (.json), when it gives the command
  std::vector<FitUnknown> unknowns;  ///< what to estimate, in order, with starts and bounds
  IdentificationOptions options;     ///< fit settings (weights, command hold, tolerances)
  std::string output_directory;      ///< where the results go
  std::string command = "identify";  ///< the command the job is for (named in identified.yaml)
};

/// Reads an identify job; relative paths in it are resolved against its directory (the
/// output directory against the working directory). Checks every starting value against its
/// bounds and the table.
IdentifyConfig loadIdentifyConfig(const std::string& path);
/// Parses an identify job's text; `origin` names it in messages.
IdentifyConfig parseIdentifyConfig(const std::string& yaml_text, const std::string& origin);

/// Reads the job's measured trial (and the command from its drive file, when given). Errors
/// name the file, the line and the column: a missing column, a value that is not a finite
/// number, a non-uniform or decreasing time base, a time base that differs from the drive's.
MeasuredTrial loadMeasuredTrial(const IdentifyConfig& config);
/// The same for any job with a `measured:` block: the trial file of `spec`, the command from
/// the drive file `drive_sidecar` (its .json) when given.
MeasuredTrial readMeasuredTrial(const MeasuredSpec& spec, const std::optional<std::string>& drive_sidecar = {});
/// Parses measured-trial CSV text; `spec.path` names it in messages. `drive`, when given,
/// supplies the command (its time base must be the file's).
MeasuredTrial parseMeasuredCsv(const std::string& text, const MeasuredSpec& spec, const DriveSignal* drive = nullptr,
                               const std::string& drive_origin = {});

/// The trial as CSV text with the header `t,u,x,a[,dP]` (SI units, 12 significant digits),
/// readable back by parseMeasuredCsv.
std::string measuredTrialCsv(const MeasuredTrial& trial);

}  // namespace shaketraj
