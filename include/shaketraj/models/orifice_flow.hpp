#pragma once
/// \file orifice_flow.hpp
/// Laminar-turbulent orifice flow law Q(P, xv) (paper eq. 10, corrected; docs/models.md#orifice-flow).
///
///   t  = tanh(alpha P)
///   k1 = Cd^2 A(xv)^2 2/rho,   b = 2 w/(w^2 + A(xv)),   k2 = nu Rtr/(2 b)
///   Q  = (sqrt(k1 P t + k2^2) - k2) t + 0.5 (k1/k2) P (1 - t^2)
///
/// Erratum: the paper prints the last term without the factor P. Without it the term
/// is not a flow and Q(0, xv) != 0. With it, Q is odd in P, near P = 0 it is the
/// laminar law Q ~ k1 P/(2 k2), and for large |P| it tends to the turbulent orifice law
/// Cd A sqrt(2|P|/rho). The underlying law is Borutzky et al. (2002):
/// P = Q^2/k1 + (2 k2/k1) Q, a turbulent plus a laminar resistance.
///
/// P is the pressure drop across the port [Pa], xv the spool position [m], Q [m^3/s].
/// k1 P t + k2^2 >= k2^2 > 0 for every P, so the square root is never singular.

#include <cmath>

#include "shaketraj/models/orifice_area.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// Q and its partial derivatives up to second order. Subscript P: pressure drop,
/// x: spool position. Entries above the requested order are left zero.
template <class S>
struct FlowJet {
  S Q{0.0};
  S Q_P{0.0}, Q_x{0.0};
  S Q_PP{0.0}, Q_Px{0.0}, Q_xx{0.0};
};

/// Derivatives of Q over the two flow-law parameters a trial can calibrate: the discharge
/// coefficient Cd (through k1 = 2 Cd^2 A^2/rho) and the transition Reynolds number Rtr
/// (through k2 = nu Rtr (w^2 + A)/(4 w)).
template <class S>
struct FlowParamJet {
  S Q_Cd{0.0};   ///< dQ/dCd [m^3/s]
  S Q_Rtr{0.0};  ///< dQ/dRtr [m^3/s]
};

/// The orifice flow law of one servovalve port.
class OrificeFlow {
 public:
  /// The flow law of one land with the orifice parameters `p`.
  explicit OrificeFlow(const OrificeParams& p)
      : area_(p),
        K1_(2.0 * p.Cd * p.Cd / p.rho),
        c2_(p.nu * p.Rtr / (4.0 * p.w)),
        w2_(p.w * p.w),
        alpha_(p.alpha),
        Cd_(p.Cd),
        rho_(p.rho),
        Rtr_(p.Rtr) {}

  /// Flow and its derivatives up to `Order` (0, 1 or 2) at pressure drop P and spool xv.
  template <int Order, class S>
  FlowJet<S> eval(const S& P, const S& xv) const {
    return eval<Order>(P, opening<Order>(xv));
  }

  /// The coefficients k1, k2 and m = k1/k2 of the law at a spool opening and, up to `Order`,
  /// their derivatives over xv (subscript x): what the ports sharing a spool position share.
  template <class S>
  struct Opening {
    S k1{0.0}, k2{0.0}, m{0.0};
    S k1x{0.0}, k2x{0.0}, mx{0.0};
    S k1xx{0.0}, k2xx{0.0}, mxx{0.0};
  };

  /// The opening coefficients at spool position xv, with derivatives up to `Order`.
  template <int Order, class S>
  Opening<S> opening(const S& xv) const {
    static_assert(Order >= 0 && Order <= 2, "Order must be 0, 1 or 2");
    const AreaJet<S> a = area_.eval(xv);
    Opening<S> o;
    o.k1 = K1_ * a.A * a.A;
    o.k2 = c2_ * (w2_ + a.A);
    o.m = o.k1 / o.k2;
    if constexpr (Order >= 1) {
      o.k1x = 2.0 * K1_ * a.A * a.dA;
      o.k2x = c2_ * a.dA;
      o.mx = (o.k1x * o.k2 - o.k1 * o.k2x) / (o.k2 * o.k2);
      if constexpr (Order >= 2) {
        o.k1xx = 2.0 * K1_ * (a.dA * a.dA + a.A * a.d2A);
        o.k2xx = c2_ * a.d2A;
        o.mxx = (o.k1xx * o.k2 - o.k1 * o.k2xx) / (o.k2 * o.k2) - 2.0 * o.k2x * o.mx / o.k2;
      }
    }
    return o;
  }

