// Example I where the record asks more than the table has (docs/algorithms.md#bounds): PRONTO
// with the barrier driven to exactness either ends strictly inside every hard bound at every
// point of its grid, with the objective of the hard-bound transcription (Ipopt), or says
// `infeasible` with the worst crossing; it never reports `converged` with a violation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "shaketraj/io/record.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

// El Centro 1940 NS, the whole record at `scale`, prepared as the shipped data/elcentro.yaml
// says (its record and eq. 13 weights).
ConsistentMotion elCentro(double scale) {
  SolveConfig c = loadSolveConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/elcentro.yaml");
  c.record.scale = scale;
  return ConsistentMotion(readRecord(c.record), c.motion);
}

// Table A on [t_begin, t_end], the weights of data/elcentro.yaml, starting on the consistent
// motion at t_begin (as windowSeismic does).
SeismicProblemSpec window(const ConsistentMotion& motion, double t_begin, double t_end) {
  SeismicProblemSpec spec;
  spec.table = referenceTableA();
  spec.t_begin = t_begin;
  spec.t_end = t_end;
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  const ConsistentMotion::Point q = motion.eval(t_begin);
  spec.x0 << q.x, q.v, spec.table.Mt / spec.table.Ap * q.a_c, 0.0;
  return spec;
}

SeismicSolverOptions pronto(ProntoBackend backend) {
  SeismicSolverOptions o;
  o.pronto.backend = backend;
  return o;
}

SeismicSolverOptions ipopt(double grid_dt) {
  SeismicSolverOptions o;
  o.method = SeismicSolverOptions::Method::Ipopt;
  o.ipopt.grid_dt = grid_dt;
  return o;
}

// Every point of the solution grid within the spool and stroke bounds.
void expectInside(const SeismicResult& r, const SeismicProblemSpec& spec) {
  const auto& sol = r.solution;
  double u = 0, x = 0;
  for (std::size_t k = 0; k < sol.t.size(); ++k) {
    u = std::max(u, std::abs(sol.u[k](0)));
    x = std::max(x, std::abs(sol.x[k](0)));
  }
  EXPECT_LE(u, spec.u_max) << sol.summary.fullReport();
  EXPECT_LE(x, spec.stroke) << sol.summary.fullReport();
  EXPECT_FALSE(sol.summary.violation.has_value()) << sol.summary.fullReport();
}

// The status says `converged` only with every bound held; otherwise `infeasible` with the
// violation named.
void expectHonest(const SeismicResult& r, const SeismicProblemSpec& spec) {
  const SolverSummary& s = r.solution.summary;
  if (s.converged()) {
    expectInside(r, spec);
  } else {
    EXPECT_EQ(s.status, SolverStatus::Infeasible) << s.fullReport();
    ASSERT_TRUE(s.violation.has_value()) << s.fullReport();
    EXPECT_LT(s.violation->slack, 0.0);
  }
}

// `s` with its states and inputs multiplied by k (a scaled neighbouring optimum as a warm start).
Solution<ShaketableModel<double>> scaled(Solution<ShaketableModel<double>> s, double k) {
  s.scaleTrajectory(k);
  return s;
}

// A rule that ends some barrier stages early: the solve from `start` with the options `o` and
// with `off` (the same, the rule switched off) both converge to the same optimum, whose
// objective `J` receives; the first inside every bound, with the spool bound active, in fewer
// iterations; `check` looks at the first's iteration log.
void expectTheEarlyEndSavesIterations(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                      const SeismicSolverOptions& o, const SeismicSolverOptions& off,
                                      const Solution<ShaketableModel<double>>& start, const char* what,
                                      const std::function<void(const std::vector<ProntoIteration>&)>& check,
                                      double& J) {
  const SeismicResult early = solveSeismic(motion, spec, o, &start);
  const SeismicResult full = solveSeismic(motion, spec, off, &start);
  ASSERT_TRUE(early.solution.summary.converged()) << early.solution.summary.fullReport();
  ASSERT_TRUE(full.solution.summary.converged()) << full.solution.summary.fullReport();
  expectInside(early, spec);
  EXPECT_GT(early.max_abs_u, 0.99 * spec.u_max) << "the spool bound is active";
  check(early.solution.summary.pronto->log);
  J = full.solution.summary.objective;
  EXPECT_NEAR(early.solution.summary.objective, J, 1e-8 * J);
  const int n_early = early.solution.summary.pronto->iterations, n_full = full.solution.summary.pronto->iterations;
  std::printf("%s: %d iterations, %d with the outside stages solved\n", what, n_early, n_full);
  EXPECT_LT(n_early, n_full);
}

}  // namespace

