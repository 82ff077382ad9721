#include "shaketraj/io/seismic_output.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "shaketraj/io/plot.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj {

namespace {

Json matrixJson(const Eigen::Matrix4d& M) {
  Json rows = Json::array();
  for (int i = 0; i < 4; ++i) rows.push(Json::numbers({M(i, 0), M(i, 1), M(i, 2), M(i, 3)}));
  return rows;
}

Json statsJson(const SolverSummary& s) {
  Json log = Json::array();
  if (!s.pronto) return log;
  for (const ProntoIteration& it : s.pronto->log) {
    Json j = Json::object();
    j.set("index", it.index)
        .set("stage", it.stage)
        .set("epsilon", it.epsilon)
        .set("delta", it.delta)
        .set("cost", it.cost)
        .set("decrement", it.decrement)
        .set("step", it.step)
        .set("order", it.newton ? "newton" : "first")
        .set("simulations", it.projections)
        .set("time_s", it.time_s);
    if (!it.fallback.empty()) j.set("fallback", it.fallback);
    log.push(std::move(j));
  }
  return log;
}

// What an engineer can change when the table cannot follow within a bound.
std::string infeasibleAdvice(const std::string& bound) {
  if (bound.rfind(kSeismicBoundSpool, 0) == 0)
    return "the valve cannot pass the flow the record asks; lower record.scale, or raise bounds.u_max if the valve "
           "opens further";
  if (bound.rfind(kSeismicBoundStroke, 0) == 0)
    return "the record needs more stroke; lower record.scale, raise prepare.Q (less displacement), or raise "
           "bounds.stroke up to the table's x0";
  return "the actuator force is not enough; lower record.scale or the specimen mass, or set bounds.pressures: false "
         "to see the demand";
}

}  // namespace

std::string seismicTrajectoryCsv(const SeismicResult& r, double t_begin) {
  const auto& s = r.solution;
  // With a spool lag, u is the spool and u_cmd, last, its command (the drive).
  const bool lag = !r.command.empty();
  std::string out = lag ? "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table,u_cmd\n"
                        : "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table\n";
  out.reserve(out.size() + s.t.size() * 13 * 18);
  char b[512];
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const auto& xd = s.x_desired[i];
    const auto& x = s.x[i];
    std::snprintf(b, sizeof b, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g",
                  t_begin + s.t[i], xd(0), xd(1), xd(2), xd(3), x(0), x(1), x(2), x(3), s.u[i](0), r.accel_desired[i],
                  r.accel_achieved[i]);
    out += b;
    if (lag) {
      std::snprintf(b, sizeof b, ",%.10g", r.command[i]);
      out += b;
    }
    out += '\n';
  }
  return out;
}

