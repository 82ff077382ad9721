// Adjoint gradients of a tracking cost (CVODES ASA) against central differences.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <thread>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/adjoint.hpp"
#include "shaketraj/solvers/shooting.hpp"
#include "shaketraj/solvers/simulation.hpp"
#include "support_models.hpp"

using namespace shaketraj;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> uniformGrid(double T, int intervals) {
  std::vector<double> g(static_cast<std::size_t>(intervals) + 1);
  for (int k = 0; k <= intervals; ++k) g[static_cast<std::size_t>(k)] = T * k / intervals;
  return g;
}

// The gradients are computed at a practical tolerance...
AdjointOptions gradientOptions() {
  AdjointOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

// ...the finite differences of J at a much tighter one: the global error of J is the sum of
// the local errors of thousands of steps and is not smooth in the parameters (the step
// sequence changes), and the difference quotient divides it by eps. At rtol 1e-10 that
// noise alone is ~1e-6 relative; at 1e-12 it is ~1e-8.
AdjointOptions referenceOptions() {
  AdjointOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

// The table problem: 0.3 s, spool nodes every 5 ms on a sine of a third of u_max, start
// at the equilibrium, track a small sine of position and velocity (eq. 14 weights).
struct TableProblem {
  TableParams p = referenceTableA();
  ShaketableModel<double> model{p};
  std::vector<double> grid = uniformGrid(0.3, 60);
  Eigen::MatrixXd nodes;
  Eigen::MatrixXd Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1e6);
  Eigen::MatrixXd P1;
  TableProblem() {
    nodes.resize(1, static_cast<Eigen::Index>(grid.size()));
    for (std::size_t k = 0; k < grid.size(); ++k)
      nodes(0, static_cast<Eigen::Index>(k)) = p.u_max / 3 * std::sin(2 * kPi * 5.0 * grid[k]);
    const TableLinearization L = linearizeAtMidStroke(p);
    P1 = solveContinuousAre(L.A, L.B, Q, R);
  }
  QuadraticTrackingCost cost() const {
    return QuadraticTrackingCost(Q, R, P1, [](double t, Eigen::Ref<Eigen::VectorXd> xd) {
      const double a = 2e-3, w = 2 * kPi * 3.0;
      xd << a * std::sin(w * t), a * w * std::cos(w * t), 0.0, 0.0;
    });
  }
};

// Checks dJ/du and dJ/dx0 against central differences in 20 random directions each.
template <class Input = PiecewiseLinearInput, class M>
void checkGradient(const M& model, const std::vector<double>& grid, const Eigen::MatrixXd& nodes,
                   const std::function<QuadraticTrackingCost()>& makeCost, const Eigen::VectorXd& x0,
                   const Eigen::VectorXd& input_scale, double eps) {
  QuadraticTrackingCost cost = makeCost();
  Input u(grid, nodes);
  const CostGradient g = computeCostGradient(model, cost, u, x0, gradientOptions());
  const CostGradient J0 = evaluateCost(model, cost, u, x0, gradientOptions());
  EXPECT_EQ(g.cost, J0.cost);  // the same forward pass
  const AdjointOptions opt = referenceOptions();
  EXPECT_GT(g.stats.backward.steps, 0);
  const Eigen::VectorXd D = model.stateScale();
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    Eigen::MatrixXd dU(nodes.rows(), nodes.cols());
    for (Eigen::Index r = 0; r < dU.rows(); ++r)
      for (Eigen::Index c = 0; c < dU.cols(); ++c) dU(r, c) = input_scale(r) * uni(rng);
    Input up(grid, nodes + eps * dU), um(grid, nodes - eps * dU);
    const double fd =
        (evaluateCost(model, cost, up, x0, opt).cost - evaluateCost(model, cost, um, x0, opt).cost) / (2 * eps);
    const double ad = (g.input_gradient.array() * dU.array()).sum();
    EXPECT_LT(std::abs(fd - ad), 1e-5 * std::abs(ad)) << "input direction " << i << ": fd " << fd << " adjoint " << ad;
  }
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd d(x0.size());
    for (Eigen::Index j = 0; j < d.size(); ++j) d(j) = D(j) * uni(rng);
    Input un(grid, nodes);
    const double fd = (evaluateCost(model, cost, un, x0 + eps * d, opt).cost -
                       evaluateCost(model, cost, un, x0 - eps * d, opt).cost) /
                      (2 * eps);
    const double ad = g.initial_state_gradient.dot(d);
    EXPECT_LT(std::abs(fd - ad), 1e-5 * std::abs(ad)) << "state direction " << i << ": fd " << fd << " adjoint " << ad;
  }
}

}  // namespace

