#pragma once
/// \file table_specimen.hpp
/// The table carrying a flexible specimen (docs/models.md, "The specimen").
///
/// `SpecimenTableModel<Base, N>` appends N linear base-excited modes to a table model `Base`
/// (ShaketableModel, or ShaketableValveModel with its spool lag). Mode i has the
/// displacement y_i relative to the platen and its rate z_i = y_i':
///
///   a        = (Ap dP + F) / Mt,   F = sum_i (k_i y_i + c_i z_i)   (the specimen's force on the platen)
///   v'       = a
///   y_i'     = z_i
///   z_i'     = -(k_i y_i + c_i z_i) / m_i - a,   k_i = m_i (2 pi f_i)^2,  c_i = 2 zeta_i m_i (2 pi f_i)
///
/// with Mt the platen's rigid mass; every other row is Base's. States: Base's (x, v, dP, sP[, u])
/// then (y_1, z_1, ..., y_N, z_N) [m, m/s]; the input is Base's. The specimen is linear, so
/// the only second derivatives are Base's pressure rows; and the rows the specimen adds to are
/// affine in Base (v' = (Ap/Mt) dP), so every Hessian of this model is one of Base's.

#include <Eigen/Core>
#include <array>
#include <numbers>
#include <stdexcept>

#include "shaketraj/models/model.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// Base with the N specimen modes of its TableParams (see the file comment).
template <class Base, int N>
class SpecimenTableModel {
  static_assert(N >= 1, "a specimen model has at least one mode");
  static_assert(!hessianMayBeNonzero<Base>(1), "the platen row v' of the base model must be affine");

 public:
  using S = typename Base::Scalar;
  static constexpr int modes = N;
  static constexpr int nb = Base::nx;  ///< the table's states (first in x)
  static constexpr int nx = nb + 2 * N;
  static constexpr int nu = Base::nu;
  using Scalar = S;
  using State = Eigen::Matrix<S, nx, 1>;
  using Input = Eigen::Matrix<S, nu, 1>;
  using Data = ModelData<S, nx, nu>;
  using BaseModel = Base;
  /// Jacobian of f over the parameters: the kTableParameterCount table columns, then
  /// (mass, frequency, damping) of each mode (specimenParameterColumn).
  static constexpr int np = kTableParameterCount + kSpecimenParameterCount * N;
  using ParamJacobian = Eigen::Matrix<S, nx, np>;
  /// Only Base's rows may have Hessians.
  static constexpr std::array<bool, nx> hessian_nonzero = [] {
    std::array<bool, nx> h{};
    for (int i = 0; i < nb; ++i) h[static_cast<std::size_t>(i)] = hessianMayBeNonzero<Base>(i);
    return h;
  }();

