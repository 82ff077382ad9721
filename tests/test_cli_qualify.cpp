// `shaketraj qualify`: the shipped example passes and writes its files; bad input is exit 2
// with nothing written.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

using shaketraj::testing::slurp;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::string kSrc = SHAKETRAJ_SOURCE_DIR;

class CliQualify : public shaketraj::testing::CliTest {};

}  // namespace

TEST_F(CliQualify, TheShippedExamplePassesAndWritesItsFiles) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run("qualify --no-level-search data/qualify_ac156.yaml -o " + out.string(), kSrc), 0) << out_ << err_;
  EXPECT_TRUE(contains(out_, "verdict     PASS")) << out_;
  EXPECT_TRUE(contains(err_, "qualify: level 1: pass (none)")) << err_;
  std::vector<std::string> expected = {"drive.csv",    "drive.f64",      "drive.json", "report.txt",
                                       "summary.json", "trajectory.csv", "trs.csv"};
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) expected.push_back("qualify.png");
  std::sort(expected.begin(), expected.end());
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(out)) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, expected);
  const std::string js = slurp(out / "summary.json");
  EXPECT_TRUE(contains(js, "\"verdict\": \"pass\"")) << js;
  EXPECT_TRUE(contains(js, "\"band_hz\": [1.3, 33.3]")) << js;
  EXPECT_TRUE(contains(js, "\"level_search\": \"disabled\"")) << js;
  const std::string csv = slurp(out / "trs.csv");
  EXPECT_EQ(csv.rfind("f_hz,rrs_m_s2,trs_desired_m_s2,trs_achieved_m_s2,ratio\n", 0), 0u) << csv.substr(0, 200);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 31);  // the header and 30 frequencies
  EXPECT_TRUE(contains(slurp(out / "drive.json"), "\"rate_hz\": 1024")) << "the job's controller rate";
}

TEST_F(CliQualify, BadInputIsExitTwoWithNothingWritten) {
  const fs::path job = dir_ / "bad.yaml";
  std::ofstream(job) << "table: " << kSrc << "/data/table_a.yaml\nrrs:\n  standard: ac156\n  sds: 0.5\n"
                     << "  tolerance: [1.1, 1.3]\noutput: {directory: " << (dir_ / "out").string() << "}\n";
  EXPECT_EQ(run("qualify " + job.string()), 2) << out_ << err_;
  EXPECT_TRUE(contains(err_, "bad.yaml:5: 'rrs.tolerance'")) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}
