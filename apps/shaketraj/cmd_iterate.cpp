// shaketraj iterate <job.yaml>: the next drive from a trial (docs/iteration.md): the solve
// job's blocks, the played drive and the measured trial in; the next trajectory.csv, drive
// files and summary.json out.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/identify_output.hpp"
#include "shaketraj/io/iterate_config.hpp"
#include "shaketraj/io/iterate_output.hpp"
#include "shaketraj/io/seismic_output.hpp"

namespace shaketraj::cli {

void registerIterate(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("iterate", "The next drive from a trial: the played drive and its measured response");
  struct Args {
    std::string config, output_dir;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config,
                  "YAML job: the solve job's blocks (table, record, prepare, weights, bounds, solver, output), "
                  "drive, measured, iteration")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_flag("-q,--quiet", args->quiet, "No per-iteration progress on stderr");
  cmd->callback([args, &exit_code]() {
    IterateConfig config = loadIterateConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    DriveSignal played;
    const MeasuredTrial trial = loadIterateTrial(config, played);
    const Accelerogram rec = readRecord(config.record);
    warnAboutUnits(rec);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    const Accelerogram ground = windowProblem(config, rec);
    std::unique_ptr<ConsistentMotion> motion;
    try {
      motion = std::make_unique<ConsistentMotion>(ground, config.motion);
    } catch (const std::invalid_argument& e) {
      throw InputError(config.origin, 0, "prepare", e.what());
    }
    std::fprintf(stderr, "iterate (%s): %zu samples at %.6g s from %s, drive %s, table %s\n",
                 toString(config.iteration.method), trial.size(), trial.dt, config.measured.path.c_str(),
                 config.drive_path.c_str(), config.table.name.empty() ? "(unnamed)" : config.table.name.c_str());
    if (!args->quiet)
      config.iteration.solver.driver.progress = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
    DriveIterationResult result;
    try {
      result = iterateDrive(*motion, config.problem, trial, config.iteration);
    } catch (const std::invalid_argument& e) {
      throw InputError(config.origin, 0, "", e.what());
    }

    const std::filesystem::path dir(config.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string csv = (dir / "trajectory.csv").string(), json = (dir / "summary.json").string();
    const std::vector<std::string> drive_files = {(dir / "drive.csv").string(), (dir / "drive.f64").string(),
                                                  (dir / "drive.json").string()};
    const std::string identified = (dir / "identified.yaml").string(),
                      identified_specimen = (dir / "identified_specimen.yaml").string();
    const bool fitted = result.identification && result.identification->summary.converged();
    const std::string specimen_text =
        fitted ? identifiedSpecimenYaml(config.identifyJob(), *result.identification) : std::string();
    if (fitted) writeFileAtomically(identified, identifiedTableYaml(config.identifyJob(), *result.identification));
    if (!specimen_text.empty()) writeFileAtomically(identified_specimen, specimen_text);
    // identified*.yaml are this run's fitted table and specimen or nothing, never an earlier run's
    if (!fitted) std::filesystem::remove(identified, ec);
    if (specimen_text.empty()) std::filesystem::remove(identified_specimen, ec);
    if (result.converged()) {
      writeFileAtomically(csv, seismicTrajectoryCsv(result.next, result.t0));
      writeDriveFiles(nextDrive(result, played), drive_files[0], drive_files[1], drive_files[2]);
    } else {
      // a failed step leaves no next drive behind, not even an earlier run's
      for (const std::string& f : drive_files) std::filesystem::remove(f, ec);
      std::filesystem::remove(csv, ec);
    }
    writeFileAtomically(json, iterateSummaryJson(result, config, trial).dump());

    std::fputs(result.fullReport().c_str(), stdout);
    if (fitted) std::printf("wrote       %s\n", identified.c_str());
    if (!specimen_text.empty()) std::printf("wrote       %s\n", identified_specimen.c_str());
    if (result.converged()) {
      std::printf("wrote       %s\n", csv.c_str());
      for (const std::string& f : drive_files) std::printf("wrote       %s\n", f.c_str());
    }
    std::printf("wrote       %s\n", json.c_str());
    if (result.identification && !fitted) {
      const IdentificationSummary& is = result.identification->summary;
      std::fprintf(stderr,
                   "shaketraj: numerical failure: iterate: the identification stopped with %s%s%s; no drive "
                   "written (see iteration.identify, docs/identification.md)\n",
                   toString(is.status), is.message.empty() ? "" : ": ", is.message.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    if (!result.converged()) {
      std::fprintf(stderr,
                   "shaketraj: numerical failure: iterate: %s stopped without converging: %s%s%s; no drive written\n",
                   result.solver.solver.c_str(), toString(result.solver.status),
                   result.solver.message.empty() ? "" : ": ", result.solver.message.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
