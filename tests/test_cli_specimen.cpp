// A specimen on the table in the CLI: the `specimen:` block of the jobs (solve, describe,
// identify, emulate), the extra result columns and summary entries, and its bad inputs
// (exit 2, the file, line and key named, nothing written).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "shaketraj/models/table_model.hpp"

using shaketraj::testing::slurp;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class CliSpecimen : public shaketraj::testing::CliTest {
 protected:
  // A solve job on the shipped synthetic record (2-4 s) with `specimen` as the block's text.
  fs::path job(const std::string& specimen, const std::string& extra = "") {
    const std::string src = SHAKETRAJ_SOURCE_DIR;
    const fs::path p = dir_ / "job.yaml";
    std::ofstream(p) << "table: " << src << "/data/table_a.yaml\n"
                     << (specimen.empty() ? "" : "specimen: " + specimen + "\n") << "record: {path: " << src
                     << "/data/synthetic_default.csv, units: g, window: [2, 4]}\n"
                     << "ends: {lead_in: 1, settle: 2}\n"
                     << "output: {directory: " << (dir_ / "out").string() << "}\n"
                     << extra;
    return p;
  }
  std::string header() const {
    const std::string csv = slurp(dir_ / "out" / "trajectory.csv");
    return csv.substr(0, csv.find('\n'));
  }
};

// A specimen block of kMaxSpecimenModes + 1 modes (1, 2, ... Hz).
std::string moreModesThanCompiled() {
  std::string b = "{modes: [";
  for (int i = 1; i <= shaketraj::kMaxSpecimenModes + 1; ++i)
    b += (i > 1 ? ", " : "") + std::string("{mass: 1, frequency: ") + std::to_string(i) + ", damping: 0}";
  return b + "]}";
}

constexpr const char* kTwoModes =
    "{name: frame, modes: [{mass: 1600, frequency: 3.0, damping: 0.02}, {mass: 400, frequency: 11.0, damping: 0.03}]}";

}  // namespace

TEST_F(CliSpecimen, SolveWritesTheModesTheBaseShearAndTheActuatorForce) {
  ASSERT_EQ(run("solve --no-plot " + job(kTwoModes).string()), 0) << out_ << err_;
  EXPECT_EQ(header(), "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table,y1,a1,y2,a2,base_shear");
  const std::string summary = slurp(dir_ / "out" / "summary.json");
  for (const char* key : {"\"specimen\"", "\"peak_base_shear\"", "\"peak_relative_displacement\"",
                          "\"peak_absolute_acceleration\"", "\"actuator\"", "\"capacity\"", "\"peak_force\""})
    EXPECT_TRUE(contains(summary, key)) << key;
  EXPECT_TRUE(contains(out_, "base shear peak")) << out_;
  EXPECT_TRUE(contains(out_, "mode 2")) << out_;
}

TEST_F(CliSpecimen, ZeroModesIsTheBareTable) {
  ASSERT_EQ(run("solve --no-plot " + job("").string()), 0) << err_;
  const std::string bare = slurp(dir_ / "out" / "trajectory.csv");
  ASSERT_EQ(run("solve --no-plot " + job("{modes: []}").string()), 0) << err_;
  EXPECT_EQ(slurp(dir_ / "out" / "trajectory.csv"), bare);
}

TEST_F(CliSpecimen, ASpecimenFileIsReadBesideTheJob) {
  std::ofstream(dir_ / "frame.yaml") << "modes:\n  - {mass: 900, frequency: 4.0, damping: 0.05}\n";
  ASSERT_EQ(run("solve --no-plot " + job("frame.yaml").string()), 0) << err_;
  EXPECT_EQ(header(), "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table,y1,a1,base_shear");
}

