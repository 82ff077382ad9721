#include "shaketraj/io/qualify_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "io/check_config_node.hpp"
#include "io/record_config.hpp"
#include "io/solve_config_node.hpp"
#include "io/yaml_node.hpp"
#include "number_text.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/plot.hpp"
#include "shaketraj/io/seismic_output.hpp"

namespace shaketraj {

namespace {

using detail::ConfigNode;
using detail::positive;

// The motion step: the grid the solve's trajectory is on.
double solveStep(const SeismicSolverOptions& s, const char*& key) {
  switch (s.method) {
    case SeismicSolverOptions::Method::Pronto:
      if (s.pronto.backend == ProntoBackend::Continuous) {
        key = "solver.grid_dt";
        return s.pronto.continuous.grid_dt;
      }
      key = "solver.discretization.step";
      return s.pronto.discrete.step;
    case SeismicSolverOptions::Method::Ipopt:
      key = "solver.grid_dt";
      return s.ipopt.grid_dt;
    case SeismicSolverOptions::Method::Nlopt:
      key = "solver.grid_dt";
      return s.nlopt.output_dt;
  }
  key = "solver";
  return kSeismicDiscreteStep;
}

std::array<double, 2> pairOf(const ConfigNode& n, const char* expected) {
  if (!n.isSequence() || n.size() != 2) n.fail(std::string("expected ") + expected);
  return {n.at(0).asNumber(), n.at(1).asNumber()};
}

void parseRrs(const ConfigNode& r, QualifyConfig& c) {
  r.requireMapWithKeys(
      {"standard", "sds", "z_over_h", "points", "units", "damping", "band", "tolerance", "resolution", "ordinate"});
  QualificationSpec& q = c.spec;
  const bool standard = r.has("standard"), points = r.has("points");
  if (standard == points) r.fail("expected either 'points: [[f_Hz, a], ...]' or 'standard: ac156' (with sds)");
  if (standard) {
    const ConfigNode s = r.child("standard");
    std::string name = s.asString();
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (name != "ac156") s.fail("unknown standard '" + s.asString() + "'; expected: ac156");
    for (const char* k : {"units"})
      if (r.has(k)) r.child(k).fail("the AC156 spectrum is given by sds [g] and z_over_h, not units");
    if (!r.has("sds")) r.fail("the AC156 spectrum needs sds, the design spectral acceleration S_DS [g]");
    const double sds = positive(r, "sds");
    double z = 0.0;
    if (r.has("z_over_h")) {
      z = r.number("z_over_h");
      if (!(z >= 0.0 && z <= 1.0)) r.child("z_over_h").fail("must be in [0, 1] (0 at grade, 1 at the roof)");
    }
    q.rrs = ac156Spectrum(sds, z);
    q.band = {kAc156FlexibleLow, kAc156Rigid};
    c.rrs_description = "AC156, S_DS " + detail::numberText(sds) + " g, z/h " + detail::numberText(z);
  } else {
    for (const char* k : {"sds", "z_over_h"})
      if (r.has(k)) r.child(k).fail("belongs to 'standard: ac156', not to corner points");
    double unit = kStandardGravity;
    if (r.has("units")) {
      const ConfigNode u = r.child("units");
      const std::string name = u.asString();
      if (name == "g")
        unit = kStandardGravity;
      else if (name == "m/s^2" || name == "m/s2")
        unit = 1.0;
      else
        u.fail("unknown units '" + name + "'; expected g or m/s^2");
    }
    const ConfigNode p = r.child("points");
    if (!p.isSequence() || p.size() < 2) p.fail("expected at least two corner points [[f_Hz, a], ...]");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const ConfigNode pt = p.at(i);
      const std::array<double, 2> fa = pairOf(pt, "[f_Hz, a]");
      if (!(fa[0] > 0.0)) pt.at(0).fail("the frequency must be positive [Hz]");
      if (!(fa[1] > 0.0)) pt.at(1).fail("the spectral acceleration must be positive");
      if (!q.rrs.f.empty() && !(fa[0] > q.rrs.f.back()))
        pt.at(0).fail("the frequencies must be strictly increasing (" + detail::numberText(fa[0]) + " Hz after " +
                      detail::numberText(q.rrs.f.back()) + " Hz)");
      q.rrs.f.push_back(fa[0]);
      q.rrs.a.push_back(fa[1] * unit);
    }
    q.band = {q.rrs.f.front(), q.rrs.f.back()};
    c.rrs_description = std::to_string(q.rrs.f.size()) + " corner points";
  }
  if (r.has("damping")) {
    q.rrs.damping = r.number("damping");
    if (!(q.rrs.damping > 0.0 && q.rrs.damping < 1.0)) r.child("damping").fail("must be in (0, 1)");
  }
  if (r.has("band")) {
    const ConfigNode b = r.child("band");
    q.band = pairOf(b, "[f_lo, f_hi] in Hz");
    if (!(q.band[0] > 0.0 && q.band[1] > q.band[0])) b.fail("expected 0 < f_lo < f_hi [Hz]");
    if (q.band[0] < q.rrs.f.front() * (1 - 1e-9) || q.band[1] > q.rrs.f.back() * (1 + 1e-9))
      b.fail("the band [" + detail::numberText(q.band[0]) + ", " + detail::numberText(q.band[1]) +
             "] Hz is outside the RRS's corners [" + detail::numberText(q.rrs.f.front()) + ", " +
             detail::numberText(q.rrs.f.back()) + "] Hz");
  }
  if (r.has("tolerance")) {
    const ConfigNode t = r.child("tolerance");
    const std::array<double, 2> lu = pairOf(t, "[lower, upper] on TRS / RRS, e.g. [0.9, 1.3]");
    if (!(lu[0] > 0.0 && lu[0] < 1.0 && lu[1] > 1.0))
      t.fail("the tolerance must bracket 1: 0 < lower < 1 < upper (e.g. [0.9, 1.3])");
    q.lower = lu[0];
    q.upper = lu[1];
  }
  if (r.has("resolution")) {
    q.resolution = positive(r, "resolution");
    if (q.resolution > 48) r.child("resolution").fail("at most 48 points per octave");
  }
  if (r.has("ordinate")) {
    const ConfigNode o = r.child("ordinate");
    const std::string name = o.asString();
    if (name == "absolute")
      q.ordinate = SpectralOrdinate::Absolute;
    else if (name == "pseudo")
      q.ordinate = SpectralOrdinate::Pseudo;
    else
      o.fail("unknown ordinate '" + name + "'; expected absolute or pseudo");
  }
}

void parseDuration(const ConfigNode& d, MotionEnvelope& e) {
  d.requireMapWithKeys({"ramp_up", "strong", "ramp_down"});
  if (d.has("ramp_up")) e.ramp_up = positive(d, "ramp_up");
  if (d.has("ramp_down")) e.ramp_down = positive(d, "ramp_down");
  if (d.has("strong")) {
    e.strong = d.number("strong");
    if (!(e.strong >= QualifyConfig::kMinimumStrong))
      d.child("strong").fail("the strong part must be at least " + detail::numberText(QualifyConfig::kMinimumStrong) +
                             " s");
  }
}

void parseQualifyBlock(const ConfigNode& k, QualificationOptions& o) {
  k.requireMapWithKeys({"max_corrections", "min_progress", "aim", "match", "content", "level_search",
                        "near_bound_fraction", "bandwidth_period", "points_per_period"});
  if (k.has("max_corrections")) {
    o.max_corrections = k.child("max_corrections").asInt();
    if (o.max_corrections < 0) k.child("max_corrections").fail("must be >= 0");
  }
  if (k.has("min_progress")) {
    o.min_progress = positive(k, "min_progress");
    if (o.min_progress > 1.0) k.child("min_progress").fail("must be in (0, 1]");
  }
  if (k.has("aim")) o.aim = positive(k, "aim");
  if (k.has("match")) {
    const ConfigNode m = k.child("match");
    m.requireMapWithKeys({"iterations", "tolerance"});
    if (m.has("iterations")) {
      o.match_iterations = m.child("iterations").asInt();
      if (o.match_iterations < 1) m.child("iterations").fail("must be at least 1");
    }
    if (m.has("tolerance")) o.match_tolerance = positive(m, "tolerance");
  }
  if (k.has("content")) {
    const ConfigNode c = k.child("content");
    const std::array<double, 2> lh = pairOf(c, "[low, high], factors on the band's ends, e.g. [0.707, 1.0]");
    if (!(lh[0] > 0.0 && lh[0] <= 1.0 && lh[1] >= 1.0)) c.fail("expected 0 < low <= 1 <= high");
    o.content_low = lh[0];
    o.content_high = lh[1];
  }
  if (k.has("level_search"))
    o.level_search = detail::parseScaleSearchBlock(k.child("level_search"),
                                                   {"max_level", "min_level", "max_levels", "level"}, o.level_search);
  if (k.has("near_bound_fraction")) {
    o.judge.near_bound_fraction = positive(k, "near_bound_fraction");
    if (o.judge.near_bound_fraction > 1.0) k.child("near_bound_fraction").fail("must be at most 1");
  }
  if (k.has("bandwidth_period")) o.judge.bandwidth_period = positive(k, "bandwidth_period");
  if (k.has("points_per_period")) o.points_per_period = positive(k, "points_per_period");
}

QualifyConfig qualifyFromNode(const ConfigNode& root) {
  if (root.has("record"))
    root.child("record").fail(
        "a qualify job synthesises its motion from the RRS; 'from:' starts it from a "
        "record's phases");
  if (root.has("motion"))
    root.child("motion").fail("the eq. 13 weights are the 'prepare:' block, in every job (docs/config.md)");
  root.requireMapWithKeys({"table", "specimen", "prepare", "weights", "bounds", "ends", "solver", "output", "drive",
                           "rrs", "duration", "seed", "from", "level", "qualify"});
  QualifyConfig c;
  c.job.origin = root.file();
  c.job.output_directory = "out/qualify";
  c.job.ends.lead_in = QualifyConfig::kDefaultLeadIn;
  c.job.ends.settle = QualifyConfig::kDefaultSettle;
  detail::tableJobFromNode(root, c.job);
  if (!c.job.drive_rate_hz) {  // the drive's defaults (docs/config.md): +-10 V = +-the table's u_max
    c.job.drive_rate_hz = QualifyConfig::kDefaultDriveRate;
    c.job.drive_scaling.u_max = c.job.problem.table.u_max;
  }
  parseRrs(root.child("rrs"), c);
  if (root.has("duration")) parseDuration(root.child("duration"), c.spec.duration);
  if (root.has("seed")) {
    const ConfigNode s = root.child("seed");
    const double v = s.asNumber();
    if (!(v >= 0.0) || v != std::floor(v) || v > 9007199254740992.0) s.fail("expected a whole number >= 0");
    c.spec.seed = static_cast<std::uint64_t>(v);
  }
  if (root.has("level")) c.spec.level = positive(root, "level");
  if (root.has("qualify")) parseQualifyBlock(root.child("qualify"), c.options);
  if (root.has("from")) {
    const ConfigNode f = root.child("from");
    c.from = detail::parseRecordSpec(f);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(c.from->path, ec))
      f.child("path").fail("no such record file: '" + c.from->path +
                           "' (relative paths are looked up beside the config, then in the working directory)");
  }
  // The motion is on the solve's grid; the band must be resolved by it.
  const char* step_key = nullptr;
  c.options.dt = solveStep(c.job.solver, step_key);
  try {
    checkQualificationStep(c.spec, c.options);
  } catch (const std::invalid_argument& e) {
    const ConfigNode r = root.child("rrs");
    const ConfigNode at = r.has("band") ? r.child("band") : r;
    at.fail(std::string(e.what()) + " (" + step_key + ")");
  }
  try {
    c.spec.validate();
  } catch (const std::invalid_argument& e) {
    root.child("rrs").fail(e.what());
  }
  return c;
}

}  // namespace

