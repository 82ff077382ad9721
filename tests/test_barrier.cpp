// The barrier's multiplier estimates (core/barrier.hpp, BarrierMultipliers) and the
// primal-dual Hessian they give the running cost (core/scaled_problem.hpp): on a bound pulled
// on with a constant force, the closed forms of docs/algorithms.md#bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "shaketraj/core/barrier.hpp"
#include "shaketraj/core/scaled_problem.hpp"
#include "shaketraj/models/shaketable.hpp"

using namespace shaketraj;

namespace {

// One bound whose slack s the tracking pulls towards 0 with a constant force lambda: the
// stage's cost lambda s - epsilon log s, optimal at s* = epsilon / lambda. One Newton step on it
// with the barrier Hessian `z / s` (z = epsilon / s: the primal Newton step).
double newtonStep(double s, double z, double lambda, double epsilon) {
  const double gradient = lambda - epsilon / s;
  return s - gradient / (z / s);
}

// The slacks of points 0, 1, ... as the back end gives them.
std::vector<PointSlack> points(const std::vector<double>& s) {
  std::vector<PointSlack> p;
  for (std::size_t i = 0; i < s.size(); ++i) p.push_back(PointSlack{i, s[i]});
  return p;
}

// The estimates of points 0 .. n-1 (NaN where none is kept).
std::vector<double> estimates(const BarrierMultipliers& z, std::size_t n) {
  std::vector<double> v(n);
  z.gather(0, n, v.data());
  return v;
}

}  // namespace

// A point five times nearer the bound than its optimum (where a stiff extension leaves the
// points at the ends of an active stretch): the primal Newton steps approach it only as
// s+ = s (2 - s / s*); the primal-dual estimate is the force itself after one step, and the
// second step lands on the optimum. Nearer still, an estimate falls by at most
// 1 / multiplier_floor per step.
TEST(Barrier, PrimalDualStepsReachAPointsOptimumFromNearTheBoundInTwoSteps) {
  const double epsilon = 1e-3, lambda = 20.0, s_opt = epsilon / lambda;
  const ApproximateBarrier exact{0.0};
  const BarrierOptions o;
  BarrierMultipliers z;
  std::vector<double> s = {0.2 * s_opt}, s_prev = s;
  z.update(points(s), 0.0, epsilon, exact, o);  // the first iterate: its primal value
  ASSERT_TRUE(z.ready());
  EXPECT_DOUBLE_EQ(estimates(z, 1)[0], epsilon / s[0]);
  for (int step = 0; step < 2; ++step) {
    s_prev = s;
    s[0] = newtonStep(s[0], estimates(z, 1)[0], lambda, epsilon);
    z.update(points(s), 1.0, epsilon, exact, o);
    if (step == 0)
      EXPECT_NEAR(estimates(z, 1)[0], lambda, 1e-12 * lambda) << "the estimate is the force after one step";
  }
  EXPECT_NEAR(s[0], s_opt, 1e-12 * s_opt);
  double primal = 0.2 * s_opt;
  int steps = 0;
  for (; std::abs(primal - s_opt) > 1e-6 * s_opt; ++steps)
    primal = newtonStep(primal, epsilon / primal, lambda, epsilon);
  EXPECT_EQ(steps, 6) << "the primal Newton steps";
  // 100 times nearer: the estimate falls tenfold, not to the force
  const std::vector<double> near = {0.01 * s_opt}, next = {newtonStep(near[0], epsilon / near[0], lambda, epsilon)};
  BarrierMultipliers w;
  w.update(points(near), 0.0, epsilon, exact, o);
  w.update(points(next), 1.0, epsilon, exact, o);
  EXPECT_DOUBLE_EQ(estimates(w, 1)[0], o.multiplier_floor * epsilon / near[0]);
}

