// Figures (not pass/fail): the LQ filter of paper eq. 13 on 10^6 samples (target < 0.2 s) and
// the 5 % response spectrum of El Centro at 200 periods (target < 50 ms).
#include <benchmark/benchmark.h>

#include "shaketraj/io/record.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/signal/response_spectrum.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;

namespace {

// 10^6 samples at 0.01 s: the synthetic record repeated (its statistics do not matter here).
Accelerogram millionSamples() {
  const Accelerogram base = synthesizeRecord();
  Accelerogram r = base;
  r.a.clear();
  r.a.reserve(1000000);
  while (r.a.size() < 1000000) r.a.push_back(base.a[r.a.size() % base.size()]);
  return r;
}

Accelerogram elCentro() {
  RecordSpec s;
  s.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv";
  return readRecord(s);
}

void BM_ConsistentMotionFilter1e6(benchmark::State& state) {
  const Accelerogram r = millionSamples();
  for (auto _ : state) {
    const ConsistentMotion m(r);
    benchmark::DoNotOptimize(m.position().back());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.size()));
}
BENCHMARK(BM_ConsistentMotionFilter1e6)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_ResponseSpectrumElCentro200(benchmark::State& state) {
  const Accelerogram r = elCentro();
  ResponseSpectrumOptions o;
  o.count = 200;
  for (auto _ : state) {
    const ResponseSpectrum s = responseSpectrum(r, o);
    benchmark::DoNotOptimize(s.psa.back());
  }
  state.SetLabel(std::to_string(r.size()) + " samples x 200 periods");
}
BENCHMARK(BM_ResponseSpectrumElCentro200)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Cost of one exact evaluation between samples (what an optimiser sampling at its own steps pays).
void BM_ConsistentMotionEval(benchmark::State& state) {
  const Accelerogram r = elCentro();
  const ConsistentMotion m(r);
  double t = m.t0() + 0.37 * m.dt();
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.eval(t).v);
    t += 0.013;
    if (t > m.endTime()) t -= m.endTime() - m.t0();
  }
}
BENCHMARK(BM_ConsistentMotionEval)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
