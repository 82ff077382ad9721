// Pole placement on the controllable subspace and inverse optimal control (weights_design).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <thread>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;
using Cplx = std::complex<double>;

namespace {

struct DoubleIntegrator {
  Eigen::MatrixXd A{{0.0, 1.0}, {0.0, 0.0}};
  Eigen::VectorXd B{{0.0, 1.0}};
};

// Eigenvalues of a symmetric matrix congruent to M by the state scaling (same inertia as
// M; the SI matrices of the table span 1e-16..1e3, where rounding hides the sign).
Eigen::VectorXd scaledEigenvalues(const Eigen::MatrixXd& M, const Eigen::VectorXd& d) {
  const Eigen::MatrixXd S = d.asDiagonal() * M * d.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S).eigenvalues();
}

double nearestRelative(const Eigen::VectorXcd& ev, Cplx p) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < ev.size(); ++i) best = std::min(best, std::abs(ev(i) - p) / std::abs(p));
  return best;
}

double minReturnDifference(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& K,
                           const SystemScaling& s) {
  double m = std::numeric_limits<double>::infinity();
  for (double w = 0.1; w < 1e4; w *= 1.01) m = std::min(m, returnDifference(A, B, K, w, s));
  return m;
}

}  // namespace

TEST(WeightsDesign, DoubleIntegratorKnownAnswer) {
  // Poles p1, p2: s^2 + k2 s + k1 with k1 = p1 p2, k2 = -(p1 + p2). With R = 1 every Q that
  // makes K optimal has Q11 = k1^2, Q22 = k2^2 - 2 k1 and P12 = k1, P22 = k2 (only Q12 and
  // P11 are free); k2^2 >= 2 k1 is Kalman's condition (damping >= 1/sqrt 2).
  const DoubleIntegrator s;
  const PolePlacementResult pp = placePoles(s.A, s.B, {Cplx(-2, 0), Cplx(-3, 0)});
  ASSERT_EQ(pp.controllable_dimension, 2);
  EXPECT_EQ(pp.uncontrollable_poles.size(), 0);
  const double k1 = 6, k2 = 5;
  EXPECT_NEAR(pp.K(0), k1, 1e-12 * k1);
  EXPECT_NEAR(pp.K(1), k2, 1e-12 * k2);
  EXPECT_LT(pp.max_relative_pole_error, 1e-12);

  const InverseOptimalResult io = solveInverseOptimalControl(s.A, s.B, pp.K);
  ASSERT_EQ(io.status, InverseOptimalStatus::kOptimal) << io.briefReport();
  EXPECT_TRUE(io.converged());
  EXPECT_EQ(io.csdp_return_code, 0);
  EXPECT_GT(io.margin, 0.0);
  ASSERT_DOUBLE_EQ(io.R, 1.0);  // no scaling: R_s = R = 1
  EXPECT_NEAR(io.Q(0, 0), k1 * k1, 1e-10 * k1 * k1);
  EXPECT_NEAR(io.Q(1, 1), k2 * k2 - 2 * k1, 1e-10 * k2 * k2);
  EXPECT_NEAR(io.Q(0, 1), io.Q(1, 0), 1e-14 * io.Q.norm());
  EXPECT_NEAR(io.P(0, 1), k1, 1e-10 * k1);
  EXPECT_NEAR(io.P(1, 1), k2, 1e-10 * k2);
  const Eigen::VectorXd eq = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(io.Q).eigenvalues();
  const Eigen::VectorXd ep = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(io.P).eigenvalues();
  EXPECT_GT(eq.minCoeff(), 0.0);
  EXPECT_GT(ep.minCoeff(), 0.0);

  const Eigen::MatrixXd Pare = solveContinuousAre(s.A, s.B, io.Q, Eigen::MatrixXd::Constant(1, 1, io.R));
  const Eigen::RowVectorXd Klqr = (s.B.transpose() * Pare) / io.R;
  EXPECT_LT((Klqr - pp.K).norm() / pp.K.norm(), 1e-6);
}

