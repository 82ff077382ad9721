#include "shaketraj/io/seismic_output.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <future>
#include <sstream>
#include <utility>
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
        .set("evaluations", it.projections)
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

std::array<double, 2> recordWindow(const SeismicProblemSpec& p) {
  return p.record_window ? *p.record_window : std::array<double, 2>{p.t_begin, p.t_end};
}

Json trackingErrorsJson(const TrackingErrors& e) {
  return Json::object()
      .set("t_begin", e.t_begin)
      .set("t_end", e.t_end)
      .set("samples", static_cast<double>(e.samples))
      .set("rms_accel_error", e.rms_accel_error)
      .set("max_accel_error", e.max_accel_error)
      .set("max_accel_error_t", e.t_max_accel_error)
      .set("rms_position_error", e.rms_position_error)
      .set("max_position_error", e.max_position_error);
}

std::string seismicTrajectoryCsv(const SeismicResult& r, double t_begin) {
  const auto& s = r.solution;
  // With a spool lag, u is the spool and u_cmd its command (the drive); with a specimen, each
  // mode's relative displacement y<i> and absolute acceleration a<i>, then the base shear.
  const bool lag = !r.command.empty();
  const int modes = r.specimen.modes();
  std::string out = lag ? "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table,u_cmd"
                        : "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table";
  for (int m = 1; m <= modes; ++m) out += ",y" + std::to_string(m) + ",a" + std::to_string(m);
  if (modes > 0) out += ",base_shear";
  out += '\n';
  out.reserve(out.size() + s.t.size() * static_cast<std::size_t>(13 + 2 * modes + 1) * 18);
  // 10 significant digits, as printf's %.10g writes them (std::to_chars, general format).
  char b[32];
  auto put = [&out, &b](double v, char end) {
    const std::to_chars_result w = std::to_chars(b, b + sizeof b, v, std::chars_format::general, 10);
    out.append(b, w.ptr);
    out += end;
  };
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const auto& xd = s.x_desired[i];
    const auto& x = s.x[i];
    put(t_begin + s.t[i], ',');
    for (int k = 0; k < 4; ++k) put(xd(k), ',');
    for (int k = 0; k < 4; ++k) put(x(k), ',');
    put(s.u[i](0), ',');
    put(r.accel_desired[i], ',');
    put(r.accel_achieved[i], lag || modes > 0 ? ',' : '\n');
    if (lag) put(r.command[i], modes > 0 ? ',' : '\n');
    for (std::size_t m = 0; m < static_cast<std::size_t>(modes); ++m) {
      put(r.specimen.y[m][i], ',');
      put(r.specimen.accel[m][i], ',');
    }
    if (modes > 0) put(r.specimen.base_shear[i], '\n');
  }
  return out;
}

ForcePeaks forcePeaks(const SeismicResult& r, const TableParams& table) {
  ForcePeaks f;
  f.capacity = table.Ap * (table.Ps - table.Pr);
  const auto& s = r.solution;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const double F = std::abs(table.Ap * s.x[i](2));
    if (F > f.actuator) {
      f.actuator = F;
      f.t_actuator = s.t[i];
    }
  }
  const SpecimenResponse& sp = r.specimen;
  f.modes.resize(static_cast<std::size_t>(sp.modes()));
  for (std::size_t m = 0; m < f.modes.size(); ++m)
    for (std::size_t i = 0; i < s.t.size(); ++i) {
      f.modes[m].displacement = std::max(f.modes[m].displacement, std::abs(sp.y[m][i]));
      f.modes[m].acceleration = std::max(f.modes[m].acceleration, std::abs(sp.accel[m][i]));
    }
  for (std::size_t i = 0; i < sp.base_shear.size(); ++i)
    f.base_shear = std::max(f.base_shear, std::abs(sp.base_shear[i]));
  return f;
}

