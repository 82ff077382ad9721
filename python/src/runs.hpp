#pragma once
// The CLI's commands as library calls, for the Python module (docs/python.md). Each run
// reads its job with the CLI's loader (a file, or YAML text the package made from a dict),
// runs what the command runs, and keeps what the command's output writers need, so the
// module's results and files are the CLI's. No Python here: module.cpp binds these.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runners/online_job.hpp"
#include "shaketraj/core/progress.hpp"
#include "shaketraj/io/check_config.hpp"
#include "shaketraj/io/emulate_config.hpp"
#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/iterate_config.hpp"
#include "shaketraj/io/online_config.hpp"
#include "shaketraj/io/online_output.hpp"
#include "shaketraj/io/periodic_config.hpp"
#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/io/qualify_config.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/models/table_summary.hpp"
#include "shaketraj/problems/drive_iteration.hpp"
#include "shaketraj/problems/hybrid.hpp"
#include "shaketraj/signal/prepare.hpp"

namespace shaketraj::python {

/// A job: a file (`path`), or YAML text with the name `origin` in messages. With
/// `record_label`, the job's record file is a temporary one holding arrays the caller was
/// given; the record is then named `record_label` in the results instead.
struct Job {
  std::string path;
  std::string text;
  std::string origin;
  std::string record_label;
};

/// Where a run sends its progress: `lines` where the CLI prints a line, `poll` where it
/// prints none (a solve inside a check's search). Both are called on the solving thread;
/// either may throw to stop the run (core/progress.hpp).
struct Hooks {
  ProgressFn lines;
  ProgressFn poll;
};

/// What a run says beside its result: the CLI's warnings ("shaketraj: warning: ..."), one
/// sentence each.
struct Notes {
  std::vector<std::string> warnings;
};

/// Named columns of a CSV text with one header row (the files the commands write).
struct Columns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;  ///< values[c][row]
};
/// Reads the CSV text a writer of io/ made (a header row, then numbers; `#` lines skipped).
Columns csvColumns(const std::string& csv);

// The runs of the solving commands (solve, check, identify, iterate, periodic, qualify,
// online) answer the same questions, bound once in module.cpp:
//   status()      the solver's status name (toString of its status enum)
//   converged()   the solver converged
//   failed()      a numerical failure: the CLI's exit 3; failure() is its message
//   objective()   the run's objective (see docs/python.md, "Results")
//   summaryJson() the CLI's summary.json; columnsCsv() its main CSV file; report() what it prints
//   write(d, plot) the CLI's files in d (empty: output.directory), the figures with plot and
//                 gnuplot; returns the paths written

/// `shaketraj solve`: trajectory.csv, the drive files (drive: and converged), summary.json, fig3.png.
struct SolveRun : Notes {
  SolveConfig config;
  SeismicResult result;

  const char* status() const { return toString(result.solution.summary.status); }
  bool converged() const { return result.solution.summary.converged(); }
  bool failed() const;  ///< infeasible, or stopped without converging
  std::string failure() const;
  double objective() const { return result.solution.summary.objective; }
  std::string summaryJson() const;
  std::string columnsCsv() const;  ///< trajectory.csv
  std::string report() const;
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
SolveRun runSolve(const Job& job, const Hooks& hooks);

/// `shaketraj check`: spectra.csv, report.txt, spectra.png, fig3.png, summary.json. The
/// solver's figures are the solve at scale 1.
struct CheckRun : Notes {
  CheckConfig config;
  FeasibilityReport feasibility;

  const char* status() const { return toString(feasibility.verdict.status); }
  bool converged() const { return feasibility.verdict.status == SolverStatus::Converged; }
  bool failed() const { return feasibility.verdict.factor == LimitingFactor::Solver; }
  std::string failure() const { return feasibility.verdict.reason; }
  double objective() const { return feasibility.verdict.objective; }
  std::string summaryJson() const;
  std::string columnsCsv() const;  ///< the trajectory of the solve at scale 1 (as trajectory.csv)
  std::string spectraCsv() const;
  std::string report() const;  ///< report.txt
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
CheckRun runCheck(const Job& job, bool scale_search, const Hooks& hooks);

/// `shaketraj identify`: fit.csv, fit.png, identified.yaml (converged), summary.json.
struct IdentifyRun : Notes {
  IdentifyConfig config;
  MeasuredTrial trial;
  IdentificationResult result;

  const char* status() const { return toString(result.summary.status); }
  bool converged() const { return result.summary.converged(); }
  bool failed() const { return !converged(); }
  std::string failure() const;
  double objective() const { return result.summary.cost; }
  std::string summaryJson() const;
  std::string columnsCsv() const;  ///< fit.csv
  std::string tableYaml() const;   ///< identified.yaml (also when the fit did not converge)
  std::string report() const { return result.summary.fullReport(); }
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
IdentifyRun runIdentify(const Job& job, const Hooks& hooks);

/// `shaketraj iterate`: identified.yaml (with iteration.identify), trajectory.csv and the
/// drive files (a step taken), summary.json; no figure.
struct IterateRun : Notes {
  IterateConfig config;
  DriveSignal played;
  MeasuredTrial trial;
  DriveIterationResult result;