// After the weight drops tenfold the old optimum is ten times too far from the bound: the
// primal Newton step overshoots it nine times over, across the bound, where the exact barrier
// is infinite; the kept estimate (a re-projection, gamma = 0) makes the first step the
// prediction along epsilon, onto the new optimum.
TEST(Barrier, KeptMultipliersPredictTheNextStagesOptimumAfterTheWeightDrops) {
  const double lambda = 20.0, epsilon_old = 1e-4, epsilon = 1e-5;
  const ApproximateBarrier exact{0.0};
  const BarrierOptions o;
  BarrierMultipliers z;
  const std::vector<double> s = {epsilon_old / lambda};
  z.update(points(s), 0.0, epsilon_old, exact, o);
  z.update(points(s), 0.0, epsilon, exact, o);  // the same trajectory under the new weight
  EXPECT_DOUBLE_EQ(estimates(z, 1)[0], epsilon_old / s[0]);
  EXPECT_NEAR(newtonStep(s[0], estimates(z, 1)[0], lambda, epsilon), epsilon / lambda, 1e-12 * epsilon / lambda);
  EXPECT_LT(newtonStep(s[0], epsilon / s[0], lambda, epsilon), 0.0) << "the primal step crosses the bound";
}

// The safeguards: a step that would drive an estimate below zero leaves multiplier_floor of
// it; an estimate stays within multiplier_ratio_max of the primal value; a point in the
// quadratic extension has the extension's force, and one that leaves it for the log region
// starts at its primal value.
TEST(Barrier, MultiplierEstimatesKeepTheirSafeguards) {
  const double epsilon = 1e-3;
  BarrierOptions o;
  o.multiplier_ratio_max = 100.0;
  o.multiplier_slack = 10.0;  // every point below keeps its estimate
  const ApproximateBarrier exact{0.0}, extended{1e-2};
  BarrierMultipliers z;
  std::vector<double> s0 = {0.1, 0.1}, s1 = {1.0, 0.1};
  z.update(points(s0), 0.0, epsilon, exact, o);
  z.update(points(s1), 1.0, epsilon, exact, o);  // the first point moved 10 times its slack away
  EXPECT_DOUBLE_EQ(estimates(z, 2)[0], o.multiplier_floor * epsilon / s0[0]);
  EXPECT_DOUBLE_EQ(estimates(z, 2)[1], epsilon / s0[1]) << "a point that stays has its primal value";
  std::vector<double> s2 = {1e-6, 0.1};
  z.update(points(s2), 1.0, epsilon, exact, o);  // the first point moved close to the bound
  EXPECT_DOUBLE_EQ(estimates(z, 2)[0], epsilon / s2[0] / o.multiplier_ratio_max);
  const std::vector<double> in = {-0.01, 0.005}, out = {0.02, 0.005};
  z.update(points(in), 1.0, epsilon, extended, o);
  EXPECT_DOUBLE_EQ(estimates(z, 2)[0], epsilon * std::abs(extended.d1(-0.01)));
  EXPECT_DOUBLE_EQ(estimates(z, 2)[1], epsilon * std::abs(extended.d1(0.005)));
  z.update(points(out), 1.0, epsilon, extended, o);
  EXPECT_DOUBLE_EQ(estimates(z, 2)[0], epsilon / out[0]);
  z.reset();
  EXPECT_FALSE(z.ready());
}

