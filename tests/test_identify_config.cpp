// The identify job and its measured trial (io/identify_config.hpp): what is read, and the
// errors naming file, line, key or column.
#include <gtest/gtest.h>

#include <cmath>

#include "shaketraj/io/identify_config.hpp"

using namespace shaketraj;

namespace {

const std::string kTable = "table: " + std::string(SHAKETRAJ_SOURCE_DIR) + "/data/table_a.yaml\n";

std::string job(const std::string& rest) {
  return kTable + "measured: {path: trial.csv}\noutput: {directory: out}\n" + rest;
}

template <class F>
InputError expectError(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "", "");
}

MeasuredSpec spec() {
  MeasuredSpec s;
  s.path = "trial.csv";
  return s;
}

}  // namespace

TEST(IdentifyConfig, ReadsEstimatesStartsBoundsWeights) {
  const IdentifyConfig c = parseIdentifyConfig(
      job("estimate: [Mt, valve_tau, initial_state]\ninitial: {valve_tau: 3.0e-3}\n"
          "bounds: {Mt: [1000, 3000]}\nweights: {dP: 0.5}\nfit: {max_iterations: 7, max_step: 1.0e-4}\n"),
      "job.yaml");
  ASSERT_EQ(c.unknowns.size(), 6u);
  EXPECT_EQ(nameOf(c.unknowns[0]), "Mt");
  EXPECT_EQ(*c.unknowns[0].lower, 1000.0);
  EXPECT_EQ(*c.unknowns[0].upper, 3000.0);
  EXPECT_EQ(*c.unknowns[1].initial, 3e-3);
  EXPECT_EQ(nameOf(c.unknowns[5]), "sP_init");
  EXPECT_EQ(c.options.weights[2], 0.5);
  EXPECT_EQ(c.options.max_iterations, 7);
  EXPECT_EQ(c.options.max_step, 1e-4);
  EXPECT_TRUE(c.measured.required[static_cast<std::size_t>(MeasuredColumn::dP)]);  // weighted
  EXPECT_EQ(c.output_directory, "out");
}

TEST(IdentifyConfig, ErrorsNameTheirKeys) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"estimate: [Mt, Mass]\n", "estimate[1]"},
      {"estimate: [Mt, Mt]\n", "estimate[1]"},
      {"estimate: [Mt]\nbounds: {Cd: [0.3, 0.9]}\n", "bounds.Cd"},
      {"estimate: [Mt]\nbounds: {Mt: [2000, 1000]}\n", "bounds.Mt"},
      {"estimate: [Mt]\nbounds: {Mt: [1600, 3000]}\n", "bounds.Mt"},
      {"estimate: [Mt]\ninitial: {Mt: -3}\n", "initial.Mt"},
      {"estimate: [Kl]\nbounds: {Kl: [0, 1.0e-9]}\n", "bounds.Kl"},
      {"estimate: [Mt]\nweights: {x: -1}\n", "weights.x"},
      {"estimate: [Mt]\nweights: {x: 0, a: 0, dP: 0}\n", "weights"},
      {"estimate: [Mt]\nfit: {max_iterations: 0}\n", "fit.max_iterations"},
      {"estimate: [Mt]\nfit: {max_stepp: 1}\n", "fit.max_stepp"},
  };
  for (const auto& [rest, key] : cases) {
    const std::string& text = rest;  // a structured binding cannot be captured by clang 14
    const InputError e = expectError([&] { parseIdentifyConfig(job(text), "job.yaml"); });
    EXPECT_EQ(e.key(), key) << rest << ": " << e.what();
    EXPECT_EQ(e.file(), "job.yaml");
  }
  const InputError e = expectError([&] {
    parseIdentifyConfig(
        kTable + "measured: {path: t.csv, command_hold: cubic}\nestimate: [Mt]\noutput: {directory: o}\n", "job.yaml");
  });
  EXPECT_EQ(e.key(), "measured.command_hold");
}

