// Throughput of `shaketraj batch` (apps/runners/batch.hpp): the same suite on 1 thread and on N threads
// (default: the machine's cores), wall time, records per minute and the speed-up. The
// suite: K windows of the shipped synthetic record (default 8 records, 4 s windows, the
// four windows inside the record repeated) on table A, each checked with its scale search
// (--search 0: the verdict at scale 1 only).
//
//   build/bench/bench_batch [--records K] [--window S] [--threads N] [--search 0|1]
//
// The target: throughput on 2 cores within 10% of twice one core (speed-up >= 1.8).
// A timing app rather than Google Benchmark: one run of each, figures printed.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "runners/batch.hpp"

using namespace shaketraj;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  int records = 8, threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double window = 4.0;
  bool search = true;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--records")
      records = std::atoi(argv[i + 1]);
    else if (a == "--window")
      window = std::atof(argv[i + 1]);
    else if (a == "--threads")
      threads = std::atoi(argv[i + 1]);
    else if (a == "--search")
      search = std::atoi(argv[i + 1]) != 0;
    else {
      std::fprintf(stderr, "usage: bench_batch [--records K] [--window S] [--threads N] [--search 0|1]\n");
      return 2;
    }
  }
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  const fs::path out = fs::temp_directory_path() / ("shaketraj_bench_batch_" + std::to_string(::getpid()));
  std::string text = "table: " + src + "/data/table_a.yaml\nrecords:\n";
  for (int k = 0; k < records; ++k) {
    const int per_record = std::max(1, static_cast<int>(18.0 / window));  // windows inside the 20 s record
    const double t0 = 1.0 + (k % per_record) * window;
    text += "  - {path: " + src + "/data/synthetic_default.csv, units: g, window: [" + std::to_string(t0) + ", " +
            std::to_string(t0 + window) + "], name: w" + std::to_string(k) + "}\n";
  }
  text +=
      "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
      "weights: {Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12], R: 1.0e6, P1: are}\n"
      "bounds: {u_max: 1.5e-3, stroke: 0.245}\n"
      "check: {scale_search: {enabled: " +
      std::string(search ? "true, relative_width: 0.05" : "false") +
      "}}\n"
      "output: {directory: " +
      out.string() + "}\n";
  const SuiteConfig suite = parseSuiteConfig(text, "bench_batch");
  double wall[2] = {0, 0}, sum[2] = {0, 0};
  const int counts[2] = {1, threads};
  for (int r = 0; r < 2; ++r) {
    SuiteRunOptions o;
    o.threads = counts[r];
    o.force = true;
    const SuiteReport rep = runSuite(suite, o);
    wall[r] = rep.wall_s;
    sum[r] = rep.cpu_sum_s;
    for (const SuiteRow& row : rep.rows)
      if (row.status != SuiteRowStatus::Done)
        std::fprintf(stderr, "record %s: %s\n", row.name.c_str(), row.csv.c_str());
    std::printf("%d thread(s): %d records in %.2f s wall (sum of record times %.2f s), %.2f records/min\n", rep.threads,
                records, wall[r], sum[r], 60.0 * records / wall[r]);
  }
  fs::remove_all(out);
  const double speedup = wall[0] / wall[1];
  std::printf("speed-up %.3f on %d threads (ideal %d; within 10%% of ideal: %s)\n", speedup, threads, threads,
              speedup >= 0.9 * threads ? "yes" : "no");
  return 0;
}
