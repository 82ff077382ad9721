#include "shaketraj/io/periodic_output.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "shaketraj/io/plot.hpp"

namespace shaketraj {

namespace {

// The periodic optimum from the Newton fixed point (or, when that failed, from the
// configured start), compared with that fixed point.
PeriodicRun runOptimum(const HybridPeriodicProblem& hp, const PeriodicConfig& c,
                       const std::function<void(const std::string&)>& progress) {
  PeriodicRun run;
  run.method = PeriodicMethod::Optimum;
  const auto pr = hp.problem(c.initial);
  FixedPointOptions fo = c.fixed_point;
  fo.method = FixedPointMethod::Newton;
  fo.progress = progress;
  const auto fp = solvePeriodicFixedPoint(pr, fo);
  PeriodicFixedPointComparison& cmp = run.fixed_point;
  cmp.available = true;
  cmp.converged = fp.summary.converged();
  cmp.status = toString(fp.summary.status);
  cmp.x0 = fp.x0;
  cmp.objective = fp.solution.summary.objective;
  if (!fp.solution.x.empty())
    cmp.running_objective = cmp.objective - terminalCost(pr, HybridPeriodicProblem::Model::State(fp.solution.x.back()));
  cmp.iterations = static_cast<int>(fp.summary.iterations.size());
  cmp.residual = fp.summary.residual;
  cmp.time_s = fp.summary.time_s;
  PeriodicOptimumOptions oo = c.optimum;
  oo.pronto = c.fixed_point.pronto;
  oo.progress = progress;
  const auto opt = solvePeriodicOptimum(hp.problem(cmp.converged ? fp.x0 : c.initial), oo);
  run.converged = opt.summary.converged();
  run.status = toString(opt.summary.status);
  run.message = opt.summary.message;
  run.x0 = opt.x0;
  run.first = fp.first;
  run.periodic = opt.solution;
  run.objective = opt.summary.objective;
  run.iterations = static_cast<int>(opt.summary.iterations.size());
  for (const auto& it : opt.summary.iterations) {
    run.residuals.push_back(it.periodicity);
    run.stationarity.push_back(it.stationarity);
    run.starts.push_back(it.x0);
  }
  run.contraction = std::numeric_limits<double>::quiet_NaN();
  run.time_s = opt.summary.time_s;
  return run;
}

}  // namespace

PeriodicRun runPeriodic(const HybridPeriodicProblem& hp, const PeriodicConfig& c,
                        const std::function<void(const std::string&)>& progress) {
  if (c.method == PeriodicMethod::Optimum) return runOptimum(hp, c, progress);
  PeriodicRun run;
  run.method = c.method;
  const auto pr = hp.problem(c.initial);
  FixedPointOptions o = c.fixed_point;
  o.method = c.method == PeriodicMethod::Picard ? FixedPointMethod::Picard : FixedPointMethod::Newton;
  o.progress = progress;
  const auto r = solvePeriodicFixedPoint(pr, o);
  run.converged = r.summary.converged();
  run.status = toString(r.summary.status);
  run.message = r.summary.message;
  run.x0 = r.x0;
  run.first = r.first;
  run.periodic = r.solution;
  run.objective = r.solution.summary.objective;
  run.iterations = static_cast<int>(r.summary.iterations.size());
  for (const auto& it : r.summary.iterations) {
    run.residuals.push_back(it.residual);
    run.starts.push_back(it.x0);
  }
  run.contraction = r.summary.contractionEstimate();
  run.time_s = r.summary.time_s;
  return run;
}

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

Json periodicSummaryJson(const HybridPeriodicProblem& hp, const PeriodicRun& run, const PeriodicConfig& c) {
  Json log = Json::array();
  for (std::size_t k = 0; k < run.residuals.size(); ++k) {
    Json j = Json::object();
    j.set("index", static_cast<int>(k)).set("residual", run.residuals[k]);
    if (k < run.starts.size()) j.set("x0", Json::numbers({run.starts[k](0), run.starts[k](1)}));
    if (k < run.stationarity.size()) j.set("stationarity", run.stationarity[k]);
    log.push(std::move(j));
  }
  const auto& spec = hp.spec();
  double max_dP = 0;
  for (const auto& x : run.periodic.x) max_dP = std::max(max_dP, std::abs(x(0)));
  Json j = Json::object();
  j.set("status", run.status)
      .set("converged", run.converged)
      .set("message", run.message)
      .set("method", toString(run.method))
      .set("initial_condition", Json::numbers({run.x0(0), run.x0(1)}))
      .set("initial_condition_units", "Pa (dP0, sP0)")
      .set("first_initial_condition", Json::numbers({c.initial(0), c.initial(1)}))
      .set("objective", run.objective)
      .set("objective_first", run.first.summary.objective)
      .set("iterations", run.iterations)
      .set("residual", run.residuals.empty() ? 0.0 : run.residuals.back())
      .set("tolerance", c.fixed_point.tolerance)
      .set("contraction_estimate", run.contraction)
      .set("time_s", run.time_s)
      .set("period_s", hp.period())
      .set("excitation", Json::object().set("w0", spec.excitation.w0).set("Omega", spec.excitation.Omega))
      .set("table_amplitude_m", std::abs(hp.motion().floor1Amplitude()))
      .set("max_abs_u", maxAbs(run.periodic.u))
      .set("max_abs_dP", max_dP)
      .set("u_max", spec.u_max)
      .set("table", c.table.name)
      .set("iteration_log", std::move(log));
  if (run.method == PeriodicMethod::Optimum) {
    const PeriodicFixedPointComparison& f = run.fixed_point;
    j.set("objective_definition", "running cost per period, no terminal term (periodic optimum)")
        .set("stationarity", run.stationarity.empty() ? 0.0 : run.stationarity.back())
        .set("stationarity_tolerance", c.optimum.stationarity_tolerance)
        .set("tolerance", c.optimum.tolerance);
    j.set("fixed_point", Json::object()
                             .set("method", "newton")
                             .set("status", f.status)
                             .set("converged", f.converged)
                             .set("initial_condition", Json::numbers({f.x0(0), f.x0(1)}))
                             .set("objective", f.objective)
                             .set("objective_definition", "eq. 17 with the terminal term")
                             .set("running_objective", f.running_objective)
                             .set("iterations", f.iterations)
                             .set("residual", f.residual)
                             .set("time_s", f.time_s));
    const Eigen::Vector2d dx = run.x0 - f.x0;
    const Eigen::Vector2d s = hp.model().stateScale();
    j.set("difference",
          Json::object()
              .set("initial_condition", Json::numbers({dx(0), dx(1)}))
              .set("initial_condition_scaled_norm", dx.cwiseQuotient(s).norm())
              .set("objective", run.objective - f.running_objective)
              .set("objective_relative",
                   f.running_objective != 0 ? (run.objective - f.running_objective) / f.running_objective : 0.0)
              .set("definition", "optimum minus fixed point; objectives both without the terminal term"));
  }
  return j;
}

std::string formatPeriodicSummary(const HybridPeriodicProblem& hp, const PeriodicRun& run) {
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b, "period      T = %.6g s (Omega = %.6g rad/s), table amplitude %.4g mm\n", hp.period(),
                hp.spec().excitation.Omega, 1e3 * std::abs(hp.motion().floor1Amplitude()));
  o << b;
  std::snprintf(b, sizeof b, "method      %s: %s after %d iterations, %.2f s\n", toString(run.method),
                run.status.c_str(), run.iterations, run.time_s);
  o << b;
  if (!run.message.empty()) o << "            " << run.message << "\n";
  std::snprintf(b, sizeof b, "periodic x0 dP0 = %.10g Pa, sP0 = %.10g Pa\n", run.x0(0), run.x0(1));
  o << b;
  std::snprintf(b, sizeof b, "objective   %.10g (first start: %.10g)\n", run.objective, run.first.summary.objective);
  o << b;
  std::snprintf(b, sizeof b, "max |u|     %.4g mm of %.4g mm\n", 1e3 * maxAbs(run.periodic.u), 1e3 * hp.spec().u_max);
  o << b;
  if (run.method == PeriodicMethod::Optimum) {
    const PeriodicFixedPointComparison& f = run.fixed_point;
    std::snprintf(
        b, sizeof b, "            periodicity %.3e, stationarity %.3e; objective = running cost (no terminal term)\n",
        run.residuals.empty() ? 0.0 : run.residuals.back(), run.stationarity.empty() ? 0.0 : run.stationarity.back());
    o << b;
    std::snprintf(b, sizeof b, "fixed point newton: %s after %d iterations, %.2f s\n", f.status.c_str(), f.iterations,
                  f.time_s);
    o << b;
    std::snprintf(b, sizeof b, "   fixed x0 dP0 = %.10g Pa, sP0 = %.10g Pa\n", f.x0(0), f.x0(1));
    o << b;
    std::snprintf(b, sizeof b, "   objective %.10g (eq. 17), %.10g without the terminal term\n", f.objective,
                  f.running_objective);
    o << b;
    const Eigen::Vector2d dx = run.x0 - f.x0;
    std::snprintf(b, sizeof b,
                  "difference  optimum - fixed point: x0 [%.6g, %.6g] Pa, running cost %.6g (%.4g relative)\n", dx(0),
                  dx(1), run.objective - f.running_objective,
                  f.running_objective != 0 ? (run.objective - f.running_objective) / f.running_objective : 0.0);
    o << b;
  }
  return o.str();
}

