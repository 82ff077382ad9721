#include "runs.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "runners/periodic_sweep.hpp"
#include "runners/qualify_job.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/identify_output.hpp"
#include "shaketraj/io/iterate_output.hpp"
#include "shaketraj/io/online_output.hpp"
#include "shaketraj/io/periodic_output.hpp"
#include "shaketraj/io/seismic_output.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj::python {

namespace {

template <class Config>
Config loadJob(const Job& job, Config (*from_file)(const std::string&),
               Config (*from_text)(const std::string&, const std::string&)) {
  return job.path.empty() ? from_text(job.text, job.origin) : from_file(job.path);
}

/// The job's record, read as the CLI reads it; renamed when it came as arrays.
Accelerogram jobRecord(RecordSpec& spec, const Job& job, Notes& notes) {
  Accelerogram rec = readRecord(spec);
  if (!job.record_label.empty()) {
    rec.source = job.record_label;
    spec.path = job.record_label;
  }
  const std::string units = recordUnitsWarning(rec);
  if (!units.empty()) notes.warnings.push_back(units);
  if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
  return rec;
}

/// The value named `name` of the keyword argument `key` (none when `name` is empty); a name
/// `parse` does not know is an InputError naming the key and what is `expected`.
template <class T>
std::optional<T> keyword(const std::string& name, std::optional<T> (*parse)(const std::string&), const char* key,
                         const char* expected) {
  if (name.empty()) return std::nullopt;
  const std::optional<T> value = parse(name);
  if (!value) throw InputError("", 0, key, "unknown " + std::string(key) + " '" + name + "'; expected: " + expected);
  return value;
}

/// Eq. 13 on the ground a solve job plays; bad weights are an InputError at `prepare`.
std::unique_ptr<ConsistentMotion> consistentMotion(const Accelerogram& ground, const SolveConfig& config) {
  try {
    return std::make_unique<ConsistentMotion>(ground, config.motion);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.origin, 0, "prepare", e.what());
  }
}

std::filesystem::path outputDirectory(const std::string& directory, const std::string& configured) {
  const std::filesystem::path dir(directory.empty() ? configured : directory);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
  return dir;
}

/// Writes `content` to dir/name and adds the path to `written`.
void put(const std::filesystem::path& dir, const char* name, const std::string& content,
         std::vector<std::string>& written) {
  const std::string path = (dir / name).string();
  writeFileAtomically(path, content);
  written.push_back(path);
}

/// Removes dir/name: a file this run did not produce is not left from an earlier one.
void drop(const std::filesystem::path& dir, const char* name) {
  std::error_code ec;
  std::filesystem::remove(dir / name, ec);
}

/// The three drive files of `d` (drive.csv, drive.f64, drive.json).
void putDrive(const std::filesystem::path& dir, const DriveSignal& d, std::vector<std::string>& written) {
  const std::string bin = driveBinary(d);
  put(dir, "drive.csv", driveCsv(d), written);
  put(dir, "drive.f64", bin, written);
  put(dir, "drive.json", driveSidecar(d, bin, "drive.f64").dump(), written);
}

/// Runs `make(png)` for a figure; adds the path when it was drawn (gnuplot there).
template <class Make>
void figure(const std::filesystem::path& dir, const char* name, std::vector<std::string>& written, Make&& make) {
  const std::string png = (dir / name).string();
  if (make(png)) written.push_back(png);
}

}  // namespace

Columns csvColumns(const std::string& csv) {
  Columns c;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (c.names.empty()) {
      std::istringstream header(line);
      for (std::string name; std::getline(header, name, ',');) c.names.push_back(name);
      c.values.resize(c.names.size());
      continue;
    }
    const char* p = line.data();
    const char* const end = p + line.size();
    for (std::vector<double>& column : c.values) {
      const char* const field_end = std::find(p, end, ',');
      double v = std::numeric_limits<double>::quiet_NaN();  // an empty field (none is written)
      std::from_chars(p, field_end, v);                     // numbers, nan and inf as the writers print them
      column.push_back(v);
      p = field_end == end ? end : field_end + 1;
    }
  }
  return c;
}

// ---- solve ----

