#include "shaketraj/problems/feasibility.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

namespace shaketraj {

const char* toString(LimitingFactor f) {
  switch (f) {
    case LimitingFactor::None:
      return "none";
    case LimitingFactor::Stroke:
      return "stroke";
    case LimitingFactor::Velocity:
      return "velocity";
    case LimitingFactor::Force:
      return "force";
    case LimitingFactor::SpecimenForce:
      return "specimen_force";
    case LimitingFactor::Bandwidth:
      return "bandwidth";
    case LimitingFactor::Baseline:
      return "baseline";
    case LimitingFactor::Solver:
      return "solver";
  }
  return "?";
}

namespace {

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

LimitingFactor factorOf(const ActiveConstraint& a) {
  if (startsWith(a.name, kSeismicBoundStroke)) return LimitingFactor::Stroke;
  if (startsWith(a.name, kSeismicBoundSpool)) return LimitingFactor::Velocity;
  return LimitingFactor::Force;  // the chamber-pressure bounds
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// A force limit on a table carrying a specimen is the specimen's when, where the actuator is
// used most (its largest chamber-pressure swing, grid point i), the specimen's reaction on the
// platen is at least o.specimen_force_share of the actuator's force Ap dP: the modes' inertia,
// not the platen's, asks for the force (docs/check.md).
void attributeForceToSpecimen(Verdict& v, const SeismicResult& r, const SeismicProblemSpec& spec,
                              const FeasibilityOptions& o) {
  if (v.factor != LimitingFactor::Force || r.specimen.modes() == 0) return;
  const auto& x = r.solution.x;
  std::size_t i = 0;
  double use = -1.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double q = std::abs(x[k](2)) + std::abs(x[k](3));
    if (q > use) {
      use = q;
      i = k;
    }
  }
  if (x.empty()) return;
  const double actuator = std::abs(spec.table.Ap * x[i](2)), shear = std::abs(r.specimen.base_shear[i]);
  if (!(actuator > 0.0) || shear < o.specimen_force_share * actuator) return;
  // the mode whose force is largest there
  std::size_t m = 0;
  double largest = -1.0;
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.specimen.modes()); ++j) {
    const SpecimenMode& q = spec.table.specimen.modes[j];
    const double f = std::abs(q.stiffness() * r.specimen.y[j][i] + q.dampingCoefficient() * r.specimen.z[j][i]);
    if (f > largest) {
      largest = f;
      m = j;
    }
  }
  v.factor = LimitingFactor::SpecimenForce;
  v.reason += fmt("; the specimen's base shear is %.0f%% of the actuator force at t = %.3f s, mostly mode %.0f",
                  100 * shear / actuator, spec.t_begin + r.solution.t[i], static_cast<double>(m + 1)) +
              fmt(" (%.3g Hz): its resonance demands the force", spec.table.specimen.modes[m].frequency);
}

}  // namespace

Verdict judgeSeismic(const SeismicResult& r, const Accelerogram& record, const SeismicProblemSpec& spec,
                     const FeasibilityOptions& o) {
  // Spectra of the target (the record over the window) and of the achieved acceleration
  // over the same window (not the lead-in or the settle).
  const auto& t = r.solution.t;
  const double dt = t.size() > 1 ? t[1] - t[0] : 0.0;
  const ResponseSpectrum target = responseSpectrum(record, o.acceptance.spectrum);
  const std::vector<double> in_window =
      r.accel_achieved.empty()
          ? std::vector<double>{}
          : std::vector<double>(r.accel_achieved.begin() + static_cast<std::ptrdiff_t>(r.window_first),
                                r.accel_achieved.begin() + static_cast<std::ptrdiff_t>(r.window_last) + 1);
  const ResponseSpectrum achieved = responseSpectrum(in_window, dt, o.acceptance.spectrum);
  SpectrumComparison c = compareSpectra(target.period, target.psa, achieved.psa, o.acceptance);
  return judgeTrajectory(r, spec, o, std::move(c), [](double period) { return fmt("%.3g s", period); });
}

