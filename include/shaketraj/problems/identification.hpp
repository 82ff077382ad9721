#pragma once
/// \file identification.hpp
/// Calibration of the table model from a measured trial (docs/identification.md).
///
/// The model (ShaketableModel, or ShaketableValveModel when the table has a spool lag, each
/// carrying the table's specimen when it has one: models/table_model.hpp) is driven by the
/// measured spool command and its channels (x, a = v' = (Ap dP + F)/Mt with F the specimen's
/// force, dP) are fitted to the measured ones by bounded Levenberg-Marquardt on
///   cost = 1/2 sum_c w_c sum_k ((y_c(t_k) - m_c(t_k)) / rms(m_c))^2,
/// each channel normalised by the RMS of its measurement. The simulation is the classical
/// RK4 method on sub-steps of the sample step, and the Jacobian of the simulated channels
/// over the unknowns is the exact derivative of that discrete simulation (the tangent of
/// every RK4 stage, with df/dp from the models' calcParamDiff). Unknowns are scaled:
/// log(p/p_start) for the table and specimen parameters, (s - s_start)/scale for the initial
/// state.
///
/// At the end, the Gauss-Newton covariance (the sandwich form with each channel's residual
/// variance) gives standard errors and correlations; parameters the data do not determine
/// (a direction of tiny singular value, a large relative standard error, a correlation
/// near +-1) are flagged as not identifiable.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/models/table_model.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// The measured channels of a trial.
enum class TrialChannel : int {
  x,  ///< table displacement [m]
  a,  ///< table acceleration [m/s^2]
  dP  ///< load pressure P1 - P2 [Pa]
};
/// Number of TrialChannel values.
inline constexpr int kTrialChannelCount = 3;
/// The channel's name ("x", "a", "dP").
const char* toString(TrialChannel c);
/// The channel's SI unit.
const char* unitOf(TrialChannel c);

/// A trial: the spool command as sent and the measured channels, at a uniform step.
struct MeasuredTrial {
  double t0 = 0.0;        ///< time of the first sample [s]
  double dt = 0.0;        ///< sample step [s] (> 0)
  std::vector<double> u;  ///< spool command as sent [m]
  /// Measured channels, indexed by TrialChannel; an empty vector: not measured.
  std::array<std::vector<double>, kTrialChannelCount> y;

  /// Number of samples.
  std::size_t size() const { return u.size(); }
  /// Whether channel `c` was measured.
  bool has(TrialChannel c) const { return !y[static_cast<std::size_t>(c)].empty(); }
  /// Channel `c`.
  const std::vector<double>& channel(TrialChannel c) const { return y[static_cast<std::size_t>(c)]; }
  std::vector<double>& channel(TrialChannel c) { return y[static_cast<std::size_t>(c)]; }
};

/// Something a fit estimates: a table parameter, a parameter of a specimen mode, or a
/// component of the state at the first sample (x, v, dP, sP; by default the table starts at
/// rest, and the specimen's modes always do).
struct FitUnknown {
  /// Which kind of unknown.
  enum class Kind { TableParameter, InitialState, SpecimenParameter };
  Kind kind = Kind::TableParameter;               ///< table or specimen parameter, or initial state
  TableParameter parameter = TableParameter::Mt;  ///< for Kind::TableParameter
  int state = 0;                                  ///< for Kind::InitialState: 0..3 = x, v, dP, sP
  std::optional<double> initial;                  ///< starting value [SI]; default: see IdentificationOptions
  std::optional<double> lower, upper;             ///< bounds [SI]; default: see IdentificationOptions
  int mode = 0;  ///< for Kind::SpecimenParameter: the mode, 0-based (its key numbers it from 1)
  SpecimenParameter specimen_parameter = SpecimenParameter::mass;  ///< for Kind::SpecimenParameter

