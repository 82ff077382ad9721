// shaketraj identify <job.yaml>: a measured trial in, a calibrated table out
// (docs/identification.md): identified.yaml, summary.json, fit.csv, fit.png.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/identify_output.hpp"

namespace shaketraj::cli {

void registerIdentify(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("identify", "Calibrate the table model from a measured trial");
  struct Args {
    std::string config, output_dir, measured;
    bool quiet = false, no_plot = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("config", args->config, "YAML job: table, measured, estimate, bounds, weights, fit, output")
      ->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_option("--measured", args->measured, "Override measured.path (relative to the working directory)");
  cmd->add_flag("-q,--quiet", args->quiet, "No per-iteration progress on stderr");
  cmd->add_flag("--no-plot", args->no_plot, "Skip fit.png");
  cmd->callback([args, &exit_code]() {
    IdentifyConfig config = loadIdentifyConfig(args->config);
    if (!args->output_dir.empty()) config.output_directory = args->output_dir;
    if (!args->measured.empty()) config.measured.path = args->measured;
    const MeasuredTrial trial = loadMeasuredTrial(config);
    std::fprintf(stderr, "identify: %zu samples at %.6g s from %s, table %s, %zu unknowns\n", trial.size(), trial.dt,
                 config.measured.path.c_str(), config.table.name.empty() ? "(unnamed)" : config.table.name.c_str(),
                 config.unknowns.size());
    if (!args->quiet) config.options.progress = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
    IdentificationResult result;
    try {
      result = identifyTable(config.table.params, trial, config.unknowns, config.options);
    } catch (const std::invalid_argument& e) {
      throw InputError(config.source, 0, "", e.what());
    }
    const IdentificationSummary& s = result.summary;

    const std::filesystem::path dir(config.output_directory);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the output directory '" + dir.string() + "': " + ec.message());
    const std::string yaml = (dir / "identified.yaml").string(), json = (dir / "summary.json").string(),
                      csv = (dir / "fit.csv").string(), png = (dir / "fit.png").string();
    writeFileAtomically(csv, identifyFitCsv(trial, result));
    const bool plotted = !args->no_plot && plotIdentificationFit(png, trial, result);
    const std::string specimen_yaml = (dir / "identified_specimen.yaml").string();
    const std::string specimen_text = identifiedSpecimenYaml(config, result);
    if (s.converged()) {
      writeFileAtomically(yaml, identifiedTableYaml(config, result));
      if (!specimen_text.empty()) writeFileAtomically(specimen_yaml, specimen_text);
    }
    if (!s.converged() || specimen_text.empty()) {
      // a failed fit leaves no table or specimen behind, not even an earlier run's
      if (!s.converged()) std::filesystem::remove(yaml, ec);
      std::filesystem::remove(specimen_yaml, ec);
    }
    writeFileAtomically(json, identifySummaryJson(config, trial, result).dump());

    std::fputs(s.fullReport().c_str(), stdout);
    if (s.converged()) std::printf("wrote       %s\n", yaml.c_str());
    if (s.converged() && !specimen_text.empty()) std::printf("wrote       %s\n", specimen_yaml.c_str());
    std::printf("wrote       %s\n", json.c_str());
    std::printf("wrote       %s\n", csv.c_str());
    if (plotted)
      std::printf("wrote       %s\n", png.c_str());
    else if (!args->no_plot)
      std::printf("no figure   (gnuplot is not available)\n");
    for (const FitEstimate& e : s.estimates)
      if (!e.identifiable && !e.at_bound)
        std::fprintf(stderr, "shaketraj: warning: '%s' is not identifiable from this trial: %s\n", e.name.c_str(),
                     e.note.c_str());
    for (const ChannelFit& c : s.channels)
      if (c.fitted && !c.residual_white)
        std::fprintf(stderr,
                     "shaketraj: warning: the residual of channel '%s' is not white (lag-one autocorrelation %.3f): "
                     "the model misses something the trial shows, and the standard errors are too small\n",
                     toString(c.channel), c.residual_autocorrelation);
    if (!s.converged()) {
      std::string why = s.message;
      for (const FitEstimate& e : s.estimates)
        if (e.at_bound) why += "; '" + e.name + "' is " + e.note + " (widen bounds." + e.name + " or leave it out)";
      std::fprintf(stderr, "shaketraj: numerical failure: identify: %s: %s; no identified.yaml written\n",
                   toString(s.status), why.c_str());
      exit_code = kNumericalFailure;
      return;
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
