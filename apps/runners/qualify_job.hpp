#pragma once
/// \file qualify_job.hpp
/// What `shaketraj qualify` runs on a job (docs/qualify.md), for the CLI and the Python
/// package.

#include <string>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/io/qualify_config.hpp"

namespace shaketraj {

/// The qualification of `config`: the phases of its `from:` record, if any (read, at least
/// two samples, resampled at the motion's step into config.spec.phase_source; named
/// `from_label` in the results when that is not empty, for a record the caller wrote to a
/// temporary file), then qualify() with `progress` (a line per solve and per level). An
/// invalid spec or options are an InputError naming config.job.origin.
QualificationReport runQualifyJob(QualifyConfig& config, const ProgressFn& progress,
                                  const std::string& from_label = "");

}  // namespace shaketraj