  /// A table parameter with default start and bounds.
  static FitUnknown table(TableParameter q) { return {Kind::TableParameter, q, 0, {}, {}, {}}; }
  /// Component `i` (0..3 = x, v, dP, sP) of the initial state, starting at rest.
  static FitUnknown initialState(int i) { return {Kind::InitialState, TableParameter::Mt, i, {}, {}, {}}; }
  /// Parameter q of specimen mode `mode` (0-based), starting at the table's specimen value.
  static FitUnknown specimen(int mode, SpecimenParameter q) {
    FitUnknown u;
    u.kind = Kind::SpecimenParameter;
    u.mode = mode;
    u.specimen_parameter = q;
    return u;
  }
};
/// The unknown's key: the table parameter's (e.g. "Kl"), a specimen mode's "mode<i>.mass",
/// "mode<i>.frequency", "mode<i>.damping" (i from 1), or "x_init", "v_init", "dP_init", "sP_init".
std::string nameOf(const FitUnknown& p);
/// The unknown's SI unit.
std::string unitOf(const FitUnknown& p);
/// The unknown of a key (as nameOf); nullopt for anything else.
std::optional<FitUnknown> fitUnknownFromString(const std::string& key);

/// How the spool command runs between two samples.
enum class CommandHold {
  ZeroOrder,  ///< held at the sample's value until the next (what a DAC outputs; the default)
  Linear      ///< linear between samples (a command logged slower than the controller ran)
};

/// Settings of identifyTable. Every field has a default.
struct IdentificationOptions {
  // --- simulation
  CommandHold command_hold = CommandHold::ZeroOrder;  ///< the command between samples
  /// Largest RK4 step [s]: each sample interval is split into ceil(dt / max_step) equal
  /// steps (2.5e-4 s: |lambda h| ~ 0.06 for table A's 37 Hz oil column). Default 2.5e-4.
  double max_step = 2.5e-4;
  /// With a specimen, each mode's period spans at least this many RK4 steps (the job refuses a
  /// mode max_step does not resolve). Default kDefaultStepsPerModePeriod (10).
  double steps_per_mode_period = kDefaultStepsPerModePeriod;
  /// With a spool lag: the spool at the first sample [m], held (not fitted). Default 0, at
  /// rest, as a trial from rest; a window cut from a longer trial starts where the spool is.
  double initial_spool = 0.0;
  // --- cost
  /// Weight of each channel's normalised residual, indexed by TrialChannel (default 1 each;
  /// 0 leaves a measured channel out of the fit; a weighted channel must be measured).
  std::array<double, kTrialChannelCount> weights{1.0, 1.0, 1.0};
  // --- start and bounds of the unknowns without their own
  /// Default bounds of a table parameter: [p_start / f, p_start * f] with f this factor
  /// (Cd is also kept <= 1). Default 10.
  double default_bound_factor = 10.0;
  /// Start of valve_tau when it is estimated and the table has none (valve_tau = 0) [s].
  /// Default 2e-3 (a spool corner near 80 Hz, mid-range of servovalves).
  double valve_tau_start = 2e-3;
  /// Start of a specimen mode's damping when it is estimated and the specimen gives 0 (a log
  /// scale cannot start at 0) [-]. Default 0.02.
  double specimen_damping_start = 0.02;
  /// Largest default upper bound of a specimen mode's damping (a mode is underdamped) [-].
  /// Default 0.9.
  double specimen_damping_upper = 0.9;
  /// Default bounds of an initial-state component: +- this many state scales
  /// (tableStateScale: x0, the no-load velocity, Ps - Pr, Ps - Pr). Default 1.
  double default_state_bound = 1.0;
  // --- Levenberg-Marquardt
  int max_iterations = 100;  ///< Jacobian evaluations (iterations) allowed. Default 100.
  /// Stop when an accepted step changes every scaled unknown by less than this (the relative
  /// change of a parameter; the change of a state in state scales). Default 1e-8.
  double step_tolerance = 1e-8;
  /// Stop when an accepted step lowers the cost by less than this fraction of it. Default 1e-12.
  double cost_tolerance = 1e-12;
  /// Stop when an accepted step lowers chi^2 = cost / (cost / residuals), the cost in units of
  /// the residual variance it implies, by less than this: N_residuals (cost_before - cost) /
  /// cost < chi2_tolerance. A chi^2 change of 1e-3 moves the estimates by a few hundredths of
  /// their standard errors (what the data cannot tell apart); it ends the slow creep of a fit
  /// along a direction the data barely see. Default 1e-3.
  double chi2_tolerance = 1e-3;
  /// Stop when the largest projected-gradient component, relative to the cost, is below this.
  /// Default 1e-12.
  double gradient_tolerance = 1e-12;
  /// Initial damping lambda relative to the largest diagonal entry of J'J. Default 1e-4.
  double initial_damping = 1e-4;
  /// Least ratio of the actual to the predicted cost decrease for a step to be accepted.
  /// Default 1e-4.
  double acceptance_ratio = 1e-4;
  /// Consecutive rejected steps before giving up (status NoDescent). Default 30.
  int max_rejections = 30;
  /// Largest change of any scaled unknown in one step (a trust bound on the log of a
  /// parameter: 1 = a factor e). Default 1.
  double max_scaled_step = 1.0;
  // --- identifiability
  /// Singular values of the column-normalised Jacobian below this fraction of the largest
  /// span directions the data do not determine. Default 1e-8.
  double rank_tolerance = 1e-8;
  /// An unknown whose weight in such a direction (|component of the right singular vector|)
  /// exceeds this is not identifiable. Default 0.1.
  double null_space_participation = 0.1;
  /// Largest relative standard error (std / |value|; for a state, std / state scale) of an
  /// identifiable unknown. Default 0.1.
  double max_relative_std_error = 0.1;
  /// Largest |correlation| of an identifiable unknown with any other. Default 0.999.
  double max_correlation = 0.999;
  /// Largest lag-one autocorrelation of a channel's residual for it to pass as white noise
  /// (white noise: about 1/sqrt(samples); a model that misses a dynamic: near 1). The
  /// standard errors assume white residuals. Default 0.5.
  double max_residual_autocorrelation = 0.5;
  // --- reporting
  /// Called after every iteration with a one-line progress message (none when empty).
  std::function<void(const std::string&)> progress;
};

