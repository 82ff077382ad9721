// Feasibility verdicts (issue 7): the spectral acceptance test, the limiting factor, and
// the scale search.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "shaketraj/io/check_config.hpp"
#include "shaketraj/problems/feasibility.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;

namespace {

// A "solved" result whose achieved acceleration is `gain` x the record (in bands), to
// test the judgement without solving.
struct Fixture {
  Accelerogram record;
  SeismicResult result;
  SeismicProblemSpec spec;
  Fixture(double gain_short, double gain_long) {
    record.dt = 0.01;
    for (int i = 0; i < 1000; ++i) {
      const double t = 0.01 * i;
      record.a.push_back(std::sin(2 * M_PI * 5 * t) + 0.5 * std::sin(2 * M_PI * 0.7 * t));
    }
    spec.table = referenceTableA();
    spec.t_end = record.endTime();
    auto& sol = result.solution;
    sol.summary.status = SolverStatus::Converged;
    // achieved on a 1 ms grid: the two components with their gains
    for (int i = 0; i <= 9990; ++i) {
      const double t = 1e-3 * i;
      sol.t.push_back(t);
      sol.x.push_back(Eigen::Vector4d::Zero());
      sol.u.push_back(Eigen::Matrix<double, 1, 1>::Zero());
      result.accel_achieved.push_back(gain_short * std::sin(2 * M_PI * 5 * t) +
                                      gain_long * 0.5 * std::sin(2 * M_PI * 0.7 * t));
    }
    result.window_last = sol.t.size() - 1;  // the record window is all of it
    result.max_abs_u = 0.3 * spec.u_max;
    result.max_abs_x = 0.3 * spec.stroke;
  }
};

}  // namespace

TEST(Feasibility, MatchingSpectraPass) {
  const Fixture f(1.0, 1.0);
  const Verdict v = judgeSeismic(f.result, f.record, f.spec, FeasibilityOptions{});
  EXPECT_TRUE(v.pass) << v.reason;
  EXPECT_EQ(v.factor, LimitingFactor::None);
  EXPECT_LT(std::abs(v.spectra.worst_ratio), 0.05);
  EXPECT_EQ(v.spectra.period.size(), 60u);
}

TEST(Feasibility, ShortPeriodShortfallIsBandwidthLongPeriodIsBaseline) {
  const Fixture s(0.7, 1.0);
  const Verdict vs = judgeSeismic(s.result, s.record, s.spec, FeasibilityOptions{});
  EXPECT_FALSE(vs.pass);
  EXPECT_EQ(vs.factor, LimitingFactor::Bandwidth) << vs.reason;
  EXPECT_LT(vs.spectra.worst_period, 0.5);
  EXPECT_LT(vs.spectra.worst_ratio, -0.1);

  const Fixture l(1.0, 0.6);
  const Verdict vl = judgeSeismic(l.result, l.record, l.spec, FeasibilityOptions{});
  EXPECT_FALSE(vl.pass);
  EXPECT_EQ(vl.factor, LimitingFactor::Baseline) << vl.reason;

  // An overshoot beyond +30% fails too.
  const Fixture o(1.5, 1.0);
  EXPECT_FALSE(judgeSeismic(o.result, o.record, o.spec, FeasibilityOptions{}).pass);
}