// The running cost's derivatives with multiplier estimates: the gradient is the barrier's own;
// in the log region the Hessian takes z / s for epsilon / s^2 (equal at z = epsilon / s); in the
// quadratic extension it keeps epsilon / delta^2.
TEST(Barrier, PrimalDualHessianReplacesTheBarriersOnlyInTheLogRegion) {
  using Model = ShaketableModel<double>;
  ScaledProblem<Model> S;
  S.Q = ScaledProblem<Model>::MatX::Identity();
  S.R = ScaledProblem<Model>::MatU::Identity();
  ScaledProblem<Model>::VecY a = ScaledProblem<Model>::VecY::Zero();
  a(Model::nx) = 1.0;  // u <= 1 and -u <= 1
  S.ca = {a, -a};
  S.cb = {1.0, 1.0};
  S.nz = {{Model::nx}, {Model::nx}};
  S.epsilon = 1e-3;
  S.barrier.delta = 0.0;
  const ScaledProblem<Model>::State x = ScaledProblem<Model>::State::Zero();
  ScaledProblem<Model>::Input u;
  u << 0.9;  // slacks 0.1 and 1.9
  ScaledProblem<Model>::State lx, lx_pd;
  ScaledProblem<Model>::Input lu, lu_pd;
  ScaledProblem<Model>::MatY H, H_pd;
  S.costDiff(x, u, x, ScaledProblem<Model>::Input::Zero(), lx, lu, &H);
  const double same[2] = {S.epsilon / 0.1, S.epsilon / 1.9};
  S.costDiff(x, u, x, ScaledProblem<Model>::Input::Zero(), lx_pd, lu_pd, &H_pd, same);
  EXPECT_NEAR((H_pd - H).norm(), 0.0, 1e-12 * H.norm());
  const double twice[2] = {2.0 * same[0], same[1]};
  S.costDiff(x, u, x, ScaledProblem<Model>::Input::Zero(), lx_pd, lu_pd, &H_pd, twice);
  EXPECT_EQ(lu_pd, lu);
  EXPECT_NEAR(H_pd(Model::nx, Model::nx) - H(Model::nx, Model::nx), S.epsilon / (0.1 * 0.1), 1e-9);
  S.barrier.delta = 0.2;  // the first slack is in the extension
  S.costDiff(x, u, x, ScaledProblem<Model>::Input::Zero(), lx, lu, &H);
  S.costDiff(x, u, x, ScaledProblem<Model>::Input::Zero(), lx_pd, lu_pd, &H_pd, twice);
  EXPECT_NEAR((H_pd - H).norm(), 0.0, 1e-12 * H.norm());
}

// Estimates are kept only at the points nearer a bound than multiplier_slack, whatever the
// back end passes: a point further away has none (the primal Hessian), one that comes near
// starts at its primal value, one that leaves loses its estimate; gather() finds each kept
// point by its index among the others.
TEST(Barrier, EstimatesAreKeptOnlyNearABound) {
  const double epsilon = 1e-3;
  const BarrierOptions o;  // multiplier_slack 0.1
  const ApproximateBarrier exact{0.0};
  BarrierMultipliers z;
  z.update({{3, 0.01}, {7, 0.5}, {12, 0.02}}, 0.0, epsilon, exact, o);
  EXPECT_EQ(z.kept(), 2u);
  std::vector<double> e(10);
  z.gather(3, 10, e.data());  // points 3 .. 12
  EXPECT_DOUBLE_EQ(e[0], epsilon / 0.01);
  EXPECT_TRUE(std::isnan(e[4])) << "point 7 is far from its bound";
  EXPECT_DOUBLE_EQ(e[9], epsilon / 0.02);
  for (int i : {1, 2, 3, 5, 6, 7, 8}) EXPECT_TRUE(std::isnan(e[static_cast<std::size_t>(i)]));
  // a step: point 3 moves (the rule), 7 comes near (its primal value), 12 leaves
  z.update({{3, 0.02}, {7, 0.05}, {12, 0.3}}, 1.0, epsilon, exact, o);
  EXPECT_EQ(z.kept(), 2u);
  z.gather(3, 10, e.data());
  const double z3 = epsilon / 0.01 + (epsilon / 0.01 - epsilon / 0.01) - (epsilon / 0.01 / 0.01) * (0.02 - 0.01);
  EXPECT_DOUBLE_EQ(e[0], std::max(z3, o.multiplier_floor * epsilon / 0.01));
  EXPECT_DOUBLE_EQ(e[4], epsilon / 0.05);
  EXPECT_TRUE(std::isnan(e[9]));
}
