#pragma once
/// \file check_config.hpp
/// `shaketraj check <job.yaml>`: a solve job (solve_config.hpp, docs/config.md) with an
/// optional `check:` block (docs/check.md):
///
///     check:
///       band: [-0.10, 0.30]          # PSA(achieved)/PSA(target) - 1 must stay within
///       spectrum: {damping: 0.05, period_min: 0.05, period_max: 4.0, count: 60}
///       scale_search: {enabled: true, max_scale: 8, relative_width: 0.02, max_solves: 14}
///       bandwidth_period: 0.5        # misfit below this period [s]: bandwidth, above: baseline

#include <string>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/seismic_output.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/feasibility.hpp"

namespace shaketraj {

/// A check job.
struct CheckConfig {
  SolveConfig job;
  FeasibilityOptions check;
};

CheckConfig loadCheckConfig(const std::string& path);
CheckConfig parseCheckConfig(const std::string& yaml_text, const std::string& origin);

/// summary.json of a check.
Json checkSummaryJson(const FeasibilityReport& report, const CheckConfig& config);
/// The short human-readable report.
std::string formatCheckReport(const FeasibilityReport& report, const CheckConfig& config);
/// `period_s,psa_target,psa_achieved,ratio,lower,upper` (m/s^2) of the verdict at scale 1.
std::string checkSpectraCsv(const FeasibilityReport& report, const CheckConfig& config);
/// Target vs achieved spectra with the tolerance band (PNG). False without gnuplot.
bool plotCheckSpectra(const std::string& png_path, const FeasibilityReport& report, const CheckConfig& config);
/// The figure of the verdict at scale 1 (plotSeismicFigure, io/seismic_output.hpp): the
/// solve's panels, its spectral panel the check's (target and achieved PSA on the check's
/// periods with the tolerance band), the verdict and its limit in the title.
SeismicFigureOptions checkFigureOptions(const FeasibilityReport& report, const CheckConfig& config);
/// That figure as a PNG. False without gnuplot.
bool plotCheckFigure(const std::string& png_path, const FeasibilityReport& report, const CheckConfig& config);

}  // namespace shaketraj
