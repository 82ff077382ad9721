#include "shaketraj/problems/qualification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "shaketraj/models/table_summary.hpp"

namespace shaketraj {

namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// The largest excursion of log(TRS / RRS) out of [log lower, log upper] (<= 0: inside).
double excursion(const std::vector<double>& trs, const std::vector<double>& rrs, double lower, double upper) {
  double e = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < trs.size(); ++j) {
    const double q = std::log(trs[j] / rrs[j]);
    e = std::max({e, std::log(lower) - q, q - std::log(upper)});
  }
  return e;
}

// The achieved table acceleration over the motion (the record window of the solve).
std::vector<double> achievedInWindow(const SeismicResult& r) {
  if (r.accel_achieved.empty()) return {};
  return {r.accel_achieved.begin() + static_cast<std::ptrdiff_t>(r.window_first),
          r.accel_achieved.begin() + static_cast<std::ptrdiff_t>(r.window_last) + 1};
}

// Solves `job` (its window the whole motion) for the motion `desired`, warm-started from
// `warm` when given. A start from rest whose desired motion (eq. 13) uses more than
// continuation_use of the stroke bound or of the no-load velocity starts from the solution
// of the same motion scaled down to that use, scaled back (the response is nearly linear):
// the projection of the desired curve itself can leave the bounds far behind. Where that
// start stops, the solve from rest is not tried: it stops as well.
SeismicResult solveMotion(const SeismicJob& job, const Accelerogram& desired, const QualificationOptions& o,
                          const Solution<ShaketableModel<double>>* warm, SeismicProblemSpec& problem, int& solves) {
  SeismicJob j = job;
  j.window.reset();
  const ConsistentMotion motion(windowSeismic(j, desired), j.motion);
  problem = j.problem;
  if (warm) {
    SeismicResult r = solveSeismic(motion, j.problem, j.solver, warm);
    ++solves;
    if (r.solution.summary.converged()) return r;
  }
  double x_use = 0.0, v_use = 0.0;
  for (double x : motion.position()) x_use = std::max(x_use, std::abs(x));
  for (double v : motion.velocity()) v_use = std::max(v_use, std::abs(v));
  const double use = std::max(x_use / j.problem.stroke, v_use / summarizeTable(j.problem.table).no_load_velocity);
  if (o.continuation_use > 0.0 && use > o.continuation_use) {
    const double k = o.continuation_use / use;
    Accelerogram lower = desired;
    for (double& a : lower.a) a *= k;
    SeismicJob jl = job;
    jl.window.reset();
    const ConsistentMotion lower_motion(windowSeismic(jl, lower), jl.motion);
    const SeismicResult rl = solveSeismic(lower_motion, jl.problem, jl.solver);
    ++solves;
    if (rl.solution.summary.converged()) {
      Solution<ShaketableModel<double>> start = rl.solution;
      start.scaleTrajectory(1.0 / k);
      SeismicResult r = solveSeismic(motion, j.problem, j.solver, &start);
      ++solves;
      return r;  // a start from rest does no better where this one stops
    }
  }
  SeismicResult r = solveSeismic(motion, j.problem, j.solver);
  ++solves;
  return r;
}

}  // namespace

void QualificationSpec::validate() const {
  rrs.validate();
  constexpr double kEdge = 1e-9;  // a band end on a corner up to rounding
  if (!(band[0] > 0.0) || !(band[1] > band[0]))
    throw std::invalid_argument("the band must be [f_lo, f_hi], 0 < f_lo < f_hi");
  if (band[0] < rrs.f.front() * (1 - kEdge) || band[1] > rrs.f.back() * (1 + kEdge))
    throw std::invalid_argument(fmt("the band [%.4g, %.4g] Hz is not inside the RRS's corners", band[0], band[1]) +
                                fmt(" [%.4g, %.4g] Hz", rrs.f.front(), rrs.f.back()));
  if (!(lower > 0.0 && lower < 1.0 && upper > 1.0) || !std::isfinite(upper))
    throw std::invalid_argument("the tolerance [lower, upper] on TRS / RRS must bracket 1, with lower > 0");
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw std::invalid_argument("the resolution (points per octave) must be positive");
  if (!(level > 0.0) || !std::isfinite(level)) throw std::invalid_argument("the level must be positive");
  duration.validate();
}

std::vector<double> qualificationFrequencies(const QualificationSpec& spec) {
  return fractionalOctaveFrequencies(spec.band[0], spec.band[1], spec.resolution);
}

