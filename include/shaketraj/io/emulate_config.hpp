#pragma once
/// \file emulate_config.hpp
/// The `emulate` job (docs/identification.md): a trial played on a model table, recorded as a
/// lab records it, for validating `identify` (and the drive iteration) without hardware.
///
///   table: true_table.yaml        # the table that plays the trial: a file or a mapping
///   specimen: specimen.yaml       # optional: the flexible specimen on it (docs/config.md)
///   drive:                        # one of:
///     file: out/job/drive.json    #   a drive file of this tool (u and x_ref at its rate)
///     random: {duration: 20, rate_hz: 1000, f_min: 0.5, f_max: 40, rms: 2.25e-4, fade: 0.5, seed: 11}
///   servo: {kp: 0.0133, kv: 0}    # optional: displacement servo gains (default 0: open loop)
///   noise: {fraction: 0.01, seed: 12}   # optional: std per channel as a fraction of its peak
///   record_dP: true               # optional: record the load pressure (default true)
///   substeps: 16                  # optional: RK4 steps per sample (default 16)
///   output: {directory: out/trial}
///
/// Every error is an InputError naming the file, the line and the key.

#include <string>
#include <vector>

#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/signal/random_signal.hpp"

namespace shaketraj {

/// An emulate job read from YAML.
struct EmulateConfig {
  std::string source;               ///< the job file (or the origin of its text)
  TableConfig table;                ///< the table that plays the trial
  std::string drive_file;           ///< the drive file's sidecar; empty for a random drive
  double duration = 0.0;            ///< length of the random drive [s]
  BandLimitedNoiseOptions random;   ///< the random drive
  TrialEmulationOptions emulation;  ///< rate, servo, noise, substeps
  std::string output_directory;     ///< where measured.csv goes
};

/// Reads an emulate job (relative paths against its directory; the output directory against
/// the working directory).
EmulateConfig loadEmulateConfig(const std::string& path);
/// Parses an emulate job's text; `origin` names it in messages.
EmulateConfig parseEmulateConfig(const std::string& yaml_text, const std::string& origin);

/// The feed-forward drive and the displacement reference of the job (read from its drive
/// file, or the random drive), with emulation.dt and emulation.t0 set to the drive's.
void emulateDrive(EmulateConfig& config, std::vector<double>& u_ff, std::vector<double>& x_ref);

}  // namespace shaketraj
