#pragma once
/// \file servovalve.hpp
/// The four-port servovalve feeding the two actuator chambers (paper eq. 9, docs/models.md).
///
/// Port flows: supply->chamber 1 Q(Ps-P1, u), chamber 1->return Q(P1-Pr, -u),
/// supply->chamber 2 Q(Ps-P2, -u), chamber 2->return Q(P2-Pr, u). The net flows into
/// the chambers are QA = Q(Ps-P1,u) - Q(P1-Pr,-u) and QB = Q(Ps-P2,-u) - Q(P2-Pr,u).
///
/// The chamber pressures are affine in two coordinates z = (z1, z2): (P1, P2) in
/// chamber coordinates, (dP, sP) in the transformed ones (paper eq. 12). This class
/// returns QA, QB with their gradients and Hessians over (z1, z2, u) for either choice.

#include <Eigen/Core>

#include "shaketraj/models/orifice_flow.hpp"

namespace shaketraj {

/// A net chamber flow with derivatives over (z1, z2, u).
template <class S>
struct ChamberFlow {
  S Q{0.0};
  Eigen::Matrix<S, 3, 1> g = Eigen::Matrix<S, 3, 1>::Zero();
  Eigen::Matrix<S, 3, 3> H = Eigen::Matrix<S, 3, 3>::Zero();
};

/// Which pair of pressure coordinates the derivatives are taken in.
enum class PressureCoordinates {
  Chamber,     ///< z = (P1, P2)
  Transformed  ///< z = (dP, sP) with P1 + P2 = sP + Ps + Pr
};

/// The four-land servovalve: chamber flows from the spool position and the pressures.
class Servovalve {
 public:
  Servovalve(const OrificeParams& p, double Ps, double Pr) : flow_(p), Ps_(Ps), Pr_(Pr) {}

  /// Net flows into chambers 1 and 2 at chamber pressures (P1, P2) and spool u, with
  /// derivatives up to `Order` in the coordinates `C`.
  template <int Order, PressureCoordinates C, class S>
  void eval(const S& P1, const S& P2, const S& u, ChamberFlow<S>& QA, ChamberFlow<S>& QB) const {
    // dP1/dz and dP2/dz.
    constexpr double g1a = (C == PressureCoordinates::Chamber) ? 1.0 : 0.5;
    constexpr double g1b = (C == PressureCoordinates::Chamber) ? 0.0 : 0.5;
    constexpr double g2a = (C == PressureCoordinates::Chamber) ? 0.0 : -0.5;
    constexpr double g2b = (C == PressureCoordinates::Chamber) ? 1.0 : 0.5;
    QA = ChamberFlow<S>{};
    QB = ChamberFlow<S>{};
    // the four lands open by u or -u: two openings for the four ports
    const Opening<S> op = flow_.template opening<Order>(u);
    const Opening<S> on = flow_.template opening<Order>(S(-u));
    // QA = +Q(Ps-P1, u) - Q(P1-Pr, -u)
    addPort<Order>(QA, +1.0, S(Ps_) - P1, -g1a, -g1b, op, +1.0);
    addPort<Order>(QA, -1.0, P1 - Pr_, g1a, g1b, on, -1.0);
    // QB = +Q(Ps-P2, -u) - Q(P2-Pr, u)
    addPort<Order>(QB, +1.0, S(Ps_) - P2, -g2a, -g2b, on, -1.0);
    addPort<Order>(QB, -1.0, P2 - Pr_, g2a, g2b, op, +1.0);
  }

  /// dQ/dCd and dQ/dRtr of the net chamber flows QA (into `A`) and QB (into `B`) at chamber
  /// pressures (P1, P2) and spool u.
  template <class S>
  void paramDerivatives(const S& P1, const S& P2, const S& u, FlowParamJet<S>& A, FlowParamJet<S>& B) const {
    const Opening<S> op = flow_.template opening<0>(u);
    const Opening<S> on = flow_.template opening<0>(S(-u));
    const FlowParamJet<S> a1 = flow_.paramDerivatives(S(Ps_) - P1, op), a2 = flow_.paramDerivatives(P1 - Pr_, on);
    const FlowParamJet<S> b1 = flow_.paramDerivatives(S(Ps_) - P2, on), b2 = flow_.paramDerivatives(P2 - Pr_, op);
    A = {a1.Q_Cd - a2.Q_Cd, a1.Q_Rtr - a2.Q_Rtr};
    B = {b1.Q_Cd - b2.Q_Cd, b1.Q_Rtr - b2.Q_Rtr};
  }

  /// The flow law of one land.
  const OrificeFlow& flow() const { return flow_; }
  /// Supply pressure [Pa].
  double Ps() const { return Ps_; }
  /// Return pressure [Pa].
  double Pr() const { return Pr_; }

 private:
  template <class S>
  using Opening = typename OrificeFlow::template Opening<S>;

  // Adds sign * Q(p, sigma u) where dp/dz = (ga, gb) and o is the opening at sigma u.
  template <int Order, class S>
  void addPort(ChamberFlow<S>& out, double sign, const S& p, double ga, double gb, const Opening<S>& o,
               double sigma) const {
    const FlowJet<S> j = flow_.template eval<Order>(p, o);
    out.Q += sign * j.Q;
    if constexpr (Order >= 1) {
      out.g(0) += sign * j.Q_P * ga;
      out.g(1) += sign * j.Q_P * gb;
      out.g(2) += sign * sigma * j.Q_x;
      if constexpr (Order >= 2) {
        out.H(0, 0) += sign * j.Q_PP * (ga * ga);
        out.H(0, 1) += sign * j.Q_PP * (ga * gb);
        out.H(1, 1) += sign * j.Q_PP * (gb * gb);
        out.H(0, 2) += sign * sigma * j.Q_Px * ga;
        out.H(1, 2) += sign * sigma * j.Q_Px * gb;
        out.H(2, 2) += sign * j.Q_xx;  // sigma^2 = 1
        out.H(1, 0) = out.H(0, 1);
        out.H(2, 0) = out.H(0, 2);
        out.H(2, 1) = out.H(1, 2);
      }
    }
  }

  OrificeFlow flow_;
  double Ps_, Pr_;
};

}  // namespace shaketraj
