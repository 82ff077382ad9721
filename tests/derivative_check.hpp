#pragma once
// Complex-step checks of a model's analytic first and second derivatives.
//
// Error measure: entry (i, j) of a derivative matrix is compared in scaled variables
// (each y_j multiplied by its nominal magnitude), relative to the entry itself, with a
// floor of `floor_rel` times the largest scaled entry of that row: entries that are pure
// rounding noise relative to their row are compared absolutely against that floor.
#include <complex>

#include <Eigen/Core>

namespace shaketraj::test {

struct DerivativeErrors {
  double jacobian = 0;  ///< worst error of [f_x f_u]
  double hessian = 0;   ///< worst error of the Hessians of the components of f
};

inline double scaledRelError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::VectorXd& col_scale,
                             double floor_rel) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const Eigen::VectorXd bs = b.row(i).transpose().cwiseProduct(col_scale);
    const double floor = std::max(floor_rel * bs.cwiseAbs().maxCoeff(), 1e-300);
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double e = std::abs(a(i, j) - b(i, j)) * col_scale(j);
      worst = std::max(worst, e / std::max(std::abs(bs(j)), floor));
    }
  }
  return worst;
}

/// Compares calcDiff/calcHess of a model on double (md) with complex steps of the same
/// model on std::complex<double> (mc).
template <class MD, class MC>
DerivativeErrors checkDerivatives(const MD& md, const MC& mc, const Eigen::Matrix<double, MD::nx, 1>& x,
                                  const Eigen::Matrix<double, MD::nu, 1>& u, double t, const Eigen::VectorXd& yscale,
                                  double floor_rel = 1e-9) {
  using cd = std::complex<double>;
  constexpr int NX = MD::nx, NU = MD::nu, NY = NX + NU;
  typename MD::Data dd;
  typename MC::Data dc;
  md.calcHess(dd, x, u, t);
  Eigen::Matrix<double, NX, NY> J;
  J << dd.Fx, dd.Fu;
  Eigen::Matrix<double, NX, NY> Jcs;
  std::array<Eigen::Matrix<double, NY, NY>, NX> Hcs;
  for (int j = 0; j < NY; ++j) {
    const double h = 1e-40 * yscale(j);
    Eigen::Matrix<cd, NX, 1> xc = x.template cast<cd>();
    Eigen::Matrix<cd, NU, 1> uc = u.template cast<cd>();
    if (j < NX)
      xc(j) += cd(0, h);
    else
      uc(j - NX) += cd(0, h);
    mc.calcDiff(dc, xc, uc, t);
    for (int i = 0; i < NX; ++i) {
      Jcs(i, j) = dc.f(i).imag() / h;
      for (int k = 0; k < NX; ++k) Hcs[static_cast<std::size_t>(i)](k, j) = dc.Fx(i, k).imag() / h;
      for (int k = 0; k < NU; ++k) Hcs[static_cast<std::size_t>(i)](NX + k, j) = dc.Fu(i, k).imag() / h;
    }
  }
  DerivativeErrors e;
  e.jacobian = scaledRelError(J, Jcs, yscale, floor_rel);
  for (int i = 0; i < NX; ++i) {
    const auto& Ha = dd.H[static_cast<std::size_t>(i)];
    const auto& Hb = Hcs[static_cast<std::size_t>(i)];
    // Scale rows too: H(k, j) y_k y_j.
    const Eigen::MatrixXd Has = yscale.asDiagonal() * Ha, Hbs = yscale.asDiagonal() * Hb;
    e.hessian = std::max(e.hessian, scaledRelError(Has, Hbs, yscale, floor_rel));
    e.hessian = std::max(e.hessian, (Ha - Ha.transpose()).cwiseAbs().maxCoeff() /
                                        std::max(Ha.cwiseAbs().maxCoeff(), 1e-300));  // symmetric
  }
  return e;
}

}  // namespace shaketraj::test
