#pragma once
// Internal: the matrix exponential used by the exact discretisations (Pade scaling and
// squaring from Eigen's unsupported MatrixFunctions, kept out of the public headers).

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

namespace shaketraj::detail {

template <class Derived>
Eigen::Matrix<typename Derived::Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> expm(
    const Eigen::MatrixBase<Derived>& M) {
  using Result = Eigen::Matrix<typename Derived::Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
  const Result m = M;
  return m.exp();
}

}  // namespace shaketraj::detail