TEST(WeightsDesign, DoubleIntegratorUnderdampedGainIsInfeasible) {
  // Poles -1 +- 2i: k1 = 5, k2 = 2, k2^2 < 2 k1. At w^2 = k1 the return difference is
  // k2 / sqrt(k1) = 0.894 < 1, so no Q >= 0 explains the gain.
  const DoubleIntegrator s;
  const PolePlacementResult pp = placePoles(s.A, s.B, {Cplx(-1, 2), Cplx(-1, -2)});
  ASSERT_NEAR(pp.K(0), 5.0, 1e-12);
  ASSERT_NEAR(pp.K(1), 2.0, 1e-12);
  EXPECT_NEAR(returnDifference(s.A, s.B, pp.K, std::sqrt(5.0)), 2.0 / std::sqrt(5.0), 1e-12);
  InverseOptimalResult io;
  ASSERT_NO_THROW(io = solveInverseOptimalControl(s.A, s.B, pp.K));
  EXPECT_EQ(io.status, InverseOptimalStatus::kInfeasible) << io.briefReport();
  EXPECT_FALSE(io.converged());
  EXPECT_LT(io.margin, 0.0);
  EXPECT_NE(io.message.find("return-difference"), std::string::npos) << io.message;
}

TEST(WeightsDesign, DoubleIntegratorCriticalDampingNeedsSingularQ) {
  // Damping exactly 1/sqrt 2: k2^2 = 2 k1, so Q22 = 0; the gain is optimal only for a
  // singular Q.
  const DoubleIntegrator s;
  const double w = 2.0, a = w / std::numbers::sqrt2;
  const PolePlacementResult pp = placePoles(s.A, s.B, {Cplx(-a, a), Cplx(-a, -a)});
  const InverseOptimalResult io = solveInverseOptimalControl(s.A, s.B, pp.K);
  EXPECT_EQ(io.status, InverseOptimalStatus::kSingularQ) << io.briefReport();
  EXPECT_TRUE(io.converged());
  EXPECT_NEAR(io.Q(0, 0), w * w * w * w, 1e-9 * w * w * w * w);
  EXPECT_NEAR(io.Q(1, 1), 0.0, 1e-6 * io.Q.norm());
}

TEST(WeightsDesign, TablePlacesTheControllablePolesAndLeavesSp) {
  const TableParams p = referenceTableA();
  const TableLinearization L = linearizeAtMidStroke(p);
  const SystemScaling sc = tableScaling(p);
  const std::vector<Cplx> poles = defaultTablePoles(p);
  ASSERT_EQ(poles.size(), 3u);
  EXPECT_NEAR(poles[0].real(), -2 * std::numbers::pi * 3.0, 1e-12);
  EXPECT_NEAR(std::abs(poles[1]), L.omega, 1e-9 * L.omega);        // at the oil-column frequency
  EXPECT_NEAR(-poles[1].real() / std::abs(poles[1]), 0.7, 1e-12);  // damping 0.7

  const PolePlacementResult pp = placePoles(L.A, L.B, poles, sc);
  ASSERT_EQ(pp.controllable_dimension, 3);
  ASSERT_EQ(pp.uncontrollable_poles.size(), 1);
  EXPECT_NEAR(pp.uncontrollable_poles(0).real(), -L.c, 1e-10 * L.c);  // the sP mode, paper §IV.C
  EXPECT_EQ(pp.K(3), 0.0);                                            // no sP feedback
  // Closed-loop eigenvalues of A - BK, computed after a diagonal similarity (the SI matrix
  // spans 1e-6..1e13): the requested poles and the untouched sP mode.
  const Eigen::MatrixXd Acl = L.A - L.B * pp.K;
  const Eigen::MatrixXd Acl_s = sc.state.cwiseInverse().asDiagonal() * Acl * sc.state.asDiagonal();
  const Eigen::VectorXcd ev = Acl_s.eigenvalues();
  for (const Cplx& q : poles) EXPECT_LT(nearestRelative(ev, q), 1e-8) << q;
  EXPECT_LT(nearestRelative(ev, Cplx(-L.c, 0)), 1e-8);
  EXPECT_LT(pp.max_relative_pole_error, 1e-8);
}

