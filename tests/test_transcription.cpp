// The Hermite–Simpson transcription (Ipopt back end): its gradient, constraint Jacobian and
// Lagrangian Hessian against central differences, and a solve against PRONTO.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/transcription.hpp"

using namespace shaketraj;
using Model = ShaketableModel<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Whether a test problem carries the table's bounds.
enum class Bounds { None, Table };

// A windowed 3 Hz table motion with the differential pressure its inertia needs.
TrackingProblem<Model> smoothProblem(const Model& m, double T, Bounds bounds) {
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
  if (bounds == Bounds::Table) {
    pr.addBounds(4, -p.u_max, p.u_max, "spool u");
    pr.addBounds(0, -0.245, 0.245, "table x");
    LinearConstraint<4, 1> c;  // P1 <= Ps: (dP + sP)/2 <= (Ps - Pr)/2
    c.a(2) = 1.0;
    c.a(3) = 1.0;
    c.b = p.Ps - p.Pr;
    c.scale = p.Ps - p.Pr;
    c.name = "P1 <= Ps";
    pr.constraints.push_back(c);
  }
  return pr;
}

Eigen::MatrixXd denseJacobian(HermiteSimpsonTranscription<Model>& tr, const Eigen::VectorXd& z) {
  std::vector<int> r(static_cast<std::size_t>(tr.jacobianNonzeros())), c(r.size());
  std::vector<double> v(r.size());
  tr.jacobianStructure(r.data(), c.data());
  tr.jacobianValues(z, v.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(tr.constraints(), tr.variables());
  for (std::size_t e = 0; e < r.size(); ++e) J(r[e], c[e]) += v[e];
  return J;
}

}  // namespace

namespace {

// The analytic derivatives of the transcription against central differences; `periodic`
// frees x(0) and appends x(T) = x(0), with a terminal target other than x_d(T).
void checkTranscriptionDerivatives(bool periodic) {
  const Model m(referenceTableA());
  TrackingProblem<Model> pr = smoothProblem(m, 0.04, Bounds::Table);
  if (periodic) pr.terminal_target = Model::State(0.01, -0.02, 3e5, -2e5);
  HermiteSimpsonTranscription<Model> tr(pr, 4, periodic);
  ASSERT_EQ(tr.points(), 9);
  ASSERT_EQ(tr.periodicRows(), periodic ? 4 : 0);
  {
    Eigen::VectorXd lo, hi;
    tr.variableBounds(lo, hi);
    EXPECT_EQ(std::isinf(lo(2)), periodic) << "dP(0) is free exactly when periodic (it has no bound of its own)";
  }
  ASSERT_EQ(tr.linearRows(), 1);  // the pressure row; the spool and stroke bounds are variable bounds
  // A point away from the desired curve, spool both inside and across the area blend.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::VectorXd z = tr.initialGuess();
  for (Eigen::Index i = 0; i < z.size(); ++i) z(i) += 0.3 * uni(rng);
  z(5 * 3 + 4) = 2e-6 / m.params().u_max;  // u = 2 um, inside the +-10 um blend
  Eigen::VectorXd lambda(tr.constraints());
  for (Eigen::Index i = 0; i < lambda.size(); ++i) lambda(i) = uni(rng);
  const double sigma = 0.7;
  const int n = tr.variables();

  Eigen::VectorXd g(n);
  tr.gradient(z, g);
  const Eigen::MatrixXd J = denseJacobian(tr, z);
  // Lagrangian gradient from the analytic first derivatives, for the Hessian check.
  auto lagrangianGradient = [&](const Eigen::VectorXd& y) {
    Eigen::VectorXd gy(n);
    tr.gradient(y, gy);
    return Eigen::VectorXd(sigma * gy + denseJacobian(tr, y).transpose() * lambda);
  };
  std::vector<int> hr(static_cast<std::size_t>(tr.hessianNonzeros())), hc(hr.size());
  std::vector<double> hv(hr.size());
  tr.hessianStructure(hr.data(), hc.data());
  tr.hessianValues(z, sigma, lambda, hv.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t e = 0; e < hr.size(); ++e) {
    ASSERT_GE(hr[e], hc[e]) << "lower triangle only";
    H(hr[e], hc[e]) += hv[e];
    if (hr[e] != hc[e]) H(hc[e], hr[e]) += hv[e];
  }

  const double eps = 1e-6;
  Eigen::MatrixXd Jfd(tr.constraints(), n), Hfd(n, n);
  Eigen::VectorXd gfd(n), cp(tr.constraints()), cm(tr.constraints());
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd zp = z, zm = z;
    zp(i) += eps;
    zm(i) -= eps;
    gfd(i) = (tr.objective(zp) - tr.objective(zm)) / (2 * eps);
    tr.constraintValues(zp, cp);
    tr.constraintValues(zm, cm);
    Jfd.col(i) = (cp - cm) / (2 * eps);
    Hfd.col(i) = (lagrangianGradient(zp) - lagrangianGradient(zm)) / (2 * eps);
  }
  EXPECT_LT((g - gfd).norm(), 1e-7 * gfd.norm());
  // Entry by entry, relative to the largest entry of the row (rows differ by the h factors).
  for (int r = 0; r < J.rows(); ++r) {
    const double rowmax = std::max(Jfd.row(r).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((J.row(r) - Jfd.row(r)).cwiseAbs().maxCoeff(), 1e-6 * rowmax) << "Jacobian row " << r;
  }
  for (int r = 0; r < n; ++r) {
    const double rowmax = std::max(Hfd.row(r).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((H.row(r) - Hfd.row(r)).cwiseAbs().maxCoeff(), 1e-5 * rowmax) << "Hessian row " << r;
  }
  // The structure holds every nonzero: a zero pattern entry of J is zero in the differences.
  EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-5 * Jfd.cwiseAbs().maxCoeff());
}

}  // namespace

