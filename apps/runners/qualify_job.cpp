#include "qualify_job.hpp"

#include <stdexcept>

#include "shaketraj/io/errors.hpp"
#include "shaketraj/io/record.hpp"

namespace shaketraj {

QualificationReport runQualifyJob(QualifyConfig& config, const ProgressFn& progress, const std::string& from_label) {
  if (config.from) {
    const Accelerogram rec = readRecord(*config.from);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    if (!from_label.empty()) config.from->path = from_label;
    config.spec.phase_source = resampleLinear(rec, config.options.dt);
  }
  try {
    return qualify(config.job, config.spec, config.options, progress);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.job.origin, 0, "", e.what());
  }
}

}  // namespace shaketraj