QualifyConfig loadQualifyConfig(const std::string& path) { return qualifyFromNode(ConfigNode::loadFile(path)); }
QualifyConfig parseQualifyConfig(const std::string& yaml_text, const std::string& origin) {
  return qualifyFromNode(ConfigNode::loadText(yaml_text, origin));
}

namespace {

struct Peaks {
  double x = 0, v = 0, a = 0, u = 0, force = 0;
};

Peaks peaksOf(const SeismicResult& r, const TableParams& p) {
  Peaks k;
  const auto& s = r.solution;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    k.x = std::max(k.x, std::abs(s.x[i](0)));
    k.v = std::max(k.v, std::abs(s.x[i](1)));
    k.force = std::max(k.force, p.Ap * std::abs(s.x[i](2)));
  }
  for (double a : r.accel_achieved) k.a = std::max(k.a, std::abs(a));
  k.u = r.max_abs_u;
  return k;
}

}  // namespace

Json qualifySummaryJson(const QualificationReport& r, const QualifyConfig& c) {
  const QualificationTrial& t = r.trial;
  const double level = c.spec.level;
  const SolverSummary& s = t.result.solution.summary;
  const Peaks pk = peaksOf(t.result, c.job.problem.table);
  Json trials = Json::array();
  for (Verdict v : r.trials) {
    v.scale *= level;
    trials.push(detail::verdictJson(v));
  }
  Json j = Json::object();
  j.set("rrs", Json::object()
                   .set("description", c.rrs_description)
                   .set("f_hz", Json::numbers(c.spec.rrs.f))
                   .set("a_m_s2", Json::numbers(c.spec.rrs.a))
                   .set("damping", c.spec.rrs.damping)
                   .set("ordinate", toString(c.spec.ordinate)))
      .set("table", c.job.table.name)
      .set("band_hz", Json::numbers({c.spec.band[0], c.spec.band[1]}))
      .set("tolerance", Json::numbers({c.spec.lower, c.spec.upper}))
      .set("resolution", c.spec.resolution)
      .set("frequencies", static_cast<int>(r.f.size()))
      .set("level", level)
      .set("verdict", t.verdict.pass ? "pass" : "fail")
      .set("limiting_factor", toString(r.limit.factor))
      .set("limiting_level", r.limit.scale ? Json(*r.limit.scale * level) : Json(nullptr))
      .set("limiting_reason", r.limit.reason)
      .set("reason", t.verdict.reason)
      .set("factor_at_level", toString(t.verdict.factor))
      .set("converged", t.converged());
  // A solve that did not converge leaves its last iterate, no motion of the table: its
  // spectra and figures are not reported.
  const bool ok = t.converged();
  auto figure = [ok](double v) { return ok ? Json(v) : Json(nullptr); };
  j.set("short_of_band_hz", ok ? Json::numbers(t.short_f) : Json(nullptr))
      .set("above_band_hz", ok ? Json::numbers(t.over_f) : Json(nullptr))
      .set("worst_ratio_low", Json::object().set("ratio", figure(t.min_ratio)).set("f_hz", figure(t.min_ratio_f)))
      .set("worst_ratio_high", Json::object().set("ratio", figure(t.max_ratio)).set("f_hz", figure(t.max_ratio_f)));
  if (r.max_level)
    j.set("max_level", *r.max_level * level).set("max_level_relative", *r.max_level);
  else
    j.set("max_level", nullptr).set("max_level_relative", nullptr);
  j.set("max_level_bounded", r.max_level_bounded)
      .set("level_search", r.search_skipped_reason.empty() ? std::string("done") : r.search_skipped_reason)
      .set("duration_s", Json::object()
                             .set("ramp_up", c.spec.duration.ramp_up)
                             .set("strong", c.spec.duration.strong)
                             .set("ramp_down", c.spec.duration.ramp_down))
      .set("strong_s", c.spec.duration.strong)
      .set("d5_95_s", figure(t.achieved.significant_duration))
      .set("t5_s", figure(t.achieved.t5))
      .set("t95_s", figure(t.achieved.t95))
      .set("arias_intensity_m_s", figure(t.achieved.arias_intensity))
      .set("peaks",
           Json::object()
               .set("x_m", figure(pk.x))
               .set("v_m_s", figure(pk.v))
               .set("a_m_s2", figure(pk.a))
               .set("u_m", figure(pk.u))
               .set("force_N", figure(pk.force))
               .set("force_capacity_N", c.job.problem.table.Ap * (c.job.problem.table.Ps - c.job.problem.table.Pr)))
      .set("seed", static_cast<double>(c.spec.seed))
      .set("from", c.from ? Json(c.from->path) : Json(nullptr))
      .set("corrections", t.corrections)
      .set("solver_status", toString(s.status))
      .set("solver_message", s.message)
      .set("at_configured_level", detail::verdictJson([&] {
             Verdict v = t.verdict;
             v.scale *= level;
             return v;
           }()))
      .set("trials", std::move(trials))
      .set("solves", r.solves)
      .set("time_s", r.time_s);
  return j;
}