SpectrumComparison compareSpectra(std::vector<double> period, std::vector<double> target, std::vector<double> achieved,
                                  const SpectrumAcceptance& band) {
  SpectrumComparison c;
  c.period = std::move(period);
  c.target = std::move(target);
  c.achieved = std::move(achieved);
  c.within = true;
  double worst_excess = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.period.size(); ++i) {
    const double q = c.target[i] > 0 ? c.achieved[i] / c.target[i] - 1.0 : 0.0;
    c.ratio.push_back(q);
    // how far outside the band (negative: inside, by that margin)
    const double excess = std::max(band.lower - q, q - band.upper);
    if (excess > worst_excess) {
      worst_excess = excess;
      c.worst_ratio = q;
      c.worst_period = c.period[i];
    }
    if (excess > 0) c.within = false;
  }
  return c;
}

Verdict judgeTrajectory(const SeismicResult& r, const SeismicProblemSpec& spec, const FeasibilityOptions& o,
                        SpectrumComparison spectra, const std::function<std::string(double)>& where) {
  Verdict v;
  const SolverSummary& s = r.solution.summary;
  v.status = s.status;
  v.evaluations = s.evaluations;
  v.iterations = s.iterations();
  v.time_s = s.time_s;
  v.objective = s.objective;
  v.errors = r.window;
  v.end_layer = r.end_layer;
  v.max_abs_u = r.max_abs_u;
  v.max_abs_x = r.max_abs_x;
  v.active = s.active;
  for (ActiveConstraint& a : v.active) {
    a.t_begin += spec.t_begin;
    a.t_end += spec.t_begin;
  }
  v.spectra = std::move(spectra);
  const SpectrumComparison& c = v.spectra;
  const ActiveConstraint* tightest = nullptr;
  for (const ActiveConstraint& a : v.active)
    if (!tightest || a.min_slack < tightest->min_slack) tightest = &a;
  bool violated = false;
  for (const ActiveConstraint& a : v.active) violated = violated || a.violated();
  const std::string worst_at = where(c.worst_period);

  if (s.status == SolverStatus::Infeasible && s.violation) {
    // no trajectory within the bounds: the table cannot do it; the crossed bound limits
    v.factor = factorOf(ActiveConstraint{s.violation->name, 0, 0, 0});
    v.reason = std::string("no trajectory within the bounds: ") + s.violation->name +
               fmt(" crossed by %.3g at t = %.3f s", s.violation->amount, s.violation->t + spec.t_begin);
    attributeForceToSpecimen(v, r, spec, o);
    return v;
  }
  // The desired displacement of eq. 13 beyond the stroke: the record asks more than the
  // table has, whether or not the optimisation found its way to a compromise.
  double max_abs_xd = 0.0;
  for (const auto& xd : r.solution.x_desired) max_abs_xd = std::max(max_abs_xd, std::abs(xd(0)));
  if (!s.converged() && max_abs_xd > spec.stroke) {
    v.factor = LimitingFactor::Stroke;
    v.reason = fmt("the desired displacement (eq. 13) reaches %.4g mm, beyond the %.4g mm stroke bound",
                   1e3 * max_abs_xd, 1e3 * spec.stroke) +
               "; the optimisation stopped without converging (" + toString(s.status) + ")";
    return v;
  }
  if (!s.converged()) {
    v.factor = LimitingFactor::Solver;
    v.reason = std::string("the optimisation stopped without converging (") + toString(s.status) +
               "): no verdict on the table";
    return v;
  }
  v.pass = c.within && !violated;
  if (v.pass) {
    v.factor = LimitingFactor::None;
    v.reason = fmt("the achieved spectrum is within [%+.0f%%, %+.0f%%] of the target at every period",
                   100 * o.acceptance.lower, 100 * o.acceptance.upper);
    if (tightest) v.reason += std::string("; ") + tightest->name + " is active";
    return v;
  }
  // Near a bound the barrier already trades tracking for margin: a bound used to within
  // near_bound_fraction limits the trajectory even where it is not reported active.
  double pressure_use = 0.0;  // max over t of |dP +- sP| / (Ps - Pr)
  for (const auto& x : r.solution.x)
    pressure_use = std::max(pressure_use, (std::abs(x(2)) + std::abs(x(3))) / (spec.table.Ps - spec.table.Pr));
  const double use_u = r.max_abs_u / spec.u_max, use_x = r.max_abs_x / spec.stroke;
  const double use_max = std::max({use_u, use_x, spec.pressure_bounds ? pressure_use : 0.0});
  if (tightest) {
    v.factor = factorOf(*tightest);
    v.reason = std::string("bound ") + tightest->name + (tightest->violated() ? " crossed" : " active") +
               fmt(" on [%.3g, %.3g] s", tightest->t_begin, tightest->t_end) +
               fmt("; worst spectral ratio %+.1f%% at ", 100 * c.worst_ratio) + worst_at;
  } else if (use_max >= o.near_bound_fraction) {
    const char* what = nullptr;
    if (use_max == use_u) {
      v.factor = LimitingFactor::Velocity;
      what = "spool";
    } else if (use_max == use_x) {
      v.factor = LimitingFactor::Stroke;
      what = "stroke";
    } else {
      v.factor = LimitingFactor::Force;
      what = "pressure range";
    }
    v.reason = std::string("the ") + what + fmt(" is used to %.0f%% of its bound", 100 * use_max) +
               fmt("; worst spectral ratio %+.1f%% at ", 100 * c.worst_ratio) + worst_at;
  } else if (c.worst_period < o.bandwidth_period) {
    v.factor = LimitingFactor::Bandwidth;
    v.reason = fmt("no bound is active; the spectrum misses by %+.1f%% at ", 100 * c.worst_ratio) + worst_at +
               " (short periods: oil-column and valve-effort limited tracking)";
  } else {
    v.factor = LimitingFactor::Baseline;
    v.reason = fmt("no bound is active; the spectrum misses by %+.1f%% at ", 100 * c.worst_ratio) + worst_at +
               " (long periods: the eq. 13 correction removes content; lower prepare.Q)";
  }
  attributeForceToSpecimen(v, r, spec, o);
  return v;
}