void checkQualificationStep(const QualificationSpec& spec, const QualificationOptions& o) {
  if (!(o.dt > 0.0) || !(o.points_per_period > 0.0))
    throw std::invalid_argument("the motion step and points_per_period must be positive");
  const double needed = 1.0 / (o.points_per_period * spec.band[1]);
  if (o.dt > needed * (1 + 1e-9))
    throw std::invalid_argument(
        fmt("the band's upper end, %.4g Hz, needs a solve step of at most %.3g s", spec.band[1], needed) +
        fmt(" (%.3g points per period); the step is %.3g s", o.points_per_period, o.dt));
  if (!(o.content_low > 0.0) || !(o.content_high * spec.band[1] < 0.5 / o.dt) ||
      !(o.content_high * spec.band[1] > o.content_low * spec.band[0]))
    throw std::invalid_argument("the synthesis's content band must lie in (0, the motion's Nyquist frequency)");
}

QualificationTrial qualifyAtLevel(const SeismicJob& job, const QualificationSpec& spec, const QualificationOptions& o,
                                  double level, const Solution<ShaketableModel<double>>* warm_start,
                                  const std::function<void(const std::string&)>& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  spec.validate();
  checkQualificationStep(spec, o);
  if (!(level > 0.0)) throw std::invalid_argument("qualifyAtLevel: the level must be positive");
  if (o.max_corrections < 0) throw std::invalid_argument("qualifyAtLevel: max_corrections must be >= 0");
  const std::vector<double> f = qualificationFrequencies(spec);
  const double aim = o.aim > 0.0 ? o.aim : std::sqrt(spec.lower * spec.upper);
  std::vector<double> rrs = spec.rrs.at(f);
  for (double& a : rrs) a *= level * spec.level;

  SpectralMatchOptions mo;
  mo.dt = o.dt;
  mo.envelope = spec.duration;
  mo.seed = spec.seed;
  mo.f_min = o.content_low * spec.band[0];
  mo.f_max = o.content_high * spec.band[1];
  mo.spectrum.damping = spec.rrs.damping;
  mo.spectrum.ordinate = spec.ordinate;
  mo.max_iterations = o.match_iterations;
  mo.tolerance = o.match_tolerance;
  SpectralMatcher matcher(mo, spec.phase_source);
  std::vector<double> target(f.size());
  for (std::size_t j = 0; j < f.size(); ++j) target[j] = aim * rrs[j];
  SpectralMatchReport match = matcher.match(f, target);

  FeasibilityOptions fo = o.judge;
  fo.acceptance.lower = spec.lower - 1.0;
  fo.acceptance.upper = spec.upper - 1.0;
  std::vector<double> period(f.size());
  for (std::size_t j = 0; j < f.size(); ++j) period[j] = 1.0 / f[j];
  const TestSpectrumOptions so{spec.rrs.damping, spec.ordinate, mo.spectrum.max_step_fraction};

  QualificationTrial best;
  best.level = level;
  double best_excursion = std::numeric_limits<double>::infinity();
  bool have_best = false;
  int solves = 0;
  std::unique_ptr<SeismicResult> previous;  // the last solve, the next one's warm start
  for (int c = 0;; ++c) {
    Accelerogram desired;
    desired.a = matcher.motion();
    desired.dt = o.dt;
    desired.source = "qualify";
    desired.description = "spectrum-matched motion";
    const Solution<ShaketableModel<double>>* warm = previous ? &previous->solution : warm_start;
    SeismicProblemSpec problem;
    auto result = std::make_unique<SeismicResult>(solveMotion(job, desired, o, warm, problem, solves));
    const SolverSummary& s = result->solution.summary;
    if (c == 0 && s.converged()) best.first = result->solution;
    const double h = result->solution.t.size() > 1 ? result->solution.t[1] - result->solution.t[0] : o.dt;
    const std::vector<double> in_window = achievedInWindow(*result);
    std::vector<double> trs =
        in_window.size() >= 2 ? testResponseSpectrum(in_window, h, f, so) : std::vector<double>(f.size(), 0.0);
    const double e =
        s.converged() ? excursion(trs, rrs, spec.lower, spec.upper) : std::numeric_limits<double>::infinity();
    Verdict v = judgeTrajectory(*result, problem, fo, compareSpectra(period, rrs, trs, fo.acceptance),
                                [](double p) { return fmt("%.3g Hz", 1.0 / p); });
    v.scale = level;
    if (v.pass)
      v.reason =
          fmt("the achieved TRS is within [%.3g, %.3g] x RRS at every frequency of the band", spec.lower, spec.upper) +
          (v.active.empty() ? std::string() : "; " + v.active.front().name + " is active");
    if (progress) {
      char line[256];
      double q_lo = std::numeric_limits<double>::infinity(), q_hi = 0.0;
      for (std::size_t k = 0; k < f.size(); ++k) {
        q_lo = std::min(q_lo, trs[k] / rrs[k]);
        q_hi = std::max(q_hi, trs[k] / rrs[k]);
      }
      if (s.converged())
        std::snprintf(line, sizeof line,
                      "qualify: level %.4g, correction %d: %s (%s), TRS/RRS %.3g to %.3g, %d evaluations, %d "
                      "iterations, %.2f s (matched in %d, worst %.3g)",
                      level * spec.level, c, v.pass ? "pass" : "fail", toString(v.factor), q_lo, q_hi, s.evaluations,
                      v.iterations, s.time_s, match.iterations, match.worst_ratio);
      else
        std::snprintf(line, sizeof line,
                      "qualify: level %.4g, correction %d: fail (%s), the solve stopped (%s), %d "
                      "evaluations, %.2f s",
                      level * spec.level, c, toString(v.factor), toString(s.status), s.evaluations, s.time_s);
      progress(line);
    }
    const bool better = !have_best || (v.pass && !best.verdict.pass) || (!best.verdict.pass && e < best_excursion);
    const double excursion_before = best_excursion;
    if (better) {
      best.trs_desired = matcher.spectrum();
      best.match = match;
      best.trs_achieved = trs;
      best.desired = desired;
      best.desired.t0 = 0.0;
      best.verdict = v;
      best.corrections = c;
      best.result = *result;
      best.problem = problem;
      best_excursion = e;
      have_best = true;
    }
    if (v.pass || !s.converged() || c >= o.max_corrections) break;
    if (c > 0 && !(e < o.min_progress * excursion_before)) break;  // the corrections stall
    for (std::size_t k = 0; k < f.size(); ++k) target[k] *= aim * rrs[k] / std::max(trs[k], 1e-12 * rrs[k]);
    match = matcher.match(f, target);
    previous = std::move(result);
  }
  best.rrs = rrs;
  best.solves = solves;
  const std::vector<double>& trs = best.trs_achieved;
  best.min_ratio = std::numeric_limits<double>::infinity();
  best.max_ratio = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < f.size(); ++j) {
    const double q = trs[j] / rrs[j];
    if (q < spec.lower) best.short_f.push_back(f[j]);
    if (q > spec.upper) best.over_f.push_back(f[j]);
    if (q < best.min_ratio) {
      best.min_ratio = q;
      best.min_ratio_f = f[j];
    }
    if (q > best.max_ratio) {
      best.max_ratio = q;
      best.max_ratio_f = f[j];
    }
  }
  const std::vector<double> in_window = achievedInWindow(best.result);
  const auto& grid = best.result.solution.t;
  if (in_window.size() >= 2) best.achieved = groundMotionParameters(in_window, grid[1] - grid[0]);
  best.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return best;
}

