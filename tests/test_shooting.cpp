// Single shooting with NLopt (shooting.hpp): the penalised cost's gradient against central
// differences, and a solve against PRONTO.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/shooting.hpp"

using namespace shaketraj;
using Model = ShaketableModel<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;

TrackingProblem<Model> smoothProblem(const Model& m, double T) {
  TrackingProblem<Model> pr;
  pr.model = &m;
  pr.T = T;
  const TableParams p = m.params();
  pr.reference = [p, T](double t, Model::State& xd, Model::Input& ud) {
    const double w = 2 * kPi * 3.0, a = 0.01, wt = kPi / T;
    const double s = std::sin(wt * t), c = std::cos(wt * t);
    const double e = s * s, de = 2 * s * c * wt, dde = 2 * wt * wt * (c * c - s * s);
    const double g = a * std::sin(w * t), dg = a * w * std::cos(w * t), ddg = -a * w * w * std::sin(w * t);
    xd << e * g, de * g + e * dg, p.Mt / p.Ap * (dde * g + 2 * de * dg + e * ddg), 0.0;
    ud.setZero();
  };
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  pr.R(0, 0) = 1e6;
  const TableLinearization L = linearizeAtMidStroke(p);
  pr.P1 = solveContinuousAre(L.A, L.B, pr.Q, pr.R);
  pr.addBounds(4, -p.u_max, p.u_max, "spool u");
  pr.addBounds(0, -0.245, 0.245, "table x");
  return pr;
}

}  // namespace

TEST(Shooting, PenaltyGradientMatchesCentralDifferences) {
  // A base cost and two constraints, one violated, one satisfied.
  QuadraticTrackingCost base(Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Constant(1, 1, 0.5),
                             Eigen::Matrix2d::Identity());
  LinearConstraint<2, 1> c1, c2;
  c1.a << 1.0, 0.5, -2.0;
  c1.b = 0.1;
  c1.scale = 0.3;
  c2.a << -1.0, 0.0, 0.0;
  c2.b = 5.0;
  c2.scale = 2.0;
  PenalizedCost<2, 1> cost(base, {c1, c2}, 40.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd x(2), u(1), lx(2), lu(1);
    x << 0.8 + 0.2 * uni(rng), uni(rng);
    u << uni(rng);
    cost.runningGradient(0.0, x, u, lx, lu);
    const double eps = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd xp = x, xm = x, up = u, um = u;
      if (i < 2) {
        xp(i) += eps;
        xm(i) -= eps;
      } else {
        up(0) += eps;
        um(0) -= eps;
      }
      const double fd = (cost.running(0.0, xp, up) - cost.running(0.0, xm, um)) / (2 * eps);
      const double an = i < 2 ? lx(i) : lu(0);
      EXPECT_NEAR(an, fd, 1e-6 * std::max(1.0, std::abs(fd))) << "trial " << trial << " component " << i;
    }
  }
  // The penalty is zero where the constraints hold.
  Eigen::VectorXd x(2), u(1);
  x << 0.0, 0.0;
  u << 0.0;
  EXPECT_EQ(cost.running(0.0, x, u), base.running(0.0, x, u));
}

