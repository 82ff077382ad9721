// The signal commands of the CLI: synth, prepare, spectrum; exit codes and atomic outputs.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using shaketraj::testing::slurp;

namespace {

class CliSignal : public shaketraj::testing::CliTest {
 protected:
  // Files in the test directory other than the captured streams (no temporaries left behind).
  std::vector<std::string> files() const {
    std::vector<std::string> f;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (n != "out.txt" && n != "err.txt") f.push_back(n);
    }
    std::sort(f.begin(), f.end());
    return f;
  }
};

const std::string kShipped = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";

}  // namespace

TEST_F(CliSignal, SynthReproducesTheShippedRecordByteForByte) {
  const fs::path out = dir_ / "synth.csv";
  ASSERT_EQ(run("synth --output " + out.string()), 0) << err_;
  EXPECT_NE(out_.find("PGA 0.3000 g"), std::string::npos) << out_;
  const std::string fresh = slurp(out), shipped = slurp(kShipped);
  // The first comment line is the command; the data must be the same bytes.
  EXPECT_EQ(fresh, shipped);
  EXPECT_EQ(files(), std::vector<std::string>{"synth.csv"});
}

TEST_F(CliSignal, PrepareWritesTheMotionCsvAndSummary) {
  const fs::path out = dir_ / "motion.csv";
  const fs::path spectra = dir_ / "spectra.csv";
  ASSERT_EQ(run("prepare " + kShipped + " --output " + out.string() + " --spectra " + spectra.string()), 0) << err_;
  const std::string sp = slurp(spectra);
  EXPECT_EQ(sp.substr(0, sp.find('\n')), "period_s,psa_a_m_s2,psa_ac_m_s2");
  EXPECT_EQ(std::count(sp.begin(), sp.end(), '\n'), 201);
  for (const char* s : {"max|x_d|", "PSA(a_c)/PSA(a)", "Butterworth", "none imposed"})
    EXPECT_NE(out_.find(s), std::string::npos) << s << "\n" << out_;
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,a,a_c,v_d,x_d");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2002);  // header + 2001 samples
  EXPECT_EQ(files(), (std::vector<std::string>{"motion.csv", "spectra.csv"}));
}

TEST_F(CliSignal, PrepareWithLimitsReportsActiveSpans) {
  const fs::path cfg = dir_ / "c.yaml";
  std::ofstream(cfg) << "record: {path: " << kShipped << "}\nlimits: {stroke: 0.08}\n";
  ASSERT_EQ(run("prepare --config " + cfg.string()), 0) << err_;
  EXPECT_NE(out_.find("active   stroke"), std::string::npos) << out_;
  EXPECT_NE(out_.find("max|x_d| 0.0800 m"), std::string::npos) << out_;
}

TEST_F(CliSignal, BadInputExitsWithTwoAndLeavesNoFile) {
  const fs::path bad = dir_ / "bad.csv";
  std::ofstream(bad) << "time_s,accel_g\n0,0.1\n0.02,0.2\n0.03,0.1\n";
  const fs::path out = dir_ / "motion.csv";
  EXPECT_EQ(run("prepare " + bad.string() + " --output " + out.string()), 2);
  EXPECT_NE(err_.find("bad.csv:4"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("prepare " + (dir_ / "missing.csv").string()), 2);
  EXPECT_EQ(run("prepare " + kShipped + " --units furlong"), 2);
  const fs::path cfg = dir_ / "c.yaml";
  std::ofstream(cfg) << "limits: {strok: 0.2}\n";
  EXPECT_EQ(run("prepare " + kShipped + " --config " + cfg.string()), 2);
  EXPECT_NE(err_.find("limits.strok"), std::string::npos) << err_;
  EXPECT_EQ(files(), (std::vector<std::string>{"bad.csv", "c.yaml"}));
}

TEST_F(CliSignal, UnwritableOutputFailsWithoutLeftovers) {
  EXPECT_EQ(run("prepare " + kShipped + " --output " + (dir_ / "no_such_dir" / "m.csv").string()), 1);
  EXPECT_NE(err_.find("cannot write"), std::string::npos) << err_;
  EXPECT_TRUE(files().empty());
}

TEST_F(CliSignal, SpectrumWritesCsvAndPlotWhenPossible) {
  const fs::path out = dir_ / "spec.csv";
  ASSERT_EQ(run("spectrum " + kShipped + " --count 50 --output " + out.string()), 0) << err_;
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "period_s,psa_m_s2,psv_m_s,sd_m");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 51);
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  EXPECT_EQ(fs::exists(dir_ / "spec.png"), have_gnuplot) << err_;
  if (have_gnuplot) {
    EXPECT_EQ(slurp(dir_ / "spec.png").substr(1, 3), "PNG");
  }
  // To standard output when no file is named (and no PNG beside the shipped record).
  ASSERT_EQ(run("spectrum " + kShipped + " --count 3 --no-plot"), 0) << err_;
  EXPECT_EQ(std::count(out_.begin(), out_.end(), '\n'), 4);
  EXPECT_EQ(run("spectrum " + kShipped + " --damping 1.5"), 2);
}