bool SolveRun::failed() const {
  const SolverSummary& s = result.solution.summary;
  return s.status == SolverStatus::Infeasible || !s.converged();
}

std::string SolveRun::failure() const {
  const SolverSummary& s = result.solution.summary;
  const std::string why = s.message.empty() ? "" : ": " + s.message;
  if (s.status == SolverStatus::Infeasible)
    return "infeasible: no trajectory of this table follows the record within its bounds" + why;
  return s.solver + " stopped without converging: " + toString(s.status) + why;
}

std::string SolveRun::summaryJson() const { return seismicSummaryJson(result, config).dump(); }
std::string SolveRun::columnsCsv() const { return seismicTrajectoryCsv(result, config.problem.t_begin); }
std::string SolveRun::report() const { return formatSeismicSummary(result, config); }

std::vector<std::string> SolveRun::write(const std::string& directory, bool plot) const {
  SolveConfig c = config;
  const std::filesystem::path dir = outputDirectory(directory, c.output_directory);
  c.output_directory = dir.string();
  std::vector<std::string> written;
  put(dir, "trajectory.csv", seismicTrajectoryCsv(result, c.problem.t_begin), written);
  // a drive only for a solution that converged within every bound: a lab sends it to the valve
  if (c.drive_rate_hz && converged())
    putDrive(dir, seismicDrive(result, *c.drive_rate_hz, c.problem.t_begin, c.drive_scaling), written);
  put(dir, "summary.json", seismicSummaryJson(result, c).dump(), written);
  if (plot) figure(dir, "fig3.png", written, [&](const std::string& png) { return plotSeismicFigure(png, result, c); });
  return written;
}

SolveRun runSolve(const Job& job, const Hooks& hooks) {
  SolveRun r;
  r.config = loadJob(job, &loadSolveConfig, &parseSolveConfig);
  const Accelerogram rec = jobRecord(r.config.record, job, r);
  const std::unique_ptr<ConsistentMotion> motion = consistentMotion(windowProblem(r.config, rec), r.config);
  r.config.solver.setProgress(hooks.lines);
  r.result = solveSeismic(*motion, r.config.problem, r.config.solver);
  r.config.solver.setProgress(nullptr);  // the hooks do not outlive the call
  return r;
}

// ---- check ----

std::string CheckRun::summaryJson() const { return checkSummaryJson(feasibility, config).dump(); }
std::string CheckRun::spectraCsv() const { return checkSpectraCsv(feasibility, config); }
std::string CheckRun::columnsCsv() const {
  return seismicTrajectoryCsv(feasibility.result, config.job.problem.t_begin);
}
std::string CheckRun::report() const { return formatCheckReport(feasibility, config); }

std::vector<std::string> CheckRun::write(const std::string& directory, bool plot) const {
  CheckConfig c = config;
  const std::filesystem::path dir = outputDirectory(directory, c.job.output_directory);
  c.job.output_directory = dir.string();
  std::vector<std::string> written;
  put(dir, "spectra.csv", checkSpectraCsv(feasibility, c), written);
  put(dir, "report.txt", formatCheckReport(feasibility, c), written);
  if (plot) {
    figure(dir, "spectra.png", written, [&](const std::string& png) { return plotCheckSpectra(png, feasibility, c); });
    figure(dir, "fig3.png", written, [&](const std::string& png) { return plotCheckFigure(png, feasibility, c); });
  }
  put(dir, "summary.json", checkSummaryJson(feasibility, c).dump(), written);
  return written;
}

CheckRun runCheck(const Job& job, bool scale_search, const Hooks& hooks) {
  CheckRun r;
  r.config = loadJob(job, &loadCheckConfig, &parseCheckConfig);
  if (!scale_search) r.config.check.scale.enabled = false;
  const Accelerogram rec = jobRecord(r.config.job.record, job, r);
  windowProblem(r.config.job, rec);  // the window checked before any solve
  r.config.check.progress = hooks.lines;
  r.config.job.solver.setProgress(hooks.poll);
  r.feasibility = checkFeasibility(rec, r.config.job, r.config.check);
  r.config.check.progress = nullptr;
  r.config.job.solver.setProgress(nullptr);
  return r;
}

// ---- identify ----

