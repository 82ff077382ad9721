// PRONTO on its continuous back end (CVODES), on the table (paper eq. 14,
// docs/problems.md#solvers): the decrement and the projection Jacobian against finite
// differences, convergence, Newton vs first order.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/building.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/pronto_continuous.hpp"
#include "shaketraj/solvers/pronto_solve.hpp"

using namespace shaketraj;
using Model = ShaketableModel<double>;

namespace {

// A smooth desired table motion: a windowed 2 Hz + 7 Hz displacement, with the
// differential pressure that the table's inertia needs (x_d, v_d, Mt/Ap a_d, 0).
struct SmoothMotion {
  TableParams p;
  double T = 1.0;
  void operator()(double t, Model::State& xd, Model::Input& ud) const {
    const double w1 = 2 * M_PI * 2, w2 = 2 * M_PI * 7;
    const double wt = M_PI / T;
    // displacement = sin^2(pi t/T) (a1 sin w1 t + a2 sin w2 t), derivatives by hand
    const double a1 = 0.01, a2 = 0.002;
    const double s = std::sin(wt * t), c = std::cos(wt * t);
    const double e = s * s, de = 2 * s * c * wt, dde = 2 * wt * wt * (c * c - s * s);
    const double g = a1 * std::sin(w1 * t) + a2 * std::sin(w2 * t);
    const double dg = a1 * w1 * std::cos(w1 * t) + a2 * w2 * std::cos(w2 * t);
    const double ddg = -a1 * w1 * w1 * std::sin(w1 * t) - a2 * w2 * w2 * std::sin(w2 * t);
    xd << e * g, de * g + e * dg, p.Mt / p.Ap * (dde * g + 2 * de * dg + e * ddg), 0.0;
    ud.setZero();
  }
};

TrackingProblem<Model> makeProblem(const Model& m, double T) {
  TrackingProblem<Model> pr;
  pr.model = &m;
  pr.T = T;
  pr.reference = SmoothMotion{m.params(), T};
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  pr.R(0, 0) = 1e6;
  const TableLinearization L = linearizeAtMidStroke(m.params());
  pr.P1 = solveContinuousAre(L.A, L.B, pr.Q, pr.R);
  return pr;
}

}  // namespace

using Backend = ContinuousBackend<Model>;

// Builds one projection's closed-loop system on a made-up (smooth, non-trivial) iterate,
// gains and direction, and compares its analytic Jacobian with central differences of its
// right-hand side.
double forwardJacobianError(const TrackingProblem<Model>& pr, double gamma, bool with_direction) {
  const ScaledProblem<Model> S(pr);
  Backend::Iterate xi;
  Backend::Direction dir;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.01 * k;
    Model::State xd;
    Model::Input ud;
    pr.reference(t, xd, ud);
    xi.x.push(t, xd.cwiseQuotient(S.sx) + Eigen::Vector4d(0.01, -0.02, 0.03, 0.01) * std::sin(40 * t));
    xi.u.push(t, Model::Input(0.3 * std::cos(30 * t)));
    dir.Kr.push(t, Eigen::RowVector4d(2.0 + t, 0.5, -0.3 * t, 0.1));
    dir.Ko.push(t, Eigen::RowVector4d(1.5, 0.7 - t, 0.2, -0.05));
    dir.vo.push(t, Model::Input(0.1 * std::sin(20 * t)));
  }
  xi.x.finalize();
  xi.u.finalize();
  dir.Kr.finalize();
  dir.Ko.finalize();
  dir.vo.finalize();
  Backend::ForwardTrial trial(S, xi, dir, gamma, with_direction);
  const int n = trial.dimension();
  double worst = 0.0;
  for (double t : {0.013, 0.047, 0.081}) {
    Eigen::VectorXd y(n);
    y.head<4>() = xi.x(t) + Eigen::Vector4d(0.02, 0.01, -0.04, 0.02);
    if (with_direction) y.tail<4>() = Eigen::Vector4d(0.3, -0.2, 0.5, 0.1);
    Eigen::MatrixXd J(n, n), Jfd(n, n);
    if (!trial.jacobian(t, y, J)) return 1e300;
    Eigen::VectorXd fp(n), fm(n);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6;
      Eigen::VectorXd yp = y, ym = y;
      yp(j) += h;
      ym(j) -= h;
      trial.rhs(t, yp, fp);
      trial.rhs(t, ym, fm);
      Jfd.col(j) = (fp - fm) / (2 * h);
    }
    for (int i = 0; i < n; ++i) {
      const double row = std::max(Jfd.row(i).cwiseAbs().maxCoeff(), 1e-12);
      worst = std::max(worst, (J.row(i) - Jfd.row(i)).cwiseAbs().maxCoeff() / row);
    }
  }
  return worst;
}