TEST(AdjointGradient, DoubleIntegratorMatchesCentralDifferences) {
  const test_models::DoubleIntegrator model;
  const std::vector<double> grid = uniformGrid(2.0, 40);
  Eigen::MatrixXd nodes(1, 41);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (Eigen::Index k = 0; k < 41; ++k) nodes(0, k) = uni(rng);
  auto makeCost = [] {
    return QuadraticTrackingCost(Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Constant(1, 1, 0.1),
                                 Eigen::Vector2d(2.0, 1.0).asDiagonal().toDenseMatrix(),
                                 [](double t, Eigen::Ref<Eigen::VectorXd> xd) { xd << std::sin(t), std::cos(t); });
  };
  // Linear-quadratic: central differences have no truncation error, any eps will do.
  checkGradient(model, grid, nodes, makeCost, Eigen::Vector2d(0.1, -0.2), Eigen::VectorXd::Ones(1), 1e-3);
}

TEST(AdjointGradient, DoubleIntegratorGradientIsExactForLinearQuadratic) {
  // With x(0) = 0, u = 0 and x_d = 0 the cost and its gradient vanish; with the terminal
  // weight only, dJ/dx0 = Phi' P1 Phi x0 with Phi = expm(A T) = [1 T; 0 1].
  const test_models::DoubleIntegrator model;
  const double T = 1.5;
  PiecewiseLinearInput u(uniformGrid(T, 10), Eigen::MatrixXd::Zero(1, 11));
  const Eigen::Matrix2d P1 = (Eigen::Matrix2d() << 3, 1, 1, 2).finished();
  QuadraticTrackingCost cost(Eigen::Matrix2d::Zero(), Eigen::MatrixXd::Constant(1, 1, 1.0), P1);
  const Eigen::Vector2d x0(0.4, -1.1);
  const CostGradient g = computeCostGradient(model, cost, u, x0, referenceOptions());
  const Eigen::Matrix2d Phi = (Eigen::Matrix2d() << 1, T, 0, 1).finished();
  const Eigen::Vector2d xT = Phi * x0;
  EXPECT_NEAR(g.cost, 0.5 * xT.dot(P1 * xT), 1e-10);
  EXPECT_LT((g.initial_state_gradient - Phi.transpose() * P1 * xT).norm(), 1e-9);
  // The co-state lambda(t) = Phi(T - t)' P1 x(T), at and between the nodes (it is linear
  // in t here, so the cubic Hermite curve is exact).
  for (double t = 0; t <= T; t += 0.0371) {
    const Eigen::Matrix2d PhiT = (Eigen::Matrix2d() << 1, T - t, 0, 1).finished();
    EXPECT_LT((g.costate(t) - PhiT.transpose() * P1 * xT).norm(), 1e-9) << t;
  }
  EXPECT_EQ(g.costate(0.0), g.initial_state_gradient);
  // dJ/du_k = int phi_k(t) B' Phi(T - t)' P1 x(T) dt = int phi_k(t) [(T - t) 1] P1 x(T) dt.
  const Eigen::Vector2d w = P1 * xT;
  const double h = T / 10;
  for (int k = 0; k <= 10; ++k) {
    const double tk = k * h;
    // int over the hat of (T - t) w0 + w1: the hat's area times the value at its centroid.
    const double area = (k == 0 || k == 10) ? h / 2 : h;
    const double centroid = k == 0 ? h / 3 : (k == 10 ? T - h / 3 : tk);
    EXPECT_NEAR(g.input_gradient(0, k), area * ((T - centroid) * w(0) + w(1)), 1e-9) << k;
  }
}