TEST(MeasuredCsv, ReadsColumnsInAnyOrderWithScales) {
  MeasuredSpec s = spec();
  s.columns[static_cast<std::size_t>(MeasuredColumn::u)] = "cmd";
  s.scale[static_cast<std::size_t>(MeasuredColumn::u)] = 1e-4;
  const MeasuredTrial t = parseMeasuredCsv("# logger v2\nx,a,cmd,t,extra\n1,2,3,0.5,9\n4,5,6,0.51,9\n", s);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.t0, 0.5);
  EXPECT_NEAR(t.dt, 0.01, 1e-15);
  EXPECT_NEAR(t.u[1], 6e-4, 1e-18);
  EXPECT_EQ(t.channel(TrialChannel::x)[1], 4.0);
  EXPECT_EQ(t.channel(TrialChannel::a)[0], 2.0);
  EXPECT_FALSE(t.has(TrialChannel::dP));
}

TEST(MeasuredCsv, RoundTripsThroughItsWriter) {
  MeasuredTrial t;
  t.t0 = 1.0;
  t.dt = 1e-3;
  for (int k = 0; k < 5; ++k) {
    t.u.push_back(1e-4 * k);
    t.channel(TrialChannel::x).push_back(1e-3 * k);
    t.channel(TrialChannel::a).push_back(0.5 * k);
    t.channel(TrialChannel::dP).push_back(1e5 * k);
  }
  const MeasuredTrial b = parseMeasuredCsv(measuredTrialCsv(t), spec());
  ASSERT_EQ(b.size(), 5u);
  EXPECT_NEAR(b.dt, 1e-3, 1e-12);
  EXPECT_EQ(b.channel(TrialChannel::dP)[4], 4e5);
  EXPECT_EQ(b.u[3], 3e-4);
}

TEST(MeasuredCsv, ErrorsNameTheFileLineAndColumn) {
  const std::vector<std::tuple<std::string, int, std::string>> cases = {
      {"t,u,x\n0,0,0\n0.001,0,0\n", 1, "missing column 'a'"},
      {"t,u,x,a\n0,0,0,0\n0.001,0,inf,0\n", 3, "column 'x': 'inf' is not a finite number"},
      {"t,u,x,a\n0,0,0,0\n0.001,0,,0\n", 3, "column 'x': '' is not a finite number"},
      {"t,u,x,a\n0,0,0,0\n0.001,0,0\n", 3, "expected 4 fields"},
      {"t,u,x,a\n0,0,0,0\n0.001,0,0,0\n0.003,0,0,0\n0.004,0,0,0\n", 3, "non-uniform"},
      {"t,u,x,a\n0,0,0,0\n", 2, "at least two samples"},
      {"t,u,x,a,x\n0,0,0,0,0\n0.001,0,0,0,0\n", 1, "appears twice"},
  };
  for (const auto& [text, line, what] : cases) {
    const std::string& csv = text;  // a structured binding cannot be captured by clang 14
    const InputError e = expectError([&] { parseMeasuredCsv(csv, spec()); });
    EXPECT_EQ(e.file(), "trial.csv");
    EXPECT_EQ(e.line(), line) << text;
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(MeasuredCsv, TheDriveGivesTheCommandOnTheSameTimeBase) {
  DriveSignal d;
  d.rate_hz = 1000.0;
  d.u = {1e-4, 2e-4, 3e-4};
  d.x_ref = {0, 0, 0};
  const std::string text = "t,x,a\n0,0,0\n0.001,0,0\n0.002,0,0\n";
  const MeasuredTrial t = parseMeasuredCsv(text, spec(), &d, "drive.json");
  EXPECT_EQ(t.u, d.u);
  d.rate_hz = 500.0;
  const InputError e = expectError([&] { parseMeasuredCsv(text, spec(), &d, "drive.json"); });
  EXPECT_NE(std::string(e.what()).find("differs from the drive drive.json"), std::string::npos) << e.what();
  d.rate_hz = 1000.0;
  d.t0 = 0.5;
  EXPECT_THROW(parseMeasuredCsv(text, spec(), &d, "drive.json"), InputError);
}
