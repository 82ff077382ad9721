// shaketraj describe <table.yaml>: parameters and derived quantities of a table.
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/models/table_summary.hpp"

namespace shaketraj::cli {

void registerDescribe(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("describe", "Parameters and derived quantities of a table (oil column, capacities)");
  auto path = std::make_shared<std::string>();
  cmd->add_option("table", *path, "table YAML file (keys: the model symbols of docs/models.md, SI units)")->required();
  cmd->callback([path, &exit_code]() {
    const TableConfig t = loadTableConfig(*path);
    const TableSummary s = summarizeTable(t.params);
    std::fputs(formatTableSummary(t.params, s, t.name).c_str(), stdout);
    exit_code = kOk;
  });
}

}  // namespace shaketraj::cli
