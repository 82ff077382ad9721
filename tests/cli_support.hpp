#pragma once
// Support for the CLI tests: a scratch directory per test, and running the shaketraj
// binary (SHAKETRAJ_CLI) with its stdout, stderr and exit code kept.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace shaketraj::testing {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fixture with a fresh directory `dir_` (removed afterwards) and `run(args)`, which
/// runs the CLI from `cwd` (when set) and keeps `out_`, `err_` and returns the exit code.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() / ("shaketraj_" + std::string(info->test_suite_name()) + "_" +
                                                     std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  int run(const std::string& args, const std::string& cwd = {}) {
    const std::string cmd = (cwd.empty() ? std::string() : "cd " + cwd + " && ") + std::string(SHAKETRAJ_CLI) + " " +
                            args + " >" + (dir_ / "out.txt").string() + " 2>" + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    out_ = slurp(dir_ / "out.txt");
    err_ = slurp(dir_ / "err.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::filesystem::path dir_;
  std::string out_, err_;
};

}  // namespace shaketraj::testing