Json seismicSummaryJson(const SeismicResult& r, const SolveConfig& c) {
  const SolverSummary& s = r.solution.summary;
  const SeismicProblemSpec& p = c.problem;
  Json active = Json::array();
  for (const ActiveConstraint& a : s.active)
    active.push(Json::object()
                    .set("name", a.name)
                    .set("t_begin", p.t_begin + a.t_begin)
                    .set("t_end", p.t_begin + a.t_end)
                    .set("min_slack", a.min_slack)
                    .set("violated", a.violated()));
  Json j = Json::object();
  j.set("status", toString(s.status))
      .set("converged", s.converged())
      .set("message", s.message)
      .set("method", toString(c.solver.method))
      .set("solver", s.solver)
      .set("objective", s.objective)
      .set("objective_units", "s (eq. 14 with SI weights)")
      .set("iterations", s.iterations)
      .set("time_s", s.time_s)
      .set("rms_accel_error", r.rms_accel_error)
      .set("max_accel_error", r.max_accel_error)
      .set("rms_position_error", r.rms_position_error)
      .set("max_position_error", r.max_position_error)
      .set("max_abs_u", r.max_abs_u)
      .set("max_abs_x", r.max_abs_x)
      .set("active_constraints", std::move(active))
      .set("violation", s.violation ? Json::object()
                                          .set("bound", s.violation->name)
                                          .set("t", p.t_begin + s.violation->t)
                                          .set("amount", s.violation->amount)
                                          .set("slack", s.violation->slack)
                                    : Json(nullptr))
      .set("units", "SI: m, m/s, m/s^2, Pa, s")
      .set("window", Json::numbers({p.t_begin, p.t_end}))
      .set("record", Json::object().set("path", c.record.path).set("scale", c.record.scale))
      .set("table", c.table.name)
      .set("bounds", Json::object().set("u_max", p.u_max).set("stroke", p.stroke).set("pressures", p.pressure_bounds))
      .set("weights", Json::object()
                          .set("Q", matrixJson(p.Q))
                          .set("R", p.R)
                          .set("P1", matrixJson(p.P1))
                          .set("designed", c.weight_design.has_value()))
      .set("prepare", Json::object().set("q_p", c.motion.q_p).set("q_v", c.motion.q_v).set("r", c.motion.r))
      .set("iteration_log", statsJson(s));
  if (s.pronto) {
    const ProntoDetails& d = *s.pronto;
    j.set("pronto", Json::object()
                        .set("cost_with_barrier", d.cost)
                        .set("initial_cost", d.initial_cost)
                        .set("decrement", d.decrement)
                        .set("barrier_epsilon", d.epsilon)
                        .set("barrier_delta", d.delta)
                        .set("barrier_stages", d.stages)
                        .set("simulations", d.simulations)
                        .set("backward_sweeps", d.backward_sweeps)
                        .set("time_forward_s", d.time_forward_s)
                        .set("time_backward_s", d.time_backward_s));
  }
  if (s.ipopt)
    j.set("ipopt", Json::object()
                       .set("mu", s.ipopt->mu)
                       .set("kkt_error", s.ipopt->kkt_error)
                       .set("primal_infeasibility", s.ipopt->primal_infeasibility)
                       .set("dual_infeasibility", s.ipopt->dual_infeasibility));
  if (s.nlopt)
    j.set("nlopt", Json::object()
                       .set("evaluations", s.nlopt->evaluations)
                       .set("gradient_evaluations", s.nlopt->gradient_evaluations)
                       .set("projected_gradient", s.nlopt->projected_gradient));
  return j;
}

std::string formatSeismicSummary(const SeismicResult& r, const SolveConfig& c) {
  const SolverSummary& s = r.solution.summary;
  const SeismicProblemSpec& p = c.problem;
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b, "window      [%.4g, %.4g] s of %s\n", p.t_begin, p.t_end, c.record.path.c_str());
  o << b;
  std::snprintf(b, sizeof b, "status      %s after %d iterations", toString(s.status), s.iterations);
  o << b;
  if (s.pronto) {
    std::snprintf(b, sizeof b, " (%d simulations)", s.pronto->simulations);
    o << b;
  }
  std::snprintf(b, sizeof b, ", %.2f s, %s\n", s.time_s, s.solver.c_str());
  o << b;
  if (!s.message.empty()) o << "            " << s.message << "\n";
  std::snprintf(b, sizeof b, "objective   %.8g s (eq. 14)", s.objective);
  o << b;
  if (s.pronto) {
    std::snprintf(b, sizeof b, ", last decrement %.3g", s.pronto->decrement);
    o << b;
  }
  o << "\n";
  std::snprintf(b, sizeof b, "accel error rms %.4g m/s^2, max %.4g m/s^2\n", r.rms_accel_error, r.max_accel_error);
  o << b;
  std::snprintf(b, sizeof b, "pos error   rms %.4g mm, max %.4g mm\n", 1e3 * r.rms_position_error,
                1e3 * r.max_position_error);
  o << b;
  std::snprintf(b, sizeof b, "max |u|     %.4g mm of %.4g mm;  max |x| %.4g mm of %.4g mm\n", 1e3 * r.max_abs_u,
                1e3 * p.u_max, 1e3 * r.max_abs_x, 1e3 * p.stroke);
  o << b;
  if (s.violation) {
    std::snprintf(b, sizeof b, "INFEASIBLE  %s crossed by %.4g at t = %.4f s: %s\n", s.violation->name.c_str(),
                  s.violation->amount, p.t_begin + s.violation->t, infeasibleAdvice(s.violation->name).c_str());
    o << b;
  }
  if (s.active.empty()) {
    o << "active      no constraint is active\n";
  } else {
    for (const ActiveConstraint& a : s.active) {
      std::snprintf(b, sizeof b, "%s %s on [%.4g, %.4g] s (min slack %.3g)\n",
                    a.violated() ? "VIOLATED   " : "active     ", a.name.c_str(), p.t_begin + a.t_begin,
                    p.t_begin + a.t_end, a.min_slack);
      o << b;
    }
  }
  return o.str();
}