// El Centro x 2.5, first 10 s: the spool bound is active on several stretches (the record
// asks for up to 1.62 mm of a 1.5 mm valve). The default discrete back end converges inside
// the bounds at every grid point.
TEST(SeismicBounds, ElCentroTimesTwoAndAHalfHoldsTheSpool) {
  const ConsistentMotion motion = elCentro(2.5);
  const SeismicProblemSpec spec = window(motion, 0.0, 10.0);
  const SeismicResult d = solveSeismic(motion, spec, pronto(ProntoBackend::Discrete));
  ASSERT_TRUE(d.solution.summary.converged()) << d.solution.summary.fullReport();
  expectInside(d, spec);
  int spool = 0;
  for (const ActiveConstraint& a : d.solution.summary.active)
    spool += a.name.find(kSeismicBoundSpool) != std::string::npos;
  EXPECT_GE(spool, 2) << d.solution.summary.fullReport();
  EXPECT_GT(d.max_abs_u, 0.99 * spec.u_max);
}

// The stretch of El Centro x 2.5 where the spool bound is active first (2.15-2.20 s), on
// 1.5-3.5 s: both PRONTO back ends converge inside the bounds with the objective of Ipopt's
// hard bounds on a 1 ms Hermite-Simpson grid, within 1e-4 relative.
TEST(SeismicBounds, BothBackEndsMatchIpoptWhereTheSpoolBoundIsActive) {
  const ConsistentMotion motion = elCentro(2.5);
  const SeismicProblemSpec spec = window(motion, 1.5, 3.5);
  const SeismicResult i = solveSeismic(motion, spec, ipopt(1e-3));
  ASSERT_TRUE(i.solution.summary.converged()) << i.solution.summary.fullReport();
  const double Ji = i.solution.summary.objective;
  for (const ProntoBackend b : {ProntoBackend::Discrete, ProntoBackend::Continuous}) {
    SCOPED_TRACE(toString(b));
    const SeismicResult r = solveSeismic(motion, spec, pronto(b));
    ASSERT_TRUE(r.solution.summary.converged()) << r.solution.summary.fullReport();
    expectInside(r, spec);
    EXPECT_GT(r.max_abs_u, 0.99 * spec.u_max) << "the spool bound is active";
    const double J = r.solution.summary.objective;
    std::printf("%s: J %.10g  ipopt (1 ms) J %.10g  rel %.2e  %s\n", toString(b), J, Ji, std::abs(J - Ji) / Ji,
                r.solution.summary.briefReport().c_str());
    EXPECT_LT(std::abs(J - Ji), 1e-4 * Ji);
  }
}

