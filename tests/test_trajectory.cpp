// Stored trajectories (cubic Hermite) and recorded simulations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "shaketraj/solvers/simulation.hpp"
#include "shaketraj/solvers/trajectory.hpp"
#include "support_models.hpp"

using namespace shaketraj;

TEST(HermiteTrajectory, ReproducesCubicsExactly) {
  // A cubic with exact slopes is reproduced on any knots, with its derivative.
  auto p = [](double t) { return Eigen::Vector2d(1 - 2 * t + 0.5 * t * t * t, 3 * t * t - t); };
  auto dp = [](double t) { return Eigen::Vector2d(-2 + 1.5 * t * t, 6 * t - 1); };
  HermiteTrajectory h(2);
  const std::vector<double> knots{-1.0, -0.3, 0.2, 0.25, 1.7, 2.0};
  for (double t : knots) h.append(t, p(t), dp(t));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 2.0);
  Eigen::Vector2d x, xd;
  HermiteTrajectory::Cursor c;
  for (int i = 0; i < 200; ++i) {
    const double t = uni(rng);
    h.evaluate(t, x, xd, &c);
    EXPECT_LT((x - p(t)).norm(), 1e-13) << t;
    EXPECT_LT((xd - dp(t)).norm(), 1e-12) << t;
  }
  EXPECT_THROW(h.evaluate(2.1, x), std::out_of_range);
  EXPECT_THROW(h.append(2.0, p(2.0), dp(2.0)), std::invalid_argument);
}

TEST(HermiteTrajectory, CursorAndBisectionAgree) {
  HermiteTrajectory h(1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> step(1e-3, 1e-1);
  double t = 0;
  for (int k = 0; k < 500; ++k, t += step(rng))
    h.append(t, Eigen::VectorXd::Constant(1, std::sin(t)), Eigen::VectorXd::Constant(1, std::cos(t)));
  const double tf = h.finalTime();
  HermiteTrajectory::Cursor fwd, bwd;
  for (int i = 0; i <= 2000; ++i) {
    const double tf_i = tf * i / 2000.0, tb_i = tf - tf_i;
    EXPECT_EQ(h.locate(tf_i, &fwd), h.locate(tf_i));
    EXPECT_EQ(h.locate(tb_i, &bwd), h.locate(tb_i));
    const std::size_t k = h.locate(tf_i);
    EXPECT_LE(h.times()[k], tf_i);
    EXPECT_GE(h.times()[k + 1], tf_i);
  }
}

TEST(HermiteTrajectory, BesselSlopesAreExactForParabolas) {
  std::vector<double> t{0.0, 0.1, 0.35, 0.4, 1.0};
  Eigen::MatrixXd X(1, 5);
  for (int k = 0; k < 5; ++k)
    X(0, k) = 2 - t[static_cast<std::size_t>(k)] + 3 * t[static_cast<std::size_t>(k)] * t[static_cast<std::size_t>(k)];
  const HermiteTrajectory h = HermiteTrajectory::fromSamples(t, X);
  for (double s = 0; s <= 1.0; s += 0.01) EXPECT_NEAR(h(s)(0), 2 - s + 3 * s * s, 1e-13) << s;
}

TEST(Simulation, OpenLoopDoubleIntegratorMatchesClosedForm) {
  // x'' = sin t from rest: x = t - sin t, v = 1 - cos t.
  const test_models::DoubleIntegrator model;
  OpenLoopInput u(1, [](double t, Eigen::Ref<Eigen::VectorXd> out) { out(0) = std::sin(t); });
  SimulationOptions opt;
  opt.integrator.rtol = 1e-10;
  opt.integrator.atol = 1e-12;
  const SimulationResult r = simulate(model, u, Eigen::Vector2d::Zero(), 0.0, 5.0, opt);
  EXPECT_GT(r.stats.steps, 10);
  EXPECT_EQ(r.trajectory.state.size(), static_cast<std::size_t>(r.stats.steps) + 1);
  EXPECT_DOUBLE_EQ(r.trajectory.state.finalTime(), 5.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 5.0);
  for (int i = 0; i < 100; ++i) {
    const double t = uni(rng);
    const Eigen::VectorXd x = r.trajectory.state(t);
    EXPECT_NEAR(x(0), t - std::sin(t), 1e-7) << t;
    EXPECT_NEAR(x(1), 1 - std::cos(t), 1e-7) << t;
    EXPECT_NEAR(r.trajectory.input(t)(0), std::sin(t), 1e-5) << t;
  }
}

TEST(Simulation, FeedbackLawMatchesMatrixExponential) {
  // u = mu + K (alpha - x) with alpha = 0, mu = 0 gives x' = (A - B K) x.
  const test_models::DoubleIntegrator model;
  Trajectory ref;
  ref.state = HermiteTrajectory(2);
  ref.input = HermiteTrajectory(1);
  for (double t : {0.0, 4.0}) {
    ref.state.append(t, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
    ref.input.append(t, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  }
  const Eigen::RowVector2d K(4.0, 2.5);
  FeedbackInput law(ref, [&](double, Eigen::Ref<Eigen::MatrixXd> k) { k = K; });
  SimulationOptions opt;
  opt.integrator.rtol = 1e-10;
  opt.integrator.atol = 1e-12;
  const Eigen::Vector2d x0(0.3, -0.2);
  const SimulationResult r = simulate(model, law, x0, 0.0, 4.0, opt);
  const Eigen::Matrix2d Acl = test_models::DoubleIntegrator::A() - test_models::DoubleIntegrator::B() * K;
  for (double t = 0; t <= 4.0; t += 0.137) {
    const Eigen::Vector2d exact = (Acl * t).exp() * x0;
    EXPECT_LT((r.trajectory.state(t) - exact).norm(), 1e-8 * x0.norm()) << t;
    EXPECT_NEAR(r.trajectory.input(t)(0), -(K * exact)(0), 1e-5) << t;
  }
}
