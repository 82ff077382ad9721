// `shaketraj check`: its files, its figure (the solve's panels with the check's spectra and
// tolerance band), and one progress line per solve.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "shaketraj/io/check_config.hpp"

using shaketraj::testing::slurp;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::string kSrc = SHAKETRAJ_SOURCE_DIR;

// A check of 1.5 s of the shipped synthetic record, with short ends to keep it quick.
std::string checkJob(const fs::path& out, const std::string& extra = {}) {
  return "table: " + kSrc + "/data/table_a.yaml\nrecord: {path: " + kSrc +
         "/data/synthetic_default.csv, units: g, window: [3, 4.5]}\n"
         "prepare: {Q: [0.156, 0.395], R: 1.0}\nends: {lead_in: 1, settle: 3}\noutput: {directory: " +
         out.string() + "}\n" + extra;
}

class CliCheck : public shaketraj::testing::CliTest {};

}  // namespace

TEST_F(CliCheck, WritesTheReportTheSpectraAndTheFigure) {
  const fs::path job = dir_ / "check.yaml";
  std::ofstream(job) << checkJob(dir_ / "out");
  ASSERT_EQ(run("check --no-scale-search " + job.string()), 0) << out_ << err_;
  EXPECT_TRUE(contains(out_, "verdict     PASS")) << out_;
  EXPECT_TRUE(contains(err_, "check: scale 1: pass (none)")) << err_;
  std::vector<std::string> expected = {"report.txt", "spectra.csv", "summary.json"};
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    expected.insert(expected.begin(), "fig3.png");
    expected.insert(expected.begin() + 3, "spectra.png");
    EXPECT_TRUE(contains(out_, "spectra.png, fig3.png")) << out_;
  }
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, expected);
  const std::string js = slurp(dir_ / "out" / "summary.json");
  EXPECT_TRUE(contains(js, "\"window\": [3, 4.5]")) << js;
  EXPECT_TRUE(contains(js, "\"span\": [2, 7.5]")) << js;
  EXPECT_TRUE(contains(js, "\"limiting_factor\": \"none\"")) << js;
  EXPECT_TRUE(contains(js, "\"limiting_scale\": null")) << js;
}

// The check's figure: the spectral panel is the check's, with its tolerance band, and the
// title carries the verdict and its limit.
TEST(CheckFigure, TheSpectralPanelIsTheChecksWithItsBand) {
  using namespace shaketraj;
  CheckConfig c = parseCheckConfig(checkJob("out") + "check: {band: [-0.15, 0.25], scale_search: {enabled: false}}\n",
                                   "check.yaml");
  const Accelerogram rec = readRecord(c.job.record);
  windowProblem(c.job, rec);
  FeasibilityReport r = checkFeasibility(rec, c.job, c.check);
  ASSERT_EQ(r.verdict.status, SolverStatus::Converged);
  r.limit.factor = LimitingFactor::Velocity;
  r.limit.scale = 2.5;
  const SeismicFigureOptions o = checkFigureOptions(r, c);
  ASSERT_TRUE(o.spectra.has_value());
  EXPECT_EQ(o.spectra->period, r.verdict.spectra.period);
  EXPECT_EQ(o.spectra->lower, -0.15);
  EXPECT_EQ(o.spectra->upper, 0.25);
  const std::string script = seismicFigureScript(r.result, c.job, o, "fig.png");
  EXPECT_TRUE(contains(script, "band [-15 %, +25 %]")) << script.substr(0, 2000);
  EXPECT_TRUE(contains(script, "target (record)"));
  EXPECT_TRUE(contains(script, "with the tolerance band"));
  EXPECT_TRUE(contains(script, "window [3, 4.5] s: PASS, limit velocity at 2.5 x"));
  EXPECT_TRUE(contains(script, "table acceleration")) << "the solve's panels too";
  // The solve's own figure keeps its desired vs achieved spectra, titled with the status.
  const std::string solve = seismicFigureScript(r.result, c.job, {}, "fig.png");
  EXPECT_FALSE(contains(solve, "tolerance band"));
  EXPECT_TRUE(contains(solve, "window [3, 4.5] s: converged"));
}
