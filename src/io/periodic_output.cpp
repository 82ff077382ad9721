#include "shaketraj/io/periodic_output.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "shaketraj/io/plot.hpp"

namespace shaketraj {

std::string periodicTrajectoryCsv(const HybridPeriodicProblem& hp, const PeriodicRun& run) {
  const auto& s = run.periodic;
  const auto& f = run.first;
  std::string out = "t,x_table,v_table,dP_d,dP,sP,u,dP_first,sP_first,u_first\n";
  char b[512];
  const bool same_grid = f.t.size() == s.t.size();
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const auto m = hp.motion()(s.t[i]);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::snprintf(b, sizeof b, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", s.t[i], m.x1, m.x2,
                  s.x_desired[i](0), s.x[i](0), s.x[i](1), s.u[i](0), same_grid ? f.x[i](0) : nan,
                  same_grid ? f.x[i](1) : nan, same_grid ? f.u[i](0) : nan);
    out += b;
  }
  return out;
}

namespace {

double maxAbs(const std::vector<Eigen::Matrix<double, 1, 1>>& u) {
  double m = 0;
  for (const auto& v : u) m = std::max(m, std::abs(v(0)));
  return m;
}

}  // namespace

namespace {

Json pair(const Eigen::VectorXd& v) { return Json::numbers({v(0), v(1)}); }

Json fixedPointJson(const PeriodicFixedPoint& f, const FixedPointSettings& settings) {
  Json log = Json::array();
  for (const FixedPointIteration& it : f.summary.iterations)
    log.push(Json::object()
                 .set("index", it.index)
                 .set("x0", pair(it.x0))
                 .set("residual", it.residual)
                 .set("step", it.step)
                 .set("objective", it.objective)
                 .set("pronto_iterations", it.pronto_iterations)
                 .set("time_s", it.time_s));
  return Json::object()
      .set("method", toString(f.summary.method))
      .set("status", toString(f.summary.status))
      .set("converged", f.summary.converged())
      .set("message", f.summary.message)
      .set("initial_condition", Json::numbers({f.x0(0), f.x0(1)}))
      .set("objective", f.objective)
      .set("objective_definition", "eq. 17 with the terminal term")
      .set("running_cost", f.running_cost)
      .set("evaluations", static_cast<int>(f.summary.iterations.size()))
      .set("residual", f.summary.residual)
      .set("tolerance", settings.tolerance)
      .set("contraction_estimate", f.contraction)
      .set("pronto_iterations", f.summary.pronto_iterations)
      .set("time_s", f.summary.time_s)
      .set("iteration_log", std::move(log));
}

Json optimumJson(const PeriodicRun& run, const PeriodicOptimumSettings& settings) {
  const PeriodicOptimum& o = *run.optimum;
  Json log = Json::array();
  for (const PeriodicOptimumIteration& it : o.summary.iterations)
    log.push(Json::object()
                 .set("index", it.index)
                 .set("x0", pair(it.x0))
                 .set("target", pair(it.target))
                 .set("periodicity", it.periodicity)
                 .set("stationarity", it.stationarity)
                 .set("step", it.step)
                 .set("running_cost", it.objective)
                 .set("pronto_iterations", it.pronto_iterations)
                 .set("time_s", it.time_s));
  return Json::object()
      .set("status", toString(o.summary.status))
      .set("converged", o.summary.converged())
      .set("message", o.summary.message)
      .set("initial_condition", Json::numbers({run.x0(0), run.x0(1)}))
      .set("target", Json::numbers({o.target(0), o.target(1)}))
      .set("running_cost", o.summary.objective)
      .set("iterations", static_cast<int>(o.summary.iterations.size()))
      .set("periodicity", o.summary.periodicity)
      .set("stationarity", o.summary.stationarity)
      .set("tolerance", settings.tolerance)
      .set("stationarity_tolerance", settings.stationarity_tolerance)
      .set("pronto_iterations", o.summary.pronto_iterations)
      .set("time_s", o.summary.time_s)
      .set("iteration_log", std::move(log));
}

}  // namespace