TEST_F(CliSignal, SpectrumWithoutOutputPlotsBesideTheRecordOrSaysWhyNot) {
  const fs::path rec = dir_ / "quake.csv";
  fs::copy_file(kShipped, rec);
  ASSERT_EQ(run("spectrum " + rec.string() + " --count 5"), 0) << err_;
  EXPECT_EQ(std::count(out_.begin(), out_.end(), '\n'), 6) << "the CSV still goes to standard output";
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  if (have_gnuplot) {
    EXPECT_NE(err_.find("wrote " + (dir_ / "quake.spectrum.png").string()), std::string::npos) << err_;
    EXPECT_EQ(slurp(dir_ / "quake.spectrum.png").substr(1, 3), "PNG");
  } else {
    EXPECT_NE(err_.find("no plot written (gnuplot is not on the PATH)"), std::string::npos) << err_;
  }
  // Where it cannot write, it says so, and the CSV is still there.
  ASSERT_EQ(run("spectrum " + rec.string() + " --count 5 --plot " + (dir_ / "no_such_dir" / "p.png").string()), 0);
  if (have_gnuplot) {
    EXPECT_NE(err_.find("no plot written (cannot write in '" + (dir_ / "no_such_dir").string() + "'"),
              std::string::npos)
        << err_;
  }
  EXPECT_EQ(std::count(out_.begin(), out_.end(), '\n'), 6);
  // Without gnuplot on the PATH: the reason.
  const std::string cmd = "PATH=/nonexistent " + std::string(SHAKETRAJ_CLI) + " spectrum " + rec.string() +
                          " --count 5 --plot " + (dir_ / "x.png").string() + " >/dev/null 2>" +
                          (dir_ / "err2.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(slurp(dir_ / "err2.txt").find("no plot written (gnuplot is not on the PATH)"), std::string::npos)
      << slurp(dir_ / "err2.txt");
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(CliSignal, VersionIsTheProjectVersion) {
  ASSERT_EQ(run("--version"), 0) << err_;
  EXPECT_EQ(out_, std::string("shaketraj ") + SHAKETRAJ_VERSION + "\n");
}

TEST_F(CliSignal, AnImplausiblePgaWarnsThatTheUnitsMayBeWrong) {
  // A CSV labelled g holding cm/s^2.
  const fs::path rec = dir_ / "cm_as_g.csv";
  std::ofstream(rec) << "time_s,accel_g\n0,0\n0.01,302.5\n0.02,-120\n0.03,0\n";
  ASSERT_EQ(run("spectrum " + rec.string() + " --count 3 --no-plot"), 0) << err_;
  EXPECT_NE(err_.find("shaketraj: warning: " + rec.string() + ": PGA 302.5 g"), std::string::npos) << err_;
  EXPECT_NE(err_.find("are the units right?"), std::string::npos) << err_;
  ASSERT_EQ(run("spectrum " + kShipped + " --count 3 --no-plot"), 0) << err_;
  EXPECT_EQ(err_.find("warning"), std::string::npos) << err_;
}

TEST_F(CliSignal, DevicesAreRefusedAtOnce) {
  // /dev/urandom would never end: refused before it is opened, exit code 2.
  EXPECT_EQ(run("prepare /dev/urandom --dt 0.01 --units g"), 2);
  EXPECT_NE(err_.find("/dev/urandom: not a regular file (a character device)"), std::string::npos) << err_;
  EXPECT_EQ(run("spectrum " + kShipped + " --max-bytes 1000"), 2);
  EXPECT_NE(err_.find("above the limit of 1000 bytes"), std::string::npos) << err_;
}

TEST_F(CliSignal, PrepareReadsASolveJob) {
  const fs::path job = dir_ / "job.yaml";
  std::ofstream(job) << "table: " << SHAKETRAJ_SOURCE_DIR << "/data/table_a.yaml\nrecord: {path: " << kShipped
                     << ", units: g, window: [2, 8]}\nprepare: {Q: [0.156, 0.395], R: 1.0}\n"
                        "weights: {R: 1.0e6}\nbounds: {u_max: 1.5e-3}\nsolver: {method: pronto}\n"
                        "ends: {lead_in: 1, settle: 3}\noutput: {directory: "
                     << (dir_ / "never").string() << "}\n";
  ASSERT_EQ(run("prepare -c " + job.string()), 0) << err_;
  EXPECT_NE(out_.find("weights    q_p 0.156, q_v 0.395, r 1"), std::string::npos) << out_;
  EXPECT_NE(out_.find("1001 samples at 0.01 s (10.00 s)"), std::string::npos)
      << "eq. 13 on what solve plays: [2, 8] s with 1 s at rest before and 3 s after\n"
      << out_;
  EXPECT_NE(err_.find("is a solve job"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "never")) << "prepare writes nothing of the solve";
  // motion: is not the eq. 13 block's name.
  std::ofstream(dir_ / "old.yaml") << "motion: {q_p: 0.1}\n";
  EXPECT_EQ(run("prepare " + kShipped + " -c " + (dir_ / "old.yaml").string()), 2);
  EXPECT_NE(err_.find("'motion': the eq. 13 weights are the 'prepare:' block"), std::string::npos) << err_;
}
