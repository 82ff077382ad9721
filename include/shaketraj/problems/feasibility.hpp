#pragma once
/// \file feasibility.hpp
/// Will this table reproduce this record? A verdict from a compatible trajectory (paper
/// Example I): the response spectrum of the achieved table acceleration against the
/// target's (the record's) over a period band, within a tolerance band (default -10% /
/// +30%, as acceptance criteria for shake-table test spectra usually are); RMS and peak
/// errors; and, when it fails, the limiting factor:
///  - stroke: the table displacement bound is active (or used to near_bound_fraction);
///  - velocity: the spool is at its bound (the valve cannot pass more flow: the velocity
///    limit of the table);
///  - force: a chamber pressure is at its bound (the actuator force capacity);
///  - specimen_force: the same, on a table carrying a specimen whose reaction on the platen is
///    most of the actuator's force where it is used most (its resonance asks for the force);
///    (for each, "at its bound" also means used to near_bound_fraction of it);
///  - bandwidth: no bound is active and the misfit is at short periods, where the
///    oil-column resonance and the valve effort weight limit tracking;
///  - baseline: no bound is active and the misfit is at long periods, where the
///    consistent-motion correction (eq. 13) removes content (lower its position weight);
///  - solver: the optimisation did not converge (then no verdict on the table).
/// And the largest scale factor of the record that the table still reproduces, by a
/// bracketing search on the scale, each solve warm-started from the nearest previous one.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/signal/accelerogram.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj {

/// The spectral acceptance test.
struct SpectrumAcceptance {
  /// Oscillators: 5% damping, 60 periods from 0.05 s to 2 s (a broad band for building
  /// specimens; set it to the specimen's, e.g. 0.2 T1 to 1.5 T1. Longer periods are what
  /// the consistent-motion correction of eq. 13 trades for a finite stroke).
  ResponseSpectrumOptions spectrum{0.05, 0.05, 2.0, 60, {}};
  double lower = -0.10;  ///< PSA(achieved)/PSA(target) - 1 must be >= this ...
  double upper = 0.30;   ///< ... and <= this at every period of the band
};

/// The scale search.
struct ScaleSearchOptions {
  bool enabled = true;           ///< search for the largest scale that passes
  double max_scale = 8.0;        ///< upper end of the search (relative to the configured scale)
  double min_scale = 1.0 / 64;   ///< lower end
  double growth = 2.0;           ///< bracketing factor
  double relative_width = 0.02;  ///< stop when hi/lo - 1 is below this
  int max_solves = 14;           ///< solves in all (bracketing + bisection)
};

/// What the check needs besides the solve job.
struct FeasibilityOptions {
  SpectrumAcceptance acceptance;
  ScaleSearchOptions scale;
  /// A misfit at periods shorter than this is a bandwidth limit, at longer ones a
  /// baseline one (when no bound is active) [s].
  double bandwidth_period = 0.5;
  /// A misfit with a bound used to this fraction (max |u|/u_max, max |x|/stroke, peak
  /// chamber pressure swing over Ps - Pr) is blamed on that bound even where it is not
  /// reported active: the barrier keeps the trajectory a little inside.
  double near_bound_fraction = 0.9;
  /// A force limit is the specimen's (LimitingFactor::SpecimenForce) when, where the actuator is
  /// used most, the specimen's base shear is at least this fraction of the actuator force
  /// Ap |dP|. Default 0.5 (the specimen asks for more of the force than the platen).
  double specimen_force_share = 0.5;
  /// One line per solve, the warm start that a cold retry follows included (the solver's
  /// own lines: SeismicJob::solver).
  ProgressFn progress;
};

/// What limits a record on a table (docs/check.md).
enum class LimitingFactor { None, Stroke, Velocity, Force, SpecimenForce, Bandwidth, Baseline, Solver };
const char* toString(LimitingFactor f);

/// Target and achieved spectra on the same periods.
struct SpectrumComparison {
  std::vector<double> period;    ///< [s]
  std::vector<double> target;    ///< PSA of the record (over the window) [m/s^2]
  std::vector<double> achieved;  ///< PSA of the achieved table acceleration [m/s^2]
  std::vector<double> ratio;     ///< achieved/target - 1
  double worst_ratio = 0.0;      ///< the ratio farthest outside (or nearest to) the band
  double worst_period = 0.0;     ///< its period [s]
  bool within = false;           ///< every ratio in [lower, upper]
};

/// The verdict for one solve.
struct Verdict {
  bool pass = false;
  LimitingFactor factor = LimitingFactor::None;
  std::string reason;  ///< one sentence for the report
  SpectrumComparison spectra;
  double scale = 1.0;        ///< record scale of this solve (relative to the configured scale)
  TrackingErrors errors;     ///< over the record window (SeismicResult::window)
  TrackingErrors end_layer;  ///< over the end layer (SeismicResult::end_layer)
  double max_abs_u = 0, max_abs_x = 0;
  double objective = 0;
  SolverStatus status = SolverStatus::InvalidProblem;
  int evaluations = 0;                   ///< the solve's objective evaluations (SolverSummary::evaluations)
  int iterations = 0;                    ///< the solve's iterations (PRONTO's or Ipopt's; 0 for NLopt)
  double time_s = 0;                     ///< the solve's wall time [s]
  std::vector<ActiveConstraint> active;  ///< record time
};

