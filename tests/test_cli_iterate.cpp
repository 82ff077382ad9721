// `shaketraj iterate`: a plan solved and its drive file "played" on a heavier table, then the
// next drive from the trial: the files, the errors in summary.json, and bad jobs named by
// file and key with nothing written.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/trial.hpp"

using namespace shaketraj;
using shaketraj::testing::slurp;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

double jsonNumber(const std::string& js, const std::string& block, const std::string& key) {
  const std::size_t b = js.find("\"" + block + "\"");
  const std::size_t k = js.find("\"" + key + "\":", b);
  return std::stod(js.substr(k + key.size() + 3));
}

class CliIterate : public shaketraj::testing::CliTest {
 protected:
  std::string blocks() const {
    const std::string src = SHAKETRAJ_SOURCE_DIR;
    return "table: " + src + "/data/table_a.yaml\n" + "record: {path: " + src +
           "/data/synthetic_default.csv, units: g, window: [0, 3]}\n" + "prepare: {Q: [0.156, 0.395], R: 1.0}\n";
  }
  // The plan on table A, its drive at 1 kHz, and the trial of that drive on a table 15 %
  // heavier with a 20 % softer oil, noise-free: plan/drive.json and trial.csv.
  void planAndPlay() {
    std::ofstream(dir_ / "plan.yaml") << blocks() << "output: {directory: " << (dir_ / "plan").string() << "}\n"
                                      << "drive: {rate: 1000}\n";
    ASSERT_EQ(run("solve -q --no-plot " + (dir_ / "plan.yaml").string()), 0) << err_;
    const DriveSignal d = readDriveFile((dir_ / "plan" / "drive.json").string());
    TableParams truth = referenceTableA();
    truth.Mt *= 1.15;
    truth.kappa *= 0.8;
    TrialEmulationOptions o;
    o.dt = d.dt();
    o.t0 = d.t0;
    o.noise_fraction = 0.0;
    std::ofstream(dir_ / "trial.csv") << measuredTrialCsv(emulateTrial(truth, d.u, {}, o));
  }
  fs::path job(const std::string& extra) {
    const fs::path p = dir_ / "job.yaml";
    std::ofstream(p) << blocks() << "output: {directory: " << (dir_ / "out").string() << "}\n"
                     << "drive: plan/drive.json\n"
                     << "measured: {path: trial.csv}\n"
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

TEST_F(CliIterate, WritesTheNextDriveAndTheErrors) {
  planAndPlay();
  ASSERT_EQ(run("iterate -q " + job("iteration: {gain: 1.0}\n").string()), 0) << out_ << err_;
  EXPECT_EQ(outputs(),
            (std::vector<std::string>{"drive.csv", "drive.f64", "drive.json", "summary.json", "trajectory.csv"}));
  const std::string js = slurp(dir_ / "out" / "summary.json");
  EXPECT_TRUE(contains(js, "\"status\": \"converged\"")) << js;
  EXPECT_TRUE(contains(js, "\"method\": \"model\"")) << js;
  const double measured = jsonNumber(js, "measured", "rms_accel_error");
  const double predicted = jsonNumber(js, "predicted", "rms_accel_error");
  EXPECT_GT(measured, 0.0);
  EXPECT_LT(predicted, 0.5 * measured) << js;
  // the next drive: the played one's time base and scaling, a different command
  const DriveSignal played = readDriveFile((dir_ / "plan" / "drive.json").string());
  const DriveSignal next = readDriveFile((dir_ / "out" / "drive.json").string());
  ASSERT_EQ(next.size(), played.size());
  EXPECT_EQ(next.t0, played.t0);
  EXPECT_EQ(next.rate_hz, played.rate_hz);
  EXPECT_EQ(next.scaling.unit, played.scaling.unit);
  double change = 0.0;
  for (std::size_t k = 0; k < next.size(); ++k) change = std::max(change, std::abs(next.u[k] - played.u[k]));
  EXPECT_GT(change, 1e-6);
  const std::string csv = slurp(dir_ / "out" / "trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table");
  // the drive's span: the 3 s window with the default 2 s lead-in and 12 s settle, at 1 kHz
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 17001);

  // the trajectory.csv of that iteration is itself a played drive for the next one
  std::ofstream(dir_ / "job2.yaml") << blocks() << "output: {directory: " << (dir_ / "out2").string() << "}\n"
                                    << "drive: out/trajectory.csv\nmeasured: {path: trial.csv}\n"
                                    << "iteration: {method: frf, frf: {segment_length: 512}}\n";
  ASSERT_EQ(run("iterate -q " + (dir_ / "job2.yaml").string()), 0) << err_;
  EXPECT_TRUE(contains(slurp(dir_ / "out2" / "summary.json"), "\"method\": \"frf\""));
}

TEST_F(CliIterate, FitsTheTableToTheTrialFirst) {
  // iteration.identify: the table fitted to the trial (15 % heavier, 20 % softer oil) and
  // written as identified.yaml, the step taken on it
  planAndPlay();
  const std::vector<std::string> all = {"drive.csv",       "drive.f64",    "drive.json",
                                        "identified.yaml", "summary.json", "trajectory.csv"};
  ASSERT_EQ(run("iterate -q " + job("iteration: {identify: {estimate: [Mt, kappa]}}\n").string()), 0) << out_ << err_;
  EXPECT_EQ(outputs(), all);
  const std::string js = slurp(dir_ / "out" / "summary.json");
  EXPECT_TRUE(contains(js, "\"identification\": {")) << js;
  EXPECT_NEAR(jsonNumber(js, "Mt", "value") / (1.15 * referenceTableA().Mt), 1.0, 1e-3) << js;
  EXPECT_NEAR(jsonNumber(js, "kappa", "value") / (0.8 * referenceTableA().kappa), 1.0, 1e-3) << js;
  const TableConfig t = loadTableConfig((dir_ / "out" / "identified.yaml").string());
  EXPECT_NEAR(t.params.Mt / (1.15 * referenceTableA().Mt), 1.0, 1e-3);
  EXPECT_TRUE(contains(slurp(dir_ / "out" / "identified.yaml"), "shaketraj iterate")) << "names the command";
  EXPECT_TRUE(contains(out_, "identified.yaml")) << out_;
  // a fit that does not converge: exit 3, summary.json only (the earlier run's files removed)
  EXPECT_EQ(
      run("iterate -q " + job("iteration: {identify: {estimate: [Mt, kappa], fit: {max_iterations: 1}}}\n").string()),
      3)
      << out_ << err_;
  EXPECT_EQ(outputs(), (std::vector<std::string>{"summary.json"}));
  EXPECT_TRUE(contains(err_, "the identification stopped with max_iterations")) << err_;
  EXPECT_TRUE(contains(slurp(dir_ / "out" / "summary.json"), "\"status\": \"identification_max_iterations\""));
}

TEST_F(CliIterate, TheShippedWalkThroughRuns) {
  // data/iterate/ as docs/iteration.md runs it (plan, trial on the true table, fit + step),
  // from a copy of the jobs beside links to the table, the records and the true table
  const fs::path src = fs::path(SHAKETRAJ_SOURCE_DIR) / "data";
  fs::create_directories(dir_ / "data" / "iterate");
  for (const char* f : {"plan.yaml", "trial.yaml", "step.yaml"})
    fs::copy_file(src / "iterate" / f, dir_ / "data" / "iterate" / f);
  for (const char* f : {"table_a.yaml", "records", "identify"}) fs::create_symlink(src / f, dir_ / "data" / f);
  const std::string cwd = dir_.string();
  ASSERT_EQ(run("solve -q --no-plot data/iterate/plan.yaml", cwd), 0) << err_;
  ASSERT_EQ(run("emulate data/iterate/trial.yaml", cwd), 0) << err_;
  ASSERT_EQ(run("iterate -q data/iterate/step.yaml", cwd), 0) << out_ << err_;
  const fs::path step = dir_ / "out" / "iterate" / "step1";
  for (const char* f : {"identified.yaml", "drive.json", "drive.f64", "trajectory.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(step / f)) << f;
  const std::string js = slurp(step / "summary.json");
  EXPECT_NEAR(jsonNumber(js, "Mt", "value") / (1.15 * referenceTableA().Mt), 1.0, 0.01) << js;
  EXPECT_NEAR(jsonNumber(js, "valve_tau", "value") / 5e-3, 1.0, 0.02) << js;
  EXPECT_LT(jsonNumber(js, "predicted", "rms_accel_error"), 0.3 * jsonNumber(js, "measured", "rms_accel_error")) << js;
}

TEST_F(CliIterate, BadJobsNameTheFileAndTheKey) {
  planAndPlay();
  struct Case {
    std::string extra, expected;
  };
  const std::vector<Case> cases = {
      {"iteration: {gain: 2}\n", "iteration.gain"},
      {"iteration: {method: newton}\n", "unknown method 'newton'"},
      {"iteration: {step: 1}\n", "step"},
      {"iteration: {cutoff: 10, method: frf}\n", "iteration.cutoff"},
      {"solver: {method: ipopt}\n", "solver.method"},
      {"iteration: {identify: {estimate: [Foo]}}\n", "unknown parameter 'Foo'"},
      {"iteration: {method: frf, identify: {estimate: [Mt]}}\n", "iteration.identify"},
      {"iteration: {identify: {estimate: [Mt], bogus: 1}}\n", "bogus"},
      {"iteration: {identify: {estimate: [Mt], bounds: {Mt: [1, 2]}}}\n", "iteration.identify.bounds"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run("iterate -q " + job(c.extra).string()), 2) << c.extra;
    EXPECT_TRUE(contains(err_, "job.yaml")) << c.extra << err_;
    EXPECT_TRUE(contains(err_, c.expected)) << c.extra << err_;
    EXPECT_TRUE(outputs().empty()) << c.extra;
  }
  // the measured file on another time base than the drive's
  {
    const std::string text = slurp(dir_ / "trial.csv");
    std::ofstream(dir_ / "short.csv") << text.substr(0, text.find("\n1.5") + 1);
    const fs::path p = dir_ / "job.yaml";
    std::ofstream(p) << blocks() << "output: {directory: " << (dir_ / "out").string() << "}\n"
                     << "drive: plan/drive.json\nmeasured: {path: short.csv}\n";
    EXPECT_EQ(run("iterate -q " + p.string()), 2);
    EXPECT_TRUE(contains(err_, "short.csv")) << err_;
    EXPECT_TRUE(contains(err_, "time base")) << err_;
    EXPECT_TRUE(contains(err_, "drive.json")) << err_;
    EXPECT_TRUE(outputs().empty());
  }
  // a missing channel
  {
    std::ofstream p(dir_ / "job.yaml");
    p << blocks() << "output: {directory: " << (dir_ / "out").string() << "}\n"
      << "drive: plan/drive.json\nmeasured: {path: trial.csv, columns: {a: acc}}\n";
    p.close();
    EXPECT_EQ(run("iterate -q " + (dir_ / "job.yaml").string()), 2);
    EXPECT_TRUE(contains(err_, "trial.csv")) << err_;
    EXPECT_TRUE(contains(err_, "'acc'")) << err_;
  }
  // no such drive
  {
    std::ofstream p(dir_ / "job.yaml");
    p << blocks() << "drive: nowhere.json\nmeasured: {path: trial.csv}\n";
    p.close();
    EXPECT_EQ(run("iterate -q " + (dir_ / "job.yaml").string()), 2);
    EXPECT_TRUE(contains(err_, "no such drive file")) << err_;
  }
}