// On the first curve xi of `pr` (the projection of its desired curve, barrier weight
// epsilon0): the back end's direction zeta (Newton if asked and the LQ problem allows it),
// its decrement Dh(xi) zeta from the projection's quadrature, and h(P(xi + gamma zeta)).
struct DirectionCheck {
  double dh = 0.0;
  bool newton = false;
  std::vector<double> costs;
};
DirectionCheck direction(const TrackingProblem<Model>& pr, const ProntoOptions& o, bool newton,
                         const std::vector<double>& gammas) {
  // the reference tolerances: the decrement is checked against differences of projected costs
  const ContinuousBackendOptions co = ContinuousBackendOptions::reference();
  Backend b(o, co);
  SolverSummary sum;
  sum.pronto.emplace();
  EXPECT_EQ(b.setup(pr, sum), "");
  ScaledProblem<Model>& S = b.scaled();
  S.epsilon = S.constraints() == 0 ? 0.0 : o.barrier.epsilon0;
  S.barrier.delta = o.barrier.delta0;
  b.firstCurve(nullptr);
  b.regulate();
  b.project();
  b.accept();
  DirectionCheck out;
  ProntoDirection d;
  if (newton) d = b.direction(ProntoOrder::Newton);
  out.newton = newton && d.ok;
  if (!out.newton) d = b.direction(ProntoOrder::FirstOrder);
  out.dh = d.dh;
  for (const double g : gammas) out.costs.push_back(b.tryStep(g).cost);
  return out;
}

// Dh(xi) zeta, the decrement PRONTO stops on (a quadrature of the projection), against
// central differences of the projected cost h(P(xi + gamma zeta)) in gamma, for the first-
// order and the Newton directions, with the bounds' barrier in the cost.
TEST(Pronto, DecrementMatchesCentralDifferencesOfTheProjectedCost) {
  const Model m(referenceTableA());
  TrackingProblem<Model> pr = makeProblem(m, 0.3);
  pr.addBounds(4, -m.params().u_max, m.params().u_max, "spool u");
  pr.addBounds(0, -0.245, 0.245, "table x");
  ProntoOptions o;
  for (const bool newton : {false, true}) {
    const double g = 1e-3;
    const auto c = direction(pr, o, newton, {g, -g, 0.5 * g, -0.5 * g});
    ASSERT_EQ(c.costs.size(), 4u);
    EXPECT_EQ(c.newton, newton);
    ASSERT_LT(c.dh, 0.0) << "not a descent direction";
    const double fd = (c.costs[0] - c.costs[1]) / (2 * g);
    const double fd_half = (c.costs[2] - c.costs[3]) / g;
    // the O(g^2) error of the central difference falls 4x with g/2; what is left is the
    // projections' integration error over the difference of costs
    EXPECT_LT(std::abs(fd - c.dh), 1e-5 * std::abs(c.dh)) << "newton " << newton << ": Dh " << c.dh << ", FD " << fd;
    EXPECT_LT(std::abs(fd_half - c.dh), 1e-5 * std::abs(c.dh))
        << "newton " << newton << ": Dh " << c.dh << ", FD(g/2) " << fd_half;
  }
}

// The projection's analytic Jacobian (closed loop df/dx - f_u K_r, and the z blocks).
TEST(Pronto, ProjectionJacobianMatchesFiniteDifferences) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.1);
  for (bool with_direction : {false, true})
    for (double gamma : {1.0, 0.49})
      EXPECT_LT(forwardJacobianError(pr, gamma, with_direction), 1e-6)
          << "with_direction " << with_direction << ", gamma " << gamma;
}

