#pragma once
/// \file shaketable.hpp
/// The uniaxial servo-hydraulic shaketable (paper eqs. 7-9 and 12; docs/models.md).
///
/// Two state coordinates, both with the spool position u [m] as the only input:
///  - ShaketableChamberModel: chi = (x, v, P1, P2) [m, m/s, Pa, Pa] (paper eq. 9);
///  - ShaketableModel:        x = (x, v, dP, sP)   [m, m/s, Pa, Pa] (paper eq. 12),
///    dP = P1 - P2, and sP = P1 + P2 - (Ps + Pr), the deviation of the pressure sum
///    from its equilibrium, so that both its equilibrium and its desired curve are 0.
///
/// Erratum (paper eq. 9): the leakage term of the P2 equation is printed as
/// +Kl(chi4 - chi3); mass conservation (paper eq. 8) and eq. 12 give +Kl(P1 - P2),
/// which is what both models implement.

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>

#include "shaketraj/models/model.hpp"
#include "shaketraj/models/servovalve.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// Nominal magnitudes of the table states and input, used to scale solvers internally.
inline Eigen::Vector4d tableStateScale(const TableParams& p) {
  const OrificeFlow q(p.orifice);
  const double vmax = q(0.5 * (p.Ps - p.Pr), p.u_max) / p.Ap;
  return {p.x0, vmax, p.Ps - p.Pr, p.Ps - p.Pr};
}

/// The table in transformed coordinates x = (x, v, dP, sP) (paper eq. 12). The default
/// model of the library: the pressure-sum mode it isolates is stable and uncontrollable
/// in the linearisation (paper §IV.C).
template <class S = double>
class ShaketableModel {
 public:
  static constexpr int nx = 4;
  static constexpr int nu = 1;
  using Scalar = S;
  using State = Eigen::Matrix<S, 4, 1>;
  using Input = Eigen::Matrix<S, 1, 1>;
  using Data = ModelData<S, 4, 1>;
  static constexpr std::array<const char*, 4> state_names{"x", "v", "dP", "sP"};
  static constexpr std::array<const char*, 4> state_units{"m", "m/s", "Pa", "Pa"};
  /// x' = v and v' = (Ap / Mt) dP are affine: only the pressure rows have Hessians.
  static constexpr std::array<bool, 4> hessian_nonzero{false, false, true, true};

  /// The table of parameters `p` (SI units; TableParams::validate is the caller's).
  explicit ShaketableModel(const TableParams& p) : p_(p), valve_(p.orifice, p.Ps, p.Pr) {}

  /// f(x, u, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<0>(d, x, u, t); }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<1>(d, x, u, t); }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u).
  void calcHess(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<2>(d, x, u, t); }

  /// Chamber pressures (P1, P2) of a transformed state.
  Eigen::Matrix<S, 2, 1> chamberPressures(const State& x) const {
    const S sum = x(3) + (p_.Ps + p_.Pr);
    return {0.5 * (sum + x(2)), 0.5 * (sum - x(2))};
  }

  /// The combinations Q_I = QA - QB and Q_II = QA + QB of the four port flows (paper
  /// eq. 12), with gradients and Hessians over (dP, sP, u).
  template <int Order>
  void portCombinations(const S& dP, const S& sP, const S& u, ChamberFlow<S>& QI, ChamberFlow<S>& QII) const {
    const S sum = sP + (p_.Ps + p_.Pr);
    ChamberFlow<S> QA, QB;
    valve_.template eval<Order, PressureCoordinates::Transformed>(S(0.5 * (sum + dP)), S(0.5 * (sum - dP)), u, QA, QB);
    QI.Q = QA.Q - QB.Q;
    QII.Q = QA.Q + QB.Q;
    QI.g = QA.g - QB.g;
    QII.g = QA.g + QB.g;
    QI.H = QA.H - QB.H;
    QII.H = QA.H + QB.H;
  }

