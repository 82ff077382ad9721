// The describe command, run as a user would.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace {
struct CliResult {
  int code;
  std::string out;
};
CliResult run(const std::string& args) {
  const std::string cmd = std::string(SHAKETRAJ_CLI) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p.get())) out += buf.data();
  const int status = pclose(p.release());
  return {WEXITSTATUS(status), out};
}
}  // namespace

TEST(CliDescribe, ReportsDerivedQuantities) {
  const CliResult r = run("describe " + std::string(SHAKETRAJ_SOURCE_DIR) + "/data/table_a.yaml");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("oil-column frequency"), std::string::npos);
  EXPECT_NE(r.out.find("36.7"), std::string::npos);
  EXPECT_NE(r.out.find("force capacity"), std::string::npos);
}

TEST(CliDescribe, MissingFileIsABadInputExit) {
  const CliResult r = run("describe /nonexistent/t.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/nonexistent/t.yaml"), std::string::npos);
}

TEST(CliDescribe, MalformedFileNamesKeyAndLine) {
  const std::string path = testing::TempDir() + "/bad_table.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("Mt: 1500\nApp: 0.01\n", f);
  std::fclose(f);
  const CliResult r = run("describe " + path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("App"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(":2:"), std::string::npos) << r.out;
}
