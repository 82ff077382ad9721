#include "shaketraj/io/online_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/plot.hpp"

namespace shaketraj {

std::string onlineTrialCsv(const OnlineTrialResult& r) {
  std::string out = "t,u,u_ff,x_ref,x,v,a,dP,a_desired,a_true\n";
  char b[400];
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    std::snprintf(b, sizeof b, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.t[k], r.u[k], r.u_ff[k],
                  r.x_ref[k], r.x[k], r.v[k], r.a[k], r.dP[k], r.a_desired[k], r.a_true[k]);
    out += b;
  }
  return out;
}

std::string onlinePlansCsv(const OnlineTrialResult& r, const OnlineOptions& o) {
  std::ostringstream out;
  out << "index,t_replan,t_switch,t_end,outcome,fit_status,fit_iterations,fit_time_s,fit_cost,solve_status,"
         "solve_iterations,solve_time_s,objective,replan_time_s";
  for (const FitUnknown& q : o.estimate) out << "," << nameOf(q);
  out << "\n";
  char b[600];
  for (const OnlinePlanRecord& p : r.plans) {
    std::snprintf(b, sizeof b, "%zu,%.9g,%.9g,%.9g,%s,%s,%d,%.6g,%.9g,%s,%d,%.6g,%.9g,%.6g", p.index, p.t_replan,
                  p.t_switch, p.t_end, toString(p.outcome), p.fitted ? toString(p.fit_status) : "", p.fit_iterations,
                  p.fit_time_s, p.fit_cost,
                  p.outcome == OnlinePlanRecord::Outcome::FitOnly ? "" : toString(p.solve_status), p.solve_iterations,
                  p.solve_time_s, p.objective, p.time_s);
    out << b;
    for (const double v : p.parameters) {
      std::snprintf(b, sizeof b, ",%.9g", v);
      out << b;
    }
    out << "\n";
  }
  return out.str();
}

Json onlineSummaryJson(const OnlineTrialResult& r, const OnlineConfig& c, const PlayedPlan* floor,
                       const PlayedPlan* nominal) {
  Json j = Json::object();
  j.set("status", r.completed() ? "completed" : "aborted");
  j.set("fault", toString(r.fault));
  j.set("message", r.message);
  if (!r.completed()) j.set("fault_time", Json(r.fault_time));
  j.set("pace", toString(r.pace));
  j.set("ticks", static_cast<unsigned long>(r.ticks));
  j.set("rate_hz", Json(c.online.rate_hz));
  j.set("tick_mean_us", Json(r.tick_mean_us));
  j.set("tick_worst_us", Json(r.tick_worst_us));
  j.set("wake_late_worst_us", Json(r.wake_late_worst_us));
  j.set("realtime_priority", r.realtime_priority);
  j.set("planner_priority", r.planner_priority);
  j.set("loop_seconds", Json(r.loop_seconds));
  j.set("replans", static_cast<unsigned long>(r.replans));
  j.set("plans", static_cast<unsigned long>(r.plans.size()));
  j.set("replan_mean_s", Json(r.replan_mean_s));
  j.set("replan_worst_s", Json(r.replan_worst_s));
  j.set("fit_mean_s", Json(r.fit_mean_s));
  j.set("solve_mean_s", Json(r.solve_mean_s));
  j.set("missed_deadlines", static_cast<unsigned long>(r.missed_deadlines));
  j.set("failed_plans", static_cast<unsigned long>(r.failed_plans));
  Json window = Json::object();
  const SeismicProblemSpec& s = c.problem;
  window.set("t_begin", Json(s.record_window ? (*s.record_window)[0] : s.t_begin))
      .set("t_end", Json(s.record_window ? (*s.record_window)[1] : s.t_end))
      .set("samples", static_cast<unsigned long>(r.window_samples));
  j.set("window", std::move(window));
  j.set("rms_accel_error", Json(r.rms_accel_error_true));
  j.set("max_accel_error", Json(r.max_accel_error_true));
  j.set("rms_accel_error_measured", Json(r.rms_accel_error));
  auto played = [](const PlayedPlan& p) {
    Json j = Json::object();
    j.set("rms_accel_error", Json(p.rms_accel_error))
        .set("status", toString(p.plan.status))
        .set("time_s", Json(p.plan.time_s));
    return j;
  };
  if (floor) {
    j.set("floor", played(*floor));
    j.set("rms_accel_error_over_floor", Json(r.rms_accel_error_true / floor->rms_accel_error));
  }
  if (nominal) j.set("nominal_plan", played(*nominal));
  Json first = Json::object();
  first.set("status", toString(r.first_plan.status))
      .set("iterations", r.first_plan.iterations())
      .set("evaluations", r.first_plan.evaluations)
      .set("objective", Json(r.first_plan.objective))
      .set("time_s", Json(r.first_plan.time_s));
  j.set("first_plan", std::move(first));
  Json est = Json::object();
  for (const FitUnknown& q : c.online.estimate) {
    Json p = Json::object();
    const std::string name = nameOf(q);
    p.set("value", Json(tableParameter(r.estimate, q.parameter)))
        .set("nominal", Json(tableParameter(c.table.params, q.parameter)))
        .set("plant", Json(tableParameter(c.plant.table, q.parameter)))
        .set("unit", unitOf(q));
    double se = std::nan(""), rse = std::nan("");
    bool identifiable = false;
    if (r.last_fit)
      for (const FitEstimate& e : r.last_fit->estimates)
        if (e.name == name) {
          se = e.std_error;
          rse = e.relative_std_error;
          identifiable = e.identifiable;
        }
    p.set("std_error", Json(se)).set("relative_std_error", Json(rse)).set("identifiable", identifiable);
    est.set(name, std::move(p));
  }
  j.set("estimate", std::move(est));
  Json settings = Json::object();
  settings.set("horizon", Json(c.online.horizon))
      .set("replan_every", Json(c.online.replan_every))
      .set("latency", Json(c.online.effectiveLatency()))
      .set("blend", Json(c.online.blend))
      .set("estimation_window", Json(c.online.estimation_window))
      .set("kp", Json(c.online.kp))
      .set("kv", Json(c.online.kv))
      .set("lead_in_seconds", Json(c.online.lead_in.seconds))
      .set("lead_in_level", Json(c.online.lead_in.level))
      .set("noise_fraction", Json(c.plant.noise_fraction))
      .set("noise_seed", static_cast<unsigned long>(c.plant.seed));
  j.set("settings", std::move(settings));
  j.set("job", c.origin);
  return j;
}