namespace {

// The limit and the level search of a report.
void appendLimit(std::ostringstream& o, const QualificationReport& r, const QualifyConfig& c) {
  char b[512];
  const double level = c.spec.level;
  if (r.limit.scale) {
    std::snprintf(b, sizeof b, "limit       %s, at %.4g x the RRS: ", toString(r.limit.factor), *r.limit.scale * level);
    o << b << r.limit.reason << "\n";
  }
  if (!r.search_skipped_reason.empty()) {
    o << "max level   not searched: " << r.search_skipped_reason << "\n";
  } else if (r.max_level) {
    std::snprintf(b, sizeof b, "max level   %.4g x the RRS (%s; %zu levels)\n", *r.max_level * level,
                  r.max_level_bounded ? "bracketed" : "the search's upper end: it passes there", r.trials.size());
    o << b;
  } else {
    std::snprintf(b, sizeof b, "max level   none found down to %.4g x the RRS (%zu levels)\n",
                  c.options.level_search.min_scale * level, r.trials.size());
    o << b;
  }
}

}  // namespace

std::string formatQualifyReport(const QualificationReport& r, const QualifyConfig& c) {
  std::ostringstream o;
  char b[512];
  const QualificationTrial& t = r.trial;
  const double level = c.spec.level;
  std::snprintf(b, sizeof b, "rrs         %s, x %.4g, %.0f%% damped (%s), band %.4g-%.4g Hz, %zu frequencies\n",
                c.rrs_description.c_str(), level, 100 * c.spec.rrs.damping, toString(c.spec.ordinate), c.spec.band[0],
                c.spec.band[1], r.f.size());
  o << b;
  std::snprintf(b, sizeof b, "verdict     %s%s%s\n", t.verdict.pass ? "PASS" : "FAIL",
                t.verdict.pass ? "" : ", limited by ", t.verdict.pass ? "" : toString(t.verdict.factor));
  o << b << "            " << t.verdict.reason << "\n";
  if (!t.converged()) {
    o << "trs         no trajectory of the table: the solve stopped (" << toString(t.result.solution.summary.status)
      << ")\n";
    std::snprintf(b, sizeof b, "time        %.2f s, %d solves\n", r.time_s, r.solves);
    appendLimit(o, r, c);
    o << b;
    return o.str();
  }
  std::snprintf(b, sizeof b,
                "trs         TRS/RRS from %.3g (at %.4g Hz) to %.3g (at %.4g Hz), band [%.3g, %.3g]; %d corrections\n",
                t.min_ratio, t.min_ratio_f, t.max_ratio, t.max_ratio_f, c.spec.lower, c.spec.upper, t.corrections);
  o << b;
  if (!t.short_f.empty()) {
    o << "short at   ";
    for (double f : t.short_f) {
      std::snprintf(b, sizeof b, " %.4g", f);
      o << b;
    }
    o << " Hz\n";
  }
  std::snprintf(b, sizeof b, "motion      %.4g s strong of %.4g s; achieved D5-95 %.4g s (%.4g to %.4g s)\n",
                c.spec.duration.strong, c.spec.duration.duration(), t.achieved.significant_duration, t.achieved.t5,
                t.achieved.t95);
  o << b;
  const Peaks pk = peaksOf(t.result, c.job.problem.table);
  std::snprintf(b, sizeof b, "peaks       |x| %.4g mm, |v| %.4g m/s, |a| %.4g g, |u| %.4g mm, force %.4g kN\n",
                1e3 * pk.x, pk.v, pk.a / kStandardGravity, 1e3 * pk.u, 1e-3 * pk.force);
  o << b;
  appendLimit(o, r, c);
  std::snprintf(b, sizeof b, "time        %.2f s, %d solves\n", r.time_s, r.solves);
  o << b;
  return o.str();
}

