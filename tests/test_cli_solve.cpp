// `shaketraj solve`: the result files, the progress log, exit codes, and nothing written
// on bad input.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "shaketraj/io/drive_file.hpp"

using shaketraj::CommandUnit;
using shaketraj::DriveSignal;
using shaketraj::readDriveFile;
using shaketraj::testing::slurp;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::size_t nthComma(const std::string& s, int n) {
  std::size_t p = 0;
  for (int i = 0; i < n; ++i) p = s.find(',', p) + 1;
  return p - 1;
}

class CliSolve : public shaketraj::testing::CliTest {
 protected:
  // A job on the shipped synthetic record and table, with `extra` appended.
  fs::path job(const std::string& extra) {
    const std::string src = SHAKETRAJ_SOURCE_DIR;
    const fs::path p = dir_ / "job.yaml";
    std::ofstream(p) << "table: " << src << "/data/table_a.yaml\n"
                     << "record: {path: " << src << "/data/synthetic_default.csv, units: g, window: [2, 4]}\n"
                     << "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
                     << "output: {directory: " << (dir_ / "out").string() << "}\n"
                     << extra;
    return p;
  }
  std::vector<std::string> outputs() const {
    std::vector<std::string> f;
    if (!fs::exists(dir_ / "out")) return f;
    for (const auto& e : fs::directory_iterator(dir_ / "out")) f.push_back(e.path().filename().string());
    std::sort(f.begin(), f.end());
    return f;
  }
};

}  // namespace

TEST_F(CliSolve, WritesTrajectorySummaryFigureAndDriveFiles) {
  ASSERT_EQ(run("solve " + job("drive: {rate: 1024}\n").string()), 0) << out_ << err_;
  // One progress line per iteration on stderr, and the summary on stdout.
  EXPECT_TRUE(contains(err_, "pronto: iter   1")) << err_;
  EXPECT_TRUE(contains(out_, "status      converged")) << out_;
  std::vector<std::string> expected = {"drive.csv", "drive.f64", "drive.json", "summary.json", "trajectory.csv"};
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) expected.insert(expected.begin() + 3, "fig3.png");
  EXPECT_EQ(outputs(), expected) << "no temporaries left behind";

  const std::string csv = slurp(dir_ / "out" / "trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table");
  // The window [2, 4] s with the default 2 s of lead-in and 12 s of settle: [0, 16] s.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8001) << "16 s on the 2 ms grid";
  EXPECT_EQ(csv.substr(csv.find('\n') + 1, 2), "0,") << "time is record time: the lead-in starts at 0 s";

  const std::string js = slurp(dir_ / "out" / "summary.json");
  for (const char* key :
       {"\"status\": \"converged\"", "\"objective\":", "\"evaluations\":", "\"time_s\":", "\"rms_accel_error\":",
        "\"max_accel_error\":", "\"rms_position_error\":", "\"max_abs_u\":", "\"active_constraints\":",
        "\"window\": [2, 4]", "\"span\": [0, 16]", "\"errors_over\": [2, 4]"})
    EXPECT_TRUE(contains(js, key)) << key << "\n" << js;
  // The drive file: 16 s at 1024 Hz from record time 0 s, u equal to the trajectory's.
  const DriveSignal d = readDriveFile((dir_ / "out" / "drive.json").string());
  EXPECT_EQ(d.size(), 16385u);
  EXPECT_EQ(d.t0, 0.0);
  EXPECT_EQ(d.rate_hz, 1024.0);
  const std::string row1 = csv.substr(csv.find('\n') + 1);
  EXPECT_NEAR(d.u[0], std::stod(row1.substr(nthComma(row1, 9) + 1)), 1e-12);
  // The command in volts, +-10 V = +-u_max of table A (1.5 mm); the references are the
  // desired motion (x_d, v_d, a_desired of the trajectory), not the achieved one.
  EXPECT_EQ(d.scaling.unit, CommandUnit::Volt);
  EXPECT_NEAR(d.command[0], 10.0 * d.u[0] / 1.5e-3, 1e-12);
  // Row k of trajectory.csv (2 ms grid from 0 s); column n.
  auto cell = [&](std::size_t k, int n) {
    std::size_t p = csv.find('\n');
    for (std::size_t i = 0; i < k; ++i) p = csv.find('\n', p + 1);
    const std::string row = csv.substr(p + 1, csv.find('\n', p + 1) - p - 1);
    return std::stod(row.substr(nthComma(row, n) + 1));
  };
  constexpr double kDigits = 1e-9;  // trajectory.csv has 10 significant digits
  // Drive sample 3072 is t = 3 s, row 1500 of the trajectory.
  EXPECT_NEAR(d.x_ref[3072], cell(1500, 1), kDigits * std::abs(cell(1500, 1)));
  EXPECT_NEAR(d.v_ref[3072], cell(1500, 2), kDigits * std::abs(cell(1500, 2)));
  EXPECT_NEAR(d.a_ref[3072], cell(1500, 10), kDigits * std::abs(cell(1500, 10)));
  EXPECT_GT(std::abs(d.x_ref[3072] - cell(1500, 5)), 100 * kDigits * std::abs(cell(1500, 1)))
      << "x_ref is the desired x_d, not the achieved x";
  const std::string dcsv = slurp(dir_ / "out" / "drive.csv");
  EXPECT_EQ(dcsv.substr(0, dcsv.find('\n')), "t_s,command_V,u_m,x_ref_m,v_ref_m_s,a_ref_m_s2");
  EXPECT_TRUE(contains(slurp(dir_ / "out" / "drive.json"), "\"unit\": \"V\"")) << slurp(dir_ / "out" / "drive.json");
  // Result files are readable like any other file (not mkstemp's 0600).
  const auto perms = fs::status(dir_ / "out" / "summary.json").permissions();
  EXPECT_NE(perms & fs::perms::others_read, fs::perms::none);
}