ScaleBracket bracketScale(const std::function<bool(double)>& passes, const ScaleSearchOptions& so, bool passes_at_one) {
  ScaleBracket br;
  int solves = 1;  // the one at scale 1
  auto trial = [&](double k) {
    ++solves;
    br.tried.push_back(k);
    return passes(k);
  };
  if (passes_at_one) {
    br.lo = 1.0;
    for (double k = so.growth; k <= so.max_scale * (1 + 1e-12) && solves < so.max_solves; k *= so.growth) {
      if (!trial(k)) {
        br.hi = k;
        break;
      }
      br.lo = k;
    }
  } else {
    br.hi = 1.0;
    for (double k = 1.0 / so.growth; k >= so.min_scale * (1 - 1e-12) && solves < so.max_solves; k /= so.growth) {
      if (trial(k)) {
        br.lo = k;
        break;
      }
      br.hi = k;
    }
  }
  while (br.lo && br.hi && *br.hi / *br.lo - 1.0 > so.relative_width && solves < so.max_solves) {
    const double k = std::sqrt(*br.lo * *br.hi);
    if (trial(k))
      br.lo = k;
    else
      br.hi = k;
  }
  return br;
}

ScaleBracket searchScale(const Verdict& at_one, const std::function<bool(double)>& passes, const ScaleSearchOptions& so,
                         const char* noun, std::string& skipped) {
  // A misfit that no bound causes (bandwidth, baseline) does not go away at a smaller
  // scale of a nearly linear system: searching downwards would only confirm it.
  const bool bound_limited = at_one.pass || at_one.factor == LimitingFactor::Stroke ||
                             at_one.factor == LimitingFactor::Velocity || at_one.factor == LimitingFactor::Force;
  skipped = !so.enabled      ? "disabled"
            : !bound_limited ? std::string("the limit at the configured ") + noun + " is " + toString(at_one.factor) +
                                   ", not a bound: a smaller " + noun + " does not remove it"
                             : "";
  if (!skipped.empty()) {
    ScaleBracket none;
    if (!at_one.pass) none.hi = 1.0;
    return none;
  }
  return bracketScale(passes, so, at_one.pass);
}

