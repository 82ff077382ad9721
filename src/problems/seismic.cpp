#include "shaketraj/problems/seismic.hpp"

#include <cmath>
#include <stdexcept>

namespace shaketraj {

TrackingProblem<ShaketableModel<double>> seismicProblem(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                                        const ShaketableModel<double>& model) {
  using Model = ShaketableModel<double>;
  if (!(spec.t_end > spec.t_begin)) throw std::invalid_argument("solveSeismic: the window is empty");
  const TableParams& p = spec.table;
  TrackingProblem<Model> pr;
  pr.model = &model;
  pr.T = spec.t_end - spec.t_begin;
  pr.Q = spec.Q;
  pr.R(0, 0) = spec.R;
  pr.P1 = spec.P1;
  pr.x0 = spec.x0;
  const double t0 = spec.t_begin, k = p.Mt / p.Ap;
  pr.reference = [&motion, t0, k](double t, Model::State& xd, Model::Input& ud) {
    const ConsistentMotion::Point q = motion.eval(t0 + t);
    xd << q.x, q.v, k * q.a_c, 0.0;
    ud.setZero();
  };
  pr.addBounds(4, -spec.u_max, spec.u_max, kSeismicBoundSpool);
  pr.addBounds(0, -spec.stroke, spec.stroke, kSeismicBoundStroke);
  if (spec.pressure_bounds) {
    // P1 = (Ps + Pr + dP + sP)/2 and P2 = (Ps + Pr - dP + sP)/2 in [Pr, Ps]:
    // |dP + sP| <= Ps - Pr and |sP - dP| <= Ps - Pr.
    const double span = p.Ps - p.Pr;
    LinearConstraint<4, 1> c;
    c.scale = span;
    const double coef[4][2] = {{1, 1}, {-1, -1}, {-1, 1}, {1, -1}};
    const char* names[4] = {"P1 <= Ps", "P1 >= Pr", "P2 <= Ps", "P2 >= Pr"};
    for (int j = 0; j < 4; ++j) {
      c.a.setZero();
      c.a(2) = coef[j][0];
      c.a(3) = coef[j][1];
      c.b = span;
      c.name = names[j];
      pr.constraints.push_back(c);
    }
  }
  return pr;
}

SeismicResult solveSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec, const ProntoOptions& options,
                           const SeismicResult::Solver::Solution* warm_start) {
  SeismicSolverOptions o;
  o.discretization = SeismicSolverOptions::Discretization::Continuous;
  o.pronto = options;
  return solveSeismic(motion, spec, o, warm_start);
}

SeismicResult solveSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                           const SeismicSolverOptions& options, const SeismicResult::Solver::Solution* warm_start) {
  using Model = ShaketableModel<double>;
  const Model model(spec.table);
  const TrackingProblem<Model> pr = seismicProblem(motion, spec, model);
  const double k = spec.table.Mt / spec.table.Ap;
  SeismicResult out;
  switch (options.method) {
    case SeismicSolverOptions::Method::Pronto:
      if (options.discretization == SeismicSolverOptions::Discretization::FixedStep)
        out.solution = DiscretePronto<Model>(options.discrete).solve(pr, warm_start);
      else
        out.solution = Pronto<Model>(options.pronto).solve(pr, warm_start);
      break;
    case SeismicSolverOptions::Method::Ipopt:
      out.solution = solveByTranscription(pr, options.ipopt);
      break;
    case SeismicSolverOptions::Method::Nlopt:
      out.solution = solveByShooting(pr, options.nlopt);
      break;
  }
  const auto& sol = out.solution;
  double se_a = 0, se_x = 0;
  for (std::size_t i = 0; i < sol.t.size(); ++i) {
    const double ad = sol.x_desired[i](2) / k, aa = sol.x[i](2) / k;
    out.accel_desired.push_back(ad);
    out.accel_achieved.push_back(aa);
    const double ea = aa - ad, ex = sol.x[i](0) - sol.x_desired[i](0);
    se_a += ea * ea;
    se_x += ex * ex;
    out.max_accel_error = std::max(out.max_accel_error, std::abs(ea));
    out.max_position_error = std::max(out.max_position_error, std::abs(ex));
    out.max_abs_u = std::max(out.max_abs_u, std::abs(sol.u[i](0)));
    out.max_abs_x = std::max(out.max_abs_x, std::abs(sol.x[i](0)));
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, sol.t.size()));
  out.rms_accel_error = std::sqrt(se_a / n);
  out.rms_position_error = std::sqrt(se_x / n);
  return out;
}

}  // namespace shaketraj