TEST_F(CliSolve, OutputDirectoryOverrideAndQuiet) {
  const fs::path other = dir_ / "elsewhere";
  ASSERT_EQ(run("solve -q --no-plot -o " + other.string() + " " + job("").string()), 0) << err_;
  EXPECT_FALSE(contains(err_, "pronto: iter")) << err_;
  EXPECT_TRUE(fs::exists(other / "summary.json"));
  EXPECT_FALSE(fs::exists(other / "fig3.png"));
  EXPECT_TRUE(outputs().empty());
}

TEST_F(CliSolve, BadInputWritesNothingAndNamesTheKey) {
  EXPECT_EQ(run("solve " + job("solver: {max_iteration: 5}\n").string()), 2);
  EXPECT_TRUE(contains(err_, "job.yaml:5: 'solver.max_iteration': unknown key")) << err_;
  EXPECT_TRUE(outputs().empty());

  const fs::path missing = dir_ / "missing.yaml";
  std::ofstream(missing) << "table: " << SHAKETRAJ_SOURCE_DIR << "/data/table_a.yaml\n"
                         << "record: {path: ../nowhere/elcentro.csv, units: g}\n";
  EXPECT_EQ(run("solve " + missing.string()), 2);
  EXPECT_TRUE(contains(err_, "'record.path': no such record file")) << err_;

  EXPECT_EQ(run("solve " + (dir_ / "no_such_job.yaml").string()), 2);
  EXPECT_TRUE(contains(err_, "no_such_job.yaml")) << err_;

  const fs::path bad_window = dir_ / "window.yaml";
  std::ofstream(bad_window) << "table: " << SHAKETRAJ_SOURCE_DIR << "/data/table_a.yaml\n"
                            << "record: {path: " << SHAKETRAJ_SOURCE_DIR
                            << "/data/synthetic_default.csv, window: [10, 25]}\n"
                            << "output: {directory: " << (dir_ / "out").string() << "}\n";
  EXPECT_EQ(run("solve " + bad_window.string()), 2);
  EXPECT_TRUE(contains(err_, "window.yaml:2: 'record.window'")) << err_;
  EXPECT_TRUE(outputs().empty());
}

TEST_F(CliSolve, StoppingEarlyIsANumericalFailureWithTheStatusRecorded) {
  // One iteration cannot reach 1e-14: the run stops at max_iterations.
  ASSERT_EQ(run("solve --no-plot " + job("solver: {tolerance: 1.0e-14, relative_tolerance: 1.0e-16, "
                                         "max_iterations: 1}\n")
                                         .string()),
            3)
      << out_ << err_;
  EXPECT_TRUE(contains(err_, "without converging: max_iterations")) << err_;
  const std::string js = slurp(dir_ / "out" / "summary.json");
  EXPECT_TRUE(contains(js, "\"status\": \"max_iterations\"")) << js;
  EXPECT_TRUE(contains(js, "\"converged\": false")) << js;
}

