// The `shaketraj periodic` configuration (periodic_config): the issue's example as
// written, defaults, and errors that name the file, line and key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "shaketraj/io/periodic_config.hpp"

using namespace shaketraj;

namespace {

const std::string kSource = SHAKETRAJ_SOURCE_DIR;
const std::string kRootOrigin = kSource + "/job.yaml";

InputError errorOf(const std::string& yaml) {
  try {
    parsePeriodicConfig(yaml, kRootOrigin);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return InputError("", 0, "", "none");
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(PeriodicConfig, TheShippedExampleAsWritten) {
  // As the issue writes it, run from the project root (the table path is relative to it).
  std::ifstream in(kSource + "/data/hybrid.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  const PeriodicConfig c = parsePeriodicConfig(text, kRootOrigin);
  EXPECT_EQ(c.method, PeriodicMethod::Newton);
  EXPECT_EQ(c.fixed_point.tolerance, 1.0e-8);
  EXPECT_EQ(c.initial, Eigen::Vector2d(2.0e5, 0.0));
  EXPECT_EQ(c.problem.building.k2, 5.0e5);
  EXPECT_EQ(c.problem.building.c1, 600.0);
  EXPECT_NEAR(c.problem.excitation.Omega, 2 * std::numbers::pi * 2.0, 1e-12);
  EXPECT_EQ(c.problem.excitation.w0, 2000.0);
  EXPECT_EQ(c.problem.Q(0, 0), 1.0e-12);
  EXPECT_EQ(c.problem.R, 1.0e6);
  ASSERT_TRUE(c.problem.P1.has_value());
  EXPECT_TRUE(c.P1_are);
  EXPECT_EQ(*c.problem.P1, hybridAreTerminalWeight(c.problem.table, c.problem.Q, c.problem.R));
  EXPECT_EQ(c.problem.u_max, 1.5e-3);
  EXPECT_EQ(c.output_directory, "out/hybrid");
  EXPECT_FALSE(c.sweep.has_value());
}

TEST(PeriodicConfig, MatricesFrequencyAndSweep) {
  const PeriodicConfig c = parsePeriodicConfig(R"(table: data/table_a.yaml
excitation: {frequency_hz: 3}
weights: {Q: [[2.0e-12, 1.0e-13], [1.0e-13, 1.0e-12]], R: 1.0e5, P1: [[1.0e-15, 0], [0, 1.0e-13]]}
periodic: {method: picard, initial: [1.0e5, -2.0e4], max_iterations: 7}
sweep: {from_hz: 0.5, to_hz: 8, count: 5}
solver: {discretization: continuous, grid_dt: 2.0e-3}
)",
                                               kRootOrigin);
  EXPECT_EQ(c.method, PeriodicMethod::Picard);
  EXPECT_NEAR(c.problem.excitation.Omega, 6 * std::numbers::pi, 1e-12);
  EXPECT_EQ(c.problem.Q(0, 1), 1.0e-13);
  EXPECT_FALSE(c.P1_are);
  EXPECT_EQ((*c.problem.P1)(1, 1), 1.0e-13);
  EXPECT_EQ(c.fixed_point.max_iterations, 7);
  // the solver block overrides only the keys it gives, on the period map's tighter defaults
  EXPECT_EQ(c.pronto.backend, ProntoBackend::Continuous);
  EXPECT_EQ(c.pronto.continuous.grid_dt, 2.0e-3);
  EXPECT_EQ(c.pronto.continuous.integrator.rtol, FixedPointOptions::defaultPronto().continuous.integrator.rtol);
  EXPECT_EQ(c.pronto.driver.relative_tolerance, FixedPointOptions::defaultPronto().driver.relative_tolerance);
  ASSERT_TRUE(c.sweep.has_value());
  ASSERT_EQ(c.sweep->frequencies_hz.size(), 5u);
  EXPECT_NEAR(c.sweep->frequencies_hz.front(), 0.5, 1e-12);
  EXPECT_NEAR(c.sweep->frequencies_hz.back(), 8.0, 1e-12);
  EXPECT_NEAR(c.sweep->frequencies_hz[2], 2.0, 1e-12);  // log-spaced
}

TEST(PeriodicConfig, TheOptimumMethodAndItsKeys) {
  const PeriodicConfig c = parsePeriodicConfig(R"(table: data/table_a.yaml
periodic: {method: optimum, tolerance: 1.0e-7, max_iterations: 12, stationarity_tolerance: 1.0e-5}
)",
                                               kRootOrigin);
  EXPECT_EQ(c.method, PeriodicMethod::Optimum);
  EXPECT_EQ(c.optimum.tolerance, 1.0e-7);
  EXPECT_EQ(c.optimum.max_iterations, 12);
  EXPECT_EQ(c.optimum.stationarity_tolerance, 1.0e-5);
  EXPECT_EQ(c.fixed_point.tolerance, 1.0e-7);  // the fixed point it is compared with uses the same tolerance
  EXPECT_EQ(periodicMethodFromString("optimum"), PeriodicMethod::Optimum);
  EXPECT_STREQ(toString(PeriodicMethod::Optimum), "optimum");
}

TEST(PeriodicConfig, ErrorsNameFileLineAndKey) {
  struct Case {
    std::string yaml, key, words;
  };
  const std::string t = "table: data/table_a.yaml\n";
  const Case cases[] = {
      {t + "periodc: {method: newton}\n", "periodc", "unknown"},
      {t + "periodic: {method: secant}\n", "periodic.method", "newton, picard or optimum"},
      {t + "periodic: {method: newton, stationarity_tolerance: 1.0e-6}\n", "periodic.stationarity_tolerance",
       "method: optimum only"},
      {t + "periodic: {method: optimum, stationarity_tolerance: 0}\n", "periodic.stationarity_tolerance", "positive"},
      {t + "weights: {P1: [[1.0e-14, 0], [0, 0]]}\nperiodic: {method: optimum}\n", "weights.P1", "positive definite"},
      {t + "periodic: {initial: [1.0e5]}\n", "periodic.initial", "[dP0, sP0]"},
      {t + "periodic: {initial: [3.0e7, 0]}\n", "periodic.initial", "outside [Pr, Ps]"},
      {t + "periodic: {tolerance: -1}\n", "periodic.tolerance", "positive"},
      {t + "building: {m1: 1000, k3: 1}\n", "building.k3", "unknown"},
      {t + "building: {m2: 0}\n", "building.m2", "positive"},
      {t + "excitation: {Omega: 10, frequency_hz: 2}\n", "excitation", "not both"},
      {t + "weights: {Q: [1.0e-12], R: 1.0e6}\n", "weights.Q", "2 values"},
      {t + "weights: {Q: [[1, 2], [3, 4]], R: 1.0e6}\n", "weights.Q", "symmetric"},
      {t + "weights: {Q: [1.0e-12, 1.0e-12], R: 0}\n", "weights.R", "positive"},
      {t + "weights: {P1: ricatti}\n", "weights.P1", "'are' or a 2x2 matrix"},
      {t + "bounds: {u_max: 1.0}\n", "bounds.u_max", "spool limit"},
      {t + "bounds: {stroke: 0.2}\n", "bounds.stroke", "not used"},
      {t + "sweep: {from_hz: 2, to_hz: 1, count: 3}\n", "sweep.to_hz", "exceed"},
      // a count that would be an allocation of its size (the fuzz target's peak memory)
      {t + "sweep: {from_hz: 1, to_hz: 2, count: 60000000}\n", "sweep.count", "at most 1000"},
      {t + "sweep: {frequencies_hz: [" +
           [] {
             std::string f;
             for (int k = 1; k <= 1001; ++k) f += (k > 1 ? ", " : "") + std::to_string(k);
             return f;
           }() +
           "]}\n",
       "sweep.frequencies_hz", "at most 1000"},
      {t + "excitation: {w0: 1.0e8}\n", "excitation", "half stroke"},
      // a leakage so large that the pressure states' ARE has no stabilising solution (the
      // config fuzz target's input that ended it)
      {"table: {Mt: 1500, Ap: 0.01, x0: 0.25, kappa: 1.05e9, Kl: 1.5e211, Ps: 21.0e6, Pr: 0.0, Cd: 0.61, rho: 870, "
       "nu: 4.0e-5, Rtr: 12, w: 0.05, A_leak: 1.0e-7, delta: 1.0e-5, alpha: 1.0e-4, u_max: 1.5e-3}\n",
       "table", "give weights.P1"},
      {"building: {m1: 1000}\n", "table", "missing required key"},
  };
  for (const Case& c : cases) {
    const InputError e = errorOf(c.yaml);
    EXPECT_EQ(e.key(), c.key) << c.yaml << "\n" << e.what();
    EXPECT_TRUE(contains(e.what(), c.words)) << c.yaml << "\n" << e.what();
    EXPECT_TRUE(contains(e.what(), "job.yaml")) << e.what();
    if (c.key != "table") {
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}
