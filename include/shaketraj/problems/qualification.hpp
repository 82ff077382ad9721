#pragma once
/// \file qualification.hpp
/// Qualification to a required response spectrum (RRS; docs/qualify.md): can this table
/// produce a motion whose test response spectrum (TRS) envelops the RRS, and with what
/// drive? The motion is judged by what the table does, not by what was asked:
///
///  1. a desired motion is synthesised by spectral matching (signal/spectral_matching.hpp)
///     to aim x level x RRS at the fractional-octave frequencies of the band, with the
///     test's ramps and strong part, starting and ending at rest;
///  2. its compatible trajectory on the table is solved as Example I (solveSeismic: the
///     consistent motion of eq. 13, the same weights, bounds and solver as `solve`);
///  3. the TRS of the achieved table acceleration is compared with level x RRS: it passes
///     when lower <= TRS / RRS <= upper at every frequency of the band;
///  4. if not, the target of the synthesis is corrected by aim x RRS / TRS(achieved) at each
///     frequency and the motion matched and solved again, until it passes, max_corrections
///     is reached, or a correction stops bringing the achieved TRS closer to the band;
///  5. a failing verdict names its limiting factor as `check` does (judgeTrajectory,
///     problems/feasibility.hpp), and the largest level that passes is searched by
///     bracketing and bisection on the level (bracketScale), each level qualified from the
///     start (so that the verdict at a level does not depend on the search), its first solve
///     warm-started from the first solve of the nearest level solved, scaled (the same motion
///     scaled), its corrections from the solve before them.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/problems/feasibility.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/signal/ground_motion.hpp"
#include "shaketraj/signal/required_spectrum.hpp"
#include "shaketraj/signal/spectral_matching.hpp"