// A warm start from the optimum at a nearby scale, scaled (as check's and qualify's searches
// start their solves): the continuation starts at BarrierOptions::warm_start_epsilon with a
// short extension, one stage before the last, instead of at epsilon0. On El Centro x 2.5
// (10 s, the spool bound active) it reaches the optimum of a cold solve, inside the bounds, in
// fewer iterations, from 1 % above and from 1 % below; with the option off the warm start runs
// the cold stages. Cold or warm the continuation (primal-dual barrier Hessians, inexact stages,
// docs/algorithms.md#bounds) takes at most kMaxIterations (measured: 14-15 cold, 8-9 warm;
// the stages outside a bound are solved, not ended at stage_epsilon_tolerance) and
// ends on the optimum of the primal continuation with exact stages (delta0 0.1,
// infeasible_delta_factor 0.01: 25-27 iterations cold, 17-18 warm) to 1e-8.
TEST(SeismicBounds, AWarmStartFromANearbyScaleStartsNearTheLastBarrierStage) {
  constexpr int kMaxIterations = 15;
  const ConsistentMotion base = elCentro(2.5);
  const SeismicProblemSpec spec = window(base, 0.0, 10.0);
  const SeismicResult r0 = solveSeismic(base, spec, pronto(ProntoBackend::Discrete));
  ASSERT_TRUE(r0.solution.summary.converged()) << r0.solution.summary.fullReport();
  EXPECT_LE(r0.solution.summary.pronto->iterations, kMaxIterations) << r0.solution.summary.fullReport();
  {
    SeismicSolverOptions primal = pronto(ProntoBackend::Discrete);
    BarrierOptions& b = primal.pronto.driver.barrier;
    b.primal_dual = false;
    b.delta0 = 0.1;
    b.infeasible_delta_factor = 0.01;
    b.stage_epsilon_tolerance = 0.0;
    const SeismicResult p = solveSeismic(base, spec, primal);
    ASSERT_TRUE(p.solution.summary.converged()) << p.solution.summary.fullReport();
    const double J = p.solution.summary.objective;
    std::printf("cold: %d iterations; primal, exact stages: %d\n", r0.solution.summary.pronto->iterations,
                p.solution.summary.pronto->iterations);
    EXPECT_NEAR(r0.solution.summary.objective, J, 1e-8 * J);
    EXPECT_GT(p.solution.summary.pronto->iterations, r0.solution.summary.pronto->iterations);
  }
  for (const double k : {1.01, 0.99}) {
    SCOPED_TRACE(k);
    const ConsistentMotion motion = elCentro(2.5 * k);
    const SeismicProblemSpec sk = window(motion, 0.0, 10.0);
    const Solution<ShaketableModel<double>> start = scaled(r0.solution, k);
    const SeismicSolverOptions o = pronto(ProntoBackend::Discrete);
    const SeismicResult cold = solveSeismic(motion, sk, o);
    const SeismicResult warm = solveSeismic(motion, sk, o, &start);
    ASSERT_TRUE(cold.solution.summary.converged()) << cold.solution.summary.fullReport();
    ASSERT_TRUE(warm.solution.summary.converged()) << warm.solution.summary.fullReport();
    expectInside(warm, sk);
    EXPECT_GT(warm.max_abs_u, 0.99 * sk.u_max) << "the spool bound is active";
    const double J = cold.solution.summary.objective;
    EXPECT_NEAR(warm.solution.summary.objective, J, 1e-8 * J);
    const ProntoDetails& w = *warm.solution.summary.pronto;
    EXPECT_DOUBLE_EQ(w.log.front().epsilon, o.pronto.driver.barrier.warm_start_epsilon);
    const int cold_iterations = cold.solution.summary.pronto->iterations, warm_iterations = w.iterations;
    std::printf("scale x %.2f: cold %d iterations, warm %d\n", k, cold_iterations, warm_iterations);
    EXPECT_LT(warm_iterations, cold_iterations);
    EXPECT_LE(cold_iterations, kMaxIterations);
    EXPECT_LE(warm_iterations, kMaxIterations);
    SeismicSolverOptions off = o;
    off.pronto.driver.barrier.warm_start_epsilon = 0.0;
    const SeismicResult all = solveSeismic(motion, sk, off, &start);
    ASSERT_TRUE(all.solution.summary.converged()) << all.solution.summary.fullReport();
    EXPECT_DOUBLE_EQ(all.solution.summary.pronto->log.front().epsilon, o.pronto.driver.barrier.epsilon0);
  }
}

// A warm start from the optimum 4.4 % below, scaled up across the spool bound (as check's search
// starts a solve above a scale that passed): with warm_outside_stage_tolerance its stages outside
// the bound end after a step or two, and the solve reaches the optimum it reaches with those
// stages solved to the end, in fewer iterations.
TEST(SeismicBounds, AWarmStartEndsItsStagesOutsideABoundEarly) {
  const ConsistentMotion below = elCentro(2.181);
  const SeismicSolverOptions o = pronto(ProntoBackend::Discrete);
  const SeismicResult r0 = solveSeismic(below, window(below, 0.0, 10.0), o);
  ASSERT_TRUE(r0.solution.summary.converged()) << r0.solution.summary.fullReport();
  const ConsistentMotion motion = elCentro(2.278);
  SeismicSolverOptions solved = o;
  solved.pronto.driver.barrier.warm_outside_stage_tolerance = 0.0;
  double J = 0.0;
  expectTheEarlyEndSavesIterations(
      motion, window(motion, 0.0, 10.0), o, solved, scaled(r0.solution, 2.278 / 2.181), "warm start across the bound",
      [](const std::vector<ProntoIteration>& log) {
        EXPECT_TRUE(std::any_of(log.begin(), log.end(), [&](const ProntoIteration& it) {
          return it.stage > 0 && it.epsilon == log.front().epsilon;
        })) << "the first stage ends outside the bound and is solved again with a steeper extension";
      },
      J);
}

