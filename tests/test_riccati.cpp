// Algebraic Riccati and Lyapunov equations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <limits>
#include <stdexcept>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"

using namespace shaketraj;

TEST(Riccati, DoubleIntegratorClosedForm) {
  // A = [0 1; 0 0], B = [0; 1], Q = diag(q1, q2), R = r: P12 = sqrt(q1 r), P22 = sqrt(r (q2 + 2 P12)),
  // P11 = P12 P22 / r.
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << 0.156, 0, 0, 0.395;
  R << 1.0;
  const Eigen::MatrixXd P = solveContinuousAre(A, B, Q, R);
  const double p12 = std::sqrt(0.156), p22 = std::sqrt(0.395 + 2 * p12), p11 = p12 * p22;
  EXPECT_NEAR(P(0, 1), p12, 1e-12);
  EXPECT_NEAR(P(1, 1), p22, 1e-12);
  EXPECT_NEAR(P(0, 0), p11, 1e-12);
  EXPECT_LT(areResidual(A, B, Q, R, P), 1e-12);
}

TEST(Riccati, TableLinearisationIsStabilised) {
  const TableLinearization L = linearizeAtMidStroke(referenceTableA());
  const Eigen::MatrixXd A = L.A, B = L.B;
  const Eigen::MatrixXd Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1e6);
  const Eigen::MatrixXd P = solveContinuousAre(A, B, Q, R);
  EXPECT_LT(areResidual(A, B, Q, R, P), 1e-9);
  const Eigen::MatrixXd K = R.llt().solve(B.transpose() * P);
  const Eigen::VectorXcd ev = (A - B * K).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) EXPECT_LT(ev(i).real(), 0.0);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), -1e-9 * P.norm());
}

TEST(Riccati, OverflowingEntriesAreAnErrorNotAHang) {
  // Found by fuzz_config: a specimen mass of 3e166 kg overflowed the Hamiltonian, and the
  // balancing loop (c >= 2 r with c = r = inf) never ended.
  Eigen::MatrixXd A(2, 2), B(2, 1), Q = Eigen::MatrixXd::Identity(2, 2), R = Eigen::MatrixXd::Identity(1, 1);
  A << 0, 1, -std::numeric_limits<double>::infinity(), 0;
  B << 0, 1;
  EXPECT_THROW(solveContinuousAre(A, B, Q, R), std::runtime_error);
  // finite entries whose row sum overflows: balancing leaves that row as it is
  Eigen::MatrixXd A3(3, 3), B3(3, 1), Q3 = Eigen::MatrixXd::Identity(3, 3);
  A3 << 0, 1.5e308, 1.5e308, -1, 0, 0, 0, -1, 0;
  B3 << 0, 0, 1;
  try {
    EXPECT_EQ(solveContinuousAre(A3, B3, Q3, R).rows(), 3);
  } catch (const std::runtime_error&) {
    // no stabilising solution at these magnitudes: an error, returned
  }
}

TEST(Lyapunov, SolvesStableSystem) {
  Eigen::MatrixXd A(3, 3), C(3, 3);
  A << -1, 2, 0, 0, -3, 1, 0.5, 0, -2;
  C = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd X = solveLyapunov(A, C);
  EXPECT_LT((A.transpose() * X + X * A + C).norm(), 1e-12);
}