  /// The table of `p` with its p.specimen, which must have exactly N modes (throws
  /// std::invalid_argument otherwise; the parameters' validity is the caller's).
  explicit SpecimenTableModel(const TableParams& p) : base_(p), inv_mt_(1.0 / p.Mt) {
    if (p.specimen.size() != N)
      throw std::invalid_argument("SpecimenTableModel: the model has " + std::to_string(N) + " modes, the specimen " +
                                  std::to_string(p.specimen.size()));
    for (int i = 0; i < N; ++i) {
      const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(i)];
      m_[i] = q.mass;
      w_[i] = q.omega();
      zeta_[i] = q.damping;
      k_[i] = q.stiffness();
      c_[i] = q.dampingCoefficient();
    }
  }

  /// f(x, u, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<0>(d, x, u, t); }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<1>(d, x, u, t); }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u).
  void calcHess(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<2>(d, x, u, t); }

  /// The specimen's force on the platen F = sum_i (k_i y_i + c_i z_i) [N].
  S specimenForce(const State& x) const {
    S F = S(0.0);
    for (int i = 0; i < N; ++i) F += k_[i] * x(nb + 2 * i) + c_[i] * x(nb + 2 * i + 1);
    return F;
  }
  /// The platen's acceleration a = (Ap dP + F) / Mt [m/s^2], evaluated as calc's f(1): the
  /// table's (Ap / Mt) dP, then F / Mt.
  S tableAcceleration(const State& x) const { return (params().Ap / params().Mt) * x(2) + inv_mt_ * specimenForce(x); }
  /// The gradient of tableAcceleration over x (it is linear in x).
  Eigen::Matrix<double, 1, nx> tableAccelerationGradient() const {
    Eigen::Matrix<double, 1, nx> g = Eigen::Matrix<double, 1, nx>::Zero();
    g(2) = inv_mt_ * params().Ap;
    for (int i = 0; i < N; ++i) {
      g(nb + 2 * i) = inv_mt_ * k_[i];
      g(nb + 2 * i + 1) = inv_mt_ * c_[i];
    }
    return g;
  }

  /// df/dp at (x, u) into Fp (columns as ParamJacobian). The table columns are Base's, the
  /// Mt column with the specimen's force: d(a)/dMt = -a/Mt. For mode i, with w = 2 pi f_i,
  /// k = m w^2 and c = 2 zeta m w: d(a)/dm = (w^2 y + 2 zeta w z)/Mt, d(a)/df = 2 pi (2 m w y +
  /// 2 zeta m z)/Mt, d(a)/dzeta = 2 m w z / Mt; every mode row z_j' has -d(a)/dp, and mode i's
  /// own -(w^2 y + 2 zeta w z) adds -2 pi (2 w y + 2 zeta z) over f and -2 w z over zeta.
  void calcParamDiff(ParamJacobian& Fp, const State& x, const Input& u, double t = 0.0) const {
    typename Base::ParamJacobian Fb;
    base_.calcParamDiff(Fb, x.template head<nb>(), u, t);
    Fp.setZero();
    Fp.template topLeftCorner<nb, kTableParameterCount>() = Fb;
    constexpr int jMt = static_cast<int>(TableParameter::Mt);
    Fp(1, jMt) -= inv_mt_ * inv_mt_ * specimenForce(x);
    constexpr double two_pi = 2.0 * std::numbers::pi;
    for (int i = 0; i < N; ++i) {
      const S y = x(nb + 2 * i), z = x(nb + 2 * i + 1);
      const double w = w_[i], m = m_[i], zeta = zeta_[i];
      Fp(1, specimenParameterColumn(i, SpecimenParameter::mass)) = inv_mt_ * (w * w * y + 2.0 * zeta * w * z);
      Fp(1, specimenParameterColumn(i, SpecimenParameter::frequency)) =
          inv_mt_ * two_pi * (2.0 * m * w * y + 2.0 * zeta * m * z);
      Fp(1, specimenParameterColumn(i, SpecimenParameter::damping)) = inv_mt_ * 2.0 * m * w * z;
    }
    for (int i = 0; i < N; ++i) {
      const int r = nb + 2 * i + 1;
      Fp.row(r) = -Fp.row(1);
      const S y = x(nb + 2 * i), z = x(nb + 2 * i + 1);
      Fp(r, specimenParameterColumn(i, SpecimenParameter::frequency)) -=
          two_pi * (2.0 * w_[i] * y + 2.0 * zeta_[i] * z);
      Fp(r, specimenParameterColumn(i, SpecimenParameter::damping)) -= 2.0 * w_[i] * z;
    }
  }

  /// Base's state scale; for mode i, y: Ap (Ps - Pr) / k_i (the displacement whose spring
  /// force is the actuator's capacity), z: w_i times that.
  Eigen::Matrix<double, nx, 1> stateScale() const {
    Eigen::Matrix<double, nx, 1> s;
    s.template head<nb>() = base_.stateScale();
    const double capacity = params().Ap * (params().Ps - params().Pr);
    for (int i = 0; i < N; ++i) {
      s(nb + 2 * i) = capacity / k_[i];
      s(nb + 2 * i + 1) = w_[i] * capacity / k_[i];
    }
    return s;
  }
  Eigen::Matrix<double, nu, 1> inputScale() const { return base_.inputScale(); }
  /// The table parameters (SI units), the specimen included.
  const TableParams& params() const { return base_.params(); }
  /// The table without the specimen (its first nb states).
  const Base& base() const { return base_; }

 private:
  template <int Order>
  void eval(Data& d, const State& x, const Input& u, double t) const {
    typename Base::Data db;  // fixed size, on the stack
    const typename Base::State xb = x.template head<nb>();
    if constexpr (Order == 0)
      base_.calc(db, xb, u, t);
    else if constexpr (Order == 1)
      base_.calcDiff(db, xb, u, t);
    else
      base_.calcHess(db, xb, u, t);
    const S F = specimenForce(x);
    d.f.template head<nb>() = db.f;
    d.f(1) += inv_mt_ * F;
    const S a = d.f(1);
    for (int i = 0; i < N; ++i) {
      const S y = x(nb + 2 * i), z = x(nb + 2 * i + 1);
      d.f(nb + 2 * i) = z;
      d.f(nb + 2 * i + 1) = -(w_[i] * w_[i]) * y - (2.0 * zeta_[i] * w_[i]) * z - a;
    }
    if constexpr (Order >= 1) {
      d.Fx.setZero();
      d.Fu.setZero();
      d.Fx.template topLeftCorner<nb, nb>() = db.Fx;
      d.Fu.template topRows<nb>() = db.Fu;
      for (int i = 0; i < N; ++i) {
        d.Fx(1, nb + 2 * i) = S(inv_mt_ * k_[i]);
        d.Fx(1, nb + 2 * i + 1) = S(inv_mt_ * c_[i]);
      }
      for (int i = 0; i < N; ++i) {
        const int r = nb + 2 * i;
        d.Fx(r, r + 1) = S(1.0);
        d.Fx.row(r + 1) = -d.Fx.row(1);
        d.Fu.row(r + 1) = -d.Fu.row(1);
        d.Fx(r + 1, r) -= w_[i] * w_[i];
        d.Fx(r + 1, r + 1) -= 2.0 * zeta_[i] * w_[i];
      }
      if constexpr (Order >= 2) {
        // Base's Hessians on its (x, u); the modes' rows and columns are zero, and so are the
        // rows the model declares affine
        constexpr int nyb = nb + nu;
        for (int r = 0; r < nx; ++r) {
          auto& H = d.H[static_cast<std::size_t>(r)];
          if (r >= nb || !hessianMayBeNonzero<Base>(r)) {
            H.setZero();
            continue;
          }
          const auto& Hb = db.H[static_cast<std::size_t>(r)];
          H.template topLeftCorner<nb, nb>() = Hb.template topLeftCorner<nb, nb>();
          H.template block<nb, 2 * N>(0, nb).setZero();
          H.template block<2 * N, nx + nu>(nb, 0).setZero();
          H.template block<nb, nu>(0, nx) = Hb.template block<nb, nu>(0, nb);
          H.template block<nu, nb>(nx, 0) = Hb.template block<nu, nb>(nb, 0);
          H.template block<nu, 2 * N>(nx, nb).setZero();
          H.template bottomRightCorner<nu, nu>() = Hb.template bottomRightCorner<nu, nu>();
          static_assert(nyb == nb + nu);
        }
      }
    }
  }

  Base base_;
  double inv_mt_;
  std::array<double, N> m_{}, w_{}, zeta_{}, k_{}, c_{};
};

}  // namespace shaketraj
