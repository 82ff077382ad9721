// shaketraj describe <table.yaml | job.yaml> [--specimen specimen.yaml]: parameters and
// derived quantities of a table, and with a specimen the coupled modes and anti-resonances.
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/models/table_summary.hpp"

namespace shaketraj::cli {

void registerDescribe(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "describe",
      "Parameters and derived quantities of a table (oil column, capacities); with a specimen its coupled modes and "
      "anti-resonances");
  auto path = std::make_shared<std::string>();
  auto specimen = std::make_shared<std::string>();
  cmd->add_option("table", *path,
                  "table YAML file (keys: the model symbols of docs/models.md, SI units), or a job file (its table: "
                  "and specimen: blocks)")
      ->required();
  cmd->add_option("--specimen", *specimen, "specimen YAML file {modes: [{mass:, frequency:, damping:}, ...]}");
  cmd->callback([path, specimen, &exit_code]() {
    TableConfig t = loadTableOfFile(*path);
    if (!specimen->empty()) {
      const SpecimenConfig sc = loadSpecimenConfig(*specimen);
      t.params.specimen = sc.params;
      t.specimen_name = sc.name;
    }
    const TableSummary s = summarizeTable(t.params);
    std::fputs(formatTableSummary(t.params, s, t.name, t.specimen_name).c_str(), stdout);
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