Json periodicSummaryJson(const HybridPeriodicProblem& hp, const PeriodicRun& run, const PeriodicConfig& c) {
  const auto& spec = hp.spec();
  double max_dP = 0;
  for (const auto& x : run.periodic.x) max_dP = std::max(max_dP, std::abs(x(0)));
  Json j = Json::object();
  j.set("status", toString(run.status))
      .set("converged", run.converged())
      .set("message", run.message)
      .set("method", toString(run.method))
      .set("initial_condition", Json::numbers({run.x0(0), run.x0(1)}))
      .set("initial_condition_units", "Pa (dP0, sP0)")
      .set("first_initial_condition", Json::numbers({c.initial(0), c.initial(1)}))
      .set("running_cost", run.running_cost)
      .set("running_cost_definition", "running cost of the periodic period: eq. 17 without the terminal term")
      .set("objective_first", run.first.summary.objective)
      .set("objective_first_definition", "eq. 17 with the terminal term, from first_initial_condition")
      .set("periodicity", run.periodicity)
      .set("pronto_solves", run.pronto_solves)
      .set("pronto_iterations", run.pronto_iterations)
      .set("time_s", run.time_s)
      .set("period_s", hp.period())
      .set("excitation", Json::object().set("w0", spec.excitation.w0).set("Omega", spec.excitation.Omega))
      .set("table_amplitude_m", std::abs(hp.motion().floor1Amplitude()))
      .set("max_abs_u", maxAbs(run.periodic.u))
      .set("max_abs_dP", max_dP)
      .set("u_max", spec.u_max)
      .set("table", c.table.name);
  if (run.fixed_point) j.set("fixed_point", fixedPointJson(*run.fixed_point, c.fixed_point));
  if (run.optimum) j.set("optimum", optimumJson(run, c.optimum));
  if (run.optimum && run.fixed_point) {
    const PeriodicFixedPoint& f = *run.fixed_point;
    const Eigen::Vector2d dx = run.x0 - f.x0;
    const Eigen::Vector2d s = hp.model().stateScale();
    j.set("difference", Json::object()
                            .set("initial_condition", Json::numbers({dx(0), dx(1)}))
                            .set("initial_condition_scaled_norm", dx.cwiseQuotient(s).norm())
                            .set("running_cost", run.running_cost - f.running_cost)
                            .set("running_cost_relative",
                                 f.running_cost != 0 ? (run.running_cost - f.running_cost) / f.running_cost : 0.0)
                            .set("definition", "optimum minus fixed point"));
  }
  return j;
}

std::string formatPeriodicSummary(const HybridPeriodicProblem& hp, const PeriodicRun& run) {
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b, "period      T = %.6g s (Omega = %.6g rad/s), table amplitude %.4g mm\n", hp.period(),
                hp.spec().excitation.Omega, 1e3 * std::abs(hp.motion().floor1Amplitude()));
  o << b;
  std::snprintf(b, sizeof b, "method      %s: %s after %d PRONTO solves (%d iterations), %.2f s\n",
                toString(run.method), toString(run.status), run.pronto_solves, run.pronto_iterations, run.time_s);
  o << b;
  if (!run.message.empty()) o << "            " << run.message << "\n";
  std::snprintf(b, sizeof b, "periodic x0 dP0 = %.10g Pa, sP0 = %.10g Pa, periodicity %.3e\n", run.x0(0), run.x0(1),
                run.periodicity);
  o << b;
  std::snprintf(b, sizeof b, "running     cost %.10g (no terminal term); first start: eq. 17 %.10g\n", run.running_cost,
                run.first.summary.objective);
  o << b;
  std::snprintf(b, sizeof b, "max |u|     %.4g mm of %.4g mm\n", 1e3 * maxAbs(run.periodic.u), 1e3 * hp.spec().u_max);
  o << b;
  if (run.fixed_point) {
    const PeriodicFixedPoint& f = *run.fixed_point;
    if (run.optimum) {
      std::snprintf(b, sizeof b, "            stationarity %.3e\n", run.optimum->summary.stationarity);
      o << b;
      std::snprintf(b, sizeof b, "fixed point newton: %s after %zu evaluations, %.2f s\n", toString(f.summary.status),
                    f.summary.iterations.size(), f.summary.time_s);
      o << b;
      std::snprintf(b, sizeof b, "   fixed x0 dP0 = %.10g Pa, sP0 = %.10g Pa\n", f.x0(0), f.x0(1));
      o << b;
    }
    std::snprintf(b, sizeof b, "%sobjective %.10g (eq. 17 of the fixed point's period), residual %.3e\n",
                  run.optimum ? "   " : "fixed point ", f.objective, f.summary.residual);
    o << b;
    if (run.optimum) {
      const Eigen::Vector2d dx = run.x0 - f.x0;
      std::snprintf(b, sizeof b,
                    "difference  optimum - fixed point: x0 [%.6g, %.6g] Pa, running cost %.6g (%.4g relative)\n", dx(0),
                    dx(1), run.running_cost - f.running_cost,
                    f.running_cost != 0 ? (run.running_cost - f.running_cost) / f.running_cost : 0.0);
      o << b;
    }
  }
  return o.str();
}