void setForcePeaks(Json& j, const ForcePeaks& f, const SeismicResult& r, const TableParams& table, double t_begin) {
  j.set("actuator", Json::object()
                        .set("peak_force", f.actuator)
                        .set("peak_force_t", t_begin + f.t_actuator)
                        .set("capacity", f.capacity)
                        .set("ratio", f.actuator / f.capacity)
                        .set("units", "N; capacity Ap (Ps - Pr)"));
  if (r.specimen.modes() == 0) return;
  Json modes = Json::array();
  for (std::size_t m = 0; m < f.modes.size(); ++m) {
    const SpecimenMode& q = table.specimen.modes[m];
    modes.push(Json::object()
                   .set("mode", static_cast<int>(m + 1))
                   .set("mass", q.mass)
                   .set("frequency", q.frequency)
                   .set("damping", q.damping)
                   .set("peak_relative_displacement", f.modes[m].displacement)
                   .set("peak_absolute_acceleration", f.modes[m].acceleration));
  }
  j.set("specimen", Json::object()
                        .set("modes", std::move(modes))
                        .set("peak_base_shear", f.base_shear)
                        .set("units", "kg, Hz, -, m, m/s^2, N"));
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
      .set("evaluations", s.evaluations)
      .set("time_s", s.time_s)
      .set("rms_accel_error", r.window.rms_accel_error)
      .set("max_accel_error", r.window.max_accel_error)
      .set("max_accel_error_t", r.window.t_max_accel_error)
      .set("rms_position_error", r.window.rms_position_error)
      .set("max_position_error", r.window.max_position_error)
      .set("errors_over", Json::numbers({r.window.t_begin, r.window.t_end}))
      .set("end_layer", trackingErrorsJson(r.end_layer).set("length_s", p.end_layer))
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
      .set("window", Json::numbers({recordWindow(p)[0], recordWindow(p)[1]}))
      .set("span", Json::numbers({p.t_begin, p.t_end}))
      .set("ends", Json::object()
                       .set("lead_in", c.ends.lead_in)
                       .set("settle", c.ends.settle)
                       .set("taper", c.ends.taper)
                       .set("end_layer", p.end_layer))
      .set("record", Json::object().set("path", c.record.path).set("scale", c.record.scale))
      .set("table", c.table.name)
      .set("bounds", Json::object().set("u_max", p.u_max).set("stroke", p.stroke).set("pressures", p.pressure_bounds))
      .set("weights", Json::object()
                          .set("Q", matrixJson(p.Q))
                          .set("R", p.R)
                          .set("P1", matrixJson(p.P1))
                          .set("base_shear", p.base_shear_weight)
                          .set("designed", c.weight_design.has_value()))
      .set("prepare", Json::object().set("q_p", c.motion.q_p).set("q_v", c.motion.q_v).set("r", c.motion.r))
      .set("iteration_log", statsJson(s));
  setForcePeaks(j, forcePeaks(r, p.table), r, p.table, p.t_begin);
  if (s.pronto) {
    const ProntoDetails& d = *s.pronto;
    j.set("pronto", Json::object()
                        .set("iterations", d.iterations)
                        .set("cost_with_barrier", d.cost)
                        .set("initial_cost", d.initial_cost)
                        .set("decrement", d.decrement)
                        .set("barrier_epsilon", d.epsilon)
                        .set("barrier_delta", d.delta)
                        .set("barrier_stages", d.stages)
                        .set("backward_sweeps", d.backward_sweeps)
                        .set("time_forward_s", d.time_forward_s)
                        .set("time_backward_s", d.time_backward_s));
  }
  if (s.ipopt)
    j.set("ipopt", Json::object()
                       .set("iterations", s.ipopt->iterations)
                       .set("mu", s.ipopt->mu)
                       .set("kkt_error", s.ipopt->kkt_error)
                       .set("primal_infeasibility", s.ipopt->primal_infeasibility)
                       .set("dual_infeasibility", s.ipopt->dual_infeasibility));
  if (s.nlopt)
    j.set("nlopt", Json::object()
                       .set("gradient_evaluations", s.nlopt->gradient_evaluations)
                       .set("projected_gradient", s.nlopt->projected_gradient));
  return j;
}