QualificationReport qualify(const SeismicJob& job, const QualificationSpec& spec, const QualificationOptions& o,
                            const std::function<void(const std::string&)>& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  QualificationReport rep;
  rep.f = qualificationFrequencies(spec);
  struct Solved {
    double level;
    Solution<ShaketableModel<double>> solution;
  };
  std::vector<Solved> solved;
  SeismicJob quiet = job;
  quiet.solver.setProgress(nullptr);

  auto at = [&](double k) -> QualificationTrial {
    // Warm start: the first solve of the nearest level whose first solve converged, scaled: the
    // synthesis is linear in its target, so this level's first motion is that one's scaled
    // (and the response nearly linear).
    const Solved* near = nullptr;
    for (const Solved& s : solved)
      if (!near || std::abs(std::log(s.level / k)) < std::abs(std::log(near->level / k))) near = &s;
    std::unique_ptr<Solution<ShaketableModel<double>>> warm;
    if (near) {
      warm = std::make_unique<Solution<ShaketableModel<double>>>(near->solution);
      warm->scaleTrajectory(k / near->level);
    }
    QualificationTrial t = qualifyAtLevel(quiet, spec, o, k, warm.get(), progress);
    rep.solves += t.solves;
    if (t.first.summary.converged()) solved.push_back({k, t.first});
    rep.trials.push_back(t.verdict);
    if (progress) {
      char line[256];
      if (t.converged())
        std::snprintf(line, sizeof line, "qualify: level %.4g: %s (%s), TRS/RRS %.3g to %.3g, %d solves, %.2f s",
                      k * spec.level, t.verdict.pass ? "pass" : "FAIL", toString(t.verdict.factor), t.min_ratio,
                      t.max_ratio, t.solves, t.time_s);
      else
        std::snprintf(line, sizeof line, "qualify: level %.4g: FAIL (%s), no trajectory, %d solves, %.2f s",
                      k * spec.level, toString(t.verdict.factor), t.solves, t.time_s);
      progress(line);
    }
    return t;
  };

  rep.trial = at(1.0);
  const ScaleBracket br = searchScale(
      rep.trial.verdict, [&](double k) { return at(k).verdict.pass; }, o.level_search, "level",
      rep.search_skipped_reason);
  rep.max_level = br.lo;
  rep.max_level_bounded = br.lo.has_value() && br.hi.has_value();
  const std::optional<double> fails_at = br.hi;
  rep.limit = scaleLimit(rep.trials, fails_at);
  rep.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

}  // namespace shaketraj
