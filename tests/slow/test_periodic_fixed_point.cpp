// The generic periodic fixed-point driver (solvers/periodic_fixed_point.hpp) on a second
// model: the table without specimen (ShaketableModel, 4 states) tracking a periodic
// table motion, and on a linear model where the period map is affine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "shaketraj/models/building.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/pronto_solve.hpp"

using namespace shaketraj;

TEST(PeriodicFixedPoint, BareTableTrackingAPeriodicMotion) {
  using Model = ShaketableModel<double>;
  const TableParams p = referenceTableA();
  const Model m(p);
  const double W = 2 * std::numbers::pi * 2.0, a = 0.01;  // 10 mm at 2 Hz
  TrackingProblem<Model> pr;
  pr.model = &m;
  pr.T = 2 * std::numbers::pi / W;
  pr.reference = [&p, W, a](double t, Model::State& xd, Model::Input& ud) {
    const double s = std::sin(W * t), c = std::cos(W * t);
    xd << a * s, a * W * c, -p.Mt / p.Ap * a * W * W * s, 0.0;
    ud.setZero();
  };
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  pr.R(0, 0) = 1e6;
  pr.P1 = areTerminalWeight(p, pr.Q, pr.R(0, 0));
  pr.x0.setZero();  // start at rest: the first period has a transient
  FixedPointOptions o;
  const auto r = solvePeriodicFixedPoint(pr, o);
  RecordProperty("report", r.summary.fullReport());
  std::printf("%s\n", r.summary.fullReport().c_str());
  ASSERT_TRUE(r.summary.converged()) << r.summary.fullReport();
  const Eigen::Vector4d s = m.stateScale();
  EXPECT_LT((r.solution.x.back() - r.solution.x.front()).cwiseQuotient(s).norm(), o.tolerance);
  EXPECT_LE(r.summary.iterations.size(), 5u);
  // The periodic start is close to the desired state at t = 0 (the tracking is good), and
  // the periodic period costs less than the first one, which had to leave rest.
  Model::State xd0;
  Model::Input ud0;
  pr.reference(0.0, xd0, ud0);
  EXPECT_LT(std::abs(r.x0(0) - xd0(0)), 0.1 * a);
  EXPECT_LT(std::abs(r.x0(1) - xd0(1)), 0.1 * a * W);
  EXPECT_LT(r.solution.summary.objective, r.first.summary.objective);
  // Newton on a map whose Jacobian is a contraction: the residual falls superlinearly.
  const auto& it = r.summary.iterations;
  ASSERT_GE(it.size(), 2u);
  EXPECT_LT(it[1].residual, 1e-2 * it[0].residual);
}

// On a linear model with a quadratic cost the period map is affine, pi(x0) = Phi x0 + c,
// so one Newton step lands on the fixed point.
TEST(PeriodicFixedPoint, AffinePeriodMapOfALinearModel) {
  using Model = BuildingModel<double>;
  const Model m(BuildingParams{});
  TrackingProblem<Model> pr;
  pr.model = &m;
  const double W = 2 * std::numbers::pi * 1.5;
  pr.T = 2 * std::numbers::pi / W;
  pr.reference = [W](double t, Model::State& xd, Model::Input& ud) {
    xd << 0.01 * std::sin(W * t), 0.01 * W * std::cos(W * t), 0.0, 0.0;
    ud.setZero();
  };
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e2, 1.0).asDiagonal();
  pr.R(0, 0) = 1e-4;
  pr.P1 = pr.Q;
  pr.x0 = Eigen::Vector4d(0.05, 0.0, -0.02, 0.1);
  FixedPointOptions o;
  o.max_newton_step = 1e3;  // no safeguard needed on an affine map
  const auto newton = solvePeriodicFixedPoint(pr, o);
  std::printf("%s\n", newton.summary.fullReport().c_str());
  ASSERT_TRUE(newton.summary.converged()) << newton.summary.fullReport();
  const auto& it = newton.summary.iterations;
  ASSERT_GE(it.size(), 2u);
  // one step lands on the fixed point up to the accuracy of the optimal periods
  EXPECT_LT(it[1].residual, 1e-6 * it[0].residual) << newton.summary.fullReport();
  EXPECT_LE(it.size(), 3u);
}
