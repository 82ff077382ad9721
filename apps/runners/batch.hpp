#pragma once
/// \file batch.hpp
/// The runner of `shaketraj batch` (docs/batch.md): the thread pool that runs the check of
/// every record of a parsed suite (io/suite.hpp), resumes from the records' row files and
/// writes suite.csv. A static library of the apps (`shaketraj_runners`), so that the
/// library's io layer parses and writes only.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/io/suite.hpp"

namespace shaketraj {

/// What to run.
struct SuiteRunOptions {
  std::optional<std::size_t> index;  ///< only this record (0-based); none: every record
  bool collect_only = false;         ///< run nothing: gather the finished rows (others pending)
  bool force = false;                ///< recompute records even when done
  std::optional<int> threads;        ///< overrides batch.threads
  /// One line per event (record started, finished, each solve), prefixed by the record name.
  ProgressFn progress;
};

/// The result of a run.
struct SuiteReport {
  std::vector<SuiteRow> rows;  ///< in suite order (only the selected record with `index`)
  std::size_t computed = 0, reused = 0, pending = 0, failed = 0, input_errors = 0;
  int threads = 1;         ///< threads used
  double wall_s = 0.0;     ///< wall time of the run
  double cpu_sum_s = 0.0;  ///< sum of the records' own solve times (computed rows)
  bool wrote_suite_csv = false;
};

/// Runs (or resumes, or collects) a suite; writes every record's files and, unless
/// `index` is set, `<output_directory>/suite.csv` (atomically). A record that fails
/// (bad record content, solver failure) gets its row and does not stop the others.
SuiteReport runSuite(const SuiteConfig& suite, const SuiteRunOptions& options = {});

}  // namespace shaketraj
