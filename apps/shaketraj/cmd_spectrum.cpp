// shaketraj spectrum <record>: elastic response spectrum as CSV, and a PNG plot if gnuplot is there.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/plot.hpp"
#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/io/spectrum_plot.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj::cli {

void registerSpectrum(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("spectrum", "Pseudo-acceleration response spectrum (Nigam-Jennings), CSV + PNG");
  struct Args {
    RecordArgs record;
    std::string output, plot;
    bool no_plot = false;
    std::optional<double> damping, period_min, period_max;
    std::optional<int> count;
  };
  auto args = std::make_shared<Args>();
  args->record.add(cmd);
  cmd->add_option("-o,--output", args->output, "CSV of period_s, psa_m_s2, psv_m_s, sd_m (default: standard output)");
  cmd->add_option("--plot", args->plot,
                  "PNG plot, PSA in m/s^2 as the CSV (default: the CSV name with .png; without -o, the record's "
                  "name with .spectrum.png beside it; needs gnuplot)");
  cmd->add_flag("--no-plot", args->no_plot, "Write no PNG");
  cmd->add_option("--damping", args->damping, "damping ratio (default 0.05)");
  cmd->add_option("--period-min", args->period_min, "shortest period [s] (default 0.02)");
  cmd->add_option("--period-max", args->period_max, "longest period [s] (default 10)");
  cmd->add_option("--count", args->count, "number of log-spaced periods (default 200)");
  cmd->callback([args, &exit_code]() {
    const PrepareConfig config = args->record.config.empty() ? PrepareConfig{} : loadPrepareConfig(args->record.config);
    const Accelerogram rec = readRecord(args->record.spec(config.record));
    warnAboutUnits(rec);
    ResponseSpectrumOptions o = config.spectrum;
    if (args->damping) o.damping = *args->damping;
    if (args->period_min) o.period_min = *args->period_min;
    if (args->period_max) o.period_max = *args->period_max;
    if (args->count) o.count = *args->count;
    if (!(o.damping >= 0.0 && o.damping < 1.0)) throw InputError("", 0, "--damping", "must be in [0, 1)");
    if (!(o.period_min > 0.0) || !(o.period_max >= o.period_min) || o.count < 1)
      throw InputError("", 0, "--period-min/--period-max/--count", "need 0 < period_min <= period_max, count >= 1");
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    const ResponseSpectrum s = responseSpectrum(rec, o);
    const std::string csv = spectrumCsv(s);
    if (args->output.empty()) {
      std::fputs(csv.c_str(), stdout);
    } else {
      writeFileAtomically(args->output, csv);
      std::fprintf(stderr, "wrote %s\n", args->output.c_str());
    }
    if (args->no_plot) {
      exit_code = kOk;
      return;
    }
    // The PNG: --plot; else beside the CSV; else beside the record.
    namespace fs = std::filesystem;
    fs::path png = args->plot;
    if (png.empty()) {
      if (!args->output.empty()) {
        png = fs::path(args->output).replace_extension(".png");
      } else {
        png = fs::path(rec.source).replace_extension(".spectrum.png");
      }
    }
    const fs::path dir = png.parent_path().empty() ? fs::path(".") : png.parent_path();
    std::string why_not;
    if (!gnuplotAvailable())
      why_not = "gnuplot is not on the PATH";
    else if (::access(dir.c_str(), W_OK) != 0)
      why_not = "cannot write in '" + dir.string() + "'; give --plot FILE";
    if (why_not.empty()) {
      const SpectrumFigure fig = spectrumFigure(s, rec.source);
      if (plotLinesPng(png.string(), {fig.series}, fig.options))
        std::fprintf(stderr, "wrote %s\n", png.string().c_str());
      else
        why_not = "gnuplot failed";
    }
    if (!why_not.empty()) std::fprintf(stderr, "note: no plot written (%s)\n", why_not.c_str());
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