TEST(Shooting, NodeGridIsGradedTowardsBothEnds) {
  const double T = 0.5, dt = 2e-3, end = 1.25e-4, ratio = 1.5;
  const std::vector<double> g = shootingNodeGrid(T, dt, end, ratio);
  ASSERT_GE(g.size(), 3u);
  EXPECT_EQ(g.front(), 0.0);
  EXPECT_EQ(g.back(), T);
  const std::size_t N = g.size() - 1;
  std::vector<double> h(N);
  for (std::size_t k = 0; k < N; ++k) h[k] = g[k + 1] - g[k];
  EXPECT_NEAR(h.front(), end, 1e-15);
  EXPECT_NEAR(h.back(), end, 1e-15);
  for (std::size_t k = 0; k < N; ++k) {
    EXPECT_GT(h[k], 0.0);
    EXPECT_LE(h[k], dt * (1 + 1e-12)) << "interval " << k;
    EXPECT_NEAR(h[k], h[N - 1 - k], 1e-12) << "symmetric ends, interval " << k;
    if (k > 0) {  // neighbouring spacings differ by at most the ratio
      EXPECT_LE(std::max(h[k], h[k - 1]) / std::min(h[k], h[k - 1]), ratio * (1 + 1e-12)) << "interval " << k;
    }
  }
  // 0.125 ms * 1.5^j below 2 ms: 7 graded spacings per end (4.02 ms), then 246 of 1.9998 ms
  EXPECT_EQ(N, 2 * 7 + 246u);

  // end_node_dt >= node_dt: the uniform grid of ceil(T / node_dt) intervals (at least 2)
  const std::vector<double> u = shootingNodeGrid(0.3, 2e-3, 2e-3, 1.5);
  ASSERT_EQ(u.size(), 151u);
  for (std::size_t k = 0; k < u.size(); ++k) EXPECT_NEAR(u[k], 0.3 * static_cast<double>(k) / 150, 1e-15);
  EXPECT_EQ(shootingNodeGrid(1e-3, 2e-3, 2e-3, 1.5).size(), 3u);

  // a horizon too short for both refined ends: only what fits, the middle keeps a spacing
  const std::vector<double> s = shootingNodeGrid(1e-3, 2e-3, 1.25e-4, 1.5);
  EXPECT_EQ(s.front(), 0.0);
  EXPECT_EQ(s.back(), 1e-3);
  for (std::size_t k = 1; k < s.size(); ++k) EXPECT_GT(s[k], s[k - 1]);

  EXPECT_THROW(shootingNodeGrid(0.0, 2e-3, 1e-4, 1.5), std::invalid_argument);
  EXPECT_THROW(shootingNodeGrid(1.0, 2e-3, -1e-4, 1.5), std::invalid_argument);
  EXPECT_THROW(shootingNodeGrid(1.0, 2e-3, 1e-4, 1.0), std::invalid_argument);
}

TEST(Shooting, InvalidNodeOptionsAreReported) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = smoothProblem(m, 0.3);
  ShootingOptions so;
  so.grading_ratio = 1.0;  // refined ends need a ratio > 1
  auto sol = solveByShooting(pr, so);
  EXPECT_EQ(sol.summary.status, SolverStatus::InvalidProblem);
  EXPECT_NE(sol.summary.message.find("grading_ratio"), std::string::npos) << sol.summary.message;
  so = ShootingOptions{};
  so.end_node_dt = 0.0;
  EXPECT_EQ(solveByShooting(pr, so).summary.status, SolverStatus::InvalidProblem);
  so = ShootingOptions{};
  so.continuation_levels = -1;
  EXPECT_EQ(solveByShooting(pr, so).summary.status, SolverStatus::InvalidProblem);
  EXPECT_TRUE(sol.t.empty());
}

TEST(Shooting, NloptAgreesWithProntoOnASmoothMotion) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = smoothProblem(m, 0.3);
  ProntoSolverOptions po;
  po.backend = ProntoBackend::Continuous;
  ContinuousBackendOptions& pc = po.continuous;
  pc.grid_dt = 1e-3;
  po.driver.tolerance = 1e-12;
  const auto ref = solvePronto(pr, po);
  ASSERT_TRUE(ref.summary.converged()) << ref.summary.fullReport();
  ShootingOptions so;
  so.output_dt = pc.grid_dt;  // nodes every 2 ms (C1 cubic), output on PRONTO's grid
  const auto sol = solveByShooting(pr, so);
  RecordProperty("report", sol.summary.fullReport());
  ASSERT_TRUE(sol.summary.converged()) << sol.summary.briefReport() << "\n" << sol.summary.message;
  ASSERT_EQ(sol.t.size(), ref.t.size());
  EXPECT_LT(std::abs(sol.summary.objective - ref.summary.objective), 1e-3 * ref.summary.objective)
      << "nlopt " << sol.summary.objective << " pronto " << ref.summary.objective;
  double du = 0, uu = 0;
  for (std::size_t k = 0; k < ref.t.size(); ++k) {
    du += std::pow(sol.u[k](0) - ref.u[k](0), 2);
    uu += std::pow(ref.u[k](0), 2);
  }
  EXPECT_LT(std::sqrt(du / uu), 0.01);
  EXPECT_TRUE(sol.summary.active.empty()) << "no bound is near here";
  EXPECT_GT(sol.summary.nlopt->gradient_evaluations, 0);
}

// A progress that throws stops the solve, and its exception reaches the caller
// (core/progress.hpp): NLopt is stopped first, nothing unwinds through its C frames.
TEST(Shooting, ThrowingProgressStopsTheSolve) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = smoothProblem(m, 0.3);
  ShootingOptions so;
  int lines = 0;
  so.progress = [&lines](const std::string&) {
    if (++lines == 3) throw std::domain_error("stop");
  };
  EXPECT_THROW(solveByShooting(pr, so), std::domain_error);
  EXPECT_EQ(lines, 3);
}
