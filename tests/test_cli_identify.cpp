// `shaketraj identify` and `shaketraj emulate` run as a user would: a fit from an emulated
// trial, the identified table loaded back by `describe`, and every bad input with its message,
// its exit code and nothing half-written (docs/identification.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_support.hpp"
#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/signal/random_signal.hpp"

using namespace shaketraj;
using shaketraj::testing::CliTest;
using shaketraj::testing::slurp;

namespace {

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// 3 s of a 0.5-40 Hz drive on table A with Mt +15 % and Cd -8 %, 1 % noise, dP recorded.
MeasuredTrial shortTrial() {
  TableParams truth = referenceTableA();
  truth.Mt *= 1.15;
  truth.orifice.Cd *= 0.92;
  BandLimitedNoiseOptions b;
  b.rms = 0.15 * truth.u_max;
  b.seed = 21;
  TrialEmulationOptions o;
  o.kp = 2.0 * M_PI * truth.u_max / tableStateScale(truth)(1);
  o.seed = 22;
  return emulateTrial(truth, bandLimitedNoise(3001, o.dt, b), {}, o);
}

class CliIdentify : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    trial_ = shortTrial();
    write(dir_ / "trial.csv", measuredTrialCsv(trial_));
  }
  // A job on table A estimating Mt and Cd from trial.csv, with `extra` YAML lines appended.
  std::string job(const std::string& extra = {}, const std::string& measured = "trial.csv") {
    const std::string text = "table: " + std::string(SHAKETRAJ_SOURCE_DIR) +
                             "/data/table_a.yaml\n"
                             "measured: {path: " +
                             measured + "}\nestimate: [Mt, Cd]\noutput: {directory: " + (dir_ / "out").string() +
                             "}\n" + extra;
    write(dir_ / "job.yaml", text);
    return (dir_ / "job.yaml").string();
  }
  // The trial CSV with line `line` (1 = the header) replaced by `text`.
  void editTrial(std::size_t line, const std::string& text) {
    std::istringstream in(measuredTrialCsv(trial_));
    std::string out, l;
    for (std::size_t k = 1; std::getline(in, l); ++k) out += (k == line ? text : l) + "\n";
    write(dir_ / "trial.csv", out);
  }
  bool outputWritten() const { return std::filesystem::exists(dir_ / "out"); }
  MeasuredTrial trial_;
};

}  // namespace