std::vector<PeriodicSweepPoint> runPeriodicSweep(const PeriodicConfig& config,
                                                 const std::function<void(const std::string&)>& progress) {
  std::vector<PeriodicSweepPoint> out;
  if (!config.sweep) return out;
  for (const double f : config.sweep->frequencies_hz) {
    PeriodicSweepPoint pt;
    pt.frequency_hz = f;
    PeriodicConfig c = config;
    c.problem.excitation.Omega = 2.0 * 3.14159265358979323846 * f;
    const HybridDesiredMotion motion(c.problem.table, c.problem.building, c.problem.excitation);
    pt.table_amplitude = std::abs(motion.floor1Amplitude());
    pt.within_stroke = pt.table_amplitude < c.problem.table.x0;
    if (!pt.within_stroke) {
      pt.status = "stroke";
    } else {
      const HybridPeriodicProblem hp(c.problem);
      const PeriodicRun run = runPeriodic(hp, c);
      pt.converged = run.converged;
      pt.status = run.status;
      pt.x0 = run.x0;
      pt.max_abs_u = maxAbs(run.periodic.u);
      for (std::size_t i = 0; i < run.periodic.x.size(); ++i) {
        pt.max_abs_dP = std::max(pt.max_abs_dP, std::abs(run.periodic.x[i](0)));
        pt.max_abs_dP_desired = std::max(pt.max_abs_dP_desired, std::abs(run.periodic.x_desired[i](0)));
      }
      pt.iterations = run.iterations;
      pt.time_s = run.time_s;
    }
    if (progress) {
      char b[300];
      std::snprintf(b, sizeof b,
                    "sweep: %.4g Hz  table amplitude %.4g mm  %s  max|u| %.4g mm  max|dP| %.4g MPa  %d it  %.1fs", f,
                    1e3 * pt.table_amplitude, pt.status.c_str(), 1e3 * pt.max_abs_u, 1e-6 * pt.max_abs_dP,
                    pt.iterations, pt.time_s);
      progress(b);
    }
    out.push_back(pt);
  }
  return out;
}

std::string periodicSweepCsv(const std::vector<PeriodicSweepPoint>& sweep) {
  std::string out =
      "frequency_hz,table_amplitude_m,status,dP0,sP0,max_abs_u,max_abs_dP,max_abs_dP_desired,iterations,time_s\n";
  char b[512];
  for (const auto& p : sweep) {
    std::snprintf(b, sizeof b, "%.10g,%.10g,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.4g\n", p.frequency_hz,
                  p.table_amplitude, p.status.c_str(), p.x0(0), p.x0(1), p.max_abs_u, p.max_abs_dP,
                  p.max_abs_dP_desired, p.iterations, p.time_s);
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
    if (!p.converged) continue;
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
  auto pressures = [](const PeriodicRun::Solution& s, const std::string& tag) {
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
  auto input = [](const PeriodicRun::Solution& s, const std::string& tag) {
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
