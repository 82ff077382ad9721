// Example II (data/hybrid.yaml) solved by PRONTO and by the Ipopt Hermite–Simpson
// transcription on the fixed-start period from the Newton fixed point x0 of the period map
// (eq. 17 with P1 from the ARE), on 2 ms and 0.5 ms intervals: the objectives agree within
// 1e-3 relative, the difference shrinks as the grid is refined, and u(t) agrees within 1% RMS
// on PRONTO's grid at 0.5 ms (issue 6, its periodic part). NLopt single shooting on the
// full period takes 40-50 s: a figure of bench/bench_periodic_backends (docs/hybrid.md), with
// the periodic optimum by both PRONTO and Ipopt (asserted in test_periodic_optimum.cpp);
// here it is checked on the first 50 ms. Last, the discrete back end's figures of the
// example against the CVODES ones on a refined grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "shaketraj/problems/hybrid.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/shooting.hpp"
#include "shaketraj/solvers/transcription.hpp"

using namespace shaketraj;
using M = HybridPeriodicProblem::Model;
using PeriodSolution = shaketraj::Solution<M>;

namespace {

HybridProblemSpec exampleSpec() {
  HybridProblemSpec s;
  s.table = referenceTableA();
  return s;  // docs/models.md#table-a: the building and the 2 Hz shaker force are the defaults
}

// The fixed-point tests' PRONTO settings on the continuous back end (CVODES), the reference
// of these cross-checks: the barrier started at its last weight (the bounds are far from
// active on this problem).
ProntoSolverOptions testPronto() {
  ProntoSolverOptions o = FixedPointOptions::defaultPronto();
  o.backend = ProntoBackend::Continuous;
  o.driver.barrier.epsilon0 = o.driver.barrier.epsilon_min;
  return o;
}

// The Newton fixed point of pi for data/hybrid.yaml (docs/hybrid.md) [Pa].
const Eigen::Vector2d kFixedPoint(-38981.416, -769.7528);

// RMS(u_a - u_b)/RMS(u_b) at the times of b, u_a linearly interpolated (exact where the
// grids coincide); with margin > 0 only at the times of b at least margin from either end.
double relativeRmsDifference(const PeriodSolution& a, const PeriodSolution& b, double margin = 0.0) {
  double du = 0, uu = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < b.t.size(); ++k) {
    const double t = b.t[k];
    if (t < b.t.front() + margin || t > b.t.back() - margin) continue;
    while (j + 2 < a.t.size() && a.t[j + 1] < t) ++j;
    const double s = std::clamp((t - a.t[j]) / (a.t[j + 1] - a.t[j]), 0.0, 1.0);
    const double ua = (1 - s) * a.u[j](0) + s * a.u[j + 1](0);
    du += std::pow(ua - b.u[k](0), 2);
    uu += std::pow(b.u[k](0), 2);
  }
  return std::sqrt(du / uu);
}

}  // namespace

TEST(PeriodicBackends, IpoptAgreesWithProntoFromTheFixedPoint) {
  const HybridPeriodicProblem hp(exampleSpec());
  const auto pr = hp.problem(kFixedPoint);
  const Eigen::Vector2d s = hp.model().stateScale();

  const PeriodSolution pronto = solvePronto(pr, testPronto());
  ASSERT_TRUE(pronto.summary.converged()) << pronto.summary.fullReport();
  const double J = pronto.summary.objective;
  // the problem the fixed point solves: the period returns to its start
  EXPECT_LT((pronto.x.back() - kFixedPoint).cwiseQuotient(s).norm(), 1e-7);

  std::vector<double> diff;
  for (double h : {2e-3, 5e-4}) {
    TranscriptionOptions to;
    to.grid_dt = h;
    const PeriodSolution r = solveByTranscription(pr, to);
    ASSERT_TRUE(r.summary.converged()) << r.summary.message;
    diff.push_back(std::abs(r.summary.objective - J) / J);
    const double du = relativeRmsDifference(r, pronto);
    std::printf("ipopt h = %g ms: objective %.10e (PRONTO %.10e), rel. diff %.3e, u rms diff %.3e, %d iterations\n",
                1e3 * h, r.summary.objective, J, diff.back(), du, r.summary.ipopt->iterations);
    RecordProperty("ipopt_h" + std::to_string(static_cast<int>(std::lround(h * 1e4))) + "e-4",
                   std::to_string(r.summary.objective));
    EXPECT_LT(diff.back(), 1e-3) << "ipopt " << r.summary.objective << " pronto " << J;
    // u has a boundary layer of about a millisecond at each end (the fixed start and the
    // terminal term against the fast dP mode): measured 2.9% RMS at 2 ms, 0.76% at 0.5 ms
    if (h == 5e-4) {
      EXPECT_LT(du, 0.01);
    }
  }
  EXPECT_LT(diff[1], diff[0]) << "refining the grid brings the objective closer to PRONTO's";
}

