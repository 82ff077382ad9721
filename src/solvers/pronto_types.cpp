#include "shaketraj/solvers/pronto_types.hpp"

#include <cstdio>
#include <sstream>
#include <utility>

namespace shaketraj {

const char* toString(ProntoStatus s) {
  switch (s) {
    case ProntoStatus::Converged:
      return "converged";
    case ProntoStatus::MaxIterations:
      return "max_iterations";
    case ProntoStatus::LineSearchFailed:
      return "line_search_failed";
    case ProntoStatus::NoDescent:
      return "no_descent";
    case ProntoStatus::IntegratorFailed:
      return "integrator_failed";
    case ProntoStatus::InvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

std::string ProntoSummary::briefReport() const {
  char b[512];
  std::snprintf(b, sizeof b, "%s: %s after %zu iterations, cost %.10g (objective %.10g), decrement %.3g, %.3f s",
                solver.c_str(), toString(status), iterations.size(), cost, objective, decrement, time_s);
  return b;
}

std::string ProntoSummary::fullReport() const {
  std::ostringstream o;
  o << briefReport() << "\n";
  if (!message.empty()) o << "  " << message << "\n";
  o << "  iter stage   epsilon          cost     decrement    step  order  sims   time[s]\n";
  char b[256];
  for (const ProntoIteration& it : iterations) {
    std::snprintf(b, sizeof b, "  %4d %5d %9.2e %13.8g %13.4e %7.4f  %-5s %5d %9.3f%s%s\n", it.index, it.stage,
                  it.epsilon, it.cost, it.decrement, it.step, it.newton ? "2nd" : "1st", it.projections, it.time_s,
                  it.fallback.empty() ? "" : "  first order: ", it.fallback.c_str());
    o << b;
  }
  std::snprintf(b, sizeof b, "  simulations %d, backward sweeps %d, time forward %.3f s, backward %.3f s\n",
                simulations, backward_sweeps, time_forward_s, time_backward_s);
  o << b;
  // the discrete-time PRONTO counts its fixed steps and model evaluations in the same fields
  const bool fixed_step = solver.find("discrete") != std::string::npos;
  for (const auto& [name, st] : {std::pair{"forward ", &forward_stats}, std::pair{"backward", &backward_stats}}) {
    if (fixed_step)
      std::snprintf(b, sizeof b, "  %s fixed steps %ld, model evaluations %ld (%ld with derivatives)\n", name,
                    st->steps, st->rhs_evals, st->jac_evals);
    else
      std::snprintf(b, sizeof b, "  %s CVODES steps %ld, rhs evals %ld (+%ld in DQ Jacobians), Jacobians %ld\n", name,
                    st->steps, st->rhs_evals, st->jac_rhs_evals, st->jac_evals);
    o << b;
  }
  return o.str();
}

}  // namespace shaketraj
