#pragma once
/// \file riccati.hpp
/// Algebraic Riccati and Lyapunov equations of small continuous-time LTI systems.

#include <Eigen/Core>

namespace shaketraj {

/// Options of the algebraic Riccati solver.
struct AreOptions {
  int max_newton_iterations = 50;  ///< Newton-Kleinman refinement steps at most
  double tolerance = 1e-13;        ///< relative residual ||A'P + PA - PBR^-1B'P + Q|| / ||Q|| to stop at
};

/// Stabilising solution P = P' >= 0 of A'P + PA - P B R^-1 B' P + Q = 0.
/// Eigenvectors of the Hamiltonian give a first P, refined by Newton-Kleinman steps.
/// Throws std::runtime_error when (A, B) is not stabilisable, (Q, A) has an unobservable
/// mode on the imaginary axis, or R is not positive definite.
Eigen::MatrixXd solveContinuousAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                   const Eigen::MatrixXd& R, const AreOptions& options = {});

/// Relative residual of the ARE at P (the figure the solver drives down).
double areResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                   const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

/// Solution X of A'X + XA + C = 0 (Kronecker form; for the small systems of this library).
Eigen::MatrixXd solveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);

}  // namespace shaketraj
