// Qualification to a required response spectrum (problems/qualification.hpp): the AC156
// 0.5 g case passes and its drive, played on the project's own simulation of the table (the
// trial emulator: RK4 substeps under the drive held at the controller rate), keeps the TRS
// in the band; an RRS below the stroke corner fails on the stroke and passes at its max level.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/qualify_config.hpp"
#include "shaketraj/models/table_params.hpp"
#include "shaketraj/problems/qualification.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

// A job on table A with the defaults of a `qualify` job: solve's weights and bounds, 1 s of
// rest before the motion and 2 s after.
SeismicJob tableAJob() {
  SeismicJob j;
  j.problem.table = referenceTableA();
  j.problem.P1 = areTerminalWeight(j.problem.table, j.problem.Q, j.problem.R);
  j.problem.u_max = j.problem.table.u_max;
  j.problem.stroke = 0.98 * j.problem.table.x0;
  j.ends.lead_in = 1.0;
  j.ends.settle = 2.0;
  return j;
}

QualificationOptions withoutSearch() {
  QualificationOptions o;
  o.level_search.enabled = false;
  return o;
}

}  // namespace

TEST(Qualification, Ac156HalfGPassesAndItsDriveOnTheTableStaysInTheBand) {
  QualificationSpec spec;
  spec.rrs = ac156Spectrum(0.5, 0.0);  // 0.5 g from 1.3 to 8.3 Hz, 0.2 g at 33.3 Hz
  const SeismicJob job = tableAJob();
  const QualificationReport rep = qualify(job, spec, withoutSearch());
  const QualificationTrial& t = rep.trial;
  ASSERT_TRUE(t.converged()) << t.result.solution.summary.fullReport();
  EXPECT_TRUE(t.verdict.pass) << t.verdict.reason;
  EXPECT_EQ(rep.f.size(), 30u);  // 1/6 octave over 1.3-33.3 Hz
  EXPECT_TRUE(t.short_f.empty());
  EXPECT_TRUE(t.over_f.empty());
  EXPECT_GE(t.min_ratio, 0.9);
  EXPECT_LE(t.max_ratio, 1.3);
  EXPECT_GE(t.achieved.significant_duration, 16.0);
  EXPECT_EQ(rep.trials.size(), 1u);
  EXPECT_EQ(t.problem.t_begin, -1.0);  // the lead-in before the motion's start at 0
  EXPECT_NEAR(t.problem.t_end, 32.0, 1e-9);

  // The drive at 1024 Hz, played open loop on the emulated table from rest.
  DriveScaling metres;
  metres.unit = CommandUnit::Metre;
  const DriveSignal d = seismicDrive(t.result, 1024.0, t.problem.t_begin, metres);
  TrialEmulationOptions eo;
  eo.dt = d.dt();
  eo.t0 = d.t0;
  eo.noise_fraction = 0.0;
  const MeasuredTrial trial = emulateTrial(job.problem.table, d.u, {}, eo);
  const std::vector<double> a = trial.channel(TrialChannel::a);
  const std::vector<double> trs = testResponseSpectrum(a, eo.dt, rep.f);
  for (std::size_t j = 0; j < rep.f.size(); ++j) {
    const double q = trs[j] / t.rrs[j];
    EXPECT_GE(q, 0.9) << rep.f[j] << " Hz";
    EXPECT_LE(q, 1.3) << rep.f[j] << " Hz";
    EXPECT_NEAR(trs[j] / t.trs_achieved[j], 1.0, 0.02) << "the played TRS is the planned one, " << rep.f[j] << " Hz";
  }
  EXPECT_GE(groundMotionParameters(a, eo.dt).significant_duration, 16.0);
}

