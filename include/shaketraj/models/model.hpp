#pragma once
/// \file model.hpp
/// The dynamics-model concept shared by all solvers, and the model data (workspace).
///
/// Following the model/data split of Crocoddyl: a model is immutable (parameters and
/// the maths), its `Data` is a preallocated workspace that `calc` (f), `calcDiff`
/// (f, f_x, f_u) and `calcHess` (f, f_x, f_u and the Hessians of every component of f
/// over (x, u)) fill. Everything is fixed-size, so evaluating a model allocates nothing
/// and can run in a real-time control loop.

#include <array>
#include <concepts>
#include <cstddef>

#include <Eigen/Core>

namespace shaketraj {

/// Workspace of a model with NX states and NU inputs on scalar S.
template <class S, int NX, int NU>
struct ModelData {
  using HessianBlock = Eigen::Matrix<S, NX + NU, NX + NU>;
  Eigen::Matrix<S, NX, 1> f = Eigen::Matrix<S, NX, 1>::Zero();      ///< x' = f(x,u,t)
  Eigen::Matrix<S, NX, NX> Fx = Eigen::Matrix<S, NX, NX>::Zero();   ///< df/dx
  Eigen::Matrix<S, NX, NU> Fu = Eigen::Matrix<S, NX, NU>::Zero();   ///< df/du
  /// H[i] = second derivative of f_i over y = (x, u): [f_xx f_xu; f_ux f_uu].
  std::array<HessianBlock, NX> H = filled(HessianBlock::Zero());

  /// Hessian over (x, u) of lambda' f, the term the Newton step of PRONTO needs.
  template <class Derived>
  HessianBlock contractHessian(const Eigen::MatrixBase<Derived>& lambda) const {
    HessianBlock out = HessianBlock::Zero();
    for (int i = 0; i < NX; ++i) out += lambda(i) * H[static_cast<std::size_t>(i)];
    return out;
  }

 private:
  static std::array<HessianBlock, NX> filled(const HessianBlock& v) {
    std::array<HessianBlock, NX> a;
    a.fill(v);
    return a;
  }
};

/// Whether component i of f may have a nonzero Hessian over (x, u). A model whose f_i is
/// affine for some i (e.g. x' = v) may declare
///   static constexpr std::array<bool, nx> hessian_nonzero{...};
/// (false: calcHess leaves H[i] identically zero) so that solvers contracting
/// sum_i w_i H[i] skip those terms; without the member every H[i] is used.
template <class M>
constexpr bool hessianMayBeNonzero(int i) {
  if constexpr (requires { M::hessian_nonzero[0]; })
    return M::hessian_nonzero[static_cast<std::size_t>(i)];
  else
    return true;
}

/// A dynamics model x' = f(x, u, t) usable by every solver of the library.
template <class M>
concept DynamicsModel = requires(const M& m, typename M::Data& d, const typename M::State& x,
                                 const typename M::Input& u, double t) {
  typename M::Scalar;
  { M::nx } -> std::convertible_to<int>;
  { M::nu } -> std::convertible_to<int>;
  m.calc(d, x, u, t);
  m.calcDiff(d, x, u, t);
  m.calcHess(d, x, u, t);
  { m.stateScale() } -> std::convertible_to<Eigen::Matrix<double, M::nx, 1>>;
  { m.inputScale() } -> std::convertible_to<Eigen::Matrix<double, M::nu, 1>>;
};

}  // namespace shaketraj
