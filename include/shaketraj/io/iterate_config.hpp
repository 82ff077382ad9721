#pragma once
/// \file iterate_config.hpp
/// The `iterate` job (docs/iteration.md): the solve job's blocks (docs/config.md: table,
/// record, prepare, weights, bounds, initial_state, solver with PRONTO's keys, output) and
///
///   drive: out/plan/drive.json          # the drive that was played: a drive file's sidecar
///                                       # (.json) or a trajectory.csv of this tool
///   measured: {path: trial.csv, columns: {t: time, x: disp, a: acc}, scale: {x: 1.0e-3}}
///   iteration:
///     method: model                     # or frf
///     gain: 1.0                         # relaxation in (0, 1]
///     cutoff: 20                        # model: the disturbance's low-pass [Hz] (0: none)
///     frf: {segment_length: 2048, overlap: 0.5, regularization: 1.0e-4,
///           coherence_threshold: 0.8, f_min: 0, f_max: 50}
///     identify:                         # model: fit the table to this trial first
///       estimate: [Mt, Kl, Cd, kappa, Rtr, valve_tau]   # and initial, bounds, weights, fit
///                                       # as in an identify job (identify_config.hpp)
///
/// The measured trial must have the drive's time base; its command (the `u` column) is not
/// needed, the drive's is used. The window is the drive's span (`record.window`, when given,
/// must be it). Every error is an InputError naming the file, the line and the key (or the
/// column).

#include <optional>
#include <string>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/drive_iteration.hpp"

namespace shaketraj {

/// An iterate job read from YAML.
struct IterateConfig : SolveConfig {
  std::string drive_path;           ///< the played drive: a drive file's sidecar or a trajectory.csv
  MeasuredSpec measured;            ///< the trial file
  DriveIterationOptions iteration;  ///< method, gain, filter, FRF settings (solver: from `solver:`)

  /// The `iteration.identify` block as an identify job (for identified.yaml and the
  /// identification's summary): this job's table, measured file, unknowns and fit settings.
  IdentifyConfig identifyJob() const;
};

/// Reads an iterate job (relative paths against its directory, or the working directory).
IterateConfig loadIterateConfig(const std::string& path);
/// Parses an iterate job's text; `origin` names it in messages and anchors relative paths.
IterateConfig parseIterateConfig(const std::string& yaml_text, const std::string& origin);

/// The played drive: a drive file (its sidecar, .json) or a trajectory.csv of `solve` or
/// `iterate` (columns `t` and `u`, or `u_cmd` when the table has a spool lag; a uniform step),
/// as a DriveSignal (the command scaling of a drive file; of a trajectory, `scaling`).
DriveSignal readPlayedDrive(const std::string& path, const DriveScaling& scaling);

/// The trial of the job: the measured file with the played drive as its command, their time
/// bases checked against each other (InputErrors name both files). Sets the job's window to
/// the drive's span, or checks `record.window` against it.
MeasuredTrial loadIterateTrial(IterateConfig& config, DriveSignal& played);

}  // namespace shaketraj