TEST(WeightsDesign, TableRecoveredWeightsReproduceThePlacedGain) {
  const TableParams p = referenceTableA();
  const TableLinearization L = linearizeAtMidStroke(p);
  const SystemScaling sc = tableScaling(p);
  const TableWeightDesign d = designTableWeights(p);
  ASSERT_EQ(d.inverse.status, InverseOptimalStatus::kOptimal) << d.inverse.fullReport();
  EXPECT_EQ(d.inverse.csdp_return_code, 0);
  EXPECT_GT(d.inverse.margin, 0.0);
  EXPECT_GT(d.R, 0.0);
  EXPECT_NEAR(d.R, 1.0 / (p.u_max * p.u_max), 1e-9 * d.R);
  EXPECT_LT((d.Q - d.Q.transpose()).norm(), 1e-14 * d.Q.norm());
  EXPECT_GT(scaledEigenvalues(d.Q, sc.state).minCoeff(), 0.0);          // Q > 0
  EXPECT_GT(scaledEigenvalues(d.inverse.P, sc.state).minCoeff(), 0.0);  // P > 0
  EXPECT_GT(scaledEigenvalues(d.P1, sc.state).minCoeff(), 0.0);
  EXPECT_EQ(d.P1, d.P1.transpose());

  // The LQR gain of the recovered weights, from the SI ARE, is the placed gain.
  const Eigen::MatrixXd Pare = solveContinuousAre(L.A, L.B, d.Q, Eigen::MatrixXd::Constant(1, 1, d.R));
  const Eigen::RowVectorXd Klqr = (L.B.transpose() * Pare) / d.R;
  EXPECT_LT((Klqr - d.placement.K).norm() / d.placement.K.norm(), 1e-6);
  // And the terminal weight "are" is that ARE solution.
  const Eigen::RowVectorXd K1 = (L.B.transpose() * d.P1) / d.R;
  EXPECT_LT((K1 - d.placement.K).norm() / d.placement.K.norm(), 1e-6);
  EXPECT_GE(minReturnDifference(L.A, L.B, d.placement.K, sc), 1.0 - 1e-12);
  // The design's one linearisation gives what the public pieces give on their own.
  const std::vector<Cplx> poles = defaultTablePoles(p);
  ASSERT_EQ(d.placement.requested_poles.size(), static_cast<Eigen::Index>(poles.size()));
  for (std::size_t i = 0; i < poles.size(); ++i)
    EXPECT_EQ(d.placement.requested_poles(static_cast<Eigen::Index>(i)), poles[i]);
  EXPECT_EQ(d.P1, areTerminalWeight(p, d.Q, d.R));
}

TEST(WeightsDesign, TableGainViolatingReturnDifferenceIsReportedInfeasible) {
  // A lightly damped low-frequency pair (-5 +- 30i) with a fast real pole: the return
  // difference dips well below 1 near 30 rad/s.
  const TableParams p = referenceTableA();
  const TableLinearization L = linearizeAtMidStroke(p);
  const SystemScaling sc = tableScaling(p);
  const PolePlacementResult pp = placePoles(L.A, L.B, {Cplx(-300, 0), Cplx(-5, 30), Cplx(-5, -30)}, sc);
  ASSERT_LT(pp.max_relative_pole_error, 1e-8);
  ASSERT_LT(minReturnDifference(L.A, L.B, pp.K, sc), 0.5);
  InverseOptimalResult io;
  ASSERT_NO_THROW(io = solveInverseOptimalControl(L.A, L.B, pp.K, sc));
  EXPECT_EQ(io.status, InverseOptimalStatus::kInfeasible) << io.briefReport();
  EXPECT_FALSE(io.converged());
  EXPECT_LT(io.margin, 0.0);
  EXPECT_EQ(io.csdp_return_code, 0);  // CSDP solved the LMI; its optimum proves infeasibility
}

TEST(WeightsDesign, UnstableClosedLoopIsInfeasibleNotAnException) {
  const DoubleIntegrator s;
  const Eigen::RowVectorXd K{{1.0, -1.0}};  // s^2 - s + 1: unstable
  InverseOptimalResult io;
  ASSERT_NO_THROW(io = solveInverseOptimalControl(s.A, s.B, K));
  EXPECT_EQ(io.status, InverseOptimalStatus::kInfeasible);
  EXPECT_EQ(io.csdp_return_code, -1);
  EXPECT_NE(io.message.find("not stable"), std::string::npos) << io.message;
}