TEST(Feasibility, ActiveOrNearlyUsedBoundsNameTheLimit) {
  Fixture f(0.7, 1.0);
  f.result.solution.summary.active.push_back(ActiveConstraint{"spool u <= 0.0015", 1.0, 1.2, 0.004});
  EXPECT_EQ(judgeSeismic(f.result, f.record, f.spec, FeasibilityOptions{}).factor, LimitingFactor::Velocity);
  f.result.solution.summary.active.push_back(ActiveConstraint{"table x >= -0.245", 2.0, 2.5, 0.001});
  const Verdict v = judgeSeismic(f.result, f.record, f.spec, FeasibilityOptions{});
  EXPECT_EQ(v.factor, LimitingFactor::Stroke) << "the tightest bound wins: " << v.reason;
  EXPECT_EQ(v.active.front().t_begin, 1.0 + f.spec.t_begin);

  Fixture n(0.7, 1.0);
  n.result.max_abs_u = 0.95 * n.spec.u_max;
  EXPECT_EQ(judgeSeismic(n.result, n.record, n.spec, FeasibilityOptions{}).factor, LimitingFactor::Velocity);

  Fixture c(1.0, 1.0);  // a crossed bound fails even when the spectra match
  c.result.solution.summary.active.push_back(ActiveConstraint{"P1 <= Ps", 3.0, 3.01, -0.002});
  const Verdict vc = judgeSeismic(c.result, c.record, c.spec, FeasibilityOptions{});
  EXPECT_FALSE(vc.pass);
  EXPECT_EQ(vc.factor, LimitingFactor::Force);

  Fixture s(1.0, 1.0);
  s.result.solution.summary.status = SolverStatus::MaxIterations;
  s.result.solution.x_desired.assign(s.result.solution.t.size(), Eigen::Vector4d::Zero());
  const Verdict vs = judgeSeismic(s.result, s.record, s.spec, FeasibilityOptions{});
  EXPECT_FALSE(vs.pass);
  EXPECT_EQ(vs.factor, LimitingFactor::Solver);
  // A solve that stops where the desired displacement itself is beyond the stroke: stroke.
  s.result.solution.x_desired[500](0) = -1.1 * s.spec.stroke;
  const Verdict vx = judgeSeismic(s.result, s.record, s.spec, FeasibilityOptions{});
  EXPECT_FALSE(vx.pass);
  EXPECT_EQ(vx.factor, LimitingFactor::Stroke) << vx.reason;
  EXPECT_NE(vx.reason.find("desired displacement"), std::string::npos) << vx.reason;
}

TEST(Feasibility, ScaleSearchBracketsTheThreshold) {
  ScaleSearchOptions o;
  o.relative_width = 0.01;
  o.max_solves = 30;
  const double threshold = 2.7;
  int calls = 0;
  auto passes = [&](double k) {
    ++calls;
    return k <= threshold;
  };
  const ScaleBracket up = bracketScale(passes, o, true);
  ASSERT_TRUE(up.lo && up.hi);
  EXPECT_LE(*up.lo, threshold);
  EXPECT_GT(*up.hi, threshold);
  EXPECT_LE(*up.hi / *up.lo - 1, o.relative_width);
  EXPECT_EQ(static_cast<std::size_t>(calls), up.tried.size());
  EXPECT_EQ(up.tried.front(), 2.0);  // first the doubling

  calls = 0;
  const ScaleBracket down = bracketScale([&](double k) { return k <= 0.3; }, o, false);
  ASSERT_TRUE(down.lo && down.hi);
  EXPECT_LE(*down.lo, 0.3);
  EXPECT_GT(*down.hi, 0.3);

  // The search range ends: passing everywhere gives lo = max_scale and no hi.
  const ScaleBracket all = bracketScale([](double) { return true; }, o, true);
  EXPECT_EQ(*all.lo, 8.0);
  EXPECT_FALSE(all.hi);
  // and max_solves bounds the work.
  o.max_solves = 3;
  const ScaleBracket few = bracketScale(passes, o, true);
  EXPECT_EQ(few.tried.size(), 2u);
}