TEST_F(CliIdentify, FitsAndWritesALoadableTable) {
  ASSERT_EQ(run("identify -q " + job()), 0) << err_;
  EXPECT_NE(out_.find("converged"), std::string::npos) << out_;
  const std::string yaml = (dir_ / "out" / "identified.yaml").string();
  ASSERT_TRUE(std::filesystem::exists(yaml));
  const TableConfig t = loadTableConfig(yaml);
  EXPECT_NEAR(t.params.Mt, 1.15 * 1500, 0.02 * 1725);
  EXPECT_NEAR(t.params.orifice.Cd, 0.92 * 0.61, 0.02 * 0.5612);
  EXPECT_EQ(t.params.kappa, referenceTableA().kappa);  // not estimated: the nominal value
  ASSERT_EQ(run("describe " + yaml), 0) << err_;
  EXPECT_NE(out_.find("identified"), std::string::npos);
  const std::string json = slurp(dir_ / "out" / "summary.json");
  for (const char* key : {"\"status\": \"converged\"", "\"parameters\"", "\"Mt\"", "\"std_error\"", "\"identifiable\"",
                          "\"correlation\"", "\"rms_residual\"", "\"iterations\"", "\"time_s\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "fit.csv"));
}

TEST_F(CliIdentify, OtherColumnNamesAndACommandInVolts) {
  // Columns named by the lab's logger, the command in volts (10 V = u_max).
  std::string csv = measuredTrialCsv(trial_);
  csv.replace(0, csv.find('\n'), "time,cmd_V,disp,acc,dp");
  std::istringstream in(csv);
  std::string out, l;
  std::getline(in, l);
  out = l + "\n";
  const double volts_per_m = 10.0 / referenceTableA().u_max;
  while (std::getline(in, l)) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    char b[64];
    std::snprintf(b, sizeof b, "%.12g", std::stod(f[1]) * volts_per_m);
    f[1] = b;
    out += f[0] + "," + f[1] + "," + f[2] + "," + f[3] + "," + f[4] + "\n";
  }
  write(dir_ / "logger.csv", out);
  std::string text = "table: " + std::string(SHAKETRAJ_SOURCE_DIR) +
                     "/data/table_a.yaml\n"
                     "measured:\n  path: logger.csv\n  columns: {t: time, u: cmd_V, x: disp, a: acc, dP: dp}\n"
                     "  scale: {u: " +
                     std::to_string(1.0 / volts_per_m) +
                     "}\nestimate: [Mt, Cd]\noutput: {directory: " + (dir_ / "out").string() + "}\n";
  write(dir_ / "job.yaml", text);
  ASSERT_EQ(run("identify -q --no-plot " + (dir_ / "job.yaml").string()), 0) << err_;
  const TableConfig t = loadTableConfig((dir_ / "out" / "identified.yaml").string());
  EXPECT_NEAR(t.params.Mt, 1725, 0.02 * 1725);
}

TEST_F(CliIdentify, MissingChannelIsNamed) {
  editTrial(1, "t,u,x,acc,dP");
  EXPECT_EQ(run("identify -q " + job()), 2);
  EXPECT_NE(err_.find("trial.csv"), std::string::npos) << err_;
  EXPECT_NE(err_.find("missing column 'a'"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
}

TEST_F(CliIdentify, WeightedPressureMustBeMeasured) {
  MeasuredTrial t = trial_;
  t.channel(TrialChannel::dP).clear();
  write(dir_ / "trial.csv", measuredTrialCsv(t));
  EXPECT_EQ(run("identify -q " + job("weights: {dP: 2}\n")), 2);
  EXPECT_NE(err_.find("missing column 'dP'"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
  // without the weight, dP is simply not used
  EXPECT_EQ(run("identify -q --no-plot " + job()), 0) << err_;
}

TEST_F(CliIdentify, NotANumberIsNamedWithItsLineAndColumn) {
  editTrial(101, "0.099,0,nan,0,0");
  EXPECT_EQ(run("identify -q " + job()), 2);
  EXPECT_NE(err_.find("trial.csv:101"), std::string::npos) << err_;
  EXPECT_NE(err_.find("column 'x'"), std::string::npos) << err_;
  EXPECT_NE(err_.find("not a finite number"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
}

TEST_F(CliIdentify, NonUniformTimeStepIsNamedWithItsLine) {
  // sample 500 (line 502) logged 0.4 ms late
  std::istringstream in(measuredTrialCsv(trial_));
  std::string l;
  for (int k = 0; k < 502; ++k) std::getline(in, l);
  editTrial(502, "0.5004" + l.substr(l.find(',')));
  EXPECT_EQ(run("identify -q " + job()), 2);
  EXPECT_NE(err_.find("trial.csv:502"), std::string::npos) << err_;
  EXPECT_NE(err_.find("non-uniform"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
}

TEST_F(CliIdentify, TimeBaseMustBeTheDrives) {
  // A drive file at 500 Hz for a trial logged at 1 kHz.
  DriveSignal d;
  d.rate_hz = 500.0;
  d.scaling.unit = CommandUnit::Metre;
  for (auto* c : {&d.command, &d.u, &d.x_ref, &d.v_ref, &d.a_ref}) c->assign(1501, 0.0);
  const std::string bin = driveBinary(d);
  write(dir_ / "drive.f64", bin);
  write(dir_ / "drive.json", driveSidecar(d, bin, "drive.f64").dump());
  EXPECT_EQ(run("identify -q " + job("drive: drive.json\n")), 2);
  EXPECT_NE(err_.find("trial.csv"), std::string::npos) << err_;
  EXPECT_NE(err_.find("differs from the drive"), std::string::npos) << err_;
  EXPECT_NE(err_.find("drive.json"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
}

TEST_F(CliIdentify, TheCommandCanComeFromTheDriveFile) {
  // The played drive file gives the command; the logger recorded only t, x, a, dP.
  DriveSignal d;
  d.rate_hz = 1.0 / trial_.dt;
  d.t0 = trial_.t0;
  d.scaling.unit = CommandUnit::Metre;
  d.u = trial_.u;
  d.command = trial_.u;
  for (auto* c : {&d.x_ref, &d.v_ref, &d.a_ref}) c->assign(d.u.size(), 0.0);
  const std::string bin = driveBinary(d);
  write(dir_ / "drive.f64", bin);
  write(dir_ / "drive.json", driveSidecar(d, bin, "drive.f64").dump());
  MeasuredTrial t = trial_;
  std::string csv = measuredTrialCsv(t), out, l;
  std::istringstream in(csv);
  while (std::getline(in, l)) {  // drop the u column
    const auto a = l.find(','), b = l.find(',', a + 1);
    out += l.substr(0, a) + l.substr(b) + "\n";
  }
  write(dir_ / "trial.csv", out);
  ASSERT_EQ(run("identify -q --no-plot " + job("drive: drive.json\n")), 0) << err_;
  const TableConfig r = loadTableConfig((dir_ / "out" / "identified.yaml").string());
  EXPECT_NEAR(r.params.Mt, 1725, 0.02 * 1725);
}

TEST_F(CliIdentify, UnknownParameterIsNamed) {
  const std::string j = job();
  std::string text = slurp(j);
  text.replace(text.find("[Mt, Cd]"), 8, "[Mt, Cdd]");
  write(j, text);
  EXPECT_EQ(run("identify -q " + j), 2);
  EXPECT_NE(err_.find("Cdd"), std::string::npos) << err_;
  EXPECT_NE(err_.find("estimate"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
}

TEST_F(CliIdentify, StartOutsideItsBoundsIsNamed) {
  EXPECT_EQ(run("identify -q " + job("bounds: {Mt: [1600, 3000]}\n")), 2);
  EXPECT_NE(err_.find("bounds.Mt"), std::string::npos) << err_;
  EXPECT_NE(err_.find("outside its bounds"), std::string::npos) << err_;
  EXPECT_FALSE(outputWritten());
}

TEST_F(CliIdentify, ParameterEndingOnItsBoundIsANumericalFailure) {
  // The true mass is 1725 kg; an upper bound of 1600 kg holds the fit on it.
  EXPECT_EQ(run("identify -q --no-plot " + job("bounds: {Mt: [1000, 1600]}\n")), 3);
  EXPECT_NE(err_.find("'Mt'"), std::string::npos) << err_;
  EXPECT_NE(err_.find("upper bound 1600"), std::string::npos) << err_;
  EXPECT_NE(err_.find("bounds.Mt"), std::string::npos) << err_;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "identified.yaml"));
  const std::string json = slurp(dir_ / "out" / "summary.json");
  EXPECT_NE(json.find("\"status\": \"at_bound\""), std::string::npos) << json;
}

TEST_F(CliIdentify, FitThatDoesNotConvergeWritesNoTable) {
  // One iteration is not enough; an identified.yaml of an earlier run is removed.
  ASSERT_EQ(run("identify -q --no-plot " + job()), 0) << err_;
  ASSERT_TRUE(std::filesystem::exists(dir_ / "out" / "identified.yaml"));
  EXPECT_EQ(run("identify -q --no-plot " + job("fit: {max_iterations: 1}\n")), 3);
  EXPECT_NE(err_.find("max_iterations"), std::string::npos) << err_;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "identified.yaml"));
  const std::string json = slurp(dir_ / "out" / "summary.json");
  EXPECT_NE(json.find("\"status\": \"max_iterations\""), std::string::npos) << json;
  // summary.json is complete JSON (written atomically)
  EXPECT_EQ(json.substr(json.size() - 2), "}\n");
}

TEST_F(CliIdentify, EmulateWritesATrialIdentifyReads) {
  write(dir_ / "emulate.yaml", "table: " + std::string(SHAKETRAJ_SOURCE_DIR) +
                                   "/data/table_a.yaml\n"
                                   "drive: {random: {duration: 2, rate_hz: 1000, f_min: 0.5, f_max: 40, rms: 2.0e-4, "
                                   "seed: 3}}\nservo: {kp: 0.0133}\nnoise: {fraction: 0.01, seed: 4}\n"
                                   "output: {directory: " +
                                   (dir_ / "emulated").string() + "}\n");
  ASSERT_EQ(run("emulate " + (dir_ / "emulate.yaml").string()), 0) << err_;
  const std::string csv = (dir_ / "emulated" / "measured.csv").string();
  ASSERT_TRUE(std::filesystem::exists(csv));
  EXPECT_EQ(slurp(csv).substr(0, 11), "t,u,x,a,dP\n");
  ASSERT_EQ(run("identify -q --no-plot " + job({}, csv)), 0) << err_;
}

TEST_F(CliIdentify, EmulateRejectsAnRmsAboveTheSpoolStroke) {
  write(dir_ / "emulate.yaml", "table: " + std::string(SHAKETRAJ_SOURCE_DIR) +
                                   "/data/table_a.yaml\n"
                                   "drive: {random: {duration: 2, rate_hz: 1000, f_min: 0.5, f_max: 40, rms: 2.0e-3}}\n"
                                   "output: {directory: " +
                                   (dir_ / "emulated").string() + "}\n");
  EXPECT_EQ(run("emulate " + (dir_ / "emulate.yaml").string()), 2);
  EXPECT_NE(err_.find("drive.random.rms"), std::string::npos) << err_;
}