TEST(AdjointGradient, TableMatchesCentralDifferences) {
  const TableProblem tp;
  // eps = 1e-4 of a third of u_max (5e-8 m of spool): the orifice area blends its pieces
  // over |u| < delta = 1e-5 m, so J's third derivative in u is large near the zero
  // crossings of the drive, and the truncation error (~eps^2) needs eps << delta/u_max.
  checkGradient(
      tp.model, tp.grid, tp.nodes, [&] { return tp.cost(); }, Eigen::Vector4d::Zero(), tp.model.inputScale() / 3.0,
      1e-4);
}

TEST(AdjointGradient, TableWithC1CubicInputMatchesCentralDifferences) {
  const TableProblem tp;
  checkGradient<CubicHermiteInput>(
      tp.model, tp.grid, tp.nodes, [&] { return tp.cost(); }, Eigen::Vector4d::Zero(), tp.model.inputScale() / 3.0,
      1e-4);
}

TEST(AdjointGradient, TableWithC1CubicInputOnAGradedGridMatchesCentralDifferences) {
  // the nodes of the shooting back end: refined geometrically towards both ends
  TableProblem tp;
  tp.grid = shootingNodeGrid(0.3, 5e-3, 2.5e-4, 1.5);
  tp.nodes.resize(1, static_cast<Eigen::Index>(tp.grid.size()));
  for (std::size_t k = 0; k < tp.grid.size(); ++k)
    tp.nodes(0, static_cast<Eigen::Index>(k)) = tp.p.u_max / 3 * std::sin(2 * kPi * 5.0 * tp.grid[k]);
  checkGradient<CubicHermiteInput>(
      tp.model, tp.grid, tp.nodes, [&] { return tp.cost(); }, Eigen::Vector4d::Zero(), tp.model.inputScale() / 3.0,
      1e-4);
}

TEST(AdjointGradient, TableUnderLqrFeedbackMatchesCentralDifferences) {
  // The pre-stabilised shooting of shooting.hpp: u = v + K (x_d - x), the gradient over the
  // feedforward nodes v_k by the adjoint of the closed loop (FeedbackDynamics, FeedbackCost).
  const TableProblem tp;
  const TableLinearization L = linearizeAtMidStroke(tp.p);
  StateFeedback fb;
  fb.K = tp.R.ldlt().solve(L.B.transpose() * tp.P1);
  fb.desired_state = [](double t, Eigen::Ref<Eigen::VectorXd> xd) {
    const double a = 2e-3, w = 2 * kPi * 3.0;
    xd << a * std::sin(w * t), a * w * std::cos(w * t), 0.0, 0.0;
  };
  ModelDynamics<ShaketableModel<double>> open(tp.model);
  FeedbackDynamics f(open, fb);
  QuadraticTrackingCost base = tp.cost();
  FeedbackCost cost(base, fb);
  // The closed loop's Jacobians and cost gradient against central differences.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const Eigen::VectorXd D = tp.model.stateScale(), su = tp.model.inputScale();
  for (int trial = 0; trial < 5; ++trial) {
    const double t = 0.05 * (trial + 1);
    Eigen::VectorXd x(4), v(1), xdot(4), lx(4), lu(1);
    x << 0.01 * uni(rng), 0.1 * uni(rng), 0.2 * D(2) * uni(rng), 0.1 * D(3) * uni(rng);
    v << 0.3 * su(0) * uni(rng);
    Eigen::MatrixXd fx(4, 4), fv(4, 1);
    f.linearize(t, x, v, xdot, fx, fv);
    cost.runningGradient(t, x, v, lx, lu);
    for (int j = 0; j < 5; ++j) {
      const double h = 1e-6 * (j < 4 ? D(j) : su(0));
      Eigen::VectorXd xp = x, xm = x, vp = v, vm = v, fp(4), fm(4);
      if (j < 4) {
        xp(j) += h;
        xm(j) -= h;
      } else {
        vp(0) += h;
        vm(0) -= h;
      }
      f.evaluate(t, xp, vp, fp);
      f.evaluate(t, xm, vm, fm);
      const Eigen::VectorXd col = (fp - fm) / (2 * h);
      const Eigen::VectorXd an = j < 4 ? Eigen::VectorXd(fx.col(j)) : Eigen::VectorXd(fv.col(0));
      EXPECT_LT((col - an).cwiseQuotient(D).norm(), 1e-6 * std::max(1.0, an.cwiseQuotient(D).norm()))
          << "trial " << trial << " column " << j;
      const double dl = (cost.running(t, xp, vp) - cost.running(t, xm, vm)) / (2 * h);
      const double al = j < 4 ? lx(j) : lu(0);
      EXPECT_NEAR(al, dl, 1e-6 * std::max(1.0, std::abs(dl))) << "trial " << trial << " component " << j;
    }
  }
  // dJ/dv_k of the whole horizon in 20 random directions.
  const Eigen::MatrixXd nodes = tp.nodes / 3.0;
  CubicHermiteInput u(tp.grid, nodes);
  const Eigen::Vector4d x0 = Eigen::Vector4d::Zero();
  const CostGradient g = computeCostGradient(f, cost, u, x0, gradientOptions());
  EXPECT_GT(g.stats.backward.steps, 0);
  const AdjointOptions opt = referenceOptions();
  const double eps = 1e-4;
  for (int i = 0; i < 20; ++i) {
    Eigen::MatrixXd dV(nodes.rows(), nodes.cols());
    for (Eigen::Index c = 0; c < dV.cols(); ++c) dV(0, c) = su(0) / 3.0 * uni(rng);
    CubicHermiteInput up(tp.grid, nodes + eps * dV), um(tp.grid, nodes - eps * dV);
    const double fd = (evaluateCost(f, cost, up, x0, opt).cost - evaluateCost(f, cost, um, x0, opt).cost) / (2 * eps);
    const double ad = (g.input_gradient.array() * dV.array()).sum();
    EXPECT_LT(std::abs(fd - ad), 1e-5 * std::abs(ad)) << "direction " << i << ": fd " << fd << " adjoint " << ad;
  }
}