TEST(Pronto, ConvergesQuadraticallyOnASmoothMotion) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 1.0);
  ProntoSolverOptions o;
  o.backend = ProntoBackend::Continuous;
  o.continuous = ContinuousBackendOptions::reference();  // quadratic convergence shows above the integration noise only
  o.driver.tolerance = 1e-10;
  const auto sol = solvePronto(pr, o);
  const SolverSummary& s = sol.summary;
  RecordProperty("report", s.fullReport());
  ASSERT_EQ(s.status, SolverStatus::Converged) << s.message;
  const ProntoDetails& d = *s.pronto;
  EXPECT_LT(d.cost, d.initial_cost);
  // cost decreases monotonically
  for (std::size_t i = 1; i < d.log.size(); ++i) EXPECT_LE(d.log[i].cost, d.log[i - 1].cost);
  // Quadratic convergence: near the optimum every Newton step takes at least two orders
  // of magnitude off the decrement (over the last three iterations).
  const auto& it = d.log;
  ASSERT_GE(it.size(), 3u);
  const std::size_t n = it.size();
  for (std::size_t i = n - 2; i < n; ++i) {
    if (it[i].step == 0.0) continue;  // a stop at the accuracy floor takes no step
    EXPECT_TRUE(it[i].newton);
    EXPECT_LT(it[i].decrement, 1e-2 * it[i - 1].decrement) << "iteration " << it[i].index;
  }
  EXPECT_LT(d.decrement, 1e-8 * d.cost);
}

TEST(Pronto, FirstOrderReachesTheSameOptimum) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.5);
  ProntoSolverOptions on, of;
  on.backend = of.backend = ProntoBackend::Continuous;
  on.continuous = of.continuous = ContinuousBackendOptions::reference();
  on.driver.tolerance = of.driver.tolerance = 1e-9;  // 1e-7 of the cost: above the projection accuracy
  of.driver.newton = false;
  of.driver.max_iterations = 200;
  const auto sn = solvePronto(pr, on);
  const auto sf = solvePronto(pr, of);
  ASSERT_TRUE(sn.summary.converged()) << sn.summary.message;
  ASSERT_TRUE(sf.summary.converged()) << sf.summary.message;
  EXPECT_NEAR(sn.summary.pronto->cost, sf.summary.pronto->cost, 1e-6 * sn.summary.pronto->cost);
  // the cost is flat near the optimum: compare the drives in the RMS sense (issue 6: 1%)
  double du2 = 0, u2 = 0;
  for (std::size_t k = 0; k < sn.u.size(); ++k) {
    du2 += std::pow(sn.u[k](0) - sf.u[k](0), 2);
    u2 += std::pow(sn.u[k](0), 2);
  }
  EXPECT_LT(std::sqrt(du2 / u2), 1e-2);
}

// On a linear model with a quadratic cost the LQ step is exact: after one full Newton step
// the decrement is at the level of the integration accuracy.
TEST(Pronto, LinearQuadraticProblemSolvedInOneStep) {
  using BModel = BuildingModel<double>;
  const BModel m(BuildingParams{});
  TrackingProblem<BModel> pr;
  pr.model = &m;
  pr.T = 2.0;
  pr.reference = [](double t, BModel::State& xd, BModel::Input& ud) {
    const double w = 2 * M_PI * 1.5;
    xd << 0.01 * std::sin(w * t), 0.01 * w * std::cos(w * t), 0.0, 0.0;
    ud.setZero();
  };
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e2, 1.0).asDiagonal();
  pr.R(0, 0) = 1e-4;
  pr.P1 = pr.Q;
  ProntoOptions o;
  o.tolerance = 1e-10;
  o.max_iterations = 3;
  const auto sol = solveProntoContinuous(pr, o, ContinuousBackendOptions::reference());
  const auto& it = sol.summary.pronto->log;
  ASSERT_GE(it.size(), 2u) << sol.summary.fullReport();
  RecordProperty("report", sol.summary.fullReport());
  EXPECT_TRUE(sol.summary.converged()) << sol.summary.fullReport();
  EXPECT_LT(it[1].decrement, 1e-8 * it[0].decrement);
}

// A progress that throws stops the solve on either back end, and its exception reaches the
// caller (core/progress.hpp).
TEST(Pronto, ThrowingProgressStopsTheSolve) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 1.0);
  for (const ProntoBackend backend : {ProntoBackend::Discrete, ProntoBackend::Continuous}) {
    ProntoSolverOptions o;
    o.backend = backend;
    int lines = 0;
    o.driver.progress = [&lines](const std::string&) {
      if (++lines == 2) throw std::domain_error("stop");
    };
    EXPECT_THROW(solvePronto(pr, o), std::domain_error);
    EXPECT_EQ(lines, 2);
  }
}
