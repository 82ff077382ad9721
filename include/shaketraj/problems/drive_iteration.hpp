#pragma once
/// \file drive_iteration.hpp
/// The next drive from a trial (docs/iteration.md): a drive u_p was played on the table and
/// its response measured; the next drive corrects the measured error of Example I (paper
/// eq. 14; problems/seismic.hpp), by one of two methods.
///
/// **Model** (the default). The model (ShaketableModel, or ShaketableValveModel when the
/// table has a spool lag, carrying the table's specimen when it has one: models/table_model.hpp,
/// the step then on the specimen's problem, problems/seismic_specimen.hpp) predicts the
/// response F(u_p) to the played drive, held over each
/// sample step; the difference d = (measured - predicted) along the trial is taken as a
/// disturbance that repeats from trial to trial: the table's response to a drive u is
/// modelled as F(u) + d. The next drive solves Example I for that response,
///
///   u* = argmin_u J(F(u) + d)   (same objective J, same bounds, by PRONTO from u_p),
///
/// which is Example I with its reference shifted by -d, and u_next = u_p + gain (u* - u_p).
/// At u_p the corrected problem has the residuals and the gradient of the measured trial,
/// J(F(u_p) + d) = J(measured) and grad = F'(u_p)' grad J(measured) (the adjoint of the model
/// linearised along its prediction, driven by the measured error), so its first Newton step
/// is the Newton (ILC) step of the true table with the model's derivatives; solved to
/// convergence, it is the norm-optimal ILC update with the nonlinear model. d has the
/// measured channels: x, the acceleration a (as dP = Mt/Ap a, the model's mass), and the
/// velocity, which no channel measures, from x and a by a fixed-interval smoother
/// (signal/kinematic_smoother.hpp); sP and the spool get none.
///
/// **FRF**. The linear iteration labs use (signal/frf.hpp): H(f) from the played drive to the
/// measured acceleration by the H1 estimator of this trial, and u_next = u_p + gain
/// IFFT(Hinv E), E = FFT(a_c - a_measured), with the coherence threshold and the Tikhonov
/// regularisation of FrfUpdateOptions; the result is clipped to |u| <= u_max.
///
/// The drive is the spool command at the trial's samples, held over each sample step (what a
/// DAC does); the model's predictions hold it likewise (the discrete PRONTO's RK4 step, one
/// per sample), so that the next drive is exactly the input the model-based step optimised.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/problems/identification.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/signal/frf.hpp"
#include "shaketraj/signal/kinematic_smoother.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// Settings of iterateDrive. Every field has a default.
struct DriveIterationOptions {
  /// How the correction is computed.
  enum class Method {
    Model,  ///< Example I on the model plus the measured disturbance, by PRONTO (the default)
    Frf     ///< the regularised inverse of the H1 frequency response
  };
  Method method = Method::Model;
  /// Relaxation of the correction: u_next = u_p + gain (u* - u_p) (Model), or the FRF
  /// update's gain (FrfUpdateOptions::gain is replaced by this). In (0, 1]; default 1.
  double gain = 1.0;
  /// Model: PRONTO's driver settings. The back end is the discrete one on the trial's own
  /// step (one RK4 step per sample, the drive held over it); its step is set from the trial.
  ProntoSolverOptions solver;
  /// Model: the velocity of the disturbance from its position and acceleration.
  KinematicSmootherOptions disturbance;
  /// Model: corner of the zero-phase low-pass (order 4, signal/butterworth.hpp) through which
  /// the disturbance's position, velocity and acceleration go, ILC's robustness filter [Hz]:
  /// above it a trial shows mostly measurement noise, which does not repeat, and a
  /// correction there would only add it to the next trial. 0: no filter. Default 20 (the
  /// band of a recorded accelerogram's strong motion; below a medium table's oil column,
  /// where a model's error is largest: docs/iteration.md has the comparison with 50 Hz).
  double disturbance_cutoff_hz = 20.0;
  /// FRF: the H1 estimate (segments of 2048 samples, half overlapping, by default).
  FrfEstimateOptions frf_estimate;
  /// FRF: the inverse's regularisation, coherence threshold and band.
  FrfUpdateOptions frf_update;
  /// Model: what to re-identify from this trial before the step (docs/iteration.md, "When
  /// the model is wrong"): spec's table is fitted to the trial first (identifyTable from
  /// spec.table, the played drive as the command), and the step is taken on the fitted table
  /// with spec's weights, bounds and x0 (x0 from the fit when it estimates the initial
  /// state). Empty (the default): the step uses spec.table as it is.
  std::vector<FitUnknown> identify;
  /// Model, with `identify`: the fit's settings; a channel the trial does not have gets
  /// weight 0.
  IdentificationOptions identification;
  /// With a specimen, each mode's period spans at least this many of the trial's steps (the
  /// model steps once per sample). Default kDefaultStepsPerModePeriod (10).
  double steps_per_mode_period = kDefaultStepsPerModePeriod;
};
/// "model", "frf".
const char* toString(DriveIterationOptions::Method m);

/// Errors of a response against the desired motion of eq. 13 on the trial's samples.
struct TrackingError {
  double rms_accel = 0.0;     ///< RMS of a - a_c [m/s^2]
  double max_accel = 0.0;     ///< largest |a - a_c| [m/s^2]
  double rms_position = 0.0;  ///< RMS of x - x_d [m]
  double max_position = 0.0;  ///< largest |x - x_d| [m]
};