TEST(NodalInput, CubicHermiteBasisEqualsBesselInterpolant) {
  // The basis form of CubicHermiteInput is the interpolant of HermiteTrajectory::fromSamples.
  std::vector<double> grid{0.0, 0.1, 0.15, 0.4, 0.45, 0.9, 1.0};
  Eigen::MatrixXd nodes(2, 7);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (Eigen::Index i = 0; i < nodes.size(); ++i) nodes.data()[i] = uni(rng);
  CubicHermiteInput u(grid, nodes);
  const HermiteTrajectory ref = HermiteTrajectory::fromSamples(grid, nodes);
  Eigen::VectorXd a(2), x(0);
  for (int i = 0; i <= 500; ++i) {
    const double t = i / 500.0;
    u.evaluate(t, x, a);
    EXPECT_LT((a - ref(t)).norm(), 1e-14) << t;
    std::size_t idx[NodalInput::max_active];
    double w[NodalInput::max_active];
    const int n = u.basis(t, idx, w);
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      sum += w[j];
      // Support radius 2: psi_k vanishes outside [t_{k-2}, t_{k+2}].
      const std::size_t k = idx[j];
      if (w[j] != 0.0) {
        EXPECT_GE(t, grid[k >= 2 ? k - 2 : 0]);
        EXPECT_LE(t, grid[std::min<std::size_t>(k + 2, 6)]);
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-14);  // constants are reproduced
  }
}