  /// Jacobian of f over the TableParameter values, column j for kTableParameters[j] [SI].
  using ParamJacobian = Eigen::Matrix<S, 4, kTableParameterCount>;

  /// df/dp at (x, u) into Fp (the valve_tau column is zero: this model has no spool lag).
  /// With c = kappa/(Ap D): df2/dMt = -(Ap/Mt^2) dP; d(f3, f4)/dkappa = (f3, f4)/kappa;
  /// d(f3, f4)/dKl = c (-2 x0 dP, 2 x dP); Cd and Rtr enter through Q_I and Q_II.
  void calcParamDiff(ParamJacobian& Fp, const State& x, const Input& uin, double /*t*/ = 0.0) const {
    const S x1 = x(0), x3 = x(2), u = uin(0);
    const double x0 = p_.x0, Ap = p_.Ap, Kl = p_.Kl;
    ChamberFlow<S> QI, QII;
    portCombinations<0>(x3, x(3), u, QI, QII);
    const S D = x0 * x0 - x1 * x1;
    const S c = p_.kappa / (Ap * D);
    const S N3 = x0 * QI.Q - x1 * QII.Q - 2.0 * Kl * x0 * x3 - 2.0 * Ap * x0 * x(1);
    const S N4 = x0 * QII.Q - x1 * QI.Q + 2.0 * Kl * x1 * x3 + 2.0 * Ap * x1 * x(1);
    const Eigen::Matrix<S, 2, 1> P = chamberPressures(x);
    FlowParamJet<S> A, B;
    valve_.paramDerivatives(P(0), P(1), u, A, B);
    const S QI_Cd = A.Q_Cd - B.Q_Cd, QII_Cd = A.Q_Cd + B.Q_Cd;
    const S QI_Rtr = A.Q_Rtr - B.Q_Rtr, QII_Rtr = A.Q_Rtr + B.Q_Rtr;
    constexpr int jMt = static_cast<int>(TableParameter::Mt), jKl = static_cast<int>(TableParameter::Kl),
                  jCd = static_cast<int>(TableParameter::Cd), jKappa = static_cast<int>(TableParameter::kappa),
                  jRtr = static_cast<int>(TableParameter::Rtr);
    Fp.setZero();
    Fp(1, jMt) = -(Ap / (p_.Mt * p_.Mt)) * x3;
    Fp(2, jKl) = c * (-2.0 * x0 * x3);
    Fp(3, jKl) = c * (2.0 * x1 * x3);
    Fp(2, jCd) = c * (x0 * QI_Cd - x1 * QII_Cd);
    Fp(3, jCd) = c * (x0 * QII_Cd - x1 * QI_Cd);
    Fp(2, jKappa) = c * N3 / p_.kappa;
    Fp(3, jKappa) = c * N4 / p_.kappa;
    Fp(2, jRtr) = c * (x0 * QI_Rtr - x1 * QII_Rtr);
    Fp(3, jRtr) = c * (x0 * QII_Rtr - x1 * QI_Rtr);
  }

  Eigen::Vector4d stateScale() const { return tableStateScale(p_); }
  Eigen::Matrix<double, 1, 1> inputScale() const { return Eigen::Matrix<double, 1, 1>(p_.u_max); }
  /// The table parameters (SI units).
  const TableParams& params() const { return p_; }
  /// The servovalve model (orifice flows of the four lands).
  const Servovalve& valve() const { return valve_; }