// A warm start well inside every bound whose optimum lies on the spool bound (El Centro x 2.5's
// own optimum scaled by 0.6, as `qualify` starts a level from the optimum of a higher one): the
// continuation starts at the last weight, and each of its stages ends outside the bound. With
// last_weight_outside_inexact those stages end as outside stages do, and the solve reaches the
// optimum it reaches with them solved to the end, in fewer iterations.
TEST(SeismicBounds, AStageOutsideABoundAtTheLastWeightEndsEarly) {
  const ConsistentMotion motion = elCentro(2.5);
  const SeismicProblemSpec spec = window(motion, 0.0, 10.0);
  const SeismicSolverOptions o = pronto(ProntoBackend::Discrete);
  const SeismicResult optimum = solveSeismic(motion, spec, o);
  ASSERT_TRUE(optimum.solution.summary.converged()) << optimum.solution.summary.fullReport();
  SeismicSolverOptions solved = o;
  solved.pronto.driver.barrier.last_weight_outside_inexact = false;
  const double epsilon_min = o.pronto.driver.barrier.epsilon_min;
  double J = 0.0;
  expectTheEarlyEndSavesIterations(
      motion, spec, o, solved, scaled(optimum.solution, 0.6), "warm start inside, optimum on the bound",
      [&](const std::vector<ProntoIteration>& log) {
        EXPECT_EQ(log.front().epsilon, epsilon_min) << "the first curve is inside: the last weight";
        EXPECT_GT(log.back().stage, 0) << "the first stage ends outside the bound";
      },
      J);
  EXPECT_NEAR(optimum.solution.summary.objective, J, 1e-8 * J);
}

// A stage solved again with a steeper extension (it ended outside the spool bound) starts with a
// first-order iteration (ProntoOptions::resolve_first_order): its first curve lies in the
// extension whose curvature has just grown 100-fold, where the Newton LQ problem breaks down and
// is retried damped before the first-order one is taken. On El Centro x 2.5 (10 s) cold: the
// same optimum in fewer backward sweeps than with Newton at once.
TEST(SeismicBounds, ASteeperExtensionStartsWithAFirstOrderIteration) {
  const ConsistentMotion motion = elCentro(2.5);
  const SeismicProblemSpec spec = window(motion, 0.0, 10.0);
  const SeismicSolverOptions o = pronto(ProntoBackend::Discrete);
  SeismicSolverOptions newton = o;
  newton.pronto.driver.resolve_first_order = 0;
  const SeismicResult first = solveSeismic(motion, spec, o);
  const SeismicResult at_once = solveSeismic(motion, spec, newton);
  ASSERT_TRUE(first.solution.summary.converged()) << first.solution.summary.fullReport();
  ASSERT_TRUE(at_once.solution.summary.converged()) << at_once.solution.summary.fullReport();
  expectInside(first, spec);
  // the first iteration of every stage that solves the last one again with a smaller delta
  auto steepened = [](const std::vector<ProntoIteration>& log) {
    std::vector<const ProntoIteration*> out;
    for (std::size_t i = 1; i < log.size(); ++i)
      if (log[i].stage != log[i - 1].stage && log[i].epsilon == log[i - 1].epsilon && log[i].delta > 0.0 &&
          log[i].delta < log[i - 1].delta)
        out.push_back(&log[i]);
    return out;
  };
  const ProntoDetails& d = *first.solution.summary.pronto;
  const std::vector<const ProntoIteration*> starts = steepened(d.log);
  ASSERT_FALSE(starts.empty()) << "the first stage ends outside the spool bound";
  for (const ProntoIteration* it : starts) {
    EXPECT_FALSE(it->newton) << "iteration " << it->index;
    EXPECT_EQ(it->fallback, "first order on the steeper extension") << "iteration " << it->index;
  }
  const ProntoDetails& n = *at_once.solution.summary.pronto;
  ASSERT_EQ(steepened(n.log).size(), starts.size());
  const double J = at_once.solution.summary.objective;
  EXPECT_NEAR(first.solution.summary.objective, J, 1e-8 * J);
  std::printf("backward sweeps: %d with a first-order start of each steeper stage, %d with Newton at once\n",
              d.backward_sweeps, n.backward_sweeps);
  EXPECT_LT(d.backward_sweeps, n.backward_sweeps);
  EXPECT_LE(d.iterations, n.iterations);
}

