#include "periodic_sweep.hpp"

#include <cstdio>

namespace shaketraj {

std::vector<PeriodicSweepPoint> runPeriodicSweep(const HybridProblemSpec& spec,
                                                 const std::vector<double>& frequencies_hz,
                                                 const PeriodicSweepOptions& options) {
  std::vector<PeriodicSweepPoint> out;
  for (const double f : frequencies_hz) {
    const PeriodicSweepPoint pt = solvePeriodicAt(spec, f, options.periodic);
    if (options.progress) {
      char b[300];
      std::snprintf(b, sizeof b,
                    "sweep: %.4g Hz  table amplitude %.4g mm  %s  max|u| %.4g mm  max|dP| %.4g MPa  %d solves  %.1fs",
                    f, 1e3 * pt.table_amplitude, pt.status.c_str(), 1e3 * pt.max_abs_u, 1e-6 * pt.max_abs_dP,
                    pt.pronto_solves, pt.time_s);
      options.progress(b);
    }
    out.push_back(pt);
  }
  return out;
}

}  // namespace shaketraj