std::string periodicSweepCsv(const std::vector<PeriodicSweepPoint>& sweep) {
  std::string out =
      "frequency_hz,table_amplitude_m,status,dP0,sP0,max_abs_u,max_abs_dP,max_abs_dP_desired,pronto_solves,time_s\n";
  char b[512];
  for (const auto& p : sweep) {
    std::snprintf(b, sizeof b, "%.10g,%.10g,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.4g\n", p.frequency_hz,
                  p.table_amplitude, p.status.c_str(), p.x0(0), p.x0(1), p.max_abs_u, p.max_abs_dP,
                  p.max_abs_dP_desired, p.pronto_solves, p.time_s);
    out += b;
  }
  return out;
}

bool plotPeriodicSweep(const std::string& png_path, const std::vector<PeriodicSweepPoint>& sweep, double u_max) {
  PlotSeries u{"max |u|", {}, {}}, lim{"u_max", {}, {}, true}, dP{"max |dP|", {}, {}},
      dPd{"max |dP desired|", {}, {}, true}, x{"table amplitude |X1|", {}, {}};
  for (const auto& p : sweep) {
    x.x.push_back(p.frequency_hz);
    x.y.push_back(1e3 * p.table_amplitude);
    if (!p.converged()) continue;
    u.x.push_back(p.frequency_hz);
    u.y.push_back(1e3 * p.max_abs_u);
    lim.x.push_back(p.frequency_hz);
    lim.y.push_back(1e3 * u_max);
    dP.x.push_back(p.frequency_hz);
    dP.y.push_back(1e-6 * p.max_abs_dP);
    dPd.x.push_back(p.frequency_hz);
    dPd.y.push_back(1e-6 * p.max_abs_dP_desired);
  }
  if (u.x.empty()) return false;
  PlotOptions o;
  o.title = "Periodic compatible trajectories against the excitation frequency";
  o.xlabel = "frequency [Hz]";
  o.log_x = true;
  o.width = 1000;
  o.height = 1000;
  return plotPanelsPng(png_path,
                       {{"spool amplitude [mm]", {std::move(u), std::move(lim)}},
                        {"dP amplitude [MPa]", {std::move(dP), std::move(dPd)}},
                        {"table amplitude [mm]", {std::move(x)}}},
                       o);
}

bool plotPeriodicFigure(const std::string& png_path, const HybridPeriodicProblem&, const PeriodicRun& run) {
  auto pressures = [](const Solution<HybridPressureModel<double>>& s, const std::string& tag) {
    PlotPanel p;
    p.ylabel = "pressure [MPa] (" + tag + ")";
    PlotSeries dP{"dP", s.t, {}}, sP{"sP", s.t, {}}, dPd{"dP desired", s.t, {}, true};
    for (std::size_t i = 0; i < s.t.size(); ++i) {
      dP.y.push_back(1e-6 * s.x[i](0));
      sP.y.push_back(1e-6 * s.x[i](1));
      dPd.y.push_back(1e-6 * s.x_desired[i](0));
    }
    p.series = {std::move(dP), std::move(sP), std::move(dPd)};
    return p;
  };
  auto input = [](const Solution<HybridPressureModel<double>>& s, const std::string& tag) {
    PlotPanel p;
    p.ylabel = "u [mm] (" + tag + ")";
    PlotSeries u{"u", s.t, {}};
    for (std::size_t i = 0; i < s.t.size(); ++i) u.y.push_back(1e3 * s.u[i](0));
    p.series = {std::move(u)};
    return p;
  };
  char a[96], c[96];
  std::snprintf(a, sizeof a, "first x0 = (%.4g, %.4g) MPa", 1e-6 * run.first.x.front()(0),
                1e-6 * run.first.x.front()(1));
  std::snprintf(c, sizeof c, "periodic x0 = (%.4g, %.4g) MPa", 1e-6 * run.x0(0), 1e-6 * run.x0(1));
  auto tagged = [](PlotPanel p, const std::string& tag) {
    p.ylabel = tag + ", " + p.ylabel.substr(0, p.ylabel.find(" ("));
    return p;
  };
  const std::vector<PlotPanel> panels = {
      tagged(pressures(run.first, "a"), std::string("(a) ") + a), tagged(input(run.first, "b"), "(b)"),
      tagged(pressures(run.periodic, "c"), std::string("(c) ") + c), tagged(input(run.periodic, "d"), "(d)")};
  PlotOptions o;
  o.title = std::string("Compatible trajectories of the hybrid system (") + toString(run.method) + ")";
  o.xlabel = "t [s]";
  o.width = 1100;
  o.height = 1200;
  return plotPanelsPng(png_path, panels, o);
}

}  // namespace shaketraj