ScaleLimit scaleLimit(const std::vector<Verdict>& trials, std::optional<double> fails_at) {
  ScaleLimit l;
  if (!fails_at) return l;
  for (const Verdict& v : trials)
    if (!v.pass && std::abs(v.scale - *fails_at) <= 1e-12 * *fails_at) {
      l.factor = v.factor;
      l.scale = v.scale;
      l.reason = v.reason;
      return l;
    }
  return l;
}

FeasibilityReport checkFeasibility(const Accelerogram& record, const SeismicJob& job, const FeasibilityOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  FeasibilityReport rep;
  struct Solved {
    double k;
    SeismicResult result;
  };
  std::vector<std::unique_ptr<Solved>> solved;
  const ProgressFn& progress = o.progress;

  auto solveAt = [&](double k) -> const Verdict& {
    Accelerogram r = record;
    for (double& a : r.a) a *= k;
    SeismicJob c = job;
    const ConsistentMotion motion(windowSeismic(c, r), job.motion);
    // Warm start: the nearest scale solved so far that converged, scaled (the response is
    // nearly linear); the last iterate of a solve that stopped is no trajectory to start from.
    const Solved* near = nullptr;
    for (const auto& s : solved)
      if (s->result.solution.summary.converged() &&
          (!near || std::abs(std::log(s->k / k)) < std::abs(std::log(near->k / k))))
        near = s.get();
    std::unique_ptr<Solution<SeismicResult::Model>> warm;
    if (near) {
      warm = std::make_unique<Solution<SeismicResult::Model>>(near->result.solution);
      warm->scaleTrajectory(k / near->k);
    }
    auto s = std::make_unique<Solved>(Solved{k, solveSeismic(motion, c.problem, c.solver, warm.get())});
    ++rep.solves;
    bool warm_kept = warm != nullptr;
    // A scaled warm start can be a poor first curve (e.g. far outside the bounds): retry cold.
    if (warm && !s->result.solution.summary.converged()) {
      if (progress) {
        const SolverSummary& w = s->result.solution.summary;
        char line[256];
        std::snprintf(line, sizeof line,
                      "check: scale %.4g: warm start from scale %.4g stopped (%s), %d evaluations, "
                      "%.2f s; solving again from rest",
                      k, near->k, toString(w.status), w.evaluations, w.time_s);
        progress(line);
      }
      s = std::make_unique<Solved>(Solved{k, solveSeismic(motion, c.problem, c.solver)});
      ++rep.solves;
      warm_kept = false;
    }
    const Accelerogram target = windowOf(r, (*c.problem.record_window)[0], (*c.problem.record_window)[1]);
    Verdict v = judgeSeismic(s->result, target, c.problem, o);
    v.scale = k;
    if (progress) {
      char line[256], from[64] = "";
      if (warm_kept) std::snprintf(from, sizeof from, ", from the optimum at scale %.4g", near->k);
      std::snprintf(line, sizeof line, "check: scale %.4g: %s (%s), %d evaluations, %d iterations, %.2f s%s", k,
                    v.pass ? "pass" : "FAIL", toString(v.factor), v.evaluations, v.iterations, v.time_s, from);
      progress(line);
    }
    solved.push_back(std::move(s));
    rep.trials.push_back(v);
    return rep.trials.back();
  };

  const Verdict first = solveAt(1.0);
  rep.verdict = first;
  rep.result = solved.front()->result;
  const ScaleBracket br = searchScale(
      first, [&](double k) { return solveAt(k).pass; }, o.scale, "scale", rep.search_skipped_reason);
  rep.max_scale = br.lo;
  rep.max_scale_bounded = br.lo.has_value() && br.hi.has_value();
  const std::optional<double> fails_at = br.hi;
  rep.limit = scaleLimit(rep.trials, fails_at);
  rep.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

}  // namespace shaketraj
