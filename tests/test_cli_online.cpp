// `shaketraj online` (docs/online.md): a short trial at pace fast writes its files; a table
// that leaves its stroke aborts with what was measured written and exit 3; bad jobs are named
// by file and key, exit 2, and write nothing.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_support.hpp"

using shaketraj::testing::slurp;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

class CliOnline : public shaketraj::testing::CliTest {
 protected:
  // El Centro [1.5, 3.5] s planned on table A, played on the true table of
  // data/identify/true_table.yaml with the keys of `plant` ("key: value" lines) replaced or added.
  fs::path job(const std::string& plant, const std::string& online, const std::string& extra = "") {
    const std::string src = SHAKETRAJ_SOURCE_DIR;
    std::string table = slurp(fs::path(src) / "data" / "identify" / "true_table.yaml");
    std::istringstream changes(plant);
    for (std::string line; std::getline(changes, line);) {
      const std::string key = line.substr(0, line.find(':') + 1);
      const std::size_t at = table.find("\n" + key);
      if (at == std::string::npos) {
        table += line + "\n";
      } else {
        const std::size_t end = table.find('\n', at + 1);
        table.replace(at + 1, end - at - 1, line);
      }
    }
    std::ofstream(dir_ / "plant.yaml") << table;
    const fs::path p = dir_ / "job.yaml";
    std::ofstream(p) << "table: " << src << "/data/table_a.yaml\n"
                     << "record: {path: " << src
                     << "/data/records/elcentro_1940_ns.csv, units: g, window: [1.5, 3.5]}\n"
                     << "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
                     << "ends: {lead_in: 0.5, settle: 0.5, taper: 0.5}\n"
                     << "output: {directory: " << (dir_ / "out").string() << "}\n"
                     << "plant:\n  table: " << (dir_ / "plant.yaml").string()
                     << "\n  noise: {fraction: 0.01, seed: 3}\n"
                     << "online:\n  pace: fast\n  min_estimation_window: 0.5\n"
                     << online << extra;
    return p;
  }
};

}  // namespace

TEST_F(CliOnline, AShortTrialWritesItsFiles) {
  ASSERT_EQ(run("online --no-plot " + job("", "  estimate: [Mt, Kl, Cd, kappa, valve_tau]\n").string()), 0)
      << err_ << out_;
  const std::string trial = slurp(dir_ / "out" / "trial.csv");
  EXPECT_EQ(trial.substr(0, trial.find('\n')), "t,u,u_ff,x_ref,x,v,a,dP,a_desired,a_true");
  EXPECT_EQ(lines(trial), 1u + 3073u);  // [1.0, 4.0] s at 1024 Hz
  const std::string plans = slurp(dir_ / "out" / "plans.csv");
  EXPECT_TRUE(contains(plans.substr(0, plans.find('\n')), ",Mt,Kl,Cd,kappa,valve_tau")) << plans;
  EXPECT_TRUE(contains(plans, ",published,")) << plans;
  const std::string js = slurp(dir_ / "out" / "summary.json");
  EXPECT_TRUE(contains(js, "\"status\": \"completed\"")) << js;
  EXPECT_TRUE(contains(js, "\"missed_deadlines\": 0")) << js;
  EXPECT_TRUE(contains(js, "\"valve_tau\": {")) << js;
  EXPECT_TRUE(contains(out_, "online (fast): completed")) << out_;
  EXPECT_TRUE(contains(err_, "\nonline: first plan on the nominal table: converged")) << err_;
  EXPECT_TRUE(contains(err_, "\nonline: re-plan 0 at t = 1.5000 s: published for t = 1.7500 s; fit ")) << err_;
}

TEST_F(CliOnline, ATableThatLeavesItsStrokeAborts) {
  // a table whose chambers close at 1 cm: the record's motion takes it there
  const fs::path p = job("x0: 0.01", "  estimate: [Mt]\n");
  EXPECT_EQ(run("online --no-plot " + p.string()), 3) << err_ << out_;
  EXPECT_TRUE(contains(err_, "aborted")) << err_;
  const std::string js = slurp(dir_ / "out" / "summary.json");
  EXPECT_TRUE(contains(js, "\"status\": \"aborted\"")) << js;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "trial.csv"));
  EXPECT_GT(lines(slurp(dir_ / "out" / "trial.csv")), 2u);
}

TEST_F(CliOnline, BadJobsAreNamedAndWriteNothing) {
  struct Case {
    std::string plant, online, extra, key;
  };
  const Case cases[] = {
      {"", "  estimate: [Mt]\n  rate_hz: 0\n", "", "online.rate_hz"},
      {"", "  estimate: [Mt]\n  horizon: 0.25\n", "", "online.horizon"},
      {"", "  estimate: [Mt]\n  latency: 0.5\n", "", "online.latency"},
      {"", "  estimate: [Mt, mass]\n", "", "online.estimate"},
      {"", "  estimate: [x_init]\n", "", "online.estimate"},
      {"", "  estimate: [Mt]\n  pace: slow\n", "", "online.pace"},
      {"", "  estimate: [Mt]\n  speed: 1\n", "", "speed"},
      {"valve_delay: 1.0e-3", "  estimate: [Mt]\n", "", "plant.table"},
      {"", "  estimate: [Mt]\n", "drive: {rate: 1000}\n", "drive"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(run("online --no-plot " + job(c.plant, c.online, c.extra).string()), 2) << c.key << ": " << err_;
    EXPECT_TRUE(contains(err_, c.key)) << c.key << ": " << err_;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.key;
  }
  // no plant
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  std::ofstream(dir_ / "noplant.yaml") << "table: " << src << "/data/table_a.yaml\n"
                                       << "record: {path: " << src
                                       << "/data/records/elcentro_1940_ns.csv, units: g, window: [1.5, 3.5]}\n"
                                       << "online: {estimate: [Mt]}\n";
  EXPECT_EQ(run("online " + (dir_ / "noplant.yaml").string()), 2) << err_;
  EXPECT_TRUE(contains(err_, "plant")) << err_;
}

TEST_F(CliOnline, APlantSpecimenMustBeResolvedAndTheJobsSpecimenIsRefused) {
  const fs::path p = job("", "  estimate: [Mt]\n");
  std::string text = slurp(p);
  // a 200 Hz mode on one RK4 step per 1024 Hz tick: 10 steps per period need 0.5 ms
  const std::string plant = "plant:\n";
  text.insert(text.find(plant) + plant.size(),
              "  specimen: {modes: [{mass: 100, frequency: 200, damping: 0.02}]}\n  substeps: 1\n");
  std::ofstream(p) << text;
  EXPECT_EQ(run("online --no-plot " + p.string()), 2) << err_;
  EXPECT_TRUE(contains(err_, "plant.specimen.modes[0].frequency")) << err_;
  EXPECT_TRUE(contains(err_, "at most 0.5 ms")) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const fs::path q = job("", "  estimate: [Mt]\n", "specimen: {modes: [{mass: 100, frequency: 5, damping: 0.02}]}\n");
  EXPECT_EQ(run("online --no-plot " + q.string()), 2) << err_;
  EXPECT_TRUE(contains(err_, "specimen")) << err_;
  EXPECT_TRUE(contains(err_, "plant.specimen")) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}
