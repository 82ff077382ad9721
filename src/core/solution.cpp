#include "shaketraj/core/solution.hpp"

#include <cstdio>
#include <sstream>
#include <utility>

namespace shaketraj {

const char* toString(SolverStatus s) {
  switch (s) {
    case SolverStatus::Converged:
      return "converged";
    case SolverStatus::MaxIterations:
      return "max_iterations";
    case SolverStatus::LineSearchFailed:
      return "line_search_failed";
    case SolverStatus::NoDescent:
      return "no_descent";
    case SolverStatus::IntegratorFailed:
      return "integrator_failed";
    case SolverStatus::Infeasible:
      return "infeasible";
    case SolverStatus::InvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

std::string SolverSummary::briefReport() const {
  char b[512];
  std::string work;
  if (pronto)
    work = std::to_string(pronto->iterations) + " iterations, ";
  else if (ipopt)
    work = std::to_string(ipopt->iterations) + " iterations, ";
  std::snprintf(b, sizeof b, "%s: %s after %s%d evaluations, objective %.10g, %.3f s", solver.c_str(), toString(status),
                work.c_str(), evaluations, objective, time_s);
  std::string out = b;
  if (violation) {
    std::snprintf(b, sizeof b, "; %s crossed by %.4g at t = %.4f s", violation->name.c_str(), violation->amount,
                  violation->t);
    out += b;
  }
  return out;
}

std::string SolverSummary::fullReport() const {
  std::ostringstream o;
  o << briefReport() << "\n";
  if (!message.empty()) o << "  " << message << "\n";
  char b[320];
  for (const ActiveConstraint& a : active) {
    std::snprintf(b, sizeof b, "  %s %s on [%.4f, %.4f] s (min slack %.3g)\n", a.violated() ? "VIOLATED" : "active  ",
                  a.name.c_str(), a.t_begin, a.t_end, a.min_slack);
    o << b;
  }
  if (pronto) {
    const ProntoDetails& p = *pronto;
    o << "  iter stage   epsilon     delta          cost     decrement    step  order  sims   time[s]\n";
    for (const ProntoIteration& it : p.log) {
      std::snprintf(b, sizeof b, "  %4d %5d %9.2e %9.2e %13.8g %13.4e %7.4f  %-5s %5d %9.3f%s%s\n", it.index, it.stage,
                    it.epsilon, it.delta, it.cost, it.decrement, it.step, it.newton ? "2nd" : "1st", it.projections,
                    it.time_s, it.fallback.empty() ? "" : "  ", it.fallback.c_str());
      o << b;
    }
    std::snprintf(b, sizeof b,
                  "  cost %.10g (with the barrier, epsilon %.3g, delta %.3g), decrement %.3g, %d barrier stages\n",
                  p.cost, p.epsilon, p.delta, p.decrement, p.stages);
    o << b;
    std::snprintf(b, sizeof b, "  simulations %d, backward sweeps %d, time forward %.3f s, backward %.3f s\n",
                  evaluations, p.backward_sweeps, p.time_forward_s, p.time_backward_s);
    o << b;
    for (const auto& [name, st] : {std::pair{"forward ", &p.forward_stats}, std::pair{"backward", &p.backward_stats}}) {
      if (p.fixed_step)
        std::snprintf(b, sizeof b, "  %s fixed steps %ld, model evaluations %ld (%ld with derivatives)\n", name,
                      st->steps, st->rhs_evals, st->jac_evals);
      else
        std::snprintf(b, sizeof b, "  %s CVODES steps %ld, rhs evals %ld (+%ld in DQ Jacobians), Jacobians %ld\n", name,
                      st->steps, st->rhs_evals, st->jac_rhs_evals, st->jac_evals);
      o << b;
    }
  }
  if (ipopt) {
    std::snprintf(b, sizeof b,
                  "  Ipopt: %d iterations, mu %.3g, KKT error %.3g (primal %.3g, dual %.3g), %d gradient and %d "
                  "Hessian evaluations, %d intervals\n",
                  ipopt->iterations, ipopt->mu, ipopt->kkt_error, ipopt->primal_infeasibility,
                  ipopt->dual_infeasibility, ipopt->gradient_evaluations, ipopt->hessian_evaluations, ipopt->intervals);
    o << b;
  }
  if (nlopt) {
    std::snprintf(b, sizeof b,
                  "  NLopt: %d evaluations (%d with the gradient), projected gradient %.3g, first cost %.10g\n",
                  evaluations, nlopt->gradient_evaluations, nlopt->projected_gradient, nlopt->initial_cost);
    o << b;
    std::snprintf(b, sizeof b, "  forward CVODES steps %ld, backward %ld\n", nlopt->forward_stats.steps,
                  nlopt->backward_stats.steps);
    o << b;
  }
  return o.str();
}

}  // namespace shaketraj