TEST(Transcription, DerivativesMatchCentralDifferences) { checkTranscriptionDerivatives(false); }

TEST(Transcription, PeriodicDerivativesMatchCentralDifferences) { checkTranscriptionDerivatives(true); }

TEST(Transcription, DefectsVanishOnAnExactCubic) {
  // The separated Hermite–Simpson defects are zero for the trajectory of x' = v, v' = const
  // (a cubic state is represented exactly): check on the table model's first two states,
  // which are linear, along a constant-acceleration motion with dP = Mt/Ap a.
  const Model m(referenceTableA());
  TrackingProblem<Model> pr = smoothProblem(m, 0.1, Bounds::None);
  HermiteSimpsonTranscription<Model> tr(pr, 5);
  const Eigen::Vector4d D = m.stateScale();
  const double a = 0.5, dP = m.params().Mt / m.params().Ap * a;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(tr.variables());
  for (int j = 0; j < tr.points(); ++j) {
    const double t = tr.time(j);
    z.segment<4>(5 * j) = Eigen::Vector4d(0.5 * a * t * t, a * t, dP, 0.0).cwiseQuotient(D);
  }
  Eigen::VectorXd c(tr.constraints());
  tr.constraintValues(z, c);
  for (int k = 0; k < tr.intervals(); ++k) {
    EXPECT_LT(std::abs(c(8 * k + 0)), 1e-13) << k;
    EXPECT_LT(std::abs(c(8 * k + 1)), 1e-13) << k;
    EXPECT_LT(std::abs(c(8 * k + 4)), 1e-13) << k;
    EXPECT_LT(std::abs(c(8 * k + 5)), 1e-13) << k;
  }
}

TEST(Transcription, IpoptAgreesWithProntoOnASmoothMotion) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = smoothProblem(m, 0.5, Bounds::Table);
  ProntoSolverOptions po;
  po.backend = ProntoBackend::Continuous;
  ContinuousBackendOptions& pc = po.continuous;
  pc.grid_dt = 5e-4;
  po.driver.tolerance = 1e-12;
  const auto ref = solvePronto(pr, po);
  ASSERT_TRUE(ref.summary.converged()) << ref.summary.fullReport();
  TranscriptionOptions to;
  to.grid_dt = 1e-3;  // points every 0.5 ms: PRONTO's grid
  const auto sol = solveByTranscription(pr, to);
  RecordProperty("report", sol.summary.fullReport());
  ASSERT_TRUE(sol.summary.converged()) << sol.summary.fullReport();
  ASSERT_EQ(sol.t.size(), ref.t.size());
  EXPECT_LT(std::abs(sol.summary.objective - ref.summary.objective), 1e-3 * ref.summary.objective)
      << "ipopt " << sol.summary.objective << " pronto " << ref.summary.objective;
  double du = 0, uu = 0;
  for (std::size_t k = 0; k < ref.t.size(); ++k) {
    ASSERT_NEAR(sol.t[k], ref.t[k], 1e-12);
    du += std::pow(sol.u[k](0) - ref.u[k](0), 2);
    uu += std::pow(ref.u[k](0), 2);
  }
  EXPECT_LT(std::sqrt(du / uu), 0.01);
  EXPECT_EQ(sol.summary.solver.rfind("Ipopt", 0), 0u);
  ASSERT_TRUE(sol.summary.ipopt.has_value());
  EXPECT_GT(sol.summary.ipopt->iterations, 0);
  EXPECT_GT(sol.summary.evaluations, sol.summary.ipopt->iterations);  // at least one objective evaluation per iteration
}

// A progress that throws stops the solve, and its exception reaches the caller
// (core/progress.hpp), not Ipopt's own handler of exceptions (a failed solve).
TEST(Transcription, ThrowingProgressStopsTheSolve) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = smoothProblem(m, 0.5, Bounds::Table);
  TranscriptionOptions to;
  int lines = 0;
  to.progress = [&lines](const std::string&) {
    if (++lines == 3) throw std::domain_error("stop");
  };
  EXPECT_THROW(solveByTranscription(pr, to), std::domain_error);
  EXPECT_EQ(lines, 3);
}
