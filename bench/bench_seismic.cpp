// Paper Example I (SPEC §2.2) end to end: PRONTO on El Centro 1940 NS, table A, the set-up
// of tests/test_seismic.cpp (prepare q_p = 0.156, q_v = 0.395, r = 1; Q = diag(1e4, 1e2,
// 1e-12, 1e-12), R = 1e6, P1 from the ARE, |u| <= 1.5 mm, |x| <= 0.245 m). One solve per
// benchmark iteration, one core. Skipped when the record is absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <string>

#include "shaketraj/io/record.hpp"
#include "shaketraj/ocp/seismic.hpp"
#include "shaketraj/ocp/weights_design.hpp"

using namespace shaketraj;

namespace {

std::string elCentro() { return std::string(SHAKETRAJ_SHARED_DATA_DIR) + "/elcentro_1940_ns/elcentro_1940_ns.csv"; }

// The record and its consistent motion, read once for all cases.
const ConsistentMotion* motion() {
  static const std::unique_ptr<ConsistentMotion> m = []() -> std::unique_ptr<ConsistentMotion> {
    if (!std::filesystem::exists(elCentro())) return nullptr;
    RecordSpec rs;
    rs.path = elCentro();
    rs.format = RecordFormat::Csv;
    rs.units = AccelUnits::G;
    ConsistentMotionOptions mo;
    mo.q_p = 0.156;
    mo.q_v = 0.395;
    mo.r = 1.0;
    return std::make_unique<ConsistentMotion>(readRecord(rs), mo);
  }();
  return m.get();
}

// state.range(0): end of the window [s]; 0 = the whole record.
void BM_SeismicElCentro(benchmark::State& state) {
  const ConsistentMotion* m = motion();
  if (!m) {
    state.SkipWithError(("El Centro record not present: " + elCentro()).c_str());
    return;
  }
  SeismicProblemSpec spec;
  spec.table = referenceTableA();
  spec.t_begin = m->t0();
  spec.t_end = state.range(0) > 0 ? m->t0() + static_cast<double>(state.range(0)) : m->endTime();
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  SeismicResult r;
  for (auto _ : state) {
    r = solveSeismic(*m, spec, ProntoOptions{});
    benchmark::DoNotOptimize(r.solution.x.data());
  }
  const ProntoSummary& s = r.solution.summary;
  if (!s.converged()) {
    state.SkipWithError(("PRONTO did not converge: " + s.briefReport()).c_str());
    return;
  }
  int newton_iterations = 0;
  for (const auto& it : s.iterations) newton_iterations += it.step > 0 ? 1 : 0;
  const double n_it = static_cast<double>(s.iterations.size());
  state.counters["horizon_s"] = spec.t_end - spec.t_begin;
  state.counters["iterations"] = n_it;
  state.counters["steps_taken"] = newton_iterations;
  state.counters["simulations"] = s.simulations;
  state.counters["sims_per_iter"] = s.simulations / n_it;
  state.counters["backward_sweeps"] = s.backward_sweeps;
  state.counters["solve_s"] = s.time_s;
  state.counters["s_per_iter"] = s.time_s / n_it;
  state.counters["forward_s"] = s.time_forward_s;
  state.counters["backward_s"] = s.time_backward_s;
  state.counters["fwd_steps"] = static_cast<double>(s.forward_stats.steps);
  state.counters["fwd_rhs"] = static_cast<double>(s.forward_stats.rhs_evals + s.forward_stats.jac_rhs_evals);
  state.counters["fwd_jacs"] = static_cast<double>(s.forward_stats.jac_evals);
  state.counters["bwd_steps"] = static_cast<double>(s.backward_stats.steps);
  state.counters["bwd_rhs"] = static_cast<double>(s.backward_stats.rhs_evals + s.backward_stats.jac_rhs_evals);
  state.counters["bwd_jacs"] = static_cast<double>(s.backward_stats.jac_evals);
  state.counters["objective"] = s.objective;
  state.counters["rms_accel_err"] = r.rms_accel_error;
}
BENCHMARK(BM_SeismicElCentro)->Arg(0)->Arg(10)->ArgName("t_end")->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
