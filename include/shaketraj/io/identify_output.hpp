#pragma once
/// \file identify_output.hpp
/// The results of `shaketraj identify` (docs/identification.md): the identified table file,
/// summary.json, fit.csv and fit.png. Each function returns the text (or draws the figure);
/// the caller writes it atomically.

#include <string>

#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/json.hpp"
#include "shaketraj/problems/identification.hpp"

namespace shaketraj {

/// `identified.yaml`: a complete table file (tableConfigToYaml) with the estimates, headed by
/// comments naming the job, the status and every estimate with its standard error, the ones
/// the data do not determine marked.
std::string identifiedTableYaml(const IdentifyConfig& config, const IdentificationResult& result);
/// identified_specimen.yaml: the fitted specimen (a specimen file, io/table_config.hpp) with
/// the same header; empty when the job's table carries no specimen.
std::string identifiedSpecimenYaml(const IdentifyConfig& config, const IdentificationResult& result);

/// `summary.json`: `status`, `converged`, `message`, `parameters` ({name: {initial, value,
/// std_error, relative_std_error, lower, upper, at_bound, identifiable, note, unit}}),
/// `correlation` ({names, matrix}), `singular_values`, `rms_residual` ({channel: [SI]}),
/// `rms_measured`, `rms_initial`, `weights`, `residual_autocorrelation` ({channel: lag-one}),
/// `residuals_white`, `iterations`, `simulations`, `cost`, `initial_cost`,
/// `gradient_norm`, `time_s`, `samples`, `substeps`, `measured` (the file), `table` (nominal
/// name).
Json identifySummaryJson(const IdentifyConfig& config, const MeasuredTrial& trial, const IdentificationResult& result);

/// `fit.csv`: `t` and, for each measured channel c, `c_measured,c_model` (SI units).
std::string identifyFitCsv(const MeasuredTrial& trial, const IdentificationResult& result);

/// `fit.png`: one panel per measured channel (measured and model over time) and a panel of
/// the residuals in % of each channel's RMS. Returns false when gnuplot is not available.
bool plotIdentificationFit(const std::string& png_path, const MeasuredTrial& trial, const IdentificationResult& result);

}  // namespace shaketraj
