// Orifice area and flow law (paper Fig. 2 and eq. 10, docs/models.md#orifice-flow).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "shaketraj/models/orifice_flow.hpp"

using namespace shaketraj;
using cd = std::complex<double>;

namespace {
const OrificeParams kP{};  // table A
constexpr double kPs = 21.0e6;
constexpr double kUmax = 1.5e-3;
}  // namespace

TEST(OrificeFlow, IsOddInPressure) {
  const OrificeFlow q(kP);
  for (double P : {1.0, 1e2, 1e4, 3e5, 1e7, 2.1e7})
    for (double xv : {-1e-3, -5e-6, 0.0, 3e-6, 1.5e-3}) EXPECT_DOUBLE_EQ(q(-P, xv), -q(P, xv)) << P << " " << xv;
}

TEST(OrificeFlow, ZeroAtZeroPressure) {
  const OrificeFlow q(kP);
  for (double xv : {-1e-3, 0.0, 1e-6, 1.5e-3}) EXPECT_EQ(q(0.0, xv), 0.0);
}

TEST(OrificeFlow, LaminarSlopeAtZeroPressure) {
  const OrificeFlow q(kP);
  for (double xv : {-1e-3, 0.0, 1e-6, 1.5e-3}) {
    const double slope = q.k1(xv) / (2.0 * q.k2(xv));
    EXPECT_NEAR(q.eval<1>(0.0, xv).Q_P / slope, 1.0, 1e-12);
    const double P = 1e-3;  // Pa: deep in the laminar regime
    EXPECT_NEAR(q(P, xv) / (slope * P), 1.0, 1e-6);
  }
}

TEST(OrificeFlow, TurbulentLimitAtHalfSupplyFullOpening) {
  const OrificeFlow q(kP);
  const double P = kPs / 2.0;
  const double rel = std::abs(q(P, kUmax) - q.turbulentLimit(P, kUmax)) / q.turbulentLimit(P, kUmax);
  EXPECT_LT(rel, 1e-3);
  // The offset is the laminar term, about k2/sqrt(k1 P), and it shrinks as P grows.
  EXPECT_NEAR(rel, q.k2(kUmax) / std::sqrt(q.k1(kUmax) * P), 0.05 * rel);
  const double rel4 = std::abs(q(4 * P, kUmax) - q.turbulentLimit(4 * P, kUmax)) / q.turbulentLimit(4 * P, kUmax);
  EXPECT_LT(rel4, rel);
}

TEST(OrificeArea, StraightPiecesAndBlendIsC2) {
  const OrificeArea A(kP);
  EXPECT_EQ(A(-1e-3), kP.A_leak);
  EXPECT_DOUBLE_EQ(A(1e-3), kP.A_leak + kP.w * 1e-3);
  // Value, first and second derivative continuous across +-delta to rounding.
  for (double edge : {-kP.delta, kP.delta}) {
    const double h = 1e-9 * kP.delta;
    const AreaJet<double> lo = A.eval(edge - h), hi = A.eval(edge + h);
    EXPECT_NEAR(lo.A, hi.A, 1e-15 * kP.w * kP.delta + 2 * h * kP.w);
    EXPECT_NEAR(lo.dA, hi.dA, 1e-8 * kP.w);
    EXPECT_NEAR(lo.d2A, hi.d2A, 1e-6 * kP.w / kP.delta);
  }
  // Inside, the blend is monotone.
  double prev = A(-kP.delta);
  for (int i = 1; i <= 100; ++i) {
    const double a = A(-kP.delta + 2 * kP.delta * i / 100.0);
    EXPECT_GE(a, prev);
    prev = a;
  }
}

TEST(OrificeArea, HigherOrderBlendsMatchMoreDerivatives) {
  for (int order = 1; order <= 4; ++order) {
    OrificeParams p = kP;
    p.blend_order = order;
    const OrificeArea A(p);
    // value and slope always match at +delta
    const double xin = p.delta * (1 - 1e-9);
    EXPECT_NEAR(A.eval(xin).A, p.A_leak + p.w * xin, 1e-12 * p.w * p.delta);
    EXPECT_NEAR(A.eval(xin).dA, p.w, 1e-8 * p.w);
    const double d2 = A.eval(xin).d2A;
    if (order >= 2) {
      EXPECT_NEAR(d2, 0.0, 1e-6 * p.w / p.delta);
    } else {
      EXPECT_GT(std::abs(d2), 0.1 * p.w / p.delta);  // C1 only: curvature jumps
    }
  }
}

TEST(OrificeFlow, DerivativesMatchComplexStep) {
  const OrificeFlow q(kP);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uP(-kPs, kPs), ux(-kUmax, kUmax), un(-3 * kP.delta, 3 * kP.delta);
  auto rel = [](double a, double b, double scale) { return std::abs(a - b) / std::max({std::abs(b), scale, 1e-300}); };
  for (int k = 0; k < 1000; ++k) {
    const double P = (k % 5 == 0) ? uP(rng) * 1e-5 : uP(rng);  // some points in the laminar range
    const double xv = (k % 3 == 0) ? un(rng) : ux(rng);        // a third within delta of u = 0
    const double h = 1e-30;
    const FlowJet<double> J = q.eval<2>(P, xv);
    const FlowJet<cd> JP = q.eval<1>(cd(P, h * std::max(1.0, std::abs(P))), cd(xv, 0.0));
    const FlowJet<cd> Jx = q.eval<1>(cd(P, 0.0), cd(xv, h * kUmax));
    const double hP = h * std::max(1.0, std::abs(P)), hx = h * kUmax;
    // First derivatives: scale floors are the magnitudes over the domain.
    const double sQP = std::abs(J.Q_P) + 1e-30, sQx = std::abs(J.Q_x) + 1e-30;
    EXPECT_LT(rel(J.Q_P, JP.Q.imag() / hP, 1e-12 * sQP), 1e-6) << P << " " << xv;
    EXPECT_LT(rel(J.Q_x, Jx.Q.imag() / hx, 1e-12 * sQx), 1e-6) << P << " " << xv;
    // Second derivatives from complex step of the analytic first derivatives.
    EXPECT_LT(rel(J.Q_PP, JP.Q_P.imag() / hP, 1e-9 * std::abs(J.Q_P) / std::max(1.0, std::abs(P))), 1e-6)
        << P << " " << xv;
    EXPECT_LT(rel(J.Q_Px, Jx.Q_P.imag() / hx, 1e-9 * std::abs(J.Q_P) / kUmax), 1e-6) << P << " " << xv;
    EXPECT_LT(rel(J.Q_Px, JP.Q_x.imag() / hP, 1e-9 * std::abs(J.Q_x) / std::max(1.0, std::abs(P))), 1e-6)
        << P << " " << xv;
    EXPECT_LT(rel(J.Q_xx, Jx.Q_x.imag() / hx, 1e-9 * std::abs(J.Q_x) / kUmax), 1e-6) << P << " " << xv;
  }
}