namespace shaketraj {

/// What the test asks for.
struct QualificationSpec {
  RequiredSpectrum rrs;  ///< the RRS at level 1 [m/s^2], and its damping
  /// Where the TRS must envelop the RRS [Hz]; inside the RRS's corner frequencies.
  std::array<double, 2> band{1.3, 33.3};
  double lower = 0.9;                                      ///< TRS / RRS must be >= this ...
  double upper = 1.3;                                      ///< ... and <= this at every frequency of the band
  double resolution = 6.0;                                 ///< frequencies per octave of the check (6: 1/6 octave)
  SpectralOrdinate ordinate = SpectralOrdinate::Absolute;  ///< the TRS's ordinate
  MotionEnvelope duration;                                 ///< ramp up, strong part, ramp down [s]
  std::uint64_t seed = 1;                                  ///< seed of the synthesis's phases
  /// A record's samples at the motion step (QualificationOptions::dt) whose phases the
  /// synthesis starts from; empty: random phases from the seed.
  std::vector<double> phase_source;
  double level = 1.0;  ///< the factor on the RRS of the verdict (> 0)
  /// Throws std::invalid_argument for an invalid RRS, a band outside its corners or empty,
  /// a tolerance that does not bracket 1, resolution <= 0, level <= 0 or an invalid duration.
  void validate() const;
};

/// How the qualification is computed.
struct QualificationOptions {
  /// The motion's sampling step [s]: the solve's step, so that the reference's knots are
  /// the grid's. Default kSeismicDiscreteStep (2 ms).
  double dt = kSeismicDiscreteStep;
  /// The band's upper end must be resolved by this many motion steps per period [-]
  /// (f_hi <= 1 / (points_per_period dt)); default 10 (50 Hz at 2 ms).
  double points_per_period = 10.0;
  /// The content of the synthesis, relative to the band: harmonics from content_low x f_lo
  /// to content_high x f_hi [-]. Defaults 1/sqrt(2) (half an octave below the band, so that
  /// its lowest oscillator is excited from both sides) and 1 (nothing above the band: it
  /// would only ask the table for bandwidth the TRS does not need).
  double content_low = 0.70710678118654752;
  double content_high = 1.0;
  int match_iterations = 30;      ///< spectral-matching iterations per match (>= 1); default 30
  double match_tolerance = 0.03;  ///< |TRS(desired) / target - 1| a match stops at [-]; default 0.03
  /// Corrections of the target from the achieved TRS after the first solve (>= 0); default 6.
  int max_corrections = 6;
  /// A correction that does not shrink the achieved TRS's largest excursion out of the band
  /// (in log) below this fraction of the best one so far ends the corrections [-]; default 0.8.
  double min_progress = 0.8;
  /// The achieved TRS is aimed at aim x RRS [-]; default 0: the band's geometric middle,
  /// sqrt(lower x upper).
  double aim = 0.0;
  /// A solve from rest whose desired motion (eq. 13) uses more than this fraction of the
  /// stroke bound or of the table's no-load velocity starts from the solution of the same
  /// motion scaled down to this use, scaled back up [-]: from the desired curve itself the
  /// first projection can leave the bounds far behind. Default 0.5; 0: never.
  double continuation_use = 0.5;
  /// The level search (relative to QualificationSpec::level): growth 2 from level 1 until the
  /// verdict changes, then bisection in log level to relative_width (2 %).
  ScaleSearchOptions level_search;
  /// The limiting-factor rules of `check` (near_bound_fraction, bandwidth_period); its
  /// `acceptance` and `scale` are not used.
  FeasibilityOptions judge;
};

/// One level qualified: the motion, its trajectory, the spectra and the verdict.
struct QualificationTrial {
  double level = 1.0;  ///< relative to QualificationSpec::level
  /// At the check frequencies (QualificationReport::f) [m/s^2]: the RRS at this level, the
  /// TRS of the desired motion (the last one synthesised), the TRS of the achieved table
  /// acceleration.
  std::vector<double> rrs, trs_desired, trs_achieved;
  Accelerogram desired;       ///< the motion asked of the table (t0 = 0, at QualificationOptions::dt)
  SpectralMatchReport match;  ///< how its synthesis matched its target
  SeismicResult result;       ///< its compatible trajectory (the kept correction's)
  /// The first solve's trajectory (no correction: the motion matched to aim x level x RRS),
  /// when it converged; empty otherwise. The synthesis is linear in its target, so another
  /// level's first motion is this one scaled, and this trajectory scaled is that solve's warm
  /// start (qualify's level search).
  Solution<ShaketableModel<double>> first;
  /// The problem solved: the job's, its span set by windowSeismic (record time: the motion
  /// from 0 to duration(), the ends around it).
  SeismicProblemSpec problem;
  /// The verdict: pass, factor and reason; the solver's figures; spectra as a comparison with
  /// period = 1 / f, target = RRS, achieved = TRS, ratio = TRS / RRS - 1.
  Verdict verdict;
  std::vector<double> short_f;                ///< frequencies where TRS < lower x RRS [Hz]
  std::vector<double> over_f;                 ///< frequencies where TRS > upper x RRS [Hz]
  double min_ratio = 0.0, min_ratio_f = 0.0;  ///< the smallest TRS / RRS and its frequency [Hz]
  double max_ratio = 0.0, max_ratio_f = 0.0;  ///< the largest and its frequency [Hz]
  GroundMotionParameters achieved;            ///< of the achieved table acceleration over the motion
  int corrections = 0;                        ///< target corrections made (of the kept solve)
  int solves = 0;                             ///< solves run (a cold retry included)
  double time_s = 0.0;
  /// The kept solve converged: its spectra and peaks are the table's (else they are the
  /// last iterate's, no motion of the table).
  bool converged() const { return result.solution.summary.converged(); }
};

/// The qualification: the verdict at the configured level and the largest passing level.
struct QualificationReport {
  std::vector<double> f;              ///< the check frequencies [Hz]
  QualificationTrial trial;           ///< at the configured level (relative level 1)
  std::optional<double> max_level;    ///< largest passing level found (relative), if any
  bool max_level_bounded = false;     ///< a failing level above it was found
  ScaleLimit limit;                   ///< what caps max_level: the verdict at the smallest failing level
  std::vector<Verdict> trials;        ///< every level's verdict, in order (scale = level, relative)
  std::string search_skipped_reason;  ///< why no level search ran, when it did not
  int solves = 0;                     ///< in all
  double time_s = 0.0;
};

/// The check frequencies of `spec`: fractionalOctaveFrequencies over the band.
std::vector<double> qualificationFrequencies(const QualificationSpec& spec);

/// Throws std::invalid_argument when options.dt does not resolve the band (f_hi >
/// 1 / (points_per_period dt)), naming the step that would, or the content band reaches the
/// motion's Nyquist frequency.
void checkQualificationStep(const QualificationSpec& spec, const QualificationOptions& options);

/// Qualifies `spec` at `level` x spec.level on `job`'s table (its weights, bounds, ends,
/// eq. 13 weights and solver; its window is the whole motion); `warm_start` seeds the first
/// solve. Throws std::invalid_argument for an invalid spec or options.
QualificationTrial qualifyAtLevel(const SeismicJob& job, const QualificationSpec& spec,
                                  const QualificationOptions& options, double level,
                                  const Solution<ShaketableModel<double>>* warm_start = nullptr,
                                  const std::function<void(const std::string&)>& progress = {});

/// The verdict at the configured level and, when options.level_search.enabled and the limit
/// is a bound (or it passes), the level search. `progress` receives one line per level.
QualificationReport qualify(const SeismicJob& job, const QualificationSpec& spec, const QualificationOptions& options,
                            const std::function<void(const std::string&)>& progress = {});

}  // namespace shaketraj