// Windows cut from the middle of the El Centro record play from rest to rest (docs/config.md,
// `ends`): the first and last drive samples have the reference x within 0.1 mm of rest and
// the command within 1 % of u_max of zero, and so has the achieved x of the trajectory.
TEST_F(CliSolve, ElCentroWindowDrivesStartAndEndAtRest) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  constexpr double kRestX = 1e-4, kFullScale = 10.0;  // [m]; the command in V at u = u_max
  for (const char* window : {"[0, 15]", "[30, 45]"}) {
    SCOPED_TRACE(window);
    const fs::path p = dir_ / "elcentro.yaml";
    std::ofstream(p) << "table: " << src << "/data/table_a.yaml\n"
                     << "record: {path: " << src << "/data/records/elcentro_1940_ns.csv, units: g, window: " << window
                     << "}\n"
                     << "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
                     << "output: {directory: " << (dir_ / "out").string() << "}\n"
                     << "drive: {rate: 1024}\n";
    ASSERT_EQ(run("solve -q --no-plot " + p.string()), 0) << out_ << err_;
    const DriveSignal d = readDriveFile((dir_ / "out" / "drive.json").string());
    ASSERT_GT(d.size(), 2u);
    for (const std::size_t i : {std::size_t{0}, d.size() - 1}) {
      EXPECT_LT(std::abs(d.x_ref[i]), kRestX) << "sample " << i;
      EXPECT_LT(std::abs(d.command[i]), 0.01 * kFullScale) << "sample " << i;
    }
    const std::string csv = slurp(dir_ / "out" / "trajectory.csv");
    const std::size_t first = csv.find('\n') + 1, last = csv.rfind('\n', csv.size() - 2) + 1;
    for (const std::size_t row : {first, last}) {
      const std::string r = csv.substr(row, csv.find('\n', row) - row);
      EXPECT_LT(std::abs(std::stod(r.substr(nthComma(r, 5) + 1))), kRestX) << "achieved x: " << r;
    }
    // The motion in the window is the record's: the table is not at rest in it.
    double peak = 0.0;
    for (const double x : d.x_ref) peak = std::max(peak, std::abs(x));
    EXPECT_GT(peak, 100 * kRestX);
  }
}

// The window's errors are its own: with no settle, the last 0.1 s of the problem (the end
// layer, where the free end bends the optimum) is reported apart and sets none of them.
TEST_F(CliSolve, WindowErrorsLeaveTheEndLayerOut) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  const fs::path p = dir_ / "elcentro.yaml";
  std::ofstream(p) << "table: " << src << "/data/table_a.yaml\n"
                   << "record: {path: " << src << "/data/records/elcentro_1940_ns.csv, units: g, window: [0, 15]}\n"
                   << "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
                   << "ends: {settle: 0, end_layer: 0.1}\n"
                   << "output: {directory: " << (dir_ / "out").string() << "}\n";
  ASSERT_EQ(run("solve -q --no-plot " + p.string()), 0) << out_ << err_;
  const YAML::Node js = YAML::LoadFile((dir_ / "out" / "summary.json").string());
  EXPECT_EQ(js["span"][1].as<double>(), 15.0);
  EXPECT_EQ(js["errors_over"][0].as<double>(), 0.0);
  EXPECT_LT(js["errors_over"][1].as<double>(), 14.9);
  EXPECT_LT(js["max_accel_error_t"].as<double>(), 14.9) << "not at the last sample";
  const YAML::Node layer = js["end_layer"];
  EXPECT_NEAR(layer["t_begin"].as<double>(), 14.9, 1e-9);
  EXPECT_EQ(layer["t_end"].as<double>(), 15.0);
  EXPECT_EQ(layer["samples"].as<int>(), 51) << "0.1 s on the 2 ms grid";
  EXPECT_GT(layer["max_accel_error"].as<double>(), 0.0);
  EXPECT_TRUE(contains(out_, "end layer   [14.9, 15] s")) << out_;
}
