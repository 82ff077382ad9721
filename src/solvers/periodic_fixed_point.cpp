#include "shaketraj/solvers/periodic_fixed_point.hpp"

#include <cmath>
#include <limits>

namespace shaketraj {

const char* toString(FixedPointMethod m) { return m == FixedPointMethod::Picard ? "picard" : "newton"; }

const char* toString(FixedPointStatus s) {
  switch (s) {
    case FixedPointStatus::Converged:
      return "converged";
    case FixedPointStatus::MaxIterations:
      return "max_iterations";
    case FixedPointStatus::SolverFailed:
      return "solver_failed";
    case FixedPointStatus::SensitivityFailed:
      return "sensitivity_failed";
    case FixedPointStatus::SingularJacobian:
      return "singular_jacobian";
  }
  return "unknown";
}

double FixedPointSummary::contractionEstimate(int last) const {
  const int n = static_cast<int>(iterations.size());
  if (n < 3) return std::numeric_limits<double>::quiet_NaN();
  const int first = std::max(1, n - last);
  double s = 0;
  int m = 0;
  for (int k = first; k < n; ++k) {
    const double a = iterations[static_cast<std::size_t>(k - 1)].residual,
                 b = iterations[static_cast<std::size_t>(k)].residual;
    if (a > 0 && b > 0) {
      s += std::log(b / a);
      ++m;
    }
  }
  return m ? std::exp(s / m) : std::numeric_limits<double>::quiet_NaN();
}

double FixedPointSummary::quadraticRatio(std::size_t k) const {
  if (k + 1 >= iterations.size()) return std::numeric_limits<double>::quiet_NaN();
  const double a = iterations[k].residual, b = iterations[k + 1].residual;
  return a > 0 ? b / (a * a) : std::numeric_limits<double>::quiet_NaN();
}

std::string FixedPointSummary::briefReport() const {
  char b[400];
  std::snprintf(b, sizeof b,
                "fixed point (%s): %s after %zu period evaluations, residual %.3e, %d PRONTO iterations, %.2f s",
                toString(method), toString(status), iterations.size(), residual, pronto_iterations, time_s);
  return b;
}

std::string FixedPointSummary::fullReport() const {
  std::string o = briefReport() + "\n";
  if (!message.empty()) o += "  " + message + "\n";
  o += "  iter      residual  r/r_prev  r/r_prev^2          step     objective  pronto   time[s]  x0\n";
  char b[512];
  for (std::size_t k = 0; k < iterations.size(); ++k) {
    const FixedPointIteration& it = iterations[k];
    const double prev = k ? iterations[k - 1].residual : 0.0;
    std::snprintf(b, sizeof b, "  %4d %13.4e %9.3g %11.3g %13.4e %13.8g %7d %9.3f ", it.index, it.residual,
                  k ? it.residual / prev : std::numeric_limits<double>::quiet_NaN(),
                  k ? quadraticRatio(k - 1) : std::numeric_limits<double>::quiet_NaN(), it.step, it.objective,
                  it.pronto_iterations, it.time_s);
    o += b;
    for (Eigen::Index i = 0; i < it.x0.size(); ++i) {
      std::snprintf(b, sizeof b, "%s%.10g", i ? ", " : "[", it.x0(i));
      o += b;
    }
    o += "]\n";
  }
  std::snprintf(b, sizeof b, "  contraction estimate %.4g (mean r/r_prev over the last steps)\n",
                contractionEstimate());
  o += b;
  return o;
}

}  // namespace shaketraj
