#pragma once
/// \file suite.hpp
/// Record suites: `shaketraj batch <suite.yaml>` runs the check of `check_config.hpp`
/// (the verdict, the limiting factor and the largest passing scale) for many records on
/// one table, a thread per record, and gathers one row per record in `suite.csv`. This
/// header parses the suite and formats and reads its rows; the runner (the thread pool) is
/// `apps/runners/batch.hpp`.
///
/// The suite file is a check job (docs/check.md) whose `record:` is replaced by
/// `records:`, either a list of record entries (the keys of `record:` plus an optional
/// `name:`) or a folder:
///
///     records:
///       - {path: records/elcentro_1940_ns.csv, units: g, window: [0, 10]}
///       - {path: data/synthetic_default.csv, units: g, name: synthetic}
///     # or
///     records: {folder: records/, pattern: "*.AT2", recursive: true, format: at2, units: g, window: [0, 20]}
///     # or a list mixing both, each entry with its own record keys (window, scale, ...)
///     records:
///       - {folder: near_field/, pattern: "*.AT2", units: g, window: [0, 20], scale: 1.5}
///       - {path: data/synthetic_default.csv, units: g, window: [2, 8]}
///     batch: {threads: 0, plots: false}    # 0 threads: one per core
///
/// Every record is an independent job with its own output directory
/// `<output.directory>/<name>/` (the files of `shaketraj check`, plus `row.csv`, written
/// last: its presence with the same fingerprint marks the record done). A rerun, or a run
/// restricted to one record (`index`, as a SLURM array task does), recomputes only
/// records that are not done; `suite.csv` is assembled from the `row.csv` files.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/check_config.hpp"

namespace shaketraj {

/// One record of a suite: its check job (the suite's settings with this record).
struct SuiteEntry {
  std::size_t index = 0;    ///< position in the suite (0-based, the SLURM array index)
  std::string name;         ///< output sub-directory and the `name` column
  CheckConfig config;       ///< the job; config.job.output_directory is the record's directory
  std::string fingerprint;  ///< hex CRC-32 of everything the result depends on (settings, table, record bytes)
};

/// Settings of the `batch:` block.
struct BatchOptions {
  int threads = 0;     ///< worker threads; 0: std::thread::hardware_concurrency() (at least 1)
  bool plots = false;  ///< write each record's spectra.png (gnuplot), off by default for speed
};

/// A parsed suite.
struct SuiteConfig {
  std::string origin;            ///< the suite file
  std::string output_directory;  ///< output.directory of the suite (suite.csv goes there)
  BatchOptions batch;
  std::vector<SuiteEntry> entries;
};

/// Reads a suite file; every record entry is validated (its file exists, its keys are
/// known) before anything runs. Errors name the file, line and key.
SuiteConfig loadSuiteConfig(const std::string& path);
/// The same from text; `origin` names it in messages and anchors relative paths.
SuiteConfig parseSuiteConfig(const std::string& yaml_text, const std::string& origin);

/// The outcome of one record.
enum class SuiteRowStatus {
  Done,           ///< a verdict (pass or fail)
  SolverFailure,  ///< PRONTO did not converge: no verdict on the table
  InputError,     ///< the record could not be read or its window is not in it
  Pending,        ///< not run (yet): only in a collected suite.csv
};
const char* toString(SuiteRowStatus s);

/// One row of suite.csv.
struct SuiteRow {
  std::size_t index = 0;
  std::string name;
  SuiteRowStatus status = SuiteRowStatus::Pending;
  std::string csv;      ///< the row as written in suite.csv (without the newline)
  bool reused = false;  ///< read back from a previous run's row.csv, not recomputed

  /// The value of column `column` (a name of suiteCsvHeader()), unquoted; empty when absent.
  std::string field(const std::string& column) const;
};

/// The header line of suite.csv (without the newline).
std::string suiteCsvHeader();

/// The table `shaketraj batch` prints, a line per row (without the newline): the name, the
/// status, the verdict, the limit with the scale at which it binds ("velocity (2.6)"), and
/// the largest passing scale, marked as the search's limit where the search reached an end
/// of its range (">= 8 (search limit)", "none (search limit)") or "not searched".
std::string suiteTableHeader();
std::string suiteTableLine(const SuiteRow& row);

/// The suite.csv row of one record (without the newline). `report` is null when there is
/// none (an input error, or a pending record); `job` is the record's job (after
/// windowProblem when there is a report: its window is the solved one).
std::string suiteRowCsv(const SuiteEntry& entry, const SolveConfig& job, SuiteRowStatus status,
                        const FeasibilityReport* report, const std::string& message);

/// The file in a record's directory whose presence, with the record's fingerprint, marks
/// it done.
inline constexpr const char* kSuiteRowFile = "row.csv";

/// The text of a record's kSuiteRowFile: a tag line with the fingerprint and the status,
/// then the row.
std::string suiteRowFile(const SuiteEntry& entry, const SuiteRow& row);

/// What a previous run's kSuiteRowFile says.
struct StoredSuiteRow {
  std::string fingerprint;                          ///< the entry's fingerprint when it ran
  SuiteRowStatus status = SuiteRowStatus::Pending;  ///< its status
  std::string csv;                                  ///< its row
};

/// Reads a kSuiteRowFile; nullopt when it is absent or not one.
std::optional<StoredSuiteRow> readSuiteRowFile(const std::string& path);

/// The text of suite.csv: the header and the rows, in the given order.
std::string suiteCsv(const std::vector<SuiteRow>& rows);

}  // namespace shaketraj
