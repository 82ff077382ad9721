#pragma once
/// \file orifice_area.hpp
/// Orifice area of a servovalve port as a function of spool position (paper Fig. 2, docs/models.md#orifice-area).
///
///   A(xv) = A_leak                 for xv <= -delta   (port closed: clearance leakage)
///   A(xv) = A_leak + w xv          for xv >=  delta   (port open, area gradient w)
///   A(xv) = A_leak + w g(xv)       in between,
///
/// where g is a Hermite blend that matches value and the first `order` derivatives of
/// both straight pieces ("matching as many derivatives as desired", paper §IV.A).
/// We build g' as the generalised smoothstep S_{order-1}(s), s = (xv+delta)/(2 delta),
/// which rises from 0 to 1 with its first order-1 derivatives zero at both ends; its
/// integral over [0,1] is 1/2 by symmetry, so g(delta) = delta and the value matches
/// too. order = 2 (the default) gives a C2 area, a degree-4 polynomial.

#include <array>
#include <stdexcept>

#include "shaketraj/models/scalar.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// Value and the first two derivatives of the area with respect to the spool position.
template <class S>
struct AreaJet {
  S A;    ///< area [m^2]
  S dA;   ///< dA/dxv [m]
  S d2A;  ///< d2A/dxv2 [-]
};

/// Smooth orifice-area law. Immutable after construction; evaluation allocates nothing.
class OrificeArea {
 public:
  static constexpr int kMaxOrder = 6;

  /// The area law of one land with the orifice parameters `p`.
  explicit OrificeArea(const OrificeParams& p) : w_(p.w), leak_(p.A_leak), delta_(p.delta), order_(p.blend_order) {
    if (order_ < 1 || order_ > kMaxOrder) throw std::invalid_argument("OrificeArea: blend_order must be in [1, 6]");
    if (!(delta_ > 0.0)) throw std::invalid_argument("OrificeArea: delta must be > 0");
    // S_N(s) = s^(N+1) sum_{n=0}^{N} C(N+n,n) C(2N+1,N-n) (-s)^n,  N = order-1.
    // G(s) = int_0^s S_N = sum_n c_n s^(N+2+n)/(N+2+n);  g(xv) = 2 delta G(s).
    coef_.fill(0.0);
    const int N = order_ - 1;
    for (int n = 0; n <= N; ++n) {
      const double c = binomial(N + n, n) * binomial(2 * N + 1, N - n) * ((n % 2) ? -1.0 : 1.0);
      const int deg = N + 2 + n;
      coef_[static_cast<std::size_t>(deg)] = c / deg;
    }
    degree_ = 2 * N + 2;
  }

  /// A, dA/dxv and d2A/dxv2 at spool position xv [m].
  template <class S>
  AreaJet<S> eval(const S& xv) const {
    const double xr = realPart(xv);
    if (xr <= -delta_) return {S(leak_), S(0.0), S(0.0)};
    if (xr >= delta_) return {S(leak_) + w_ * xv, S(w_), S(0.0)};
    const S s = (xv + delta_) / (2.0 * delta_);
    // Horner for G, G', G'' together.
    S G(0.0), G1(0.0), G2(0.0);
    for (int j = degree_; j >= 0; --j) {
      G2 = G2 * s + 2.0 * G1;
      G1 = G1 * s + G;
      G = G * s + coef_[static_cast<std::size_t>(j)];
    }
    return {S(leak_) + w_ * (2.0 * delta_) * G, w_ * G1, w_ * G2 / (2.0 * delta_)};
  }

  /// Area only.
  template <class S>
  S operator()(const S& xv) const {
    return eval(xv).A;
  }

  /// Port width (area gradient) w [m].
  double width() const { return w_; }
  /// Clearance area with the port closed [m^2].
  double leakArea() const { return leak_; }
  /// Half width of the smooth area transition [m].
  double delta() const { return delta_; }
  /// Order of the smooth transition polynomial.
  int order() const { return order_; }

 private:
  static double binomial(int n, int k) {
    double r = 1.0;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
  }

  double w_, leak_, delta_;
  int order_;
  int degree_ = 0;
  std::array<double, 2 * kMaxOrder + 1> coef_{};
};

}  // namespace shaketraj