std::string qualifyTrsCsv(const QualificationReport& r) {
  std::string out = "f_hz,rrs_m_s2,trs_desired_m_s2,trs_achieved_m_s2,ratio\n";
  const QualificationTrial& t = r.trial;
  char b[256];
  for (std::size_t j = 0; j < r.f.size(); ++j) {
    if (t.converged())
      std::snprintf(b, sizeof b, "%.8g,%.8g,%.8g,%.8g,%.6g\n", r.f[j], t.rrs[j], t.trs_desired[j], t.trs_achieved[j],
                    t.trs_achieved[j] / t.rrs[j]);
    else  // no trajectory of the table: nothing achieved
      std::snprintf(b, sizeof b, "%.8g,%.8g,%.8g,,\n", r.f[j], t.rrs[j], t.trs_desired[j]);
    out += b;
  }
  return out;
}

namespace {

std::vector<PlotPanel> figurePanels(const QualificationReport& r, const QualifyConfig& c) {
  const QualificationTrial& t = r.trial;
  const double g = kStandardGravity;
  auto inG = [g](std::vector<double> v) {
    for (double& x : v) x /= g;
    return v;
  };
  PlotPanel spectra;
  spectra.ylabel = "spectral acceleration [g]";
  spectra.xlabel = "frequency [Hz]";
  spectra.log_x = true;
  std::vector<double> lo = t.rrs, hi = t.rrs;
  for (double& x : lo) x *= c.spec.lower;
  for (double& x : hi) x *= c.spec.upper;
  spectra.series = {PlotSeries{"RRS", r.f, inG(t.rrs)},
                    PlotSeries{"RRS x " + detail::numberText(c.spec.lower), r.f, inG(lo), true},
                    PlotSeries{"RRS x " + detail::numberText(c.spec.upper), r.f, inG(hi), true},
                    PlotSeries{"TRS desired", r.f, inG(t.trs_desired), true}};
  PlotPanel history;
  history.ylabel = "table acceleration [g]";
  PlotSeries a{"achieved", {}, {}};
  if (t.converged()) {
    spectra.series.push_back(PlotSeries{"TRS achieved (table)", r.f, inG(t.trs_achieved)});
    const auto& sol = t.result.solution;
    for (std::size_t i = 0; i < sol.t.size(); ++i) {
      a.x.push_back(t.problem.t_begin + sol.t[i]);
      a.y.push_back(t.result.accel_achieved[i] / g);
    }
  } else {  // no trajectory of the table: the motion asked for
    a.title = "desired (the solve did not converge)";
    for (std::size_t i = 0; i < t.desired.size(); ++i) {
      a.x.push_back(t.desired.t0 + t.desired.dt * static_cast<double>(i));
      a.y.push_back(t.desired.a[i] / g);
    }
  }
  double peak = 0.0;
  for (double y : a.y) peak = std::max(peak, std::abs(y));
  const double s0 = c.spec.duration.ramp_up, s1 = s0 + c.spec.duration.strong;
  PlotSeries strong{"strong part", {s0, s0, s1, s1}, {-peak, peak, peak, -peak}, true};
  history.series = {a, strong};
  return {spectra, history};
}

PlotOptions figureOptions(const QualificationReport& r, const QualifyConfig& c) {
  PlotOptions o;
  char b[256];
  std::snprintf(b, sizeof b, "qualify: %s, level %.4g, on %s: %s", c.rrs_description.c_str(), c.spec.level,
                c.job.table.name.empty() ? "the table" : c.job.table.name.c_str(),
                r.trial.verdict.pass ? "PASS" : "FAIL");
  o.title = b;
  o.xlabel = "time [s]";
  o.height = 900;
  return o;
}

}  // namespace