std::string IdentifyRun::failure() const {
  const IdentificationSummary& s = result.summary;
  std::string why = s.message;
  for (const FitEstimate& e : s.estimates)
    if (e.at_bound) why += "; '" + e.name + "' is " + e.note + " (widen bounds." + e.name + " or leave it out)";
  return std::string("identify: ") + toString(s.status) + ": " + why;
}

std::string IdentifyRun::summaryJson() const { return identifySummaryJson(config, trial, result).dump(); }
std::string IdentifyRun::columnsCsv() const { return identifyFitCsv(trial, result); }
std::string IdentifyRun::tableYaml() const { return identifiedTableYaml(config, result); }

std::vector<std::string> IdentifyRun::write(const std::string& directory, bool plot) const {
  const std::filesystem::path dir = outputDirectory(directory, config.output_directory);
  std::vector<std::string> written;
  put(dir, "fit.csv", identifyFitCsv(trial, result), written);
  if (plot)
    figure(dir, "fit.png", written, [&](const std::string& png) { return plotIdentificationFit(png, trial, result); });
  if (converged())
    put(dir, "identified.yaml", identifiedTableYaml(config, result), written);
  else
    drop(dir, "identified.yaml");  // a failed fit leaves no table behind
  put(dir, "summary.json", identifySummaryJson(config, trial, result).dump(), written);
  return written;
}

IdentifyRun runIdentify(const Job& job, const Hooks& hooks) {
  IdentifyRun r;
  r.config = loadJob(job, &loadIdentifyConfig, &parseIdentifyConfig);
  r.trial = loadMeasuredTrial(r.config);
  r.config.options.progress = hooks.lines;
  try {
    r.result = identifyTable(r.config.table.params, r.trial, r.config.unknowns, r.config.options);
  } catch (const std::invalid_argument& e) {
    throw InputError(r.config.source, 0, "", e.what());
  }
  r.config.options.progress = nullptr;
  for (const FitEstimate& e : r.result.summary.estimates)
    if (!e.identifiable && !e.at_bound)
      r.warnings.push_back("'" + e.name + "' is not identifiable from this trial: " + e.note);
  for (const ChannelFit& c : r.result.summary.channels)
    if (c.fitted && !c.residual_white) {
      char b[64];
      std::snprintf(b, sizeof b, "%.3f", c.residual_autocorrelation);
      r.warnings.push_back(std::string("the residual of channel '") + toString(c.channel) +
                           "' is not white (lag-one autocorrelation " + b +
                           "): the model misses something the trial shows, and the standard errors are too small");
    }
  return r;
}

// ---- iterate ----

std::string IterateRun::failure() const {
  if (result.identification && !fitted()) {
    const IdentificationSummary& s = result.identification->summary;
    return std::string("iterate: the identification stopped with ") + toString(s.status) +
           (s.message.empty() ? "" : ": " + s.message) + "; no drive (see iteration.identify, docs/identification.md)";
  }
  const SolverSummary& s = result.solver;
  return "iterate: " + s.solver + " stopped without converging: " + toString(s.status) +
         (s.message.empty() ? "" : ": " + s.message) + "; no drive";
}

std::string IterateRun::summaryJson() const { return iterateSummaryJson(result, config, trial).dump(); }
std::string IterateRun::columnsCsv() const {
  return result.converged() ? seismicTrajectoryCsv(result.next, result.t0) : std::string();
}

std::vector<std::string> IterateRun::write(const std::string& directory, bool /*plot: no figure*/) const {
  IterateConfig c = config;
  const std::filesystem::path dir = outputDirectory(directory, c.output_directory);
  c.output_directory = dir.string();
  std::vector<std::string> written;
  if (fitted())
    put(dir, "identified.yaml", identifiedTableYaml(c.identifyJob(), *result.identification), written);
  else
    drop(dir, "identified.yaml");
  if (result.converged()) {
    put(dir, "trajectory.csv", seismicTrajectoryCsv(result.next, result.t0), written);
    putDrive(dir, nextDrive(result, played), written);
  } else {
    for (const char* f : {"drive.csv", "drive.f64", "drive.json", "trajectory.csv"}) drop(dir, f);
  }
  put(dir, "summary.json", iterateSummaryJson(result, c, trial).dump(), written);
  return written;
}