 private:
  template <int Order>
  void eval(Data& d, const State& x, const Input& uin, double /*t*/) const {
    const S x1 = x(0), x2 = x(1), x3 = x(2);
    const S u = uin(0);
    const double x0 = p_.x0, Ap = p_.Ap, Kl = p_.Kl;
    ChamberFlow<S> QI, QII;
    portCombinations<Order>(x3, x(3), u, QI, QII);
    const S D = x0 * x0 - x1 * x1;
    const S c = p_.kappa / (Ap * D);
    const S N3 = x0 * QI.Q - x1 * QII.Q - 2.0 * Kl * x0 * x3 - 2.0 * Ap * x0 * x2;
    const S N4 = x0 * QII.Q - x1 * QI.Q + 2.0 * Kl * x1 * x3 + 2.0 * Ap * x1 * x2;
    d.f(0) = x2;
    d.f(1) = (Ap / p_.Mt) * x3;
    d.f(2) = c * N3;
    d.f(3) = c * N4;
    if constexpr (Order >= 1) {
      using Vec5 = Eigen::Matrix<S, 5, 1>;
      const S c1 = c * 2.0 * x1 / D;  // dc/dx1
      Vec5 g3, g4;                    // gradients of N3, N4 over (x, u)
      g3 << -QII.Q, S(-2.0 * Ap * x0), x0 * QI.g(0) - x1 * QII.g(0) - 2.0 * Kl * x0, x0 * QI.g(1) - x1 * QII.g(1),
          x0 * QI.g(2) - x1 * QII.g(2);
      g4 << -QI.Q + 2.0 * Kl * x3 + 2.0 * Ap * x2, 2.0 * Ap * x1, x0 * QII.g(0) - x1 * QI.g(0) + 2.0 * Kl * x1,
          x0 * QII.g(1) - x1 * QI.g(1), x0 * QII.g(2) - x1 * QI.g(2);
      Vec5 df3 = c * g3, df4 = c * g4;
      df3(0) += c1 * N3;
      df4(0) += c1 * N4;
      d.Fx.setZero();
      d.Fx(0, 1) = S(1.0);
      d.Fx(1, 2) = S(Ap / p_.Mt);
      d.Fx.row(2) = df3.template head<4>().transpose();
      d.Fx.row(3) = df4.template head<4>().transpose();
      d.Fu << S(0.0), S(0.0), df3(4), df4(4);
      if constexpr (Order >= 2) {
        using Mat5 = Eigen::Matrix<S, 5, 5>;
        const S c2 = c * (2.0 / D + 8.0 * x1 * x1 / (D * D));  // d2c/dx1^2
        Mat5 H3 = Mat5::Zero(), H4 = Mat5::Zero();             // Hessians of N3, N4
        H3.template block<3, 3>(2, 2) = x0 * QI.H - x1 * QII.H;
        H4.template block<3, 3>(2, 2) = x0 * QII.H - x1 * QI.H;
        for (int j = 0; j < 3; ++j) {
          H3(0, 2 + j) = H3(2 + j, 0) = -QII.g(j);
          H4(0, 2 + j) = H4(2 + j, 0) = -QI.g(j);
        }
        H4(0, 2) += 2.0 * Kl;
        H4(2, 0) += 2.0 * Kl;
        H4(0, 1) = H4(1, 0) = S(2.0 * Ap);
        auto assemble = [&](const Mat5& HN, const Vec5& gN, const S& N, Mat5& out) {
          out = c * HN;
          out.row(0) += c1 * gN.transpose();
          out.col(0) += c1 * gN;
          out(0, 0) += c2 * N;
        };
        d.H[0].setZero();
        d.H[1].setZero();
        assemble(H3, g3, N3, d.H[2]);
        assemble(H4, g4, N4, d.H[3]);
      }
    }
  }

  TableParams p_;
  Servovalve valve_;
};

/// The table in chamber coordinates chi = (x, v, P1, P2) (paper eq. 9, corrected).
template <class S = double>
class ShaketableChamberModel {
 public:
  static constexpr int nx = 4;
  static constexpr int nu = 1;
  using Scalar = S;
  using State = Eigen::Matrix<S, 4, 1>;
  using Input = Eigen::Matrix<S, 1, 1>;
  using Data = ModelData<S, 4, 1>;
  static constexpr std::array<const char*, 4> state_names{"x", "v", "P1", "P2"};
  static constexpr std::array<const char*, 4> state_units{"m", "m/s", "Pa", "Pa"};
  /// x' = v and v' = (Ap / Mt) (P1 - P2) are affine: only the pressure rows have Hessians.
  static constexpr std::array<bool, 4> hessian_nonzero{false, false, true, true};

