#include "batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/record.hpp"

namespace shaketraj {

namespace {

namespace fs = std::filesystem;

/// Runs one record and writes its files; returns its row. Never throws.
SuiteRow runEntry(const SuiteEntry& e, bool plots, const ProgressFn& progress, double& time_s) {
  SuiteRow row;
  row.index = e.index;
  row.name = e.name;
  auto say = [&](const std::string& line) {
    if (progress) progress("[" + e.name + "] " + line);
  };
  FeasibilityReport rep;
  bool have_report = false;
  std::string message;
  CheckConfig config = e.config;
  try {
    const Accelerogram rec = readRecord(config.job.record);
    if (const std::string w = recordUnitsWarning(rec); !w.empty()) say("warning: " + w);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    windowProblem(config.job, rec);  // the window checked before any solve
    config.check.progress = say;
    rep = checkFeasibility(rec, config.job, config.check);
    have_report = true;
    row.status = rep.verdict.factor == LimitingFactor::Solver ? SuiteRowStatus::SolverFailure : SuiteRowStatus::Done;
    if (row.status == SuiteRowStatus::SolverFailure) message = rep.verdict.reason;
    const fs::path dir(config.job.output_directory);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    writeFileAtomically((dir / "spectra.csv").string(), checkSpectraCsv(rep, config));
    writeFileAtomically((dir / "report.txt").string(), formatCheckReport(rep, config));
    if (plots) plotCheckSpectra((dir / "spectra.png").string(), rep, config);
    writeFileAtomically((dir / "summary.json").string(), checkSummaryJson(rep, config).dump());
    row.csv = suiteRowCsv(e, config.job, row.status, &rep, message);
    // Written last: a record is done when this file is there with its fingerprint.
    writeFileAtomically((dir / kSuiteRowFile).string(), suiteRowFile(e, row));
    time_s = rep.time_s;
    say(std::string("done: ") +
        (row.status == SuiteRowStatus::Done ? (rep.verdict.pass ? "pass" : "fail") : "solver failure"));
    return row;
  } catch (const InputError& ex) {
    row.status = SuiteRowStatus::InputError;
    message = ex.what();
  } catch (const std::exception& ex) {
    // An integrator failure or an I/O error: the record has no verdict; it is rerun next time.
    row.status = SuiteRowStatus::SolverFailure;
    message = ex.what();
  }
  row.csv = suiteRowCsv(e, config.job, row.status, have_report ? &rep : nullptr, message);
  say(std::string(toString(row.status)) + ": " + message);
  return row;
}

}  // namespace

SuiteReport runSuite(const SuiteConfig& suite, const SuiteRunOptions& o) {
  const auto clock0 = std::chrono::steady_clock::now();
  SuiteReport report;
  std::vector<std::size_t> selected;
  if (o.index) {
    if (*o.index >= suite.entries.size())
      throw InputError(suite.origin, 0, "--index",
                       "the suite has " + std::to_string(suite.entries.size()) + " records (indices 0 to " +
                           std::to_string(suite.entries.size() == 0 ? 0 : suite.entries.size() - 1) + "); got " +
                           std::to_string(*o.index));
    selected.push_back(*o.index);
  } else {
    for (std::size_t i = 0; i < suite.entries.size(); ++i) selected.push_back(i);
  }
  report.rows.resize(selected.size());
  std::vector<std::size_t> todo;  // positions in `selected`
  for (std::size_t k = 0; k < selected.size(); ++k) {
    const SuiteEntry& e = suite.entries[selected[k]];
    SuiteRow& row = report.rows[k];
    row.index = e.index;
    row.name = e.name;
    const auto stored =
        o.force ? std::nullopt : readSuiteRowFile((fs::path(e.config.job.output_directory) / kSuiteRowFile).string());
    if (stored && stored->fingerprint == e.fingerprint) {
      row.status = stored->status;
      row.csv = stored->csv;
      row.reused = true;
      ++report.reused;
      if (o.progress) o.progress("[" + e.name + "] done before (fingerprint " + e.fingerprint + "): not recomputed");
    } else if (o.collect_only) {
      row.status = SuiteRowStatus::Pending;
      row.csv = suiteRowCsv(e, e.config.job, SuiteRowStatus::Pending, nullptr,
                            stored ? "settings or record changed since its run" : "");
      ++report.pending;
    } else {
      todo.push_back(k);
    }
  }

  int threads = o.threads.value_or(suite.batch.threads);
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(1, todo.size())));
  report.threads = threads;
  std::vector<double> times(todo.size(), 0.0);
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  const ProgressFn progress = [&](const std::string& line) {
    if (!o.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    o.progress(line);
  };
  auto worker = [&]() {
    for (std::size_t j = next.fetch_add(1); j < todo.size(); j = next.fetch_add(1)) {
      const std::size_t k = todo[j];
      const SuiteEntry& e = suite.entries[selected[k]];
      progress("[" + e.name + "] start (record " + std::to_string(e.index + 1) + " of " +
               std::to_string(suite.entries.size()) + ")");
      report.rows[k] = runEntry(e, suite.batch.plots, progress, times[j]);
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  report.computed = todo.size();
  for (double t : times) report.cpu_sum_s += t;
  for (const SuiteRow& r : report.rows) {
    if (r.status == SuiteRowStatus::SolverFailure) ++report.failed;
    if (r.status == SuiteRowStatus::InputError) ++report.input_errors;
  }
  if (!o.index) {
    std::error_code ec;
    fs::create_directories(suite.output_directory, ec);
    if (ec)
      throw std::runtime_error("cannot create the output directory '" + suite.output_directory + "': " + ec.message());
    writeFileAtomically((fs::path(suite.output_directory) / "suite.csv").string(), suiteCsv(report.rows));
    report.wrote_suite_csv = true;
  }
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  return report;
}

}  // namespace shaketraj