bool plotSeismicFigure(const std::string& png_path, const SeismicResult& r, const SolveConfig& c) {
  // Panels: table acceleration [g]; x [mm] with the stroke bound; u [mm] with +-u_max; the
  // pressure states dP, sP [MPa]; the 5 %-damped PSA [g] of desired and achieved.
  const auto& s = r.solution;
  const SeismicProblemSpec& p = c.problem;
  const std::size_t n = s.t.size();
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = p.t_begin + s.t[i];
  auto series = [&](const char* title, bool dashed, const auto& value) {
    PlotSeries out{title, t, std::vector<double>(n), dashed};
    for (std::size_t i = 0; i < n; ++i) out.y[i] = value(i);
    return out;
  };
  constexpr double kMm = 1e3, kMPa = 1e-6;
  std::vector<PlotPanel> panels;
  panels.push_back({"a [g]",
                    {series("achieved", false, [&](std::size_t i) { return r.accel_achieved[i] / kStandardGravity; }),
                     series("desired", true, [&](std::size_t i) { return r.accel_desired[i] / kStandardGravity; })},
                    {},
                    "table acceleration"});
  panels.push_back({"x [mm]",
                    {series("achieved", false, [&](std::size_t i) { return kMm * s.x[i](0); }),
                     series("desired", true, [&](std::size_t i) { return kMm * s.x_desired[i](0); })},
                    {{kMm * p.stroke, "stroke bound"}, {-kMm * p.stroke, "stroke bound"}},
                    "displacement"});
  panels.push_back({"u [mm]",
                    {series("u", false, [&](std::size_t i) { return kMm * s.u[i](0); })},
                    {{kMm * p.u_max, "+-u_max"}, {-kMm * p.u_max, "+-u_max"}},
                    "spool"});
  panels.push_back({"dP, sP [MPa]",
                    {series("dP", false, [&](std::size_t i) { return kMPa * s.x[i](2); }),
                     series("dP desired", true, [&](std::size_t i) { return kMPa * s.x_desired[i](2); }),
                     series("sP", false, [&](std::size_t i) { return kMPa * s.x[i](3); })},
                    {},
                    "pressures: difference dP = P1 - P2 and sum deviation sP = P1 + P2 - (Ps + Pr)"});
  // The spectra of the desired and achieved table acceleration, on the solution grid.
  if (n > 2) {
    ResponseSpectrumOptions so;  // 5 % damped, 60 periods from 0.02 s (near the PGA) to 5 s
    constexpr double kShortest = 0.02, kLongest = 5.0;
    constexpr int kPeriods = 60;
    so.period_min = kShortest;
    so.period_max = kLongest;
    so.count = kPeriods;
    const double dt = s.t[1] - s.t[0];
    const ResponseSpectrum want = responseSpectrum(r.accel_desired, dt, so);
    const ResponseSpectrum got = responseSpectrum(r.accel_achieved, dt, so);
    PlotSeries a{"achieved", want.period, {}}, d{"desired", want.period, {}, true};
    for (std::size_t j = 0; j < want.period.size(); ++j) {
      a.y.push_back(got.psa[j] / kStandardGravity);
      d.y.push_back(want.psa[j] / kStandardGravity);
    }
    PlotPanel spectra{"PSA [g]", {std::move(a), std::move(d)}, {}, "response spectra, 5 % damped", "period [s]"};
    spectra.log_x = true;
    panels.push_back(std::move(spectra));
  }
  PlotOptions o;
  const std::string record = std::filesystem::path(c.record.path).filename().string();
  char window[96];
  std::snprintf(window, sizeof window, "[%.4g, %.4g] s", p.t_begin, p.t_end);
  o.title = record + ", window " + window + ": " + toString(s.summary.status);
  o.xlabel = "t [s]";
  o.width = 1000;
  o.height = 1500;
  return plotPanelsPng(png_path, panels, o);
}

}  // namespace shaketraj
