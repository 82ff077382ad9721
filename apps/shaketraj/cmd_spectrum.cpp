// shaketraj spectrum <record>: elastic response spectrum as CSV, and a PNG plot if gnuplot is there.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/plot.hpp"
#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj::cli {

void registerSpectrum(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("spectrum", "Pseudo-acceleration response spectrum (Nigam-Jennings), CSV + PNG");
  struct Args {
    RecordArgs record;
    std::string output, plot;
    std::optional<double> damping, period_min, period_max;
    std::optional<int> count;
  };
  auto args = std::make_shared<Args>();
  args->record.add(cmd);
  cmd->add_option("-o,--output", args->output, "CSV of period_s, psa, psv, sd (default: standard output)");
  cmd->add_option("--plot", args->plot, "PNG plot (default: the CSV name with .png; needs gnuplot)");
  cmd->add_option("--damping", args->damping, "damping ratio (default 0.05)");
  cmd->add_option("--period-min", args->period_min, "shortest period [s] (default 0.02)");
  cmd->add_option("--period-max", args->period_max, "longest period [s] (default 10)");
  cmd->add_option("--count", args->count, "number of log-spaced periods (default 200)");
  cmd->callback([args, &exit_code]() {
    const PrepareConfig config = args->record.config.empty() ? PrepareConfig{} : loadPrepareConfig(args->record.config);
    const Accelerogram rec = readRecord(args->record.spec(config.record));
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
    std::string png = args->plot;
    if (png.empty() && !args->output.empty()) {
      const std::size_t dot = args->output.find_last_of('.');
      const std::size_t slash = args->output.find_last_of('/');
      png = (dot != std::string::npos && (slash == std::string::npos || dot > slash) ? args->output.substr(0, dot)
                                                                                     : args->output) +
            ".png";
    }
    if (!png.empty()) {
      PlotOptions po;
      po.title = "Pseudo-acceleration spectrum, " + std::to_string(static_cast<int>(100 * o.damping + 0.5)) +
                 "% damping: " + rec.source;
      po.xlabel = "period [s]";
      po.ylabel = "PSA [g]";
      po.log_x = true;
      PlotSeries ps{"PSA", s.period, s.psa};
      for (double& y : ps.y) y /= kStandardGravity;
      if (plotLinesPng(png, {ps}, po))
        std::fprintf(stderr, "wrote %s\n", png.c_str());
      else
        std::fprintf(stderr, "note: no plot written (gnuplot not available or failed)\n");
    }
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