TEST(Feasibility, CheckOfAShortWindowGivesAVerdict) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  CheckConfig c = parseCheckConfig("table: " + src + "/data/table_a.yaml\n" + "record: {path: " + src +
                                       "/data/synthetic_default.csv, units: g, window: [3, 4.5]}\n"
                                       "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
                                       "check: {scale_search: {enabled: false}}\n",
                                   "check.yaml");
  const Accelerogram rec = readRecord(c.job.record);
  const FeasibilityReport r = checkFeasibility(rec, c.job, c.check);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.search_skipped_reason, "disabled");
  EXPECT_EQ(r.verdict.status, SolverStatus::Converged);
  EXPECT_TRUE(r.verdict.pass) << r.verdict.reason;
  EXPECT_EQ(r.verdict.spectra.period.size(), 60u);
  const std::string js = checkSummaryJson(r, c).dump();
  EXPECT_NE(js.find("\"verdict\": \"pass\""), std::string::npos) << js;
}

// What caps the largest passing scale is named on a pass too, with the scale at which it binds.
TEST(Feasibility, TheLimitIsTheVerdictAtTheSmallestFailingScale) {
  auto trial = [](double k, bool pass, LimitingFactor f) {
    Verdict v;
    v.scale = k;
    v.pass = pass;
    v.factor = f;
    v.reason = "at " + std::to_string(k);
    return v;
  };
  const std::vector<Verdict> up = {trial(1, true, LimitingFactor::None), trial(2, true, LimitingFactor::None),
                                   trial(4, false, LimitingFactor::Stroke),
                                   trial(2.83, false, LimitingFactor::Velocity),
                                   trial(2.38, true, LimitingFactor::None)};
  const ScaleLimit l = scaleLimit(up, 2.83);
  EXPECT_EQ(l.factor, LimitingFactor::Velocity);
  ASSERT_TRUE(l.scale.has_value());
  EXPECT_EQ(*l.scale, 2.83);
  EXPECT_EQ(l.reason, up[3].reason);
  // Passing up to the search's end: nothing found caps it.
  const ScaleLimit none = scaleLimit(up, std::nullopt);
  EXPECT_EQ(none.factor, LimitingFactor::None);
  EXPECT_FALSE(none.scale.has_value());
  // A failing verdict without a search binds at the configured scale.
  EXPECT_EQ(scaleLimit({trial(1, false, LimitingFactor::Bandwidth)}, 1.0).factor, LimitingFactor::Bandwidth);

  // The summary and the report say it, in absolute scale.
  FeasibilityReport r;
  r.verdict = up[0];
  r.verdict.status = SolverStatus::Converged;
  r.trials = up;
  r.max_scale = 2.38;
  r.max_scale_bounded = true;
  r.limit = l;
  CheckConfig c;
  c.job.record.scale = 0.5;
  const std::string js = checkSummaryJson(r, c).dump();
  EXPECT_NE(js.find("\"verdict\": \"pass\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"limiting_factor\": \"velocity\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"limiting_scale\": 1.415"), std::string::npos) << js;
  const std::string text = formatCheckReport(r, c);
  EXPECT_NE(text.find("limit       velocity, binding at 1.415 x the record: at 2.83"), std::string::npos) << text;
  r.limit = none;
  r.max_scale_bounded = false;
  r.max_scale = 8.0;
  EXPECT_NE(formatCheckReport(r, c).find("limit       none found: it passes up to 4 x, the search's upper end"),
            std::string::npos)
      << formatCheckReport(r, c);
}

