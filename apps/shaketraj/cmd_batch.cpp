// shaketraj batch <suite.yaml>: the check of many records on one table, a thread per
// record, resumable, one suite.csv; --index N runs one record (a SLURM array task).
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "commands.hpp"
#include "runners/batch.hpp"

namespace shaketraj::cli {

void registerBatch(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("batch", "Check a suite of records on one table (threads, resumable, suite.csv)");
  struct Args {
    std::string config, output_dir;
    int threads = -1;
    long index = -1;
    bool collect = false, force = false, list = false, plots = false, no_search = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("suite", args->config, "YAML suite: a check job with records: (a list or a folder)")->required();
  cmd->add_option("-o,--output-dir", args->output_dir, "Override output.directory");
  cmd->add_option("-j,--threads", args->threads, "Worker threads (0: one per core; default: batch.threads)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--index", args->index,
                  "Run only record N (0-based), e.g. --index $SLURM_ARRAY_TASK_ID; suite.csv is not written")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--collect", args->collect, "Run nothing: write suite.csv from the finished records");
  cmd->add_flag("--force", args->force, "Recompute records that are already done");
  cmd->add_flag("--list", args->list, "Print the records with their indices and stop");
  cmd->add_flag("--plots", args->plots, "Write each record's spectra.png");
  cmd->add_flag("--no-scale-search", args->no_search, "Only the verdict at the configured scale");
  cmd->callback([args, &exit_code]() {
    SuiteConfig suite = loadSuiteConfig(args->config);
    if (!args->output_dir.empty()) {
      for (SuiteEntry& e : suite.entries) e.config.job.output_directory = args->output_dir + "/" + e.name;
      suite.output_directory = args->output_dir;
    }
    if (args->plots) suite.batch.plots = true;
    if (args->no_search)
      for (SuiteEntry& e : suite.entries) e.config.check.scale.enabled = false;
    if (args->list) {
      for (const SuiteEntry& e : suite.entries)
        std::printf("%zu\t%s\t%s\n", e.index, e.name.c_str(), e.config.job.record.path.c_str());
      std::printf("# %zu records: a SLURM array job runs them with --array=0-%zu and --index $SLURM_ARRAY_TASK_ID\n",
                  suite.entries.size(), suite.entries.empty() ? 0 : suite.entries.size() - 1);
      exit_code = kOk;
      return;
    }
    SuiteRunOptions run;
    if (args->index >= 0) run.index = static_cast<std::size_t>(args->index);
    if (args->threads >= 0) run.threads = args->threads;
    run.collect_only = args->collect;
    run.force = args->force;
    run.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const SuiteReport rep = runSuite(suite, run);
    std::printf("%s\n", suiteTableHeader().c_str());
    for (const SuiteRow& r : rep.rows) std::printf("%s\n", suiteTableLine(r).c_str());
    std::printf("records     %zu computed, %zu done before, %zu pending; %zu solver failures, %zu input errors\n",
                rep.computed, rep.reused, rep.pending, rep.failed, rep.input_errors);
    std::printf("threads     %d; wall %.2f s; sum of record times %.2f s\n", rep.threads, rep.wall_s, rep.cpu_sum_s);
    if (rep.wrote_suite_csv) std::printf("wrote       %s/suite.csv\n", suite.output_directory.c_str());
    exit_code = rep.input_errors ? kBadInput : rep.failed ? kNumericalFailure : kOk;
  });
}

}  // namespace shaketraj::cli