// El Centro x 3 on a table with 200 mm of stroke: the record's consistent motion leaves the
// stroke; the optimum holds it.
TEST(SeismicBounds, ElCentroTimesThreeHoldsTheStroke) {
  const ConsistentMotion motion = elCentro(3.0);
  SeismicProblemSpec spec = window(motion, 0.0, 10.0);
  spec.stroke = 0.2;
  double xd = 0;
  for (double t = 0; t <= 10.0; t += 1e-3) xd = std::max(xd, std::abs(motion.eval(t).x));
  ASSERT_GT(xd, spec.stroke) << "the desired motion must leave the stroke";
  const SeismicResult d = solveSeismic(motion, spec, pronto(ProntoBackend::Discrete));
  ASSERT_TRUE(d.solution.summary.converged()) << d.solution.summary.fullReport();
  expectInside(d, spec);
  EXPECT_GT(d.max_abs_x, 0.99 * spec.stroke) << "the stroke bound is active";
}

// A spool bound 10 % below the unconstrained optimum's largest spool: on either back end the
// solve is either converged inside the bounds or infeasible, never converged with a violation
// (and with an input bound a feasible trajectory exists, so it converges).
TEST(SeismicBounds, ABoundTheUnconstrainedOptimumCrossesBy10PercentIsHeld) {
  const ConsistentMotion motion = elCentro(1.0);
  SeismicProblemSpec spec = window(motion, 1.0, 3.0);
  spec.u_max = 1.0;  // no spool bound in effect
  const SeismicResult free = solveSeismic(motion, spec, pronto(ProntoBackend::Discrete));
  ASSERT_TRUE(free.solution.summary.converged()) << free.solution.summary.fullReport();
  spec.u_max = free.max_abs_u / 1.1;
  for (const ProntoBackend b : {ProntoBackend::Discrete, ProntoBackend::Continuous}) {
    SCOPED_TRACE(toString(b));
    const SeismicResult r = solveSeismic(motion, spec, pronto(b));
    expectHonest(r, spec);
    EXPECT_TRUE(r.solution.summary.converged()) << r.solution.summary.fullReport();
    EXPECT_GT(r.solution.summary.objective, free.solution.summary.objective);
  }
}

// A start outside the stroke: no trajectory within the bounds exists; both back ends say
// `infeasible`, naming the stroke bound at the start.
TEST(SeismicBounds, AStartOutsideTheStrokeIsInfeasible) {
  const ConsistentMotion motion = elCentro(1.0);
  SeismicProblemSpec spec = window(motion, 0.0, 1.0);
  spec.stroke = 0.1;
  spec.x0(0) = 0.11;
  for (const ProntoBackend b : {ProntoBackend::Discrete, ProntoBackend::Continuous}) {
    SCOPED_TRACE(toString(b));
    const SeismicResult r = solveSeismic(motion, spec, pronto(b));
    const SolverSummary& s = r.solution.summary;
    EXPECT_EQ(s.status, SolverStatus::Infeasible) << s.fullReport();
    ASSERT_TRUE(s.violation.has_value()) << s.fullReport();
    EXPECT_NE(s.violation->name.find(kSeismicBoundStroke), std::string::npos) << s.violation->name;
    EXPECT_LT(s.violation->t, 0.1);
    EXPECT_NEAR(s.violation->amount, 0.01, 1e-3);
  }
}