// A search on a real record: a pass names its limit, and every solve prints its line.
TEST(Feasibility, ASearchNamesTheLimitOfAPassAndPrintsEverySolve) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  CheckConfig c = parseCheckConfig("table: " + src + "/data/table_a.yaml\n" + "record: {path: " + src +
                                       "/data/synthetic_default.csv, units: g, window: [3, 4.5]}\n"
                                       "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
                                       "ends: {lead_in: 1, settle: 3}\n"
                                       "check: {scale_search: {relative_width: 0.1}}\n",
                                   "check.yaml");
  const Accelerogram rec = readRecord(c.job.record);
  std::vector<std::string> lines;
  c.check.progress = [&](const std::string& l) { lines.push_back(l); };
  const FeasibilityReport r = checkFeasibility(rec, c.job, c.check);
  ASSERT_TRUE(r.verdict.pass) << r.verdict.reason;
  EXPECT_EQ(r.verdict.factor, LimitingFactor::None) << "the verdict at scale 1";
  ASSERT_TRUE(r.max_scale_bounded) << formatCheckReport(r, c);
  ASSERT_TRUE(r.limit.scale.has_value());
  EXPECT_GT(*r.limit.scale, *r.max_scale);
  EXPECT_NE(r.limit.factor, LimitingFactor::None);
  EXPECT_NE(r.limit.factor, LimitingFactor::Solver);
  EXPECT_FALSE(r.limit.reason.empty());
  EXPECT_EQ(lines.size(), static_cast<std::size_t>(r.solves)) << "one line per solve, retries included";
  EXPECT_GE(static_cast<std::size_t>(r.solves), r.trials.size());
  // A warm-started solve names the scale whose optimum it started from: one solved before it.
  ASSERT_FALSE(lines.empty());
  const std::string from = ", from the optimum at scale ";
  EXPECT_EQ(lines.front().find(from), std::string::npos) << "the first solve starts from rest: " << lines.front();
  std::vector<double> before;
  int warm = 0;
  for (const std::string& l : lines) {
    double k = 0;
    ASSERT_EQ(std::sscanf(l.c_str(), "check: scale %lf", &k), 1) << l;
    if (const std::size_t at = l.find(from); at != std::string::npos) {
      const double k0 = std::stod(l.substr(at + from.size()));
      EXPECT_TRUE(std::any_of(before.begin(), before.end(), [&](double b) { return std::abs(b / k0 - 1) < 1e-3; }))
          << l;
      ++warm;
    }
    before.push_back(k);
  }
  EXPECT_GT(warm, 0) << "the search's solves start from earlier optima";
}

TEST(Feasibility, CheckConfigErrorsNameTheKey) {
  const std::string src = SHAKETRAJ_SOURCE_DIR;
  const std::string head =
      "table: " + src + "/data/table_a.yaml\nrecord: {path: " + src + "/data/synthetic_default.csv}\n";
  auto keyOf = [&](const std::string& extra) {
    try {
      parseCheckConfig(head + extra, "c.yaml");
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("(none)");
  };
  EXPECT_EQ(keyOf("check: {bandd: [-0.1, 0.3]}\n"), "check.bandd");
  EXPECT_EQ(keyOf("check: {band: [0.1, 0.3]}\n"), "check.band[0]");
  EXPECT_EQ(keyOf("check: {scale_search: {max_scale: 0.5}}\n"), "check.scale_search.max_scale");
  EXPECT_EQ(keyOf("check: {spectrum: {period_min: 2, period_max: 1}}\n"), "check.spectrum");
  EXPECT_EQ(keyOf("chek: {}\n"), "chek");
}

// A trial whose solve did not converge reports no error figures (its last iterate may have
// diverged, e.g. max |u| of 1e14 m), only its status.
TEST(Feasibility, UnconvergedTrialsReportNoFigures) {
  FeasibilityReport r;
  Verdict ok;
  ok.status = SolverStatus::Converged;
  ok.max_abs_u = 1.2e-3;
  Verdict bad;
  bad.status = SolverStatus::LineSearchFailed;
  bad.factor = LimitingFactor::Solver;
  bad.scale = 4.0;
  bad.max_abs_u = 2.2e14;
  bad.errors.rms_accel_error = 6e10;
  r.verdict = ok;
  r.trials = {ok, bad};
  CheckConfig c;
  const std::string json = checkSummaryJson(r, c).dump();
  EXPECT_EQ(json.find("2.2e+14"), std::string::npos) << json;
  EXPECT_EQ(json.find("6e+10"), std::string::npos) << json;
  EXPECT_NE(json.find("0.0012"), std::string::npos) << json;
  EXPECT_NE(json.find("line_search_failed"), std::string::npos) << json;
  EXPECT_NE(json.find("null"), std::string::npos) << json;
}
