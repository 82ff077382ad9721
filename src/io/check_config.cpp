#include "shaketraj/io/check_config.hpp"

#include <cstdio>
#include <sstream>

#include "io/check_config_node.hpp"
#include "io/solve_config_node.hpp"
#include "shaketraj/io/plot.hpp"
#include "shaketraj/io/seismic_output.hpp"

namespace shaketraj {

namespace {

using detail::positive;

}  // namespace

namespace detail {

ScaleSearchOptions parseScaleSearchBlock(const ConfigNode& s, const ScaleSearchKeys& keys, ScaleSearchOptions g) {
  s.requireMapWithKeys({"enabled", keys.max, keys.min, "growth", "relative_width", keys.count});
  if (s.has("enabled")) g.enabled = s.child("enabled").asBool();
  if (s.has(keys.max)) g.max_scale = positive(s, keys.max);
  if (s.has(keys.min)) g.min_scale = positive(s, keys.min);
  if (!(g.max_scale >= 1.0))
    s.child(keys.max).fail(std::string("must be at least 1 (the configured ") + keys.noun + ")");
  if (!(g.min_scale <= 1.0))
    s.child(keys.min).fail(std::string("must be at most 1 (the configured ") + keys.noun + ")");
  if (s.has("growth")) {
    g.growth = s.number("growth");
    if (!(g.growth > 1.0)) s.child("growth").fail("must be above 1");
  }
  if (s.has("relative_width")) g.relative_width = positive(s, "relative_width");
  if (s.has(keys.count)) {
    g.max_solves = s.child(keys.count).asInt();
    if (g.max_solves < 1) s.child(keys.count).fail("must be at least 1");
  }
  return g;
}

CheckConfig checkConfigFromNode(const ConfigNode& root, const std::vector<const char*>& extra_keys,
                                const ConfigNode* record) {
  std::vector<const char*> keys = {"check"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  CheckConfig c;
  c.job = solveConfigFromNode(root, keys, record);
  if (!root.has("check")) return c;
  const detail::ConfigNode k = root.child("check");
  k.requireMapWithKeys(
      {"band", "spectrum", "scale_search", "bandwidth_period", "near_bound_fraction", "specimen_force_share"});
  FeasibilityOptions& o = c.check;
  if (k.has("band")) {
    const detail::ConfigNode b = k.child("band");
    if (!b.isSequence() || b.size() != 2) b.fail("expected [lower, upper], e.g. [-0.10, 0.30]");
    o.acceptance.lower = b.at(0).asNumber();
    o.acceptance.upper = b.at(1).asNumber();
    if (!(o.acceptance.lower < 0 && o.acceptance.lower > -1)) b.at(0).fail("the lower tolerance must be in (-1, 0)");
    if (!(o.acceptance.upper > 0)) b.at(1).fail("the upper tolerance must be positive");
  }
  if (k.has("spectrum")) {
    const detail::ConfigNode s = k.child("spectrum");
    s.requireMapWithKeys({"damping", "period_min", "period_max", "count"});
    ResponseSpectrumOptions& r = o.acceptance.spectrum;
    if (s.has("damping")) {
      r.damping = s.number("damping");
      if (!(r.damping >= 0 && r.damping < 1)) s.child("damping").fail("must be in [0, 1)");
    }
    if (s.has("period_min")) r.period_min = positive(s, "period_min");
    if (s.has("period_max")) r.period_max = positive(s, "period_max");
    if (!(r.period_max > r.period_min)) s.fail("period_max must be above period_min");
    if (s.has("count")) {
      r.count = s.child("count").asInt();
      if (r.count < 2) s.child("count").fail("must be at least 2");
    }
  }
  if (k.has("scale_search"))
    o.scale =
        parseScaleSearchBlock(k.child("scale_search"), {"max_scale", "min_scale", "max_solves", "scale"}, o.scale);
  if (k.has("bandwidth_period")) o.bandwidth_period = positive(k, "bandwidth_period");
  if (k.has("near_bound_fraction")) {
    o.near_bound_fraction = positive(k, "near_bound_fraction");
    if (o.near_bound_fraction > 1.0) k.child("near_bound_fraction").fail("must be at most 1");
  }
  if (k.has("specimen_force_share")) {
    o.specimen_force_share = positive(k, "specimen_force_share");
    if (o.specimen_force_share > 1.0) k.child("specimen_force_share").fail("must be at most 1");
  }
  return c;
}

}  // namespace detail

namespace detail {

Json verdictJson(const Verdict& v) {
  Json active = Json::array();
  for (const ActiveConstraint& a : v.active)
    active.push(Json::object()
                    .set("name", a.name)
                    .set("t_begin", a.t_begin)
                    .set("t_end", a.t_end)
                    .set("min_slack", a.min_slack)
                    .set("violated", a.violated()));
  Json j = Json::object();
  j.set("scale", v.scale)
      .set("pass", v.pass)
      .set("limiting_factor", toString(v.factor))
      .set("reason", v.reason)
      .set("solver_status", toString(v.status))
      .set("evaluations", v.evaluations)
      .set("iterations", v.iterations)
      .set("time_s", v.time_s);
  // A solve that did not converge leaves its last iterate, which can be far from any
  // motion of the table: its figures are not the table's, so none are reported.
  const bool converged = v.status == SolverStatus::Converged;
  const std::pair<const char*, double> figures[] = {{"objective", v.objective},
                                                    {"rms_accel_error", v.errors.rms_accel_error},
                                                    {"max_accel_error", v.errors.max_accel_error},
                                                    {"rms_position_error", v.errors.rms_position_error},
                                                    {"max_position_error", v.errors.max_position_error},
                                                    {"max_abs_u", v.max_abs_u},
                                                    {"max_abs_x", v.max_abs_x},
                                                    {"worst_spectral_ratio", v.spectra.worst_ratio},
                                                    {"worst_period_s", v.spectra.worst_period}};
  for (const auto& [name, value] : figures) j.set(name, converged ? Json(value) : Json(nullptr));
  j.set("end_layer", converged ? trackingErrorsJson(v.end_layer) : Json(nullptr));
  j.set("active_constraints", std::move(active));
  return j;
}

}  // namespace detail

namespace {

using detail::verdictJson;

CheckConfig fromNode(const detail::ConfigNode& root) { return detail::checkConfigFromNode(root); }

}  // namespace

CheckConfig loadCheckConfig(const std::string& path) { return fromNode(detail::ConfigNode::loadFile(path)); }
CheckConfig parseCheckConfig(const std::string& yaml_text, const std::string& origin) {
  return fromNode(detail::ConfigNode::loadText(yaml_text, origin));
}

Json checkSummaryJson(const FeasibilityReport& r, const CheckConfig& c) {
  Json trials = Json::array();
  for (const Verdict& v : r.trials) trials.push(verdictJson(v));
  const double s0 = c.job.record.scale;
  Json j = Json::object();
  j.set("record", c.job.record.path)
      .set("table", c.job.table.name)
      .set("window", Json::numbers({recordWindow(c.job.problem)[0], recordWindow(c.job.problem)[1]}))
      .set("span", Json::numbers({c.job.problem.t_begin, c.job.problem.t_end}))
      .set("verdict", r.verdict.pass ? "pass" : "fail")
      .set("limiting_factor", toString(r.limit.factor))
      .set("limiting_scale", r.limit.scale ? Json(*r.limit.scale * c.job.record.scale) : Json(nullptr))
      .set("limiting_reason", r.limit.reason)
      .set("reason", r.verdict.reason)
      .set("band", Json::numbers({c.check.acceptance.lower, c.check.acceptance.upper}))
      .set("period_band_s",
           Json::numbers({c.check.acceptance.spectrum.period_min, c.check.acceptance.spectrum.period_max}))
      .set("configured_scale", s0)
      .set("at_configured_scale", verdictJson(r.verdict));
  if (r.max_scale) {
    j.set("max_scale", *r.max_scale * s0).set("max_scale_relative", *r.max_scale);
  } else {
    j.set("max_scale", nullptr).set("max_scale_relative", nullptr);
  }
  j.set("max_scale_bounded", r.max_scale_bounded)
      .set("scale_search", r.search_skipped_reason.empty() ? std::string("done") : r.search_skipped_reason)
      .set("trials", std::move(trials))
      .set("time_s", r.time_s);
  return j;
}

std::string formatCheckReport(const FeasibilityReport& r, const CheckConfig& c) {
  std::ostringstream o;
  char b[512];
  const Verdict& v = r.verdict;
  std::snprintf(b, sizeof b, "record      %s, window [%.4g, %.4g] s, scale %.4g\n", c.job.record.path.c_str(),
                recordWindow(c.job.problem)[0], recordWindow(c.job.problem)[1], c.job.record.scale);
  o << b;
  std::snprintf(b, sizeof b, "verdict     %s%s%s\n", v.pass ? "PASS" : "FAIL", v.pass ? "" : ", limited by ",
                v.pass ? "" : toString(v.factor));
  o << b << "            " << v.reason << "\n";
  std::snprintf(b, sizeof b,
                "spectra     PSA %.0f%% damped, %.3g-%.3g s, band [%+.0f%%, %+.0f%%]; worst %+.1f%% at %.3g s\n",
                100 * c.check.acceptance.spectrum.damping, c.check.acceptance.spectrum.period_min,
                c.check.acceptance.spectrum.period_max, 100 * c.check.acceptance.lower, 100 * c.check.acceptance.upper,
                100 * v.spectra.worst_ratio, v.spectra.worst_period);
  o << b;
  std::snprintf(b, sizeof b,
                "errors      accel rms %.4g, max %.4g m/s^2; position rms %.4g mm; max |u| %.4g mm, max |x| %.4g mm\n",
                v.errors.rms_accel_error, v.errors.max_accel_error, 1e3 * v.errors.rms_position_error,
                1e3 * v.max_abs_u, 1e3 * v.max_abs_x);
  o << b;
  if (v.end_layer.samples > 0) {
    std::snprintf(b, sizeof b, "end layer   [%.4g, %.4g] s: accel max %.4g m/s^2, position max %.4g mm\n",
                  v.end_layer.t_begin, v.end_layer.t_end, v.end_layer.max_accel_error,
                  1e3 * v.end_layer.max_position_error);
    o << b;
  }
  if (r.limit.scale) {
    std::snprintf(b, sizeof b, "limit       %s, binding at %.4g x the record: ", toString(r.limit.factor),
                  *r.limit.scale * c.job.record.scale);
    o << b << r.limit.reason << "\n";
  } else if (r.search_skipped_reason.empty()) {
    std::snprintf(b, sizeof b, "limit       none found: it passes up to %.4g x, the search's upper end\n",
                  c.check.scale.max_scale * c.job.record.scale);
    o << b;
  }
  if (!r.search_skipped_reason.empty()) {
    o << "max scale   not searched: " << r.search_skipped_reason << "\n";
  } else {
    if (r.max_scale) {
      std::snprintf(b, sizeof b, "max scale   %.4g x the record (%s; %zu solves)\n", *r.max_scale * c.job.record.scale,
                    r.max_scale_bounded ? "bracketed" : "the search's upper end: it passes there", r.trials.size());
    } else {
      std::snprintf(b, sizeof b, "max scale   none found down to %.4g x (%zu solves)\n",
                    c.check.scale.min_scale * c.job.record.scale, r.trials.size());
    }
    o << b;
  }
  std::snprintf(b, sizeof b, "time        %.2f s\n", r.time_s);
  o << b;
  return o.str();
}

std::string checkSpectraCsv(const FeasibilityReport& r, const CheckConfig& c) {
  std::string out = "period_s,psa_target,psa_achieved,ratio,lower,upper\n";
  const SpectrumComparison& s = r.verdict.spectra;
  char b[256];
  for (std::size_t i = 0; i < s.period.size(); ++i) {
    std::snprintf(b, sizeof b, "%.8g,%.8g,%.8g,%.6g,%.6g,%.6g\n", s.period[i], s.target[i], s.achieved[i], s.ratio[i],
                  c.check.acceptance.lower, c.check.acceptance.upper);
    out += b;
  }
  return out;
}

bool plotCheckSpectra(const std::string& png_path, const FeasibilityReport& r, const CheckConfig& c) {
  const SpectrumComparison& s = r.verdict.spectra;
  PlotSeries target{"target (record)", s.period, s.target}, achieved{"achieved (table)", s.period, s.achieved};
  PlotSeries lo{"target " + std::to_string(static_cast<int>(100 * c.check.acceptance.lower)) + "%", s.period, {}, true};
  PlotSeries hi{
      "target +" + std::to_string(static_cast<int>(100 * c.check.acceptance.upper)) + "%", s.period, {}, true};
  for (double v : s.target) {
    lo.y.push_back((1 + c.check.acceptance.lower) * v);
    hi.y.push_back((1 + c.check.acceptance.upper) * v);
  }
  PlotOptions o;
  o.title = std::string("Response spectra, ") + (r.verdict.pass ? "PASS" : "FAIL");
  o.xlabel = "period [s]";
  o.ylabel = "PSA [m/s^2]";
  o.log_x = true;
  return plotLinesPng(png_path, {achieved, target, lo, hi}, o);
}

SeismicFigureOptions checkFigureOptions(const FeasibilityReport& r, const CheckConfig& c) {
  SeismicFigureOptions o;
  const SpectrumComparison& s = r.verdict.spectra;
  o.spectra = FigureSpectra{s.period,         s.target, s.achieved, c.check.acceptance.lower, c.check.acceptance.upper,
                            "target (record)"};
  o.status = r.verdict.pass ? "PASS" : "FAIL";
  if (r.limit.scale) {
    char b[128];
    std::snprintf(b, sizeof b, ", limit %s at %.4g x", toString(r.limit.factor), *r.limit.scale * c.job.record.scale);
    o.status += b;
  }
  return o;
}

bool plotCheckFigure(const std::string& png_path, const FeasibilityReport& r, const CheckConfig& c) {
  return plotSeismicFigure(png_path, r.result, c.job, checkFigureOptions(r, c));
}

}  // namespace shaketraj
