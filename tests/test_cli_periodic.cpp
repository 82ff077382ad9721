// shaketraj periodic: the Example II job end to end (files, summary.json keys, exit codes).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using shaketraj::testing::slurp;

namespace {

// The CLI runs from the project root, where the shipped job's paths are written from.
class CliPeriodic : public shaketraj::testing::CliTest {
 protected:
  int run(const std::string& args) { return CliTest::run(args, SHAKETRAJ_SOURCE_DIR); }
};

}  // namespace

TEST_F(CliPeriodic, WritesThePeriodTheSummaryAndFig5) {
  // The shipped job with a looser tolerance, to keep the test short.
  const fs::path cfg = dir_ / "job.yaml";
  std::ofstream(cfg) << slurp(fs::path(SHAKETRAJ_SOURCE_DIR) / "data/hybrid.yaml")
                     << "solver: {discretization: {step: 1.0e-3}}\n";  // the shared solver block parses too
  std::string text = slurp(cfg);
  const std::string from = "tolerance: 1.0e-8", to = "tolerance: 1.0e-6";
  text.replace(text.find(from), from.size(), to);
  std::ofstream(cfg) << text;
  const fs::path out = dir_ / "res";
  ASSERT_EQ(run("periodic " + cfg.string() + " -o " + out.string()), 0) << err_ << out_;
  EXPECT_NE(err_.find("periodic: newton iter 0"), std::string::npos) << err_;
  const std::string csv = slurp(out / "periodic.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x_table,v_table,dP_d,dP,sP,u,dP_first,sP_first,u_first");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 400);  // 0.5 s at 1 ms
  const std::string json = slurp(out / "summary.json");
  for (const char* key :
       {"\"status\": \"converged\"", "\"method\": \"newton\"", "\"initial_condition\"", "\"running_cost\"",
        "\"pronto_solves\"", "\"time_s\"", "\"fixed_point\"", "\"evaluations\"", "\"contraction_estimate\""})
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  // The common fields of the fixed point: its running cost is eq. 17 less the terminal
  // term, each period-map evaluation one PRONTO solve, the periodicity its last residual.
  const auto j = nlohmann::json::parse(json);
  const auto& fp = j.at("fixed_point");
  EXPECT_EQ(j.at("running_cost").get<double>(), fp.at("running_cost").get<double>());
  EXPECT_LT(fp.at("running_cost").get<double>(), fp.at("objective").get<double>());
  EXPECT_EQ(j.at("pronto_solves").get<int>(), fp.at("evaluations").get<int>());
  EXPECT_EQ(j.at("periodicity").get<double>(), fp.at("residual").get<double>());
  EXPECT_EQ(j.count("optimum"), 0u);
  EXPECT_NE(out_.find("periodic x0"), std::string::npos) << out_;
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(out / "fig5.png"));
  }
}

TEST_F(CliPeriodic, OptimumReportsTheFixedPointAndTheDifference) {
  // The shipped job as the periodic optimum (-m overrides the method), started near the
  // fixed point with looser tolerances, to keep the test short.
  const fs::path cfg = dir_ / "job.yaml";
  std::string text = slurp(fs::path(SHAKETRAJ_SOURCE_DIR) / "data/hybrid.yaml");
  const std::string from = "tolerance: 1.0e-8, initial: [2.0e5, 0.0]",
                    to = "tolerance: 1.0e-6, stationarity_tolerance: 1.0e-3, initial: [-3.9e4, -770.0]";
  ASSERT_NE(text.find(from), std::string::npos) << text;
  text.replace(text.find(from), from.size(), to);
  text.replace(text.find("method: newton"), 14, "method: optimum");  // the key given with its method
  std::ofstream(cfg) << text;
  const fs::path out = dir_ / "res";
  ASSERT_EQ(run("periodic " + cfg.string() + " -m optimum --no-plot -o " + out.string()), 0) << err_ << out_;
  EXPECT_NE(err_.find("periodic: optimum iter 0"), std::string::npos) << err_;
  EXPECT_NE(err_.find("periodic: newton iter 0"), std::string::npos) << err_;  // the fixed point compared with
  const std::string json = slurp(out / "summary.json");
  for (const char* key : {"\"status\": \"converged\"", "\"method\": \"optimum\"", "\"initial_condition\"",
                          "\"running_cost\"", "\"pronto_solves\"", "\"time_s\"", "\"stationarity\"", "\"fixed_point\"",
                          "\"optimum\"", "\"difference\"", "\"running_cost_relative\""})
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  // The common fields cover the whole run, the fixed point it starts from included; the
  // optimum's running cost is never above the fixed point's (its period is feasible).
  const auto j = nlohmann::json::parse(json);
  const auto &fp = j.at("fixed_point"), &opt = j.at("optimum");
  EXPECT_EQ(j.at("pronto_solves").get<int>(), fp.at("evaluations").get<int>() + opt.at("iterations").get<int>());
  EXPECT_EQ(j.at("pronto_iterations").get<int>(),
            fp.at("pronto_iterations").get<int>() + opt.at("pronto_iterations").get<int>());
  EXPECT_EQ(j.at("running_cost").get<double>(), opt.at("running_cost").get<double>());
  EXPECT_LE(j.at("running_cost").get<double>(), fp.at("running_cost").get<double>());
  EXPECT_GE(j.at("time_s").get<double>(), opt.at("time_s").get<double>() + fp.at("time_s").get<double>());
  EXPECT_NE(out_.find("fixed point newton"), std::string::npos) << out_;
  EXPECT_NE(out_.find("difference"), std::string::npos) << out_;
  const std::string csv = slurp(out / "periodic.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 400);
}

TEST_F(CliPeriodic, BadConfigExitsWithTwoAndWritesNothing) {
  const fs::path cfg = dir_ / "bad.yaml";
  std::ofstream(cfg) << "table: data/table_a.yaml\nperiodic: {method: secant}\noutput: {directory: "
                     << (dir_ / "res").string() << "}\n";
  EXPECT_EQ(run("periodic " + cfg.string()), 2);
  EXPECT_NE(err_.find("periodic.method"), std::string::npos) << err_;
  EXPECT_NE(err_.find("bad.yaml:2"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "res"));
  EXPECT_EQ(run("periodic " + (dir_ / "missing.yaml").string()), 2);
}
