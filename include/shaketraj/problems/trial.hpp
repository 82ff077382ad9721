#pragma once
/// \file trial.hpp
/// An emulated trial: a drive played on a table model by a digital displacement controller,
/// with the channels a lab records and their measurement noise (docs/identification.md).
/// Without hardware, this is the "measured" trial the identification and the drive
/// iteration start from.
///
/// At each sample t_k the controller sends u_k = clip(u_ff,k + kp (x_ref,k - x(t_k)) -
/// kv v(t_k), -u_max, u_max) (DisplacementServo), held until t_k+1 (a DAC); the table
/// (ShaketableModel, or ShaketableValveModel when valve_tau > 0, carrying the table's specimen
/// when it has one: models/table_model.hpp) is stepped by RK4 (FixedStepPlant) on `substeps`
/// steps per sample; the spool sees the command valve_delay later (at rest before), the delay
/// rounded to a whole number of RK4 steps. Recorded: t, the command as sent u, x, the table's
/// acceleration a = v' = (Ap dP + F)/Mt (F the specimen's force) and dP, each measured channel
/// with Gaussian noise of a fraction of its peak.

#include <cstdint>
#include <vector>

#include "shaketraj/models/table_model.hpp"
#include "shaketraj/models/table_params.hpp"
#include "shaketraj/problems/identification.hpp"

namespace shaketraj {

/// Settings of emulateTrial.
struct TrialEmulationOptions {
  double dt = 1e-3;   ///< controller and recording step [s]. Default 1e-3
  int substeps = 16;  ///< RK4 steps of the table per sample. Default 16
  double kp = 0.0;    ///< displacement gain [m of spool per m of table]. Default 0 (open loop)
  double kv = 0.0;    ///< velocity damping gain [m of spool per m/s]. Default 0
  /// Standard deviation of each channel's measurement noise, as a fraction of the channel's
  /// peak |value| (the command as sent is exact). Default 0.01.
  double noise_fraction = 0.01;
  std::uint64_t seed = 1;  ///< seed of the noise (std::mt19937_64). Default 1
  bool record_dP = true;   ///< record the load pressure dP. Default true
  double t0 = 0.0;         ///< time of the first sample [s]. Default 0
  /// With a specimen, each mode's period spans at least this many RK4 steps (dt / substeps).
  /// Default kDefaultStepsPerModePeriod (10).
  double steps_per_mode_period = kDefaultStepsPerModePeriod;
};

/// Plays the feed-forward `u_ff` [m] with the displacement reference `x_ref` [m] (empty:
/// zero) on `table` from rest. Returns the recorded trial (u_ff.size() samples). Throws
/// std::invalid_argument for an invalid table, mismatched sizes or settings, a specimen mode
/// the RK4 step does not resolve (steps_per_mode_period); and
/// std::runtime_error when the table leaves its stroke.
MeasuredTrial emulateTrial(const TableParams& table, const std::vector<double>& u_ff, const std::vector<double>& x_ref,
                           const TrialEmulationOptions& options = {});

}  // namespace shaketraj