std::string formatSeismicSummary(const SeismicResult& r, const SolveConfig& c) {
  const SolverSummary& s = r.solution.summary;
  const SeismicProblemSpec& p = c.problem;
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b, "window      [%.4g, %.4g] s of %s\n", recordWindow(p)[0], recordWindow(p)[1],
                c.record.path.c_str());
  o << b;
  std::snprintf(b, sizeof b, "at rest     from %.4g s to %.4g s (lead-in %.3g s, settle %.3g s, taper %.3g s)\n",
                p.t_begin, p.t_end, recordWindow(p)[0] - p.t_begin, p.t_end - recordWindow(p)[1], c.ends.taper);
  o << b;
  if (s.pronto)
    std::snprintf(b, sizeof b, "status      %s after %d iterations (%d simulations)", toString(s.status),
                  s.pronto->iterations, s.evaluations);
  else if (s.ipopt)
    std::snprintf(b, sizeof b, "status      %s after %d iterations (%d evaluations)", toString(s.status),
                  s.ipopt->iterations, s.evaluations);
  else
    std::snprintf(b, sizeof b, "status      %s after %d evaluations", toString(s.status), s.evaluations);
  o << b;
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
  std::snprintf(b, sizeof b, "accel error rms %.4g m/s^2, max %.4g m/s^2 (at %.4g s) over [%.4g, %.4g] s\n",
                r.window.rms_accel_error, r.window.max_accel_error, r.window.t_max_accel_error, r.window.t_begin,
                r.window.t_end);
  o << b;
  std::snprintf(b, sizeof b, "pos error   rms %.4g mm, max %.4g mm\n", 1e3 * r.window.rms_position_error,
                1e3 * r.window.max_position_error);
  o << b;
  if (r.end_layer.samples > 0) {
    std::snprintf(b, sizeof b,
                  "end layer   [%.4g, %.4g] s: accel error rms %.4g, max %.4g m/s^2; pos error max %.4g mm\n",
                  r.end_layer.t_begin, r.end_layer.t_end, r.end_layer.rms_accel_error, r.end_layer.max_accel_error,
                  1e3 * r.end_layer.max_position_error);
    o << b;
  }
  std::snprintf(b, sizeof b, "max |u|     %.4g mm of %.4g mm;  max |x| %.4g mm of %.4g mm\n", 1e3 * r.max_abs_u,
                1e3 * p.u_max, 1e3 * r.max_abs_x, 1e3 * p.stroke);
  o << b;
  const ForcePeaks f = forcePeaks(r, p.table);
  std::snprintf(b, sizeof b, "force       actuator peak %.4g kN of %.4g kN (Ap (Ps - Pr))", 1e-3 * f.actuator,
                1e-3 * f.capacity);
  o << b;
  if (!f.modes.empty()) {
    std::snprintf(b, sizeof b, "; base shear peak %.4g kN", 1e-3 * f.base_shear);
    o << b;
  }
  o << "\n";
  for (std::size_t m = 0; m < f.modes.size(); ++m) {
    const SpecimenMode& q = p.table.specimen.modes[m];
    std::snprintf(b, sizeof b, "mode %zu      %.4g kg at %.4g Hz: peak |y| %.4g mm, peak |a| %.4g g\n", m + 1, q.mass,
                  q.frequency, 1e3 * f.modes[m].displacement, f.modes[m].acceleration / kStandardGravity);
    o << b;
  }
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

