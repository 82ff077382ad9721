#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>

#include "shaketraj/solvers/pronto_discrete.hpp"

namespace shaketraj {

double rk4AmplificationOfEigenvalues(const Eigen::Ref<const Eigen::MatrixXd>& hA, double* h_lambda) {
  if (h_lambda) *h_lambda = 0.0;
  const Eigen::VectorXcd z = Eigen::EigenSolver<Eigen::MatrixXd>(hA, false).eigenvalues();
  double amp = 0.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (h_lambda) *h_lambda = std::max(*h_lambda, std::abs(z(i)));
    if (z(i).real() > 0.0) continue;
    const std::complex<double> R = 1.0 + z(i) * (1.0 + z(i) * (0.5 + z(i) * (1.0 / 6 + z(i) / 24.0)));
    amp = std::max(amp, std::abs(R));
  }
  return amp;
}

}  // namespace shaketraj