TEST(AdjointGradient, TableCostateIsTheGradientOfTheCostToGo) {
  // lambda(t_k) = dJ/dx(t_k): the initial-state gradient of the same problem restarted at
  // t_k from x(t_k) on the remaining grid.
  const TableProblem tp;
  QuadraticTrackingCost cost = tp.cost();
  PiecewiseLinearInput u(tp.grid, tp.nodes);
  const AdjointOptions opt = referenceOptions();
  const CostGradient full = computeCostGradient(tp.model, cost, u, Eigen::Vector4d::Zero(), opt);
  const std::size_t k = tp.grid.size() / 2;
  SimulationOptions sopt;
  sopt.integrator.rtol = opt.rtol;
  sopt.integrator.atol = opt.atol;
  PiecewiseLinearInput u_head(tp.grid, tp.nodes);
  const Eigen::VectorXd xk = simulate(tp.model, u_head, Eigen::Vector4d::Zero(), 0.0, tp.grid[k], sopt)
                                 .trajectory.state.knotValues()
                                 .rightCols(1);
  const std::vector<double> tail_grid(tp.grid.begin() + static_cast<std::ptrdiff_t>(k), tp.grid.end());
  PiecewiseLinearInput u_tail(tail_grid, tp.nodes.rightCols(static_cast<Eigen::Index>(tail_grid.size())));
  const CostGradient tail = computeCostGradient(tp.model, cost, u_tail, xk, opt);
  const Eigen::VectorXd D = tp.model.stateScale();
  const Eigen::VectorXd lk = full.costate(tp.grid[k]);
  EXPECT_LT((lk - tail.initial_state_gradient).cwiseProduct(D).norm(), 1e-6 * lk.cwiseProduct(D).norm());
  // The tail's node gradients are the full problem's, except at its first node, whose hat
  // the full problem also integrates over [t_{k-1}, t_k].
  const Eigen::MatrixXd full_tail = full.input_gradient.rightCols(tail.input_gradient.cols());
  EXPECT_LT((full_tail.rightCols(full_tail.cols() - 1) - tail.input_gradient.rightCols(full_tail.cols() - 1)).norm(),
            1e-6 * full_tail.norm());
}

TEST(AdjointGradient, TwoThreadsReproduceSerialResults) {
  const TableProblem tp;
  auto solve = [&](double phase) {
    Eigen::MatrixXd nodes = tp.nodes;
    nodes.array() *= std::cos(phase);
    PiecewiseLinearInput u(tp.grid, nodes);
    QuadraticTrackingCost cost = tp.cost();
    return computeCostGradient(tp.model, cost, u, Eigen::Vector4d::Zero(), gradientOptions());
  };
  const CostGradient s1 = solve(0.0), s2 = solve(0.5);
  CostGradient c1, c2;
  std::thread a([&] { c1 = solve(0.0); });
  std::thread b([&] { c2 = solve(0.5); });
  a.join();
  b.join();
  EXPECT_EQ(c1.cost, s1.cost);
  EXPECT_EQ(c2.cost, s2.cost);
  EXPECT_TRUE(c1.input_gradient == s1.input_gradient);
  EXPECT_TRUE(c2.input_gradient == s2.input_gradient);
  EXPECT_TRUE(c1.initial_state_gradient == s1.initial_state_gradient);
  EXPECT_TRUE(c2.initial_state_gradient == s2.initial_state_gradient);
  EXPECT_NE(s1.cost, s2.cost);
}

TEST(AdjointGradient, FailuresAreDiagnosed) {
  const TableProblem tp;
  QuadraticTrackingCost cost = tp.cost();
  PiecewiseLinearInput u(tp.grid, tp.nodes);
  AdjointOptions opt;
  opt.max_steps = 20;  // far too few for 0.3 s of the table
  try {
    computeCostGradient(tp.model, cost, u, Eigen::Vector4d::Zero(), opt);
    FAIL() << "expected an IntegrationError";
  } catch (const IntegrationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("forward pass"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CVodeF"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CV_TOO_MUCH_WORK"), std::string::npos) << msg;
    EXPECT_GT(e.time(), 0.0);
    EXPECT_LT(e.time(), 0.3);
  }
  // An exception inside a callback stops CVODES and is named in the diagnosis.
  class Throwing final : public CostFunction {
   public:
    double running(double t, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>&) override {
      if (t > 0.1) throw std::runtime_error("desired curve undefined after 0.1 s");
      return 0.0;
    }
    void runningGradient(double, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                         Eigen::Ref<Eigen::VectorXd> lx, Eigen::Ref<Eigen::VectorXd> lu) override {
      lx.setZero();
      lu.setZero();
    }
    double terminal(double, const Eigen::Ref<const Eigen::VectorXd>&) override { return 0.0; }
    void terminalGradient(double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> mx) override {
      mx.setZero();
    }
  } throwing;
  try {
    evaluateCost(tp.model, throwing, u, Eigen::Vector4d::Zero());
    FAIL() << "expected an IntegrationError";
  } catch (const IntegrationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("desired curve undefined after 0.1 s"), std::string::npos) << msg;
    EXPECT_GT(e.time(), 0.09);
  }
}