std::string qualifyFigureScript(const QualificationReport& r, const QualifyConfig& c, const std::string& output) {
  return panelsScript(figurePanels(r, c), figureOptions(r, c), output);
}

bool plotQualifyFigure(const std::string& png_path, const QualificationReport& r, const QualifyConfig& c) {
  return plotPanelsPng(png_path, figurePanels(r, c), figureOptions(r, c));
}

std::vector<std::string> writeQualifyFiles(const std::string& directory, const QualificationReport& rep,
                                           const QualifyConfig& config, bool plot) {
  createOutputDirectory(directory);
  const std::filesystem::path dir(directory);
  const QualificationTrial& t = rep.trial;
  std::vector<std::string> written;
  auto put = [&](const char* name, const std::string& content) {
    written.push_back((dir / name).string());
    writeFileAtomically(written.back(), content);
  };
  put("trs.csv", qualifyTrsCsv(rep));
  put("trajectory.csv", seismicTrajectoryCsv(t.result, t.problem.t_begin));
  put("report.txt", formatQualifyReport(rep, config));
  // A drive only for a motion that qualifies: a lab sends it to the valve. A motion that does
  // not leaves none behind, not even an earlier run's.
  const std::string drive[3] = {(dir / "drive.csv").string(), (dir / "drive.f64").string(),
                                (dir / "drive.json").string()};
  if (t.verdict.pass) {
    writeDriveFiles(seismicDrive(t.result, *config.job.drive_rate_hz, t.problem.t_begin, config.job.drive_scaling),
                    drive[0], drive[1], drive[2]);
    written.insert(written.end(), std::begin(drive), std::end(drive));
  } else {
    std::error_code ec;
    for (const std::string& f : drive) std::filesystem::remove(f, ec);
  }
  const std::string png = (dir / "qualify.png").string();
  if (plot && plotQualifyFigure(png, rep, config)) written.push_back(png);
  put("summary.json", qualifySummaryJson(rep, config).dump());
  return written;
}

}  // namespace shaketraj
