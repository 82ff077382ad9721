// PRONTO on the table (SPEC §3): convergence, descent, Newton vs first order.
#include <gtest/gtest.h>

#include <cmath>

#include "shaketraj/models/building.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/ocp/riccati.hpp"
#include "shaketraj/solvers/pronto.hpp"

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

TEST(Pronto, ConvergesQuadraticallyOnASmoothMotion) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 1.0);
  ProntoOptions o;
  o.grid_dt = 1e-3;
  o.tolerance = 1e-10;
  Pronto<Model> solver(o);
  const auto sol = solver.solve(pr);
  const ProntoSummary& s = sol.summary;
  RecordProperty("report", s.fullReport());
  ASSERT_EQ(s.status, ProntoStatus::Converged) << s.message;
  EXPECT_LT(s.cost, s.initial_cost);
  // cost decreases monotonically
  for (std::size_t i = 1; i < s.iterations.size(); ++i) EXPECT_LE(s.iterations[i].cost, s.iterations[i - 1].cost);
  // Quadratic convergence: near the optimum every Newton step takes at least two orders
  // of magnitude off the decrement (over the last three iterations, as the issue asks).
  const auto& it = s.iterations;
  ASSERT_GE(it.size(), 3u);
  const std::size_t n = it.size();
  for (std::size_t i = n - 2; i < n; ++i) {
    if (it[i].step == 0.0) continue;  // a stop at the accuracy floor takes no step
    EXPECT_TRUE(it[i].newton);
    EXPECT_LT(it[i].decrement, 1e-2 * it[i - 1].decrement) << "iteration " << it[i].index;
  }
  EXPECT_LT(s.decrement, 1e-8 * s.cost);
}

TEST(Pronto, FirstOrderReachesTheSameOptimum) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.5);
  ProntoOptions on, of;
  on.tolerance = of.tolerance = 1e-9;  // 1e-7 of the cost: above the projection accuracy
  of.newton = false;
  of.max_iterations = 200;
  const auto sn = Pronto<Model>(on).solve(pr);
  const auto sf = Pronto<Model>(of).solve(pr);
  ASSERT_TRUE(sn.summary.converged()) << sn.summary.message;
  ASSERT_TRUE(sf.summary.converged()) << sf.summary.message;
  EXPECT_NEAR(sn.summary.cost, sf.summary.cost, 1e-6 * sn.summary.cost);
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
  const auto sol = Pronto<BModel>(o).solve(pr);
  const auto& it = sol.summary.iterations;
  ASSERT_GE(it.size(), 2u) << sol.summary.fullReport();
  RecordProperty("report", sol.summary.fullReport());
  EXPECT_TRUE(sol.summary.converged()) << sol.summary.fullReport();
  EXPECT_LT(it[1].decrement, 1e-8 * it[0].decrement);
}