TEST(WeightsDesign, PlacementRejectsImpossibleRequests) {
  const TableParams p = referenceTableA();
  const TableLinearization L = linearizeAtMidStroke(p);
  const SystemScaling sc = tableScaling(p);
  auto message = [&](const std::vector<Cplx>& poles) -> std::string {
    try {
      placePoles(L.A, L.B, poles, sc);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({-10.0, -20.0, -30.0, -40.0}).find("expected 3 poles"), std::string::npos);
  EXPECT_NE(message({-10.0, -20.0}).find("expected 3 poles"), std::string::npos);
  EXPECT_NE(message({-10.0, Cplx(-20, 5), 1.0}).find("open left half plane"), std::string::npos);
  EXPECT_NE(message({-10.0, 0.0, -30.0}).find("open left half plane"), std::string::npos);
  EXPECT_NE(message({-10.0, Cplx(-20, 5), Cplx(-20, 6)}).find("conjugate"), std::string::npos);

  // An uncontrollable unstable mode: not stabilisable.
  Eigen::MatrixXd A{{0.0, 1.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.5}};
  Eigen::VectorXd B{{0.0, 1.0, 0.0}};
  try {
    placePoles(A, B, {-1.0, -2.0});
    ADD_FAILURE() << "an unstable uncontrollable mode was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not stabilisable"), std::string::npos) << e.what();
  }
}

TEST(WeightsDesign, CsdpIsSilent) {
  const DoubleIntegrator s;
  testing::internal::CaptureStdout();
  const InverseOptimalResult io = solveInverseOptimalControl(s.A, s.B, Eigen::RowVectorXd{{6.0, 5.0}});
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_TRUE(io.converged());
  EXPECT_EQ(out, "");
}

TEST(WeightsDesign, CoupledUncontrollableModeIsExtendedConsistently) {
  // x3 is uncontrollable (x3' = -x3) but drives the controllable double integrator
  // (A_cu != 0), unlike the table's decoupled sP. Any K_u is then LQR-optimal for a Q with
  // cross terms; the ARE of the recovered (Q, R) must return the whole gain, K_u included.
  const Eigen::MatrixXd A{{0.0, 1.0, 0.5}, {0.0, 0.0, 0.3}, {0.0, 0.0, -1.0}};
  const Eigen::VectorXd B{{0.0, 1.0, 0.0}};
  const PolePlacementResult pp = placePoles(A, B, {-2.0, -3.0});
  ASSERT_EQ(pp.controllable_dimension, 2);
  ASSERT_EQ(pp.uncontrollable_poles.size(), 1);
  EXPECT_NEAR(pp.uncontrollable_poles(0).real(), -1.0, 1e-12);
  for (const double ku : {0.0, 0.7}) {
    Eigen::RowVectorXd K = pp.K;
    K(2) = ku;
    const InverseOptimalResult io = solveInverseOptimalControl(A, B, K);
    ASSERT_EQ(io.status, InverseOptimalStatus::kOptimal) << "K_u = " << ku << ": " << io.briefReport();
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(io.Q).eigenvalues().minCoeff(), 0.0);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(io.P).eigenvalues().minCoeff(), 0.0);
    const Eigen::MatrixXd Pare = solveContinuousAre(A, B, io.Q, Eigen::MatrixXd::Constant(1, 1, io.R));
    const Eigen::RowVectorXd Klqr = (B.transpose() * Pare) / io.R;
    EXPECT_LT((Klqr - K).norm() / K.norm(), 1e-6) << "K_u = " << ku << ": K_lqr = " << Klqr;
  }
}

TEST(WeightsDesign, ConcurrentSolvesGiveTheSerialResults) {
  // Solves from two threads (the wrapper serialises CSDP, which has static state) give the
  // serial results bit for bit.
  const TableParams p = referenceTableA();
  const TableWeightDesign serial = designTableWeights(p);
  const DoubleIntegrator s;
  const InverseOptimalResult serial2 = solveInverseOptimalControl(s.A, s.B, Eigen::RowVectorXd{{6.0, 5.0}});
  TableWeightDesign a;
  InverseOptimalResult b;
  std::thread t1([&] {
    for (int i = 0; i < 20; ++i) a = designTableWeights(p);
  });
  std::thread t2([&] {
    for (int i = 0; i < 20; ++i) b = solveInverseOptimalControl(s.A, s.B, Eigen::RowVectorXd{{6.0, 5.0}});
  });
  t1.join();
  t2.join();
  EXPECT_EQ(a.Q, serial.Q);
  EXPECT_EQ(a.P1, serial.P1);
  EXPECT_EQ(b.Q, serial2.Q);
  EXPECT_EQ(b.P, serial2.P);
}