  /// The table of parameters `p` (SI units), in chamber-pressure states.
  explicit ShaketableChamberModel(const TableParams& p) : p_(p), valve_(p.orifice, p.Ps, p.Pr) {}

  /// f(x, u, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<0>(d, x, u, t); }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<1>(d, x, u, t); }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u).
  void calcHess(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<2>(d, x, u, t); }

  Eigen::Vector4d stateScale() const {
    Eigen::Vector4d s = tableStateScale(p_);
    s(2) = s(3) = p_.Ps;
    return s;
  }
  Eigen::Matrix<double, 1, 1> inputScale() const { return Eigen::Matrix<double, 1, 1>(p_.u_max); }
  /// The table parameters (SI units).
  const TableParams& params() const { return p_; }

 private:
  template <int Order>
  void eval(Data& d, const State& x, const Input& uin, double /*t*/) const {
    const S xp = x(0), v = x(1), P1 = x(2), P2 = x(3), u = uin(0);
    const double x0 = p_.x0, Ap = p_.Ap, Kl = p_.Kl;
    ChamberFlow<S> QA, QB;
    valve_.template eval<Order, PressureCoordinates::Chamber>(P1, P2, u, QA, QB);
    const S L1 = x0 + xp, L2 = x0 - xp;
    const S c1 = p_.kappa / (Ap * L1), c2 = p_.kappa / (Ap * L2);
    const S N1 = QA.Q - Kl * (P1 - P2) - Ap * v;
    const S N2 = QB.Q + Kl * (P1 - P2) + Ap * v;
    d.f(0) = v;
    d.f(1) = (Ap / p_.Mt) * (P1 - P2);
    d.f(2) = c1 * N1;
    d.f(3) = c2 * N2;
    if constexpr (Order >= 1) {
      using Vec5 = Eigen::Matrix<S, 5, 1>;
      Vec5 g1, g2;  // gradients of N1, N2 over (x, v, P1, P2, u)
      g1 << S(0.0), S(-Ap), QA.g(0) - Kl, QA.g(1) + Kl, QA.g(2);
      g2 << S(0.0), S(Ap), QB.g(0) + Kl, QB.g(1) - Kl, QB.g(2);
      const S c1x = -c1 / L1, c2x = c2 / L2;
      Vec5 df3 = c1 * g1, df4 = c2 * g2;
      df3(0) += c1x * N1;
      df4(0) += c2x * N2;
      d.Fx.setZero();
      d.Fx(0, 1) = S(1.0);
      d.Fx(1, 2) = S(Ap / p_.Mt);
      d.Fx(1, 3) = S(-Ap / p_.Mt);
      d.Fx.row(2) = df3.template head<4>().transpose();
      d.Fx.row(3) = df4.template head<4>().transpose();
      d.Fu << S(0.0), S(0.0), df3(4), df4(4);
      if constexpr (Order >= 2) {
        using Mat5 = Eigen::Matrix<S, 5, 5>;
        auto assemble = [](const ChamberFlow<S>& Qc, const Vec5& g, const S& N, const S& c, const S& cx, const S& cxx,
                           Mat5& out) {
          out.setZero();
          out.template block<3, 3>(2, 2) = c * Qc.H;
          out.row(0) += cx * g.transpose();
          out.col(0) += cx * g;
          out(0, 0) += cxx * N;
        };
        d.H[0].setZero();
        d.H[1].setZero();
        assemble(QA, g1, N1, c1, c1x, S(2.0) * c1 / (L1 * L1), d.H[2]);
        assemble(QB, g2, N2, c2, c2x, S(2.0) * c2 / (L2 * L2), d.H[3]);
      }
    }
  }

  TableParams p_;
  Servovalve valve_;
};

static_assert(DynamicsModel<ShaketableModel<double>>);
static_assert(DynamicsModel<ShaketableChamberModel<double>>);

}  // namespace shaketraj