/// Judges a solved problem: `record` is the target over the solve's record window (same
/// scale), against the achieved acceleration over the same window.
Verdict judgeSeismic(const SeismicResult& result, const Accelerogram& record, const SeismicProblemSpec& spec,
                     const FeasibilityOptions& options);

/// `achieved` against `target` on the same `period`s [s]: ratio = achieved / target - 1, the
/// worst ratio (farthest outside the band, or nearest to its edge) and its period, within.
SpectrumComparison compareSpectra(std::vector<double> period, std::vector<double> target, std::vector<double> achieved,
                                  const SpectrumAcceptance& band);

/// The verdict of a solved Example I whose spectrum compares with a target as `spectra`
/// says: the solver's figures; pass when the spectra are within the band, the solve
/// converged and no bound is crossed; else the limiting factor (the file comment's rules:
/// the crossed or tightest active bound, a bound used to near_bound_fraction, bandwidth at
/// periods below options.bandwidth_period, baseline above, or the solver) and its reason,
/// where `where(period)` names a point of the spectrum ("0.068 s", "14.6 Hz"). judgeSeismic
/// is this on the record's PSA; `shaketraj qualify` judges a required response spectrum
/// with it (problems/qualification.hpp). Verdict::scale is left at 1.
Verdict judgeTrajectory(const SeismicResult& result, const SeismicProblemSpec& spec, const FeasibilityOptions& options,
                        SpectrumComparison spectra, const std::function<std::string(double)>& where);

/// The result of a scale search: the largest passing scale `lo` and the smallest failing
/// one `hi` found (either may be absent), and the scales tried after scale 1.
struct ScaleBracket {
  std::optional<double> lo, hi;
  std::vector<double> tried;
};

/// The search: from scale 1 (whose outcome is `passes_at_one`), multiply (or divide) by
/// `growth` until the outcome changes or the search range ends, then bisect in log scale
/// until hi/lo - 1 <= relative_width; at most max_solves calls in all, counting scale 1.
/// `passes(k)` solves and judges the record at scale k.
ScaleBracket bracketScale(const std::function<bool(double)>& passes, const ScaleSearchOptions& options,
                          bool passes_at_one);

/// The scale search from the verdict `at_one` at scale 1: bracketScale with `passes` when
/// options.enabled and the verdict passes or is limited by a bound (stroke, velocity, force:
/// a limit a smaller scale can remove); otherwise no search, `skipped` saying why ("disabled",
/// or the limit, `noun` naming the scale in it: "scale", "level"), and the bracket is hi = 1
/// for a failing verdict, empty for a passing one. `skipped` is empty when the search ran.
ScaleBracket searchScale(const Verdict& at_one, const std::function<bool(double)>& passes,
                         const ScaleSearchOptions& options, const char* noun, std::string& skipped);

/// What caps the largest passing scale of a record (docs/check.md), pass or fail.
struct ScaleLimit {
  /// The limiting factor of the verdict at `scale`; None when no solve failed (the record
  /// passes at every scale tried, up to the search's upper end, or no search ran).
  LimitingFactor factor = LimitingFactor::None;
  std::optional<double> scale;  ///< where it binds: the smallest failing scale solved (relative)
  std::string reason;           ///< that verdict's reason
};

/// The limit of a check: the verdict among `trials` at the failing scale `fails_at` (the
/// search's hi, or 1 for a failing verdict without a search); none when `fails_at` is none.
ScaleLimit scaleLimit(const std::vector<Verdict>& trials, std::optional<double> fails_at);

/// The check of one record: the verdict at the configured scale, and the scale search.
struct FeasibilityReport {
  Verdict verdict;                    ///< at the configured scale
  SeismicResult result;               ///< its trajectory
  std::optional<double> max_scale;    ///< largest passing scale found (relative), if searched and any passed
  bool max_scale_bounded = false;     ///< a failing scale above it was found (else it is the search's max_scale)
  ScaleLimit limit;                   ///< what caps max_scale, and the scale at which it binds
  std::vector<Verdict> trials;        ///< every verdict of the search, in order (one per scale)
  int solves = 0;                     ///< solves run, a cold retry of a failed warm start included
  std::string search_skipped_reason;  ///< why no scale search ran, when it did not
  double time_s = 0;
};

/// Runs the check of `job` on `record` (read whole, at the configured scale): the window,
/// the weights and the solver are the job's; options.progress receives one line per solve.
FeasibilityReport checkFeasibility(const Accelerogram& record, const SeismicJob& job,
                                   const FeasibilityOptions& options);

}  // namespace shaketraj