// NLopt single shooting (HybridPressureModel instantiation) on the whole period of the same
// fixed-start problem at its defaults (LQR-prestabilised, nodes every 2 ms refined to
// 0.125 ms at both ends, L-BFGS memory 400): it converges with the objective within 1e-3 of
// PRONTO's and u within 1% RMS over the whole horizon, its ~1 ms end layers included.
// Measured: 3.0e-8, 0.042% (2.6e-6 without the first and last 5 ms), 24 evaluations, 1.2 s
// (open loop: 375 evaluations, 38-49 s, docs/hybrid.md).
TEST(PeriodicBackends, NloptShootingAgreesWithProntoOnThePeriod) {
  const HybridPeriodicProblem hp(exampleSpec());
  const auto pr = hp.problem(kFixedPoint);
  const PeriodSolution pronto = solvePronto(pr, testPronto());
  ASSERT_TRUE(pronto.summary.converged()) << pronto.summary.fullReport();
  const double J = pronto.summary.objective;
  const PeriodSolution nl = solveByShooting(pr, ShootingOptions{});
  EXPECT_TRUE(nl.summary.converged()) << nl.summary.message;
  ASSERT_EQ(nl.t.size(), pronto.t.size()) << nl.summary.message;
  const double dJ = std::abs(nl.summary.objective - J) / J;
  const double du = relativeRmsDifference(nl, pronto);
  std::printf(
      "nlopt (period): %s, objective %.10e (PRONTO %.10e), rel. diff %.3e, u rms diff %.3e, interior %.3e, %d "
      "evaluations, %.2f s\n",
      toString(nl.summary.status), nl.summary.objective, J, dJ, du, relativeRmsDifference(nl, pronto, 5e-3),
      nl.summary.evaluations, nl.summary.time_s);
  EXPECT_LT(dJ, 1e-3) << "nlopt " << nl.summary.objective << " pronto " << J;
  EXPECT_LT(du, 0.01);
}

// The figures of data/hybrid.yaml (the Newton fixed point and the periodic optimum: the
// periodic start x0 and the objective) on the default discrete back end converge to the
// CVODES ones as the step is refined: at 0.025 ms within 1e-6, x0 relative to the largest
// |dP|, |sP| over the period (the optimum's dP0 is near zero), the objective relative to
// itself. The Newton fixed point keeps its exact Newton sensitivity at every step (the
// second-order terms are not faded on a fine grid).
TEST(PeriodicBackends, DiscreteFiguresConvergeToTheCvodesOnes) {
  const HybridPeriodicProblem hp(exampleSpec());
  for (const PeriodicMethod method : {PeriodicMethod::Newton, PeriodicMethod::Optimum}) {
    SCOPED_TRACE(method == PeriodicMethod::Newton ? "newton" : "optimum");
    PeriodicSolveOptions o;
    o.method = method;
    o.initial = Eigen::Vector2d(2.0e5, 0.0);
    o.pronto.backend = ProntoBackend::Continuous;
    const PeriodicRun ref = solvePeriodic(hp, o);
    ASSERT_TRUE(ref.converged()) << toString(ref.status) << ": " << ref.message;
    // the method's own objective: eq. 17 for the fixed point, the running cost for the optimum
    auto objective = [&](const PeriodicRun& r) {
      return method == PeriodicMethod::Newton ? r.fixed_point->objective : r.running_cost;
    };
    Eigen::Vector2d amplitude = Eigen::Vector2d::Zero();
    for (const auto& x : ref.periodic.x) amplitude = amplitude.cwiseMax(x.cwiseAbs());
    double previous = 0.0;
    for (const double step : {1e-4, 5e-5, 2.5e-5}) {
      o.pronto.backend = ProntoBackend::Discrete;
      o.pronto.discrete.step = step;
      const PeriodicRun r = solvePeriodic(hp, o);
      ASSERT_TRUE(r.converged()) << toString(r.status) << ": " << r.message;
      if (method == PeriodicMethod::Newton) {
        EXPECT_TRUE(r.periodic.sensitivity.newton) << "h = " << step;
      }
      const double dx = (r.x0 - ref.x0).cwiseQuotient(amplitude).cwiseAbs().maxCoeff();
      const double dJ = std::abs(objective(r) - objective(ref)) / objective(ref);
      std::printf("h %.3g ms: x0 [%.6f, %.6f] (CVODES [%.6f, %.6f]) rel %.2e, objective rel %.2e\n", 1e3 * step,
                  r.x0(0), r.x0(1), ref.x0(0), ref.x0(1), dx, dJ);
      // until both are at the reference's own accuracy (CVODES at rtol 1e-12: about 3e-8)
      if (previous > 1e-7) {
        EXPECT_LT(dx, 0.5 * previous) << "x0 converges as h is refined";
      }
      previous = dx;
      if (step == 2.5e-5) {
        EXPECT_LT(dx, 1e-6);
        EXPECT_LT(dJ, 1e-6);
      }
    }
  }
}