bool plotOnlineFigure(const std::string& png_path, const OnlineTrialResult& r, const OnlineConfig& c) {
  if (r.t.empty()) return false;
  PlotPanel err;
  err.ylabel = "a - a_c [m/s^2]";
  char title[200];
  std::snprintf(title, sizeof title, "%s: rms %.4g m/s^2 over the record window, %zu re-plans, %zu missed",
                r.completed() ? "completed" : "aborted", r.rms_accel_error_true, r.replans, r.missed_deadlines);
  err.title = title;
  // from the problem's start (the lead-in's own motion is not an error)
  PlotSeries measured{"measured", {}, {}, false}, table{"table (noise-free)", {}, {}, false};
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (r.t[k] < c.problem.t_begin) continue;
    measured.x.push_back(r.t[k]);
    measured.y.push_back(r.a[k] - r.a_desired[k]);
    table.x.push_back(r.t[k]);
    table.y.push_back(r.a_true[k] - r.a_desired[k]);
  }
  err.series = {std::move(measured), std::move(table)};
  PlotPanel par;
  par.ylabel = "estimate / plant value";
  for (std::size_t i = 0; i < c.online.estimate.size(); ++i) {
    const TableParameter q = c.online.estimate[i].parameter;
    const double truth = tableParameter(c.plant.table, q);
    PlotSeries s{nameOf(c.online.estimate[i]), {}, {}, false};
    s.x.push_back(r.t.front());
    s.y.push_back(truth > 0.0 ? tableParameter(c.table.params, q) / truth : 0.0);
    for (const OnlinePlanRecord& p : r.plans) {
      if (i >= p.parameters.size() || !(truth > 0.0)) continue;
      s.x.push_back(p.t_replan);
      s.y.push_back(p.parameters[i] / truth);
    }
    par.series.push_back(std::move(s));
  }
  par.levels.push_back({1.0, "plant"});
  PlotOptions o;
  o.xlabel = "t [s]";
  o.height = 800;
  return plotPanelsPng(png_path, {err, par}, o);
}

std::vector<std::string> writeOnlineFiles(const std::string& directory, const OnlineTrialResult& r,
                                          const OnlineConfig& config, const PlayedPlan* floor,
                                          const PlayedPlan* nominal, bool plot) {
  createOutputDirectory(directory);
  const std::filesystem::path dir(directory);
  const std::string trial = (dir / "trial.csv").string(), plans = (dir / "plans.csv").string(),
                    json = (dir / "summary.json").string(), png = (dir / "online.png").string();
  writeFileAtomically(trial, onlineTrialCsv(r));
  writeFileAtomically(plans, onlinePlansCsv(r, config.online));
  writeFileAtomically(json, onlineSummaryJson(r, config, floor, nominal).dump());
  std::vector<std::string> written = {trial, plans, json};
  if (plot && plotOnlineFigure(png, r, config)) written.push_back(png);
  return written;
}

}  // namespace shaketraj
