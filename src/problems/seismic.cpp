#include "shaketraj/problems/seismic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "shaketraj/problems/seismic_specimen.hpp"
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
  // The consistent acceleration is linear between the record's samples: the reference has
  // a kink at each, at whole multiples of dt from the window's start when it starts on one.
  const double offset = (spec.t_begin - motion.t0()) / motion.dt();
  if (motion.dt() > 0.0 && std::abs(offset - std::round(offset)) <= 1e-9 * std::max(1.0, std::abs(offset)))
    pr.reference_period = motion.dt();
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

Accelerogram windowSeismic(SeismicJob& job, const Accelerogram& record) {
  if (record.size() < 2 || !(record.dt > 0.0))
    throw std::invalid_argument("the record needs at least two samples and a positive step");
  const double record_t0 = record.t0, record_t_end = record.endTime();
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
  Accelerogram ground = windowAtRest(record, t0, t1, job.ends);
  SeismicProblemSpec& pr = job.problem;
  pr.t_begin = ground.t0;
  pr.t_end = ground.endTime();
  pr.record_window = std::array<double, 2>{t0, t1};
  pr.x0 = job.initial_state ? *job.initial_state : Eigen::Vector4d::Zero();
  return ground;
}

namespace {

// The errors of `r` over the grid points i in [first, last].
TrackingErrors trackingErrors(const SeismicResult& r, double t_begin, std::size_t first, std::size_t last) {
  TrackingErrors e;
  const auto& sol = r.solution;
  if (sol.t.empty() || first > last) return e;
  double se_a = 0, se_x = 0;
  for (std::size_t i = first; i <= last; ++i) {
    const double ea = r.accel_achieved[i] - r.accel_desired[i], ex = sol.x[i](0) - sol.x_desired[i](0);
    se_a += ea * ea;
    se_x += ex * ex;
    if (std::abs(ea) > e.max_accel_error) {
      e.max_accel_error = std::abs(ea);
      e.t_max_accel_error = t_begin + sol.t[i];
    }
    e.max_position_error = std::max(e.max_position_error, std::abs(ex));
  }
  e.samples = last - first + 1;
  const double n = static_cast<double>(e.samples);
  e.rms_accel_error = std::sqrt(se_a / n);
  e.rms_position_error = std::sqrt(se_x / n);
  e.t_begin = t_begin + sol.t[first];
  e.t_end = t_begin + sol.t[last];
  return e;
}

}  // namespace

SeismicResult solveSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                           const SeismicSolverOptions& options, const Solution<ShaketableModel<double>>* warm_start) {
  using Model = ShaketableModel<double>;
  if (!spec.table.specimen.empty()) return solveSpecimenSeismic(motion, spec, options, warm_start);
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
    ProntoSolverOptions po = options.pronto;
    po.discrete.step = std::min(po.discrete.step, spec.table.valve_tau / options.valve_lag_steps);
    out.solution = tableView(solveValveProblem(vp, po, warm.get()), out.command);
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
  for (std::size_t i = 0; i < out.solution.t.size(); ++i) {
    out.accel_desired.push_back(out.solution.x_desired[i](2) / k);
    out.accel_achieved.push_back(out.solution.x[i](2) / k);
  }
  detail::finishSeismicResult(out, spec);
  return out;
}

namespace detail {

void finishSeismicResult(SeismicResult& out, const SeismicProblemSpec& spec) {
  const auto& sol = out.solution;
  const std::size_t n = sol.t.size();
  for (std::size_t i = 0; i < n; ++i) {
    out.max_abs_u = std::max(out.max_abs_u, std::abs(out.command.empty() ? sol.u[i](0) : out.command[i]));
    out.max_abs_x = std::max(out.max_abs_x, std::abs(sol.x[i](0)));
  }
  if (n == 0) return;
  // The grid points of the record window and of the end layer (record time, up to rounding).
  const double eps = 1e-9 * std::max(1.0, std::abs(spec.t_end));
  const double w0 = spec.record_window ? (*spec.record_window)[0] : spec.t_begin;
  const double w1 = spec.record_window ? (*spec.record_window)[1] : spec.t_end;
  std::size_t first = 0, last = n - 1, layer = n;
  while (first + 1 < n && spec.t_begin + sol.t[first] < w0 - eps) ++first;
  while (last > first && spec.t_begin + sol.t[last] > w1 + eps) --last;
  while (layer > 0 && spec.t_begin + sol.t[layer - 1] >= spec.t_end - spec.end_layer - eps) --layer;
  if (spec.end_layer <= 0.0) layer = n;
  out.window_first = first;
  out.window_last = last;
  // The window's figures leave the end layer out, unless it would leave nothing.
  const std::size_t window_last = layer > first && layer <= last ? layer - 1 : last;
  out.window = trackingErrors(out, spec.t_begin, first, window_last);
  if (layer < n) out.end_layer = trackingErrors(out, spec.t_begin, layer, n - 1);
}

}  // namespace detail

}  // namespace shaketraj
