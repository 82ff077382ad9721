#include "shaketraj/solvers/periodic_optimum.hpp"

#include <cstdio>

namespace shaketraj {

const char* toString(PeriodicOptimumStatus s) {
  switch (s) {
    case PeriodicOptimumStatus::Converged:
      return "converged";
    case PeriodicOptimumStatus::MaxIterations:
      return "max_iterations";
    case PeriodicOptimumStatus::SolverFailed:
      return "solver_failed";
    case PeriodicOptimumStatus::LinearisationFailed:
      return "linearisation_failed";
    case PeriodicOptimumStatus::SingularJacobian:
      return "singular_jacobian";
    case PeriodicOptimumStatus::InvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

std::string PeriodicOptimumSummary::briefReport() const {
  char b[400];
  std::snprintf(b, sizeof b,
                "periodic optimum: %s after %zu PRONTO solves, periodicity %.3e, stationarity %.3e, objective %.10g, "
                "%d PRONTO iterations, %.2f s",
                toString(status), iterations.size(), periodicity, stationarity, objective, pronto_iterations, time_s);
  return b;
}

std::string PeriodicOptimumSummary::fullReport() const {
  std::string o = briefReport() + "\n";
  if (!message.empty()) o += "  " + message + "\n";
  o += "  iter   periodicity  stationarity          step       objective  pronto   time[s]  x0\n";
  char b[512];
  for (const PeriodicOptimumIteration& it : iterations) {
    std::snprintf(b, sizeof b, "  %4d %13.4e %13.4e %13.4e %15.10g %7d %9.3f ", it.index, it.periodicity,
                  it.stationarity, it.step, it.objective, it.pronto_iterations, it.time_s);
    o += b;
    for (Eigen::Index i = 0; i < it.x0.size(); ++i) {
      std::snprintf(b, sizeof b, "%s%.10g", i ? ", " : "[", it.x0(i));
      o += b;
    }
    o += "]\n";
  }
  return o;
}

}  // namespace shaketraj
