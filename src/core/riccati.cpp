#include "shaketraj/core/riccati.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace shaketraj {

namespace {
// Osborne/Parlett-Reinsch balancing by powers of 2: returns d with diag(d)^-1 M diag(d)
// balanced. The table's Hamiltonian mixes entries from 1e-12 to 1e18; without balancing
// its eigenvalues near the imaginary axis are lost in rounding.
Eigen::VectorXd balance(const Eigen::MatrixXd& M) {
  const Eigen::Index n = M.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd B = M;
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0, r = 0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) {
          c += std::abs(B(j, i));
          r += std::abs(B(i, j));
        }
      if (c == 0 || r == 0 || !std::isfinite(c + r)) continue;  // inf: c >= 2 r would never end
      double f = 1.0;
      const double s = c + r;
      while (c < r / 2) {
        c *= 2;
        r /= 2;
        f *= 2;
      }
      while (c >= r * 2) {
        c /= 2;
        r *= 2;
        f /= 2;
      }
      if ((c + r) < 0.95 * s) {
        converged = false;
        d(i) *= f;
        B.row(i) /= f;
        B.col(i) *= f;
      }
    }
    if (converged) break;
  }
  return d;
}
}  // namespace

Eigen::MatrixXd solveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // vec(A'X + XA) = (I kron A' + A' kron I) vec(X)
  Eigen::MatrixXd K(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) K.block(i * n, j * n, n, n) = I(i, j) * A.transpose() + A(j, i) * I;
  const Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(C.data(), n * n);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  if (!lu.isInvertible()) throw std::runtime_error("solveLyapunov: A and -A share an eigenvalue");
  const Eigen::VectorXd x = lu.solve(-c);
  const Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

double areResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                   const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd res = A.transpose() * P + P * A - P * B * R.llt().solve(B.transpose() * P) + Q;
  const double scale = std::max({Q.norm(), (A.transpose() * P).norm(), 1e-300});
  return res.norm() / scale;
}

Eigen::MatrixXd solveContinuousAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                   const Eigen::MatrixXd& R, const AreOptions& options) {
  const Eigen::Index n = A.rows();
  Eigen::LLT<Eigen::MatrixXd> Rllt(R);
  if (Rllt.info() != Eigen::Success) throw std::runtime_error("solveContinuousAre: R is not positive definite");
  const Eigen::MatrixXd G = B * Rllt.solve(B.transpose());
  // Hamiltonian [A -G; -Q -A']: its n stable eigenvectors [V1; V2] give P = V2 V1^-1.
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  if (!H.allFinite())
    throw std::runtime_error("solveContinuousAre: the Hamiltonian is not finite (an entry of A, B, Q or R overflows)");
  const Eigen::VectorXd d = balance(H);
  const Eigen::MatrixXd Hb = d.cwiseInverse().asDiagonal() * H * d.asDiagonal();
  Eigen::EigenSolver<Eigen::MatrixXd> es(Hb);
  if (es.info() != Eigen::Success) throw std::runtime_error("solveContinuousAre: eigen-decomposition failed");
  Eigen::MatrixXcd V(2 * n, n);
  Eigen::Index k = 0;
  const double hscale = Hb.norm();
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const double re = es.eigenvalues()(i).real();
    if (std::abs(re) <= 1e-12 * hscale)
      throw std::runtime_error(
          "solveContinuousAre: the Hamiltonian has an eigenvalue on the imaginary axis "
          "(an unstabilisable or undetectable mode)");
    if (re < 0 && k < n) V.col(k++) = d.cast<std::complex<double>>().asDiagonal() * es.eigenvectors().col(i);
  }
  if (k != n) throw std::runtime_error("solveContinuousAre: no stabilising solution");
  const Eigen::MatrixXcd V1 = V.topRows(n), V2 = V.bottomRows(n);
  Eigen::MatrixXd P = (V2 * V1.inverse()).real();
  P = 0.5 * (P + P.transpose());
  // Newton-Kleinman: (A - G P)' X + X (A - G P) + P G P + Q = 0.
  for (int it = 0; it < options.max_newton_iterations && areResidual(A, B, Q, R, P) > options.tolerance; ++it) {
    const Eigen::MatrixXd Ac = A - G * P;
    const Eigen::MatrixXd next = solveLyapunov(Ac, P * G * P + Q);
    if (!next.allFinite()) break;
    P = next;
  }
  if (!P.allFinite()) throw std::runtime_error("solveContinuousAre: the solution is not finite");
  return P;
}

}  // namespace shaketraj