/// What iterateDrive returns.
struct DriveIterationResult {
  DriveIterationOptions::Method method = DriveIterationOptions::Method::Model;
  double t0 = 0.0;             ///< time of the first sample (record time) [s]
  double dt = 0.0;             ///< sample step [s]
  std::vector<double> played;  ///< the played drive u_p [m]
  std::vector<double> drive;   ///< the next drive u_next at the same samples, held over each step [m]
  std::size_t clipped = 0;     ///< FRF: samples of the next drive clipped to +-u_max
  TrackingError measured;      ///< the trial: measured against desired
  TrackingError model_played;  ///< the model's prediction of the played drive against desired
  TrackingError predicted;     ///< the next drive: model prediction plus the disturbance, against desired
  /// FRF: the RMS acceleration error the FRF itself predicts for the next drive,
  /// IFFT(E - H dU) [m/s^2] (0 for the model method).
  double frf_predicted_rms_accel = 0.0;
  /// The disturbance d = measured - predicted along the trial: x [m], v [m/s] (smoothed), a [m/s^2].
  std::vector<double> disturbance_x, disturbance_v, disturbance_a;
  SmoothedKinematics smoother;  ///< the noise levels and crossover of the velocity estimate
  /// With DriveIterationOptions::identify: the fit of this trial. Its table is the model of
  /// the step when it converged; otherwise no step was taken (drive = played).
  std::optional<IdentificationResult> identification;
  /// The next drive's predicted trajectory (model plus disturbance) on the trial's samples,
  /// in problem time (0 at t0), with the desired motion; for a table with a spool lag, u is
  /// the spool and `command` the next drive. For trajectory.csv and the drive files.
  SeismicResult next;
  SolverSummary solver;                                      ///< Model: PRONTO on the corrected problem
  FrfEstimate frf;                                           ///< FRF: the H1 estimate used
  std::size_t frf_bins_corrected = 0, frf_bins_in_band = 0;  ///< FRF: as FrfUpdate
  double time_s = 0.0;                                       ///< wall-clock time [s]

  /// The correction was computed: the model method's identification (when asked) and PRONTO
  /// converged (the FRF always).
  bool converged() const;
  /// One line: method, measured and predicted RMS acceleration error, time.
  std::string briefReport() const;
  /// Several lines: the brief report, the errors, the solver's or the FRF's figures.
  std::string fullReport() const;
};

/// The next drive from `trial` (the played drive in trial.u, the command as sent, held over
/// each sample; the measured x and a) for Example I of `motion` on `spec` (its table, weights
/// and bounds; t_begin and t_end must be the trial's first and last sample times, and x0 the
/// state at t_begin). Throws std::invalid_argument for a trial that does not fit (fewer than 3
/// samples, a non-finite sample, no x or a, times that are not spec's window, a non-positive
/// step), a gain outside (0, 1], `identify` with the FRF method, a table with a
/// valve_delay (not supported here), or a specimen mode the trial's step does not resolve.
/// Numerical trouble of the model method's solve is in `solver` (converged() false).
DriveIterationResult iterateDrive(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                  const MeasuredTrial& trial, const DriveIterationOptions& options = {});

/// The disturbance of a trial for the model method: d = measured - F(u_p), the model's
/// (spec.table's, with its spool lag if any) response F(u_p) to the played drive trial.u held
/// over each sample from spec.x0 (the spool at rest), in x and a; the velocity from both by
/// the fixed-interval smoother of `options.disturbance`; all three through the zero-phase
/// low-pass at options.disturbance_cutoff_hz. On the trial's samples.
struct TrialDisturbance {
  std::vector<double> x, v, a;  ///< [m], [m/s], [m/s^2]
  SmoothedKinematics smoother;  ///< the noise levels and crossover of the velocity estimate
  TrackingError model_played;   ///< F(u_p) against the desired motion of `motion`
};
TrialDisturbance trialDisturbance(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                  const MeasuredTrial& trial, const DriveIterationOptions& options = {});

/// The model method's corrected problem: Example I of `motion` on `spec` for the response
/// F(u) + d, which is Example I with its reference shifted by -d (x by d.x, v by d.v, dP by
/// Mt/Ap d.a, linear between the samples of step `dt`), on `model` (the table's model of
/// spec.table; it must outlive the problem; the problem holds its own copy of d). With a
/// spool lag, iterateDrive lifts it (liftToValveModel).
TrackingProblem<ShaketableModel<double>> correctedProblem(const ConsistentMotion& motion,
                                                          const SeismicProblemSpec& spec,
                                                          const ShaketableModel<double>& model,
                                                          const TrialDisturbance& d, double dt);

/// The objective J of Example I (paper eq. 14; the lifted problem with a spool lag) of
/// `motion` on `spec` (its table, weights and x0) for the drive `u` held over each step `dt`
/// from spec.t_begin: along the response of spec.table's model (simulateHeldDrive), the
/// state term of the running cost by the trapezoidal rule over the samples, the input term
/// exactly for the held drive (u_k over [t_k, t_k+1)), plus the terminal term at the last
/// sample; the bounds' barrier is not in it. With spec.table a table's "true" parameters, the
/// drive's score on that table (docs/iteration.md, "Validation without hardware").
double heldDriveObjective(const ConsistentMotion& motion, const SeismicProblemSpec& spec, const std::vector<double>& u,
                          double dt);

/// The response of `table`'s model (the valve model when it has a spool lag) from `x0` (the
/// spool at rest) to the drive `u` held over each step `dt`, by one classical RK4 step per
/// sample: the states (x, v, dP, sP[, spool]) at every sample (states x samples).
Eigen::MatrixXd simulateHeldDrive(const TableParams& table, const Eigen::Vector4d& x0, const std::vector<double>& u,
                                  double dt);

}  // namespace shaketraj
