#pragma once
/// \file qualify_config.hpp
/// `shaketraj qualify <job.yaml>` (docs/qualify.md): the blocks of a solve job that describe
/// the table and the solve (`table`, `prepare`, `weights`, `bounds`, `ends`, `solver`,
/// `output`, `drive`; no `record`) and the test:
///
///     rrs:                               # the required response spectrum
///       standard: ac156                  #   AC156's horizontal RRS from sds [g] and z_over_h, or
///       sds: 0.5
///       z_over_h: 0.0
///       # points: [[1.3, 0.5], [8.3, 0.5], [33.3, 0.2]]   corner points [Hz, units]
///       # units: g                       # g | m/s^2 (of the points)
///       damping: 0.05                    # of the oscillators, in (0, 1)
///       band: [1.3, 33.3]                # where the TRS must envelop [Hz]; default: the first to the last corner
///       tolerance: [0.9, 1.3]            # TRS / RRS must stay within
///       resolution: 6                    # check frequencies per octave
///       ordinate: absolute               # absolute | pseudo acceleration
///     duration: {ramp_up: 5, strong: 20, ramp_down: 5}   # [s]
///     seed: 1                            # of the synthesis's random phases
///     from: {path: records/elcentro_1940_ns.csv, units: g}   # optional: a record's phases instead
///     level: 1.0                         # factor on the RRS of the verdict
///     qualify:                           # how it is computed (all optional)
///       max_corrections: 6
///       level_search: {enabled: true, max_level: 8, min_level: 0.015625, growth: 2,
///                      relative_width: 0.02, max_levels: 14}
///       near_bound_fraction: 0.9
///
/// Unknown keys and impossible values are InputErrors naming the file, line and key.

#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/qualification.hpp"

namespace shaketraj {

/// A qualify job.
struct QualifyConfig {
  /// The table, weights, bounds, ends, eq. 13 weights, solver, output and drive (no record;
  /// its window is the whole motion). The default ends are QualifyConfig's: the motion
  /// starts and ends at rest already.
  SolveConfig job;
  QualificationSpec spec;
  QualificationOptions options;
  std::optional<RecordSpec> from;  ///< the record whose phases start the synthesis
  std::string rrs_description;     ///< "AC156, S_DS 0.5 g, z/h 0" or "4 corner points"
  /// Ground at rest around the motion when the job has no `ends:` [s]: 1 s before, 2 s after
  /// (the motion is at rest at both ends; the settle lets eq. 13's motion come to rest).
  static constexpr double kDefaultLeadIn = 1.0, kDefaultSettle = 2.0;
  /// The shortest strong part a job may ask for [s] (AC156 asks for about 20 s).
  static constexpr double kMinimumStrong = 5.0;
  /// The drive rate when the job has no `drive:` block [Hz].
  static constexpr double kDefaultDriveRate = 1024.0;
};

QualifyConfig loadQualifyConfig(const std::string& path);
QualifyConfig parseQualifyConfig(const std::string& yaml_text, const std::string& origin);

/// summary.json of a qualification (docs/qualify.md).
Json qualifySummaryJson(const QualificationReport& report, const QualifyConfig& config);
/// The short human-readable report.
std::string formatQualifyReport(const QualificationReport& report, const QualifyConfig& config);
/// trs.csv: `f_hz,rrs_m_s2,trs_desired_m_s2,trs_achieved_m_s2,ratio` at the configured level.
std::string qualifyTrsCsv(const QualificationReport& report);
/// The figure's gnuplot script, writing its PNG to `output`: the TRS (desired and achieved)
/// against the RRS and its band on a log-frequency axis [g], and the achieved table
/// acceleration over time with the strong part marked.
std::string qualifyFigureScript(const QualificationReport& report, const QualifyConfig& config,
                                const std::string& output);
/// That figure as a PNG. False without gnuplot.
bool plotQualifyFigure(const std::string& png_path, const QualificationReport& report, const QualifyConfig& config);

/// The files of `shaketraj qualify` in `directory` (created if need be), each atomically:
/// trs.csv, trajectory.csv, report.txt, on a pass the drive files (drive.csv, drive.f64,
/// drive.json; a fail removes an earlier run's), with `plot` qualify.png when gnuplot is
/// there, and summary.json last. Returns the paths written, in that order.
std::vector<std::string> writeQualifyFiles(const std::string& directory, const QualificationReport& report,
                                           const QualifyConfig& config, bool plot);

}  // namespace shaketraj
