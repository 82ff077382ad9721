// shaketraj prepare <record>: consistent table motion (paper eq. 13) and its summary.
#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "record_args.hpp"
#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/signal/prepare.hpp"

namespace shaketraj::cli {

void registerPrepare(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("prepare", "Consistent position/velocity of a record (paper eq. 13), with limits");
  struct Args {
    RecordArgs record;
    std::string output, spectra;
  };
  auto args = std::make_shared<Args>();
  args->record.add(cmd);
  cmd->add_option("-o,--output", args->output, "CSV of t, a, a_c, v_d, x_d (SI units); written atomically");
  cmd->add_option("--spectra", args->spectra, "CSV of period_s, psa_a, psa_ac (m/s^2); written atomically");
  cmd->callback([args, &exit_code]() {
    const PrepareConfig config = args->record.config.empty() ? PrepareConfig{} : loadPrepareConfig(args->record.config);
    Accelerogram rec = readRecord(args->record.spec(config.record));
    warnAboutUnits(rec);
    if (rec.size() < 2) throw InputError(rec.source, 0, "", "the record needs at least two samples");
    if (config.solve_ends && args->record.window.empty()) {
      // What the solve plays: its window with the ground at rest around it (docs/config.md, ends).
      const std::array<double, 2> w = config.solve_window.value_or(std::array<double, 2>{rec.t0, rec.endTime()});
      const RestEnds& e = *config.solve_ends;
      try {
        rec = windowAtRest(rec, w[0], w[1], e);
      } catch (const std::invalid_argument& err) {
        throw InputError(args->record.config, 0, "record.window", err.what());
      }
      std::fprintf(stderr,
                   "note: %s is a solve job: eq. 13 runs on what the solve plays, its window [%g, %g] s with %g s of "
                   "ground at rest before and %g s after (ends; --window restricts the record instead)\n",
                   args->record.config.c_str(), w[0], w[1], e.lead_in, e.settle);
    }
    PreparedMotion p;
    try {
      p = prepareMotion(rec, config);
    } catch (const std::invalid_argument& e) {
      throw InputError(args->record.config, 0, "", e.what());
    }
    if (!args->output.empty()) writeFileAtomically(args->output, preparedMotionCsv(p));
    if (!args->spectra.empty()) writeFileAtomically(args->spectra, spectrumCsv(p.spectrum_a, &p.spectrum_ac));
    std::fputs(formatPrepareSummary(p).c_str(), stdout);
    for (const std::string* f : {&args->output, &args->spectra})
      if (!f->empty()) std::printf("wrote      %s\n", f->c_str());
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
