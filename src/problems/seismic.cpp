#include "shaketraj/problems/seismic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "shaketraj/problems/seismic_valve.hpp"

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

const char* toString(SeismicSolverOptions::Method m) {
  switch (m) {
    case SeismicSolverOptions::Method::Pronto:
      return "pronto";
    case SeismicSolverOptions::Method::Ipopt:
      return "ipopt";
    case SeismicSolverOptions::Method::Nlopt:
      return "nlopt";
  }
  return "unknown";
}

void windowSeismic(SeismicJob& job, const ConsistentMotion& motion) {
  const double record_t0 = motion.t0(), record_t_end = motion.endTime();
  const double slack = 1e-9 * std::max(1.0, std::abs(record_t_end));
  double t0 = record_t0, t1 = record_t_end;
  if (job.window) {
    t0 = (*job.window)[0];
    t1 = (*job.window)[1];
    if (t0 < record_t0 - slack || t1 > record_t_end + slack) {
      char b[200];
      std::snprintf(b, sizeof b, "the window [%.10g, %.10g] s is not inside the record [%.10g, %.10g] s", t0, t1,
                    record_t0, record_t_end);
      throw std::invalid_argument(b);
    }
    t0 = std::max(t0, record_t0);
    t1 = std::min(t1, record_t_end);
  }
  SeismicProblemSpec& pr = job.problem;
  pr.t_begin = t0;
  pr.t_end = t1;
  if (job.initial_state) {
    pr.x0 = *job.initial_state;
  } else if (t0 > record_t0 + slack) {
    const ConsistentMotion::Point q = motion.eval(t0);
    pr.x0 << q.x, q.v, pr.table.Mt / pr.table.Ap * q.a_c, 0.0;
  } else {
    pr.x0.setZero();
  }
}

SeismicResult solveSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                           const SeismicSolverOptions& options, const Solution<ShaketableModel<double>>* warm_start) {
  using Model = ShaketableModel<double>;
  const Model model(spec.table);
  const TrackingProblem<Model> pr = seismicProblem(motion, spec, model);
  const double k = spec.table.Mt / spec.table.Ap;
  SeismicResult out;
  if (spec.table.valve_tau > 0.0) {
    if (options.method != SeismicSolverOptions::Method::Pronto)
      throw std::invalid_argument(std::string("solveSeismic: a table with a spool lag (valve_tau > 0) is solved by "
                                              "PRONTO only, not by ") +
                                  toString(options.method));
    const ShaketableValveModel<double> valve(spec.table);
    const TrackingProblem<ShaketableValveModel<double>> vp = liftToValveModel(pr, valve, liftedTerminalWeight(spec));
    std::unique_ptr<Solution<ShaketableValveModel<double>>> warm;
    if (warm_start) {
      std::vector<double> command(warm_start->u.size());
      for (std::size_t i = 0; i < command.size(); ++i) command[i] = warm_start->u[i](0);
      warm = std::make_unique<Solution<ShaketableValveModel<double>>>(valveView(*warm_start, command));
    }
    out.solution = tableView(solveValveProblem(vp, options.pronto, warm.get()), out.command);
  } else {
    switch (options.method) {
      case SeismicSolverOptions::Method::Pronto:
        out.solution = solvePronto(pr, options.pronto, warm_start);
        break;
      case SeismicSolverOptions::Method::Ipopt:
        out.solution = solveByTranscription(pr, options.ipopt);
        break;
      case SeismicSolverOptions::Method::Nlopt:
        out.solution = solveByShooting(pr, options.nlopt);
        break;
    }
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
    out.max_abs_u = std::max(out.max_abs_u, std::abs(out.command.empty() ? sol.u[i](0) : out.command[i]));
    out.max_abs_x = std::max(out.max_abs_x, std::abs(sol.x[i](0)));
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, sol.t.size()));
  out.rms_accel_error = std::sqrt(se_a / n);
  out.rms_position_error = std::sqrt(se_x / n);
  return out;
}

}  // namespace shaketraj