/// The start and bounds a fit uses for one unknown [SI]: its own, or the defaults of
/// IdentificationOptions (parameters: the table's or specimen's value, within a factor
/// default_bound_factor either way, Cd <= 1 and a mode's damping <= specimen_damping_upper;
/// initial-state components: 0 within default_state_bound state scales).
struct FitRange {
  double start = 0.0, lower = 0.0, upper = 0.0;
  /// Why they cannot be used (empty when they can): a parameter not starting positive, a
  /// non-positive lower bound, lower >= upper, a start outside the bounds, a mode the
  /// specimen does not have.
  std::string problem;
  bool problem_in_bounds = false;  ///< the problem is in the bounds (else in the start)
};
/// The range of unknown `q` on table `nominal` (see FitRange).
FitRange fitRange(const TableParams& nominal, const FitUnknown& q, const IdentificationOptions& options);

/// The simulated channels of a trial and, when requested, their Jacobian over the unknowns.
struct TrialSimulation {
  /// Simulated channels (x, a, dP), one row per TrialChannel, one column per sample [SI].
  Eigen::MatrixXd y;
  /// d y_c / d theta for each channel c (samples x unknowns), in the scaled unknowns theta of
  /// the fit (log for table parameters, state scales for the initial state); empty unless
  /// requested.
  std::array<Eigen::MatrixXd, kTrialChannelCount> jacobian;
  /// The state at every sample (states x samples): (x, v, dP, sP[, spool][, y_1, z_1, ...]).
  Eigen::MatrixXd states;
  /// False when the simulation left the finite numbers (the table left its domain, or the
  /// RK4 step was unstable); then y is meaningless after failed_at.
  bool finite = true;
  std::size_t failed_at = 0;  ///< first sample that is not finite
};

/// Simulates `trial`'s command on `table` from `initial_state` (x, v, dP, sP; the spool, when
/// the table has a lag, starts at options.initial_spool, by default at rest, 0, as the trial
/// emulator's and the lifted problem's).
/// When `unknowns` is non-empty, also the Jacobian over them at their values in `table` /
/// `initial_state` (scaled as in the fit: the derivative over log p of a table parameter,
/// over s / scale of a state). The command is delayed by table.valve_delay (linear
/// interpolation of the samples; zero before the delay).
TrialSimulation simulateTrial(const TableParams& table, const MeasuredTrial& trial,
                              const Eigen::Vector4d& initial_state, const std::vector<FitUnknown>& unknowns,
                              const IdentificationOptions& options = {});