  /// Flow and its derivatives up to `Order` at pressure drop P and the spool opening `o`
  /// (from opening<Order>(xv)).
  template <int Order, class S>
  FlowJet<S> eval(const S& P, const Opening<S>& o) const {
    using std::sqrt;
    using std::tanh;
    static_assert(Order >= 0 && Order <= 2, "Order must be 0, 1 or 2");
    const S& k1 = o.k1;
    const S& k2 = o.k2;
    const S& m = o.m;
    const S t = tanh(alpha_ * P);
    const S z = 1.0 - t * t;
    const S s = k1 * P * t + k2 * k2;
    const S r = sqrt(s);
    FlowJet<S> J;
    J.Q = (r - k2) * t + 0.5 * m * P * z;
    if constexpr (Order >= 1) {
      const S& k1x = o.k1x;
      const S& k2x = o.k2x;
      const S& mx = o.mx;
      const S tP = alpha_ * z;
      const S zP = -2.0 * t * tP;
      const S sP = k1 * (t + P * tP);
      const S sx = k1x * P * t + 2.0 * k2 * k2x;
      const S rP = sP / (2.0 * r);
      const S rx = sx / (2.0 * r);
      J.Q_P = rP * t + (r - k2) * tP + 0.5 * m * (z + P * zP);
      J.Q_x = (rx - k2x) * t + 0.5 * mx * P * z;
      if constexpr (Order >= 2) {
        const S& k1xx = o.k1xx;
        const S& k2xx = o.k2xx;
        const S& mxx = o.mxx;
        const S tPP = -2.0 * alpha_ * t * tP;
        const S zPP = -2.0 * (tP * tP + t * tPP);
        const S sPP = k1 * (2.0 * tP + P * tPP);
        const S sPx = k1x * (t + P * tP);
        const S sxx = k1xx * P * t + 2.0 * (k2x * k2x + k2 * k2xx);
        const S r3 = 4.0 * r * s;  // 4 r^3
        const S rPP = sPP / (2.0 * r) - sP * sP / r3;
        const S rPx = sPx / (2.0 * r) - sP * sx / r3;
        const S rxx = sxx / (2.0 * r) - sx * sx / r3;
        J.Q_PP = rPP * t + 2.0 * rP * tP + (r - k2) * tPP + 0.5 * m * (2.0 * zP + P * zPP);
        J.Q_Px = rPx * t + (rx - k2x) * tP + 0.5 * mx * (z + P * zP);
        J.Q_xx = (rxx - k2xx) * t + 0.5 * mxx * P * z;
      }
    }
    return J;
  }

  /// dQ/dCd and dQ/dRtr at pressure drop P and the spool opening `o`: with
  /// r = sqrt(k1 P t + k2^2), dQ/dk1 = t^2 P/(2 r) + P (1 - t^2)/(2 k2) and
  /// dQ/dk2 = t (k2/r - 1) - k1 P (1 - t^2)/(2 k2^2); dk1/dCd = 2 k1/Cd, dk2/dRtr = k2/Rtr.
  template <class S>
  FlowParamJet<S> paramDerivatives(const S& P, const Opening<S>& o) const {
    using std::sqrt;
    using std::tanh;
    const S t = tanh(alpha_ * P);
    const S z = 1.0 - t * t;
    const S r = sqrt(o.k1 * P * t + o.k2 * o.k2);
    const S Q_k1 = t * t * P / (2.0 * r) + 0.5 * P * z / o.k2;
    const S Q_k2 = t * (o.k2 / r - 1.0) - 0.5 * o.k1 * P * z / (o.k2 * o.k2);
    return {Q_k1 * (2.0 * o.k1 / Cd_), Q_k2 * (o.k2 / Rtr_)};
  }

  /// Flow only [m^3/s].
  template <class S>
  S operator()(const S& P, const S& xv) const {
    return eval<0>(P, xv).Q;
  }

  /// The turbulent orifice law Cd A(xv) sqrt(2|P|/rho) sgn(P), the large-|P| limit.
  double turbulentLimit(double P, double xv) const {
    const double q = Cd_ * area_(xv) * std::sqrt(2.0 * std::abs(P) / rho_);
    return P >= 0.0 ? q : -q;
  }

  /// The laminar coefficients k1 and k2 at spool position xv (laminar slope k1/(2 k2)).
  double k1(double xv) const { return K1_ * area_(xv) * area_(xv); }
  /// Coefficient k2(xv) of the flow law at spool opening xv.
  double k2(double xv) const { return c2_ * (w2_ + area_(xv)); }

  /// The area law.
  const OrificeArea& area() const { return area_; }

 private:
  OrificeArea area_;
  double K1_, c2_, w2_, alpha_, Cd_, rho_, Rtr_;
};

}  // namespace shaketraj
