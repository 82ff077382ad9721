#pragma once
/// \file iterate_output.hpp
/// The result files of `shaketraj iterate` (docs/iteration.md), as text the caller writes
/// atomically: trajectory.csv of the next drive's predicted response (the columns of
/// seismic_output.hpp, `u_cmd` with a spool lag), the drive files of the next drive
/// (drive_file.hpp) and summary.json:
///   status, converged, method, gain, time_s,
///   measured {rms_accel_error, max_accel_error, rms_position_error, max_position_error}:
///     the played drive on the table (the trial against the desired motion),
///   model_played {...}: the model's prediction of the played drive,
///   predicted {...}: the next drive, predicted (model plus the measured disturbance),
///   solver (model) or frf (frf), disturbance noise levels, the files used;
///   identification (with iteration.identify): the fit's summary, as identify's summary.json.

#include <string>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/iterate_config.hpp"
#include "shaketraj/io/json.hpp"
#include "shaketraj/problems/drive_iteration.hpp"

namespace shaketraj {

/// summary.json of an iteration on `trial` (the measured trial it corrected).
Json iterateSummaryJson(const DriveIterationResult& result, const IterateConfig& config, const MeasuredTrial& trial);

/// The next drive as a drive file's signal: at the played drive's rate and time base, in its
/// command scaling, with the desired motion as references.
DriveSignal nextDrive(const DriveIterationResult& result, const DriveSignal& played);

}  // namespace shaketraj