IterateRun runIterate(const Job& job, const Hooks& hooks) {
  IterateRun r;
  r.config = loadJob(job, &loadIterateConfig, &parseIterateConfig);
  r.trial = loadIterateTrial(r.config, r.played);
  const Accelerogram rec = jobRecord(r.config.record, job, r);
  const std::unique_ptr<ConsistentMotion> motion = consistentMotion(windowProblem(r.config, rec), r.config);
  r.config.iteration.solver.driver.progress = hooks.lines;
  r.config.iteration.identification.progress = hooks.lines;
  try {
    r.result = iterateDrive(*motion, r.config.problem, r.trial, r.config.iteration);
  } catch (const std::invalid_argument& e) {
    throw InputError(r.config.origin, 0, "", e.what());
  }
  r.config.iteration.solver.driver.progress = nullptr;
  r.config.iteration.identification.progress = nullptr;
  return r;
}

// ---- qualify ----

std::string QualifyRun::trajectoryCsv() const {
  return seismicTrajectoryCsv(qualification.trial.result, qualification.trial.problem.t_begin);
}

std::vector<std::string> QualifyRun::write(const std::string& directory, bool plot) const {
  return writeQualifyFiles(directory.empty() ? config.job.output_directory : directory, qualification, config, plot);
}

QualifyRun runQualify(const Job& job, bool level_search, const Hooks& hooks) {
  QualifyRun r;
  r.config = loadJob(job, &loadQualifyConfig, &parseQualifyConfig);
  if (!level_search) r.config.options.level_search.enabled = false;
  r.qualification = runQualifyJob(r.config, hooks.lines, job.record_label);
  return r;
}

// ---- online ----

std::vector<std::string> OnlineRun::write(const std::string& directory, bool plot) const {
  return run.write(directory.empty() ? config.output_directory : directory, config, plot);
}

OnlineRun runOnline(const Job& job, const std::string& pace, bool floor, const Hooks& hooks) {
  OnlineRun r;
  r.config = loadJob(job, &loadOnlineConfig, &parseOnlineConfig);
  if (const auto p = keyword(pace, &onlinePaceFromString, "pace", "realtime | fast")) r.config.pace = *p;
  const Accelerogram rec = jobRecord(r.config.record, job, r);
  const Accelerogram ground = windowProblem(r.config, rec);
  r.config.online.progress = hooks.lines;
  r.run = runOnlineJob(r.config, ground, floor);
  r.config.online.progress = nullptr;
  if (!r.run.no_floor.empty()) r.warnings.push_back("no floor: " + r.run.no_floor);
  return r;
}

// ---- emulate ----

std::string EmulateRun::columnsCsv() const { return failure.empty() ? measuredTrialCsv(trial) : std::string(); }

std::vector<std::string> EmulateRun::write(const std::string& directory) const {
  const std::filesystem::path dir = outputDirectory(directory, config.output_directory);
  std::vector<std::string> written;
  put(dir, "measured.csv", measuredTrialCsv(trial), written);
  return written;
}

EmulateRun runEmulate(const Job& job, std::optional<std::uint64_t> noise_seed) {
  EmulateRun r;
  r.config = loadJob(job, &loadEmulateConfig, &parseEmulateConfig);
  if (noise_seed) r.config.emulation.seed = *noise_seed;
  std::vector<double> u_ff, x_ref;
  emulateDrive(r.config, u_ff, x_ref);
  try {
    r.trial = emulateTrial(r.config.table.params, u_ff, x_ref, r.config.emulation);
  } catch (const std::runtime_error& e) {
    r.failure = e.what();
  }
  return r;
}

// ---- periodic ----

std::string PeriodicJobRun::failure() const {
  std::string m =
      std::string("no periodic trajectory: ") + toString(run.status) + (run.message.empty() ? "" : ": " + run.message);
  // the diagnosis when the valve cannot supply the motion at all (docs/hybrid.md)
  const ValveFlowDemand demand = hybridFlowDemand(config.problem);
  if (config.problem.pressure_bounds && demand.exceeded())
    m += "; the excitation asks more oil than the valve passes: " + demand.report() +
         "; lower the excitation (excitation.w0 or Omega) or raise bounds.u_max or the table's Ps";
  return m;
}