// SD / PSV = 1 / w exceeds stroke / (velocity limit) = 0.245 m / 0.7 m/s below about 0.45 Hz:
// an RRS there asks for stroke before valve flow.
TEST(Qualification, AnRrsBelowTheStrokeCornerFailsOnTheStrokeAndPassesAtItsMaxLevel) {
  QualificationSpec spec;
  spec.rrs.f = {0.2, 0.4};
  spec.rrs.a = {0.3 * kStandardGravity, 0.3 * kStandardGravity};
  spec.band = {0.2, 0.4};
  spec.duration = {2.0, 10.0, 2.0};
  QualificationOptions o;
  o.level_search.relative_width = 0.1;
  const SeismicJob job = tableAJob();
  const QualificationReport rep = qualify(job, spec, o);
  EXPECT_FALSE(rep.trial.verdict.pass);
  EXPECT_EQ(rep.trial.verdict.factor, LimitingFactor::Stroke) << rep.trial.verdict.reason;
  ASSERT_TRUE(rep.max_level.has_value());
  EXPECT_TRUE(rep.max_level_bounded);
  EXPECT_LT(*rep.max_level, 1.0);
  EXPECT_EQ(rep.limit.factor, LimitingFactor::Stroke) << rep.limit.reason;
  ASSERT_TRUE(rep.limit.scale.has_value());
  EXPECT_LE(*rep.limit.scale / *rep.max_level - 1.0, 0.1 + 1e-12);
  // The RRS scaled by its max level passes, qualified from the start.
  spec.level = *rep.max_level;
  const QualificationTrial at_max = qualifyAtLevel(job, spec, o, 1.0);
  EXPECT_TRUE(at_max.verdict.pass) << at_max.verdict.reason;
  EXPECT_GT(at_max.result.max_abs_x, 0.5 * job.problem.stroke) << "the stroke is what it uses";
}

TEST(Qualification, RefusesABandTheStepDoesNotResolve) {
  QualificationSpec spec;
  spec.rrs = ac156Spectrum(0.5, 0.0);
  QualificationOptions o;
  o.dt = 5e-3;  // 33.3 Hz needs 1 / (10 x 33.3) = 3 ms
  try {
    checkQualificationStep(spec, o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at most 0.003 s"), std::string::npos) << e.what();
  }
  spec.band = {1.3, 50.0};
  EXPECT_THROW(spec.validate(), std::invalid_argument) << "a band above the last corner";
  spec.band = {1.3, 33.3};
  spec.lower = 1.1;
  EXPECT_THROW(spec.validate(), std::invalid_argument) << "a tolerance that does not bracket 1";
}

// The synthesis is linear in its target, so a level's first motion (no correction) is another
// level's first motion scaled, and that level's first trajectory scaled is the better warm start
// of the two it has (the level search of data/qualify_ac156.yaml near its max level 7.829): from
// it the first solve reaches the same optimum in fewer iterations than from the trajectory of
// the other level's kept correction, whose target was corrected.
TEST(Qualification, ALevelsFirstSolveStartsFromAnotherLevelsFirstSolve) {
  const QualifyConfig c = loadQualifyConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/qualify_ac156.yaml");
  QualificationOptions o = c.options;
  o.level_search.enabled = false;
  const double from = 7.661, to = 7.829;
  const QualificationTrial near = qualifyAtLevel(c.job, c.spec, o, from);
  ASSERT_TRUE(near.converged()) << near.result.solution.summary.fullReport();
  ASSERT_TRUE(near.first.summary.converged());
  ASSERT_GE(near.corrections, 1) << "the kept solve is a corrected one";
  EXPECT_EQ(near.first.t.size(), near.result.solution.t.size());
  o.max_corrections = 0;
  auto scaled = [&](Solution<ShaketableModel<double>> s) {
    s.scaleTrajectory(to / from);
    return s;
  };
  const Solution<ShaketableModel<double>> from_first = scaled(near.first), from_kept = scaled(near.result.solution);
  const QualificationTrial a = qualifyAtLevel(c.job, c.spec, o, to, &from_first);
  const QualificationTrial b = qualifyAtLevel(c.job, c.spec, o, to, &from_kept);
  ASSERT_TRUE(a.converged()) << a.result.solution.summary.fullReport();
  ASSERT_TRUE(b.converged()) << b.result.solution.summary.fullReport();
  EXPECT_GT(a.result.max_abs_u, 0.99 * c.job.problem.u_max) << "the spool bound is active";
  const double J = b.result.solution.summary.objective;
  EXPECT_NEAR(a.result.solution.summary.objective, J, 1e-8 * J);
  const int na = a.result.solution.summary.pronto->iterations, nb = b.result.solution.summary.pronto->iterations;
  std::printf("level %.4g from level %.4g's first solve: %d iterations; from its kept correction: %d\n", to, from, na,
              nb);
  EXPECT_LT(na, nb);
}
