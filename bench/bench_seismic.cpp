// Paper Example I (eq. 14) end to end: PRONTO (on CVODES, and discrete-time) on El Centro 1940 NS, table A, the
// set-up of tests/test_seismic.cpp (prepare q_p = 0.156, q_v = 0.395, r = 1; Q = diag(1e4, 1e2, 1e-12, 1e-12), R = 1e6,
// P1 from the ARE, |u| <= 1.5 mm, |x| <= 0.245 m). One solve per benchmark iteration, one core. Skipped when the record
// is absent.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "shaketraj/io/record.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

// The minimum and maximum over the repetitions, beside Google Benchmark's mean, median and
// standard deviation.
void minAndMax(benchmark::internal::Benchmark* b) {
  b->ComputeStatistics("min", [](const std::vector<double>& v) {
     return *std::min_element(v.begin(), v.end());
   })->ComputeStatistics("max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });
}

std::string elCentro() { return std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv"; }

// The whole record at `scale` with the eq. 13 weights of the shipped data/elcentro.yaml.
ConsistentMotion elCentroAt(double scale) {
  SolveConfig c = loadSolveConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/elcentro.yaml");
  c.record.scale = scale;
  return ConsistentMotion(readRecord(c.record), c.motion);
}

// The record and its consistent motion, read once for all cases.
const ConsistentMotion* motion() {
  static const std::unique_ptr<ConsistentMotion> m = []() -> std::unique_ptr<ConsistentMotion> {
    if (!std::filesystem::exists(elCentro())) return nullptr;
    return std::make_unique<ConsistentMotion>(elCentroAt(1.0));
  }();
  return m.get();
}

SeismicProblemSpec elCentroSpec(const ConsistentMotion& m, long t_end) {
  SeismicProblemSpec spec;
  spec.table = referenceTableA();
  spec.t_begin = m.t0();
  spec.t_end = t_end > 0 ? m.t0() + static_cast<double>(t_end) : m.endTime();
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  return spec;
}

// PRONTO on its continuous back end (CVODES) at its defaults.
SeismicSolverOptions continuousPronto() {
  SeismicSolverOptions o;
  o.pronto.backend = ProntoBackend::Continuous;
  return o;
}

// The objectives of the CVODES PRONTO at ContinuousBackendOptions::reference() (docs/performance.md),
// to compare with.
double cvodesObjective(long t_end) { return t_end == 10 ? 0.24445408 : t_end == 0 ? 0.36924584 : 0.0; }

void reportCounters(benchmark::State& state, const SeismicProblemSpec& spec, const SeismicResult& r) {
  const SolverSummary& sum = r.solution.summary;
  const ProntoDetails& s = *sum.pronto;
  int newton_iterations = 0;
  for (const auto& it : s.log) newton_iterations += it.step > 0 ? 1 : 0;
  const double n_it = static_cast<double>(s.iterations);
  state.counters["horizon_s"] = spec.t_end - spec.t_begin;
  state.counters["iterations"] = n_it;
  state.counters["steps_taken"] = newton_iterations;
  state.counters["simulations"] = sum.evaluations;
  state.counters["sims_per_iter"] = sum.evaluations / n_it;
  state.counters["backward_sweeps"] = s.backward_sweeps;
  state.counters["solve_s"] = sum.time_s;
  state.counters["s_per_iter"] = sum.time_s / n_it;
  state.counters["forward_s"] = s.time_forward_s;
  state.counters["backward_s"] = s.time_backward_s;
  state.counters["fwd_steps"] = static_cast<double>(s.forward_stats.steps);
  state.counters["fwd_rhs"] = static_cast<double>(s.forward_stats.rhs_evals + s.forward_stats.jac_rhs_evals);
  state.counters["fwd_jacs"] = static_cast<double>(s.forward_stats.jac_evals);
  state.counters["bwd_steps"] = static_cast<double>(s.backward_stats.steps);
  state.counters["bwd_rhs"] = static_cast<double>(s.backward_stats.rhs_evals + s.backward_stats.jac_rhs_evals);
  state.counters["bwd_jacs"] = static_cast<double>(s.backward_stats.jac_evals);
  state.counters["objective"] = sum.objective;
  state.counters["rms_accel_err"] = r.window.rms_accel_error;
}

// state.range(0): end of the window [s]; 0 = the whole record. PRONTO on CVODES.
void BM_SeismicElCentro(benchmark::State& state) {
  const ConsistentMotion* m = motion();
  if (!m) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  const SeismicProblemSpec spec = elCentroSpec(*m, state.range(0));
  SeismicResult r;
  for (auto _ : state) {
    r = solveSeismic(*m, spec, continuousPronto());
    benchmark::DoNotOptimize(r.solution.x.data());
  }
  const SolverSummary& s = r.solution.summary;
  if (!s.converged()) {
    state.SkipWithError(("PRONTO did not converge: " + s.briefReport()).c_str());
    return;
  }
  reportCounters(state, spec, r);
}
BENCHMARK(BM_SeismicElCentro)->Arg(0)->Arg(10)->ArgName("t_end")->Unit(benchmark::kSecond)->Iterations(1);

// Discrete-time PRONTO (solvers/pronto_discrete.hpp; 2 ms is the default step). state.range(0): end of the window [s]
// (0: the whole record); state.range(1): the step [us]. Reports the relative difference of the objective to the CVODES
// PRONTO's (rel_diff_cvodes; 0 when no reference is known).
void BM_SeismicElCentroDiscrete(benchmark::State& state) {
  const ConsistentMotion* m = motion();
  if (!m) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  const SeismicProblemSpec spec = elCentroSpec(*m, state.range(0));
  SeismicSolverOptions o;
  o.pronto.discrete.step = 1e-6 * static_cast<double>(state.range(1));
  if (std::getenv("SHAKETRAJ_BENCH_PROGRESS"))
    o.pronto.driver.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  SeismicResult r;
  for (auto _ : state) {
    r = solveSeismic(*m, spec, o);
    benchmark::DoNotOptimize(r.solution.x.data());
  }
  const SolverSummary& s = r.solution.summary;
  if (!s.converged()) {
    state.SkipWithError(("discrete PRONTO did not converge: " + s.briefReport()).c_str());
    return;
  }
  if (std::getenv("SHAKETRAJ_BENCH_PROGRESS")) std::fprintf(stderr, "%s", s.fullReport().c_str());
  reportCounters(state, spec, r);
  state.counters["step_us"] = static_cast<double>(state.range(1));
  const double ref = cvodesObjective(state.range(0));
  state.counters["rel_diff_cvodes"] = ref > 0 ? (s.objective - ref) / ref : 0.0;
}
BENCHMARK(BM_SeismicElCentroDiscrete)
    ->Args({0, 2000})
    ->Args({10, 2000})
    ->Args({0, 1000})
    ->Args({10, 1000})
    ->Args({0, 500})
    ->Args({10, 500})
    ->ArgNames({"t_end", "step_us"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

// Both solvers on the same window, and their solutions compared on the discrete grid:
// u_rms_diff = RMS(u_discrete - u_cvodes) / RMS(u_cvodes), rel_diff = (J_d - J_c)/J_c.
// state.range(0): end of the window [s] (0: whole record); state.range(1): step [us].
void BM_SeismicElCentroCompare(benchmark::State& state) {
  const ConsistentMotion* m = motion();
  if (!m) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  const SeismicProblemSpec spec = elCentroSpec(*m, state.range(0));
  SeismicSolverOptions o;
  o.pronto.discrete.step = 1e-6 * static_cast<double>(state.range(1));
  SeismicResult rd, rc;
  for (auto _ : state) {
    rd = solveSeismic(*m, spec, o);
    rc = solveSeismic(*m, spec, continuousPronto());
  }
  const auto& sd = rd.solution;
  const auto& sc = rc.solution;
  if (!sd.summary.converged() || !sc.summary.converged()) {
    state.SkipWithError(("not converged: " + sd.summary.briefReport() + " / " + sc.summary.briefReport()).c_str());
    return;
  }
  // CVODES's solution is on its 1 ms output grid; the discrete one on its own grid: compare
  // at the common instants (the discrete grid is a multiple or a subset of 1 ms).
  double du2 = 0, u2 = 0, dx2 = 0, x2 = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < sd.t.size(); ++k) {
    while (j + 1 < sc.t.size() && sc.t[j] < sd.t[k] - 1e-9) ++j;
    if (std::abs(sc.t[j] - sd.t[k]) > 1e-9) continue;
    du2 += std::pow(sd.u[k](0) - sc.u[j](0), 2);
    u2 += std::pow(sc.u[j](0), 2);
    dx2 += std::pow(sd.x[k](0) - sc.x[j](0), 2);
    x2 += std::pow(sc.x[j](0), 2);
  }
  state.counters["J_discrete"] = sd.summary.objective;
  state.counters["J_cvodes"] = sc.summary.objective;
  state.counters["rel_diff"] = (sd.summary.objective - sc.summary.objective) / sc.summary.objective;
  state.counters["u_rms_diff"] = std::sqrt(du2 / u2);
  state.counters["x_rms_diff"] = std::sqrt(dx2 / x2);
  state.counters["discrete_s"] = sd.summary.time_s;
  state.counters["cvodes_s"] = sc.summary.time_s;
  state.counters["speedup"] = sc.summary.time_s / sd.summary.time_s;
}
BENCHMARK(BM_SeismicElCentroCompare)
    ->Args({10, 2000})
    ->Args({10, 1000})
    ->Args({0, 1000})
    ->ArgNames({"t_end", "step_us"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

// The full record on the discrete back end (2 ms) on table A bare (state.range(0) = 0) and
// carrying the two-mode specimen of data/specimen/two_modes.yaml (state.range(0) = 2: 1600 kg at
// 3 Hz, 2 %; 400 kg at 11 Hz, 3 %; P1 the ARE of the whole linearisation). Five repetitions,
// with their min, median and max: the specimen's solve is meant to stay within 2x the bare one's.
void BM_SeismicElCentroSpecimen(benchmark::State& state) {
  const ConsistentMotion* m = motion();
  if (!m) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  SeismicProblemSpec spec = elCentroSpec(*m, 0);
  if (state.range(0) == 2) {
    spec.table.specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}};
    spec.P1_specimen = specimenTerminalWeight(spec.table, spec.Q, spec.R);
  }
  SeismicResult r;
  for (auto _ : state) {
    r = solveSeismic(*m, spec);
    benchmark::DoNotOptimize(r.solution.x.data());
  }
  if (!r.solution.summary.converged()) {
    state.SkipWithError(("not converged: " + r.solution.summary.briefReport()).c_str());
    return;
  }
  reportCounters(state, spec, r);
  state.counters["modes"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_SeismicElCentroSpecimen)
    ->Arg(0)
    ->Arg(2)
    ->ArgName("modes")
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->Apply(minAndMax);

// Where the spool bound is active: El Centro x 2.5, its first 10 s from the consistent motion at
// t = 0 (SeismicBounds.AWarmStartFromANearbyScaleStartsNearTheLastBarrierStage), the discrete
// back end at 2 ms. state.range(0): 0 the same problem with no bound in reach (u_max 1 m, stroke
// 10 m), 1 a cold solve, 2 warm-started from the optimum at 1 % less scaled up (as check's and
// qualify's searches start their solves: it crosses the bound), 3 from the optimum at 1 % more
// scaled down. state.range(1): 1 the primal continuation with exact stages (BarrierOptions of
// before the primal-dual Hessians: delta0 0.1, infeasible_delta_factor 0.01,
// stage_epsilon_tolerance 0, primal_dual off), 0 the defaults. Five repetitions, with their
// min, median and max CPU time (docs/performance.md).
struct BoundActiveCase {
  std::unique_ptr<ConsistentMotion> motion;
  SeismicProblemSpec spec;
};
BoundActiveCase boundActiveCase(double scale) {
  BoundActiveCase c;
  c.motion = std::make_unique<ConsistentMotion>(elCentroAt(scale));
  c.spec.table = referenceTableA();
  c.spec.t_begin = 0.0;
  c.spec.t_end = 10.0;
  c.spec.P1 = areTerminalWeight(c.spec.table, c.spec.Q, c.spec.R);
  const ConsistentMotion::Point q = c.motion->eval(0.0);
  c.spec.x0 << q.x, q.v, c.spec.table.Mt / c.spec.table.Ap * q.a_c, 0.0;
  return c;
}
SeismicSolverOptions boundActiveOptions(bool primal) {
  SeismicSolverOptions o;
  if (primal) {
    BarrierOptions& b = o.pronto.driver.barrier;
    b.primal_dual = false;
    b.delta0 = 0.1;
    b.infeasible_delta_factor = 0.01;
    b.stage_epsilon_tolerance = 0.0;
  }
  return o;
}
void BM_SeismicBoundActive(benchmark::State& state) {
  if (!std::filesystem::exists(elCentro())) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  const double scale = 2.5;
  const long what = state.range(0);
  const bool primal = state.range(1) != 0;
  const SeismicSolverOptions o = boundActiveOptions(primal);
  BoundActiveCase c = boundActiveCase(scale);
  if (what == 0) {
    c.spec.u_max = 1.0;
    c.spec.stroke = 10.0;
  }
  // the warm start: the optimum at the neighbouring scale, scaled to this one
  std::unique_ptr<Solution<ShaketableModel<double>>> warm;
  if (what >= 2) {
    const double k = what == 2 ? 1.0 / 1.01 : 1.01;
    const BoundActiveCase n = boundActiveCase(scale * k);
    const SeismicResult rn = solveSeismic(*n.motion, n.spec, o);
    if (!rn.solution.summary.converged()) {
      state.SkipWithError(("the neighbouring solve did not converge: " + rn.solution.summary.briefReport()).c_str());
      return;
    }
    warm = std::make_unique<Solution<ShaketableModel<double>>>(rn.solution);
    warm->scaleTrajectory(1.0 / k);
  }
  SeismicResult r;
  for (auto _ : state) {
    r = solveSeismic(*c.motion, c.spec, o, warm.get());
    benchmark::DoNotOptimize(r.solution.x.data());
  }
  const SolverSummary& s = r.solution.summary;
  if (!s.converged()) {
    state.SkipWithError(("not converged: " + s.briefReport()).c_str());
    return;
  }
  state.counters["iterations"] = s.pronto->iterations;
  state.counters["sweeps"] = s.pronto->backward_sweeps;
  state.counters["stages"] = s.pronto->stages;
  state.counters["simulations"] = s.evaluations;
  state.counters["objective"] = s.objective;
  state.counters["max_u_mm"] = 1e3 * r.max_abs_u;
}
BENCHMARK(BM_SeismicBoundActive)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->ArgNames({"case", "primal"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(5)
    ->Apply(minAndMax);

// The solves of `shaketraj check data/elcentro.yaml`'s scale search that meet the spool bound,
// each from the warm start check gives it (the optimum at the scale named, scaled), against the
// same problem with the bounds out of reach (|u| <= 1 m, |x| <= 10 m), from that warm start and
// cold. state.range(0): the solve (kCheckSolves); state.range(1): 0 as check runs it, 1 without
// the bounds from the same warm start, 2 without the bounds, cold.
constexpr double kCheckSolves[][2] = {{2.828, 2.0},   {2.378, 2.0},   {2.181, 2.0},
                                      {2.278, 2.181}, {2.229, 2.181}, {2.205, 2.181}};
struct CheckSolve {
  SolveConfig job;
  Accelerogram record;
};
const CheckSolve& checkJob() {
  static const CheckSolve c = [] {
    CheckSolve j{loadSolveConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/elcentro.yaml"), {}};
    j.record = readRecord(j.job.record);
    return j;
  }();
  return c;
}
// The record at `k` x the job's scale, windowed as check does, and its problem.
struct CheckProblem {
  SeismicJob job;
  std::unique_ptr<ConsistentMotion> motion;
};
CheckProblem checkProblem(double k, bool bounds) {
  const CheckSolve& c = checkJob();
  CheckProblem p{c.job, nullptr};
  Accelerogram r = c.record;
  for (double& a : r.a) a *= k;
  if (!bounds) {
    p.job.problem.u_max = 1.0;
    p.job.problem.stroke = 10.0;
  }
  p.motion = std::make_unique<ConsistentMotion>(windowSeismic(p.job, r), c.job.motion);
  return p;
}
void BM_CheckSearchSolve(benchmark::State& state) {
  if (!std::filesystem::exists(elCentro())) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  const double k = kCheckSolves[state.range(0)][0], from = kCheckSolves[state.range(0)][1];
  const long variant = state.range(1);
  std::unique_ptr<Solution<SeismicResult::Model>> warm;
  if (variant < 2) {
    const CheckProblem n = checkProblem(from, true);
    const SeismicResult rn = solveSeismic(*n.motion, n.job.problem, n.job.solver);
    if (!rn.solution.summary.converged()) {
      state.SkipWithError(("the neighbouring solve did not converge: " + rn.solution.summary.briefReport()).c_str());
      return;
    }
    warm = std::make_unique<Solution<SeismicResult::Model>>(rn.solution);
    warm->scaleTrajectory(k / from);
  }
  const CheckProblem p = checkProblem(k, variant == 0);
  SeismicResult r;
  for (auto _ : state) {
    r = solveSeismic(*p.motion, p.job.problem, p.job.solver, warm.get());
    benchmark::DoNotOptimize(r.solution.x.data());
  }
  const SolverSummary& s = r.solution.summary;
  if (!s.converged()) {
    state.SkipWithError(("not converged: " + s.briefReport()).c_str());
    return;
  }
  state.counters["scale"] = k;
  state.counters["from"] = variant < 2 ? from : 0.0;
  state.counters["iterations"] = s.pronto->iterations;
  state.counters["sweeps"] = s.pronto->backward_sweeps;
  state.counters["max_u_mm"] = 1e3 * r.max_abs_u;
}
BENCHMARK(BM_CheckSearchSolve)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0, 1, 2}})
    ->ArgNames({"solve", "variant"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(5)
    ->Apply(minAndMax);

}  // namespace

BENCHMARK_MAIN();
