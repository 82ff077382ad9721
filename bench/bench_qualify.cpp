// Time of `shaketraj qualify` (problems/qualification.hpp) on a job (default: the shipped
// data/qualify_ac156.yaml, AC156 0.5 g on table A, a 30 s motion): the qualification at the
// configured level alone, and with the level search (bisection to 2 %). CPU time of the
// process (one thread) and wall time, min / median / max over the runs, with the solves and
// the PRONTO iterations of the last run.
//
//   build/bench/bench_qualify [--job FILE] [--runs N] [--search-runs M] [--sds G]
//
// The targets: one qualification at a fixed level <= 10 s on one core; with the
// level search <= 60 s. A timing app rather than Google Benchmark: the runs are long.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "shaketraj/io/qualify_config.hpp"

using namespace shaketraj;

namespace {

struct Times {
  std::vector<double> cpu, wall;
};

void print(const char* what, Times t) {
  std::sort(t.cpu.begin(), t.cpu.end());
  std::sort(t.wall.begin(), t.wall.end());
  const std::size_t n = t.cpu.size();
  std::printf("%-22s CPU %.3f / %.3f / %.3f s, wall %.3f / %.3f / %.3f s (min / median / max of %zu)\n", what,
              t.cpu.front(), t.cpu[n / 2], t.cpu.back(), t.wall.front(), t.wall[n / 2], t.wall.back(), n);
}

int iterations(const QualificationReport& r) { return r.trial.result.solution.summary.iterations(); }

}  // namespace

int main(int argc, char** argv) {
  std::string job = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/qualify_ac156.yaml";
  int runs = 5, search_runs = 3;
  double sds = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--job")
      job = argv[i + 1];
    else if (a == "--runs")
      runs = std::atoi(argv[i + 1]);
    else if (a == "--search-runs")
      search_runs = std::atoi(argv[i + 1]);
    else if (a == "--sds")
      sds = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_qualify [--job FILE] [--runs N] [--search-runs M] [--sds G]\n");
      return 2;
    }
  }
  QualifyConfig c = loadQualifyConfig(job);
  if (sds > 0.0) {  // the job's AC156 spectrum at another S_DS
    const double k = sds * kStandardGravity / c.spec.rrs.a.front();
    for (double& a : c.spec.rrs.a) a *= k;
    c.rrs_description += " scaled to S_DS " + std::to_string(sds) + " g";
  }
  std::printf("%s: %s, %.4g s motion\n", job.c_str(), c.rrs_description.c_str(), c.spec.duration.duration());
  auto time = [&](bool search, int n, const char* what) {
    QualifyConfig q = c;
    q.options.level_search.enabled = search;
    Times t;
    QualificationReport r;
    for (int k = 0; k < n; ++k) {
      const std::clock_t c0 = std::clock();
      const auto w0 = std::chrono::steady_clock::now();
      r = qualify(q.job, q.spec, q.options);
      t.cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      t.wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
    }
    print(what, t);
    std::printf("%-22s %s, %d solves, %zu levels, %d PRONTO iterations at the configured level", "",
                r.trial.verdict.pass ? "pass" : "fail", r.solves, r.trials.size(), iterations(r));
    if (r.max_level) std::printf(", max level %.4g", *r.max_level * q.spec.level);
    std::printf("\n");
  };
  if (runs > 0) time(false, runs, "fixed level");
  if (search_runs > 0) time(true, search_runs, "with the level search");
  return 0;
}