  bool fitted() const { return result.identification && result.identification->summary.converged(); }
  const char* status() const { return toString(result.solver.status); }
  bool converged() const { return result.converged(); }
  bool failed() const { return (result.identification && !fitted()) || !result.converged(); }
  std::string failure() const;
  double objective() const { return result.solver.objective; }
  std::string summaryJson() const;
  std::string columnsCsv() const;  ///< the next drive's trajectory.csv (empty unless converged)
  std::string report() const { return result.fullReport(); }
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
IterateRun runIterate(const Job& job, const Hooks& hooks);

/// `shaketraj periodic`: periodic.csv, fig5.png, summary.json, sweep.csv and sweep.png.
struct PeriodicJobRun : Notes {
  PeriodicConfig config;
  std::unique_ptr<const HybridPeriodicProblem> problem;  ///< not movable: held by pointer
  PeriodicRun run;
  std::vector<PeriodicSweepPoint> sweep;

  const char* status() const { return toString(run.status); }
  bool converged() const { return run.converged(); }
  bool failed() const { return !converged(); }
  std::string failure() const;
  double objective() const { return run.running_cost; }
  std::string summaryJson() const;
  std::string columnsCsv() const;  ///< periodic.csv
  std::string sweepCsv() const;    ///< empty without sweep:
  std::string report() const;
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
PeriodicJobRun runPeriodic(const Job& job, const std::string& method, const Hooks& hooks);

/// `shaketraj qualify`: trs.csv, trajectory.csv, report.txt, the drive files (a pass),
/// qualify.png, summary.json. The solver's figures are the kept solve's at the configured level.
struct QualifyRun : Notes {
  QualifyConfig config;
  QualificationReport qualification;

  const Verdict& verdict() const { return qualification.trial.verdict; }
  const char* status() const { return toString(verdict().status); }
  bool converged() const { return qualification.trial.converged(); }
  bool failed() const { return verdict().factor == LimitingFactor::Solver; }
  std::string failure() const { return verdict().reason; }
  double objective() const { return verdict().objective; }
  std::string summaryJson() const { return qualifySummaryJson(qualification, config).dump(); }
  std::string columnsCsv() const { return qualifyTrsCsv(qualification); }  ///< trs.csv
  std::string trajectoryCsv() const;
  std::string report() const { return formatQualifyReport(qualification, config); }  ///< report.txt
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
QualifyRun runQualify(const Job& job, bool level_search, const Hooks& hooks);

/// `shaketraj online`: trial.csv, plans.csv, summary.json, online.png. The status is the
/// trial's (completed or aborted), the objective its RMS table-acceleration error.
struct OnlineRun : Notes {
  OnlineConfig config;
  OnlineJobRun run;

  const char* status() const { return run.result.completed() ? "completed" : "aborted"; }
  bool converged() const { return run.result.completed(); }
  bool failed() const { return !converged(); }
  std::string failure() const { return "online: aborted: " + run.result.message; }
  double objective() const { return run.result.rms_accel_error_true; }
  std::string summaryJson() const { return run.summary(config).dump(); }
  std::string columnsCsv() const { return onlineTrialCsv(run.result); }               ///< trial.csv
  std::string plansCsv() const { return onlinePlansCsv(run.result, config.online); }  ///< plans.csv
  std::string report() const { return run.report(); }
  std::vector<std::string> write(const std::string& directory, bool plot) const;
};
/// `pace`: "realtime", "fast", or empty (online.pace); `floor`: --floor.
OnlineRun runOnline(const Job& job, const std::string& pace, bool floor, const Hooks& hooks);

/// `shaketraj emulate`.
struct EmulateRun {
  EmulateConfig config;
  MeasuredTrial trial;
  std::string failure;  ///< the numerical failure of the emulation (empty: none)

  std::string columnsCsv() const;  ///< measured.csv (empty after a failure)
  std::vector<std::string> write(const std::string& directory) const;
};
EmulateRun runEmulate(const Job& job, std::optional<std::uint64_t> noise_seed);

/// `shaketraj prepare` on a prepare job (or a solve job) that names its record.
struct PrepareRun : Notes {
  PrepareConfig config;
  PreparedMotion motion;

  std::string columnsCsv() const;  ///< the -o CSV (t, a, a_c, v_d, x_d)
  std::string spectraCsv() const;
  std::string report() const { return formatPrepareSummary(motion); }
  /// motion.csv and spectra.csv in `directory` (the CLI's -o and --spectra).
  std::vector<std::string> write(const std::string& directory) const;
};
PrepareRun runPrepare(const Job& job);

/// `shaketraj describe`.
struct Description {
  TableConfig table;
  TableSummary summary;
  std::string yaml() const { return tableConfigToYaml(table); }
  std::string report() const { return formatTableSummary(table.params, summary, table.name); }
};
Description runDescribe(const Job& job);

}  // namespace shaketraj::python