/// What the fit found for one unknown.
struct FitEstimate {
  std::string name;                 ///< nameOf(unknown)
  std::string unit;                 ///< SI unit
  double initial = 0.0;             ///< starting value [SI]
  double value = 0.0;               ///< estimate [SI]
  double lower = 0.0, upper = 0.0;  ///< bounds used [SI]
  /// Standard error [SI] from the Gauss-Newton covariance; NaN when not determined (at a
  /// bound, or in a direction the data do not determine).
  double std_error = 0.0;
  double relative_std_error = 0.0;  ///< std_error / |value| (a state: / its scale)
  bool at_bound = false;            ///< the estimate is on a bound (not a free optimum)
  bool identifiable = true;         ///< the data determine it (see IdentificationOptions)
  std::string note;                 ///< why it is not identifiable, or at which bound it is
};

/// The fit of one channel.
struct ChannelFit {
  TrialChannel channel = TrialChannel::x;
  bool fitted = false;        ///< measured and weighted
  double weight = 0.0;        ///< the weight used
  double rms_measured = 0.0;  ///< RMS of the measurement [SI]
  double rms_residual = 0.0;  ///< RMS of model - measurement at the estimate [SI]
  double rms_initial = 0.0;   ///< the same at the start [SI]
  /// Lag-one autocorrelation of the residual at the estimate [-] (white noise: ~0).
  double residual_autocorrelation = 0.0;
  /// The residual passes as white (|autocorrelation| <= max_residual_autocorrelation).
  bool residual_white = true;
};

/// Summary of identifyTable.
struct IdentificationSummary {
  /// How the fit ended.
  enum class Status {
    Converged,          ///< a stopping test met with every unknown free of its bounds
    AtBound,            ///< a stopping test met with an unknown on a bound
    MaxIterations,      ///< max_iterations reached
    NoDescent,          ///< no step lowered the cost (max_rejections in a row)
    IntegratorFailure,  ///< the simulation at the start is not finite
  };
  Status status = Status::MaxIterations;
  int iterations = 0;                                   ///< Jacobian evaluations
  int simulations = 0;                                  ///< trial simulations (with or without the Jacobian)
  double initial_cost = 0.0;                            ///< cost at the start [-]
  double cost = 0.0;                                    ///< cost at the estimate [-]
  double gradient_norm = 0.0;                           ///< largest projected-gradient component at the estimate [-]
  double time_s = 0.0;                                  ///< wall-clock time [s]
  std::size_t samples = 0;                              ///< samples of the trial
  int substeps = 0;                                     ///< RK4 steps per sample
  std::string message;                                  ///< what stopped it, in words
  std::vector<FitEstimate> estimates;                   ///< one per unknown, in the order given
  Eigen::MatrixXd correlation;                          ///< of the free unknowns' estimates (NaN rows for the others)
  Eigen::VectorXd singular_values;                      ///< of the column-normalised Jacobian, largest first
  std::array<ChannelFit, kTrialChannelCount> channels;  ///< indexed by TrialChannel

  /// Whether the fit converged with every unknown free of its bounds.
  bool converged() const { return status == Status::Converged; }
  /// Whether every estimate is identifiable.
  bool allIdentifiable() const;
  /// Whether every fitted channel's residual passes as white noise (if not, the model misses
  /// something the trial shows, and the standard errors are too small).
  bool residualsWhite() const;
  /// One line: status, iterations, cost, time.
  std::string briefReport() const;
  /// Several lines: the brief report, each estimate with its standard error and flag, each
  /// channel's residual.
  std::string fullReport() const;
};

/// The status as a word: "converged", "at_bound", "max_iterations", "no_descent",
/// "integrator_failure".
const char* toString(IdentificationSummary::Status s);

/// What identifyTable returns.
struct IdentificationResult {
  IdentificationSummary summary;
  TableParams table;              ///< the nominal table with the estimated parameters (its specimen's too)
  Eigen::Vector4d initial_state;  ///< the (estimated or rest) state at the first sample
  TrialSimulation fit;            ///< the channels simulated at the estimate
};

/// Fits `unknowns` of the table `nominal` to `trial`. Throws std::invalid_argument for a trial
/// or unknowns that cannot be fitted (sizes, a non-positive step, a non-finite sample, a
/// weighted channel not measured, an unknown twice, a start outside its bounds); numerical
/// trouble is reported in the summary's status instead.
IdentificationResult identifyTable(const TableParams& nominal, const MeasuredTrial& trial,
                                   const std::vector<FitUnknown>& unknowns, const IdentificationOptions& options = {});

}  // namespace shaketraj