std::string PeriodicJobRun::summaryJson() const { return periodicSummaryJson(*problem, run, config).dump(); }
std::string PeriodicJobRun::columnsCsv() const { return periodicTrajectoryCsv(*problem, run); }
std::string PeriodicJobRun::sweepCsv() const { return config.sweep ? periodicSweepCsv(sweep) : std::string(); }
std::string PeriodicJobRun::report() const { return formatPeriodicSummary(*problem, run); }

std::vector<std::string> PeriodicJobRun::write(const std::string& directory, bool plot) const {
  const std::filesystem::path dir = outputDirectory(directory, config.output_directory);
  std::vector<std::string> written;
  put(dir, "periodic.csv", periodicTrajectoryCsv(*problem, run), written);
  if (plot)
    figure(dir, "fig5.png", written, [&](const std::string& png) { return plotPeriodicFigure(png, *problem, run); });
  put(dir, "summary.json", periodicSummaryJson(*problem, run, config).dump(), written);
  if (config.sweep) {
    put(dir, "sweep.csv", periodicSweepCsv(sweep), written);
    if (plot)
      figure(dir, "sweep.png", written,
             [&](const std::string& png) { return plotPeriodicSweep(png, sweep, config.problem.u_max); });
  }
  return written;
}

PeriodicJobRun runPeriodic(const Job& job, const std::string& method, const Hooks& hooks) {
  PeriodicJobRun r;
  r.config = loadJob(job, &loadPeriodicConfig, &parsePeriodicConfig);
  if (const auto m = keyword(method, &periodicMethodFromString, "method", "newton, picard or optimum"))
    r.config.method = *m;
  r.problem = std::make_unique<const HybridPeriodicProblem>(r.config.problem);
  r.config.progress = hooks.lines;
  r.config.pronto.driver.progress = hooks.poll;
  r.run = solvePeriodic(*r.problem, r.config);
  if (r.config.sweep) {
    PeriodicSweepOptions so;
    so.periodic = r.config;
    so.periodic.progress = hooks.poll;  // one line per frequency, not per period
    so.progress = hooks.lines;
    r.sweep = runPeriodicSweep(r.config.problem, r.config.sweep->frequencies_hz, so);
  }
  r.config.progress = nullptr;
  r.config.pronto.driver.progress = nullptr;
  return r;
}

// ---- prepare ----

std::string PrepareRun::columnsCsv() const { return preparedMotionCsv(motion); }
std::string PrepareRun::spectraCsv() const { return spectrumCsv(motion.spectrum_a, &motion.spectrum_ac); }

std::vector<std::string> PrepareRun::write(const std::string& directory) const {
  const std::filesystem::path dir = outputDirectory(directory, ".");
  std::vector<std::string> written;
  put(dir, "motion.csv", columnsCsv(), written);
  put(dir, "spectra.csv", spectraCsv(), written);
  return written;
}

PrepareRun runPrepare(const Job& job) {
  PrepareRun r;
  r.config = loadJob(job, &loadPrepareConfig, &parsePrepareConfig);
  const std::string origin = job.path.empty() ? job.origin : job.path;
  if (!r.config.record) throw InputError(origin, 0, "record", "no record: a prepare job needs a record: block");
  Accelerogram rec = jobRecord(*r.config.record, job, r);
  if (r.config.solve_ends) {
    // what the solve plays: its window with the ground at rest around it (docs/config.md, ends)
    const std::array<double, 2> w = r.config.solve_window.value_or(std::array<double, 2>{rec.t0, rec.endTime()});
    try {
      rec = windowAtRest(rec, w[0], w[1], *r.config.solve_ends);
    } catch (const std::invalid_argument& err) {
      throw InputError(origin, 0, "record.window", err.what());
    }
  }
  try {
    r.motion = prepareMotion(rec, r.config);
  } catch (const std::invalid_argument& e) {
    throw InputError(origin, 0, "", e.what());
  }
  return r;
}

// ---- describe ----

Description runDescribe(const Job& job) {
  Description d;
  d.table = loadJob(job, &loadTableConfig, &parseTableConfig);
  d.summary = summarizeTable(d.table.params);
  return d;
}

}  // namespace shaketraj::python