namespace {

// The figure's panels and options.
std::pair<std::vector<PlotPanel>, PlotOptions> seismicFigure(const SeismicResult& r, const SolveConfig& c,
                                                             const SeismicFigureOptions& fo) {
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
  if (r.specimen.modes() > 0) {
    // The specimen: each mode's displacement relative to the platen, and the forces on the
    // platen (the actuator's against its capacity, the specimen's base shear).
    PlotPanel modes{"y [mm]", {}, {}, "specimen: each mode's displacement relative to the table"};
    for (std::size_t m = 0; m < static_cast<std::size_t>(r.specimen.modes()); ++m) {
      char title[64];
      std::snprintf(title, sizeof title, "mode %zu (%.3g Hz)", m + 1, p.table.specimen.modes[m].frequency);
      modes.series.push_back(series(title, false, [&](std::size_t i) { return kMm * r.specimen.y[m][i]; }));
    }
    panels.push_back(std::move(modes));
    const double cap = 1e-3 * p.table.Ap * (p.table.Ps - p.table.Pr);
    panels.push_back({"F [kN]",
                      {series("actuator Ap dP", false, [&](std::size_t i) { return 1e-3 * p.table.Ap * s.x[i](2); }),
                       series("base shear", false, [&](std::size_t i) { return 1e-3 * r.specimen.base_shear[i]; })},
                      {{cap, "capacity"}, {-cap, "capacity"}},
                      "forces on the table"});
  }
  if (fo.spectra) {
    // The caller's spectra with the tolerance band, in g.
    const FigureSpectra& f = *fo.spectra;
    PlotSeries a{"achieved", f.period, {}}, d{f.target_title, f.period, {}, true};
    PlotSeries lo{"band", f.period, {}, true}, hi{"", f.period, {}, true};
    char band[64];
    std::snprintf(band, sizeof band, "band [%+.0f %%, %+.0f %%]", 100 * f.lower, 100 * f.upper);
    lo.title = band;
    for (std::size_t j = 0; j < f.period.size(); ++j) {
      a.y.push_back(f.achieved[j] / kStandardGravity);
      d.y.push_back(f.target[j] / kStandardGravity);
      lo.y.push_back((1 + f.lower) * f.target[j] / kStandardGravity);
      hi.y.push_back((1 + f.upper) * f.target[j] / kStandardGravity);
    }
    PlotPanel spectra{"PSA [g]",
                      {std::move(a), std::move(d), std::move(lo), std::move(hi)},
                      {},
                      "response spectra over the window, with the tolerance band",
                      "period [s]"};
    spectra.log_x = true;
    panels.push_back(std::move(spectra));
  } else if (n > 2) {
    // The spectra of the desired and achieved table acceleration, on the solution grid.
    ResponseSpectrumOptions so;  // 5 % damped, 60 periods from 0.02 s (near the PGA) to 5 s
    constexpr double kShortest = 0.02, kLongest = 5.0;
    constexpr int kPeriods = 60;
    so.period_min = kShortest;
    so.period_max = kLongest;
    so.count = kPeriods;
    const double dt = s.t[1] - s.t[0];
    auto inWindow = [&](const std::vector<double>& a) {  // the record window, not the lead-in or the settle
      return std::vector<double>(a.begin() + static_cast<std::ptrdiff_t>(r.window_first),
                                 a.begin() + static_cast<std::ptrdiff_t>(r.window_last) + 1);
    };
    // The two spectra side by side (each is tens of ms on a long record).
    const std::vector<double> desired = inWindow(r.accel_desired), achieved = inWindow(r.accel_achieved);
    std::future<ResponseSpectrum> wanted =
        std::async(std::launch::async, [&desired, dt, &so] { return responseSpectrum(desired, dt, so); });
    const ResponseSpectrum got = responseSpectrum(achieved, dt, so);
    const ResponseSpectrum want = wanted.get();
    PlotSeries a{"achieved", want.period, {}}, d{"desired", want.period, {}, true};
    for (std::size_t j = 0; j < want.period.size(); ++j) {
      a.y.push_back(got.psa[j] / kStandardGravity);
      d.y.push_back(want.psa[j] / kStandardGravity);
    }
    PlotPanel spectra{
        "PSA [g]", {std::move(a), std::move(d)}, {}, "response spectra over the window, 5 % damped", "period [s]"};
    spectra.log_x = true;
    panels.push_back(std::move(spectra));
  }
  PlotOptions o;
  const std::string record = std::filesystem::path(c.record.path).filename().string();
  char window[96];
  std::snprintf(window, sizeof window, "[%.4g, %.4g] s", recordWindow(p)[0], recordWindow(p)[1]);
  o.title = record + ", window " + window + ": " + (fo.status.empty() ? toString(s.summary.status) : fo.status);
  o.xlabel = "t [s]";
  o.width = 1000;
  o.height = 300 * static_cast<int>(panels.size());  // 300 px a panel
  return {std::move(panels), o};
}

}  // namespace

bool plotSeismicFigure(const std::string& png_path, const SeismicResult& r, const SolveConfig& c,
                       const SeismicFigureOptions& options) {
  const auto figure = seismicFigure(r, c, options);
  return plotPanelsPng(png_path, figure.first, figure.second);
}

std::string seismicFigureScript(const SeismicResult& r, const SolveConfig& c, const SeismicFigureOptions& options,
                                const std::string& output) {
  const auto figure = seismicFigure(r, c, options);
  return panelsScript(figure.first, figure.second, output);
}

}  // namespace shaketraj