TEST_F(CliSpecimen, BadSpecimensAreErrorsNamingTheKeyAndWriteNothing) {
  struct Case {
    std::string block, key, what;
  };
  const std::vector<Case> cases = {
      {"{modes: [{mass: 0, frequency: 3, damping: 0.02}]}", "specimen.modes[0].mass", "positive modal mass"},
      {"{modes: [{mass: 100, frequency: -1, damping: 0.02}]}", "specimen.modes[0].frequency", "positive"},
      {"{modes: [{mass: 100, frequency: 3, damping: 1.0}]}", "specimen.modes[0].damping", "[0, 1)"},
      {"{modes: [{mass: 100, frequency: 3, damping: -0.1}]}", "specimen.modes[0].damping", "[0, 1)"},
      {"{modes: [{mass: 100, frequency: 3, damping: 0.02, stiffness: 5}]}", "stiffness", "unknown key"},
      {"{modes: [{mass: 100, frequency: 3}]}", "damping", ""},
      {"{mode: []}", "mode", "unknown key"},
      {"missing_specimen.yaml", "", "missing_specimen.yaml"},
      // 80 Hz needs 1.25 ms steps at 10 steps per period; the default step is 2 ms
      {"{modes: [{mass: 100, frequency: 80, damping: 0.02}]}", "specimen.modes[0].frequency", "at most 1.25 ms"},
      // one mode more than the build compiles the solvers for: the message names the setting
      {moreModesThanCompiled(), "specimen",
       "at most " + std::to_string(shaketraj::kMaxSpecimenModes) +
           ": configure the build with "
           "-DSHAKETRAJ_MAX_SPECIMEN_MODES=" +
           std::to_string(shaketraj::kMaxSpecimenModes + 1)},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run("solve " + job(c.block).string()), 2) << c.block << "\n" << out_ << err_;
    EXPECT_TRUE(contains(err_, c.key)) << c.block << ": " << err_;
    EXPECT_TRUE(contains(err_, c.what)) << c.block << ": " << err_;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.block;
  }
  // a finer step resolves the 80 Hz mode
  EXPECT_EQ(run("solve --no-plot " + job("{modes: [{mass: 100, frequency: 80, damping: 0.02}]}",
                                         "solver: {discretization: {step: 1.0e-3}}\n")
                                         .string()),
            0)
      << err_;
}

TEST_F(CliSpecimen, DescribeGivesTheCoupledModesAndTheAntiResonances) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  ASSERT_EQ(run("describe " + src + "/data/table_a.yaml --specimen " + src + "/data/specimen/two_modes.yaml"), 0)
      << err_;
  EXPECT_TRUE(contains(out_, "Coupled modes of table and specimen")) << out_;
  EXPECT_TRUE(contains(out_, "Anti-resonances")) << out_;
  EXPECT_TRUE(contains(out_, "mode 2")) << out_;
  // a job file gives its table and specimen
  const std::string direct = out_;
  ASSERT_EQ(run("describe " + src + "/data/specimen/elcentro.yaml"), 0) << err_;
  EXPECT_TRUE(contains(out_, "Anti-resonances")) << out_;
}

TEST_F(CliSpecimen, IdentifyRefusesAModeTheSpecimenDoesNotHave) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  std::ofstream(dir_ / "measured.csv") << "t,u,x,a,dP\n0,0,0,0,0\n0.001,0,0,0,0\n";
  std::ofstream(dir_ / "id.yaml") << "table: " << src << "/data/table_a.yaml\n"
                                  << "specimen: {modes: [{mass: 800, frequency: 6, damping: 0.04}]}\n"
                                  << "measured: {path: " << (dir_ / "measured.csv").string() << "}\n"
                                  << "estimate: [mode2.mass]\n"
                                  << "output: {directory: " << (dir_ / "out").string() << "}\n";
  EXPECT_EQ(run("identify " + (dir_ / "id.yaml").string()), 2) << err_;
  EXPECT_TRUE(contains(err_, "mode2.mass")) << err_;
  EXPECT_TRUE(contains(err_, "1 mode")) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}
