// Table models (paper eqs. 9, 12), the hybrid model (eq. 16; docs/models.md): derivatives and consistency.
#include <gtest/gtest.h>

#include <complex>
#include <random>

#include "derivative_check.hpp"
#include "shaketraj/models/building.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/integrator.hpp"

using namespace shaketraj;
using cd = std::complex<double>;

namespace {

const TableParams kTable = referenceTableA();

// A random point of the physical domain: |x| < x0, Pr < P1, P2 < Ps, |u| <= u_max,
// a third of the spool positions within delta of u = 0.
struct DomainSampler {
  std::mt19937 rng{2024};
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  Eigen::Vector4d chamberState(const TableParams& p) {
    const double vmax = tableStateScale(p)(1);
    return {uniform(-0.98, 0.98) * p.x0, uniform(-1.2, 1.2) * vmax, uniform(p.Pr, p.Ps), uniform(p.Pr, p.Ps)};
  }
  double spool(const TableParams& p, int k) {
    return (k % 3 == 0) ? uniform(-2.0, 2.0) * p.orifice.delta : uniform(-1.0, 1.0) * p.u_max;
  }
};

Eigen::Vector4d toTransformed(const Eigen::Vector4d& chi, const TableParams& p) {
  return {chi(0), chi(1), chi(2) - chi(3), chi(2) + chi(3) - (p.Ps + p.Pr)};
}

Eigen::VectorXd yScale(const Eigen::Vector4d& xs, double us) {
  Eigen::VectorXd y(5);
  y << xs, us;
  return y;
}

}  // namespace

TEST(Servovalve, PortCombinationSymmetry) {
  // D1 Q_I = D2 Q_II and D2 Q_I = D1 Q_II (paper §IV.C), over (dP, sP).
  const ShaketableModel<double> m(kTable);
  DomainSampler s;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector4d x = toTransformed(s.chamberState(kTable), kTable);
    ChamberFlow<double> QI, QII;
    m.portCombinations<1>(x(2), x(3), s.spool(kTable, k), QI, QII);
    const double scale = std::max({std::abs(QI.g(0)), std::abs(QI.g(1)), 1e-300});
    EXPECT_NEAR(QI.g(0), QII.g(1), 1e-12 * scale);
    EXPECT_NEAR(QI.g(1), QII.g(0), 1e-12 * scale);
  }
}

TEST(ShaketableModel, DerivativesMatchComplexStepAt1000Points) {
  const ShaketableModel<double> md(kTable);
  const ShaketableModel<cd> mc(kTable);
  DomainSampler s;
  const Eigen::VectorXd ys = yScale(md.stateScale(), kTable.u_max);
  double worst_j = 0, worst_h = 0;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector4d x = toTransformed(s.chamberState(kTable), kTable);
    const Eigen::Matrix<double, 1, 1> u(s.spool(kTable, k));
    const test::DerivativeErrors e = test::checkDerivatives(md, mc, x, u, 0.0, ys);
    worst_j = std::max(worst_j, e.jacobian);
    worst_h = std::max(worst_h, e.hessian);
    ASSERT_LT(e.jacobian, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
    ASSERT_LT(e.hessian, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
  }
  RecordProperty("worst_jacobian_error", std::to_string(worst_j));
  RecordProperty("worst_hessian_error", std::to_string(worst_h));
}

TEST(ShaketableChamberModel, DerivativesMatchComplexStepAt1000Points) {
  const ShaketableChamberModel<double> md(kTable);
  const ShaketableChamberModel<cd> mc(kTable);
  DomainSampler s;
  const Eigen::VectorXd ys = yScale(md.stateScale(), kTable.u_max);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector4d x = s.chamberState(kTable);
    const Eigen::Matrix<double, 1, 1> u(s.spool(kTable, k));
    const test::DerivativeErrors e = test::checkDerivatives(md, mc, x, u, 0.0, ys);
    ASSERT_LT(e.jacobian, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
    ASSERT_LT(e.hessian, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
  }
}

TEST(HybridModel, DerivativesMatchComplexStep) {
  const BuildingParams b;
  const SineForce w;
  const HybridModel<double> md(kTable, b, w);
  const HybridModel<cd> mc(kTable, b, w);
  DomainSampler s;
  Eigen::VectorXd ys(7);
  ys << md.stateScale(), kTable.u_max;
  for (int k = 0; k < 300; ++k) {
    Eigen::Matrix<double, 6, 1> x;
    x << toTransformed(s.chamberState(kTable), kTable), s.uniform(-0.05, 0.05), s.uniform(-0.5, 0.5);
    const Eigen::Matrix<double, 1, 1> u(s.spool(kTable, k));
    const test::DerivativeErrors e = test::checkDerivatives(md, mc, x, u, s.uniform(0, 1), ys);
    ASSERT_LT(e.jacobian, 1e-6);
    ASSERT_LT(e.hessian, 1e-6);
  }
}

TEST(ShaketableModel, AgreesWithChamberModel) {
  // The same physics in two coordinates: f_transformed(T chi) = T f_chamber(chi).
  const ShaketableModel<double> mt(kTable);
  const ShaketableChamberModel<double> mc(kTable);
  ShaketableModel<double>::Data dt;
  ShaketableChamberModel<double>::Data dc;
  DomainSampler s;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector4d chi = s.chamberState(kTable);
    const Eigen::Matrix<double, 1, 1> u(s.spool(kTable, k));
    mt.calc(dt, toTransformed(chi, kTable), u);
    mc.calc(dc, chi, u);
    const Eigen::Vector4d expect(dc.f(0), dc.f(1), dc.f(2) - dc.f(3), dc.f(2) + dc.f(3));
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(dt.f(i), expect(i), 1e-10 * (std::abs(dc.f(2)) + std::abs(dc.f(3)) + std::abs(expect(i)) + 1e-12));
  }
}

TEST(ShaketableModel, ChamberAndTransformedTrajectoriesAgree) {
  // CVODES, 2 s of a 5 Hz spool sine of half the spool stroke, from rest at mid-stroke.
  const ShaketableModel<double> mt(kTable);
  const ShaketableChamberModel<double> mc(kTable);
  const double amp = 0.5 * kTable.u_max, f = 5.0;
  auto drive = [amp, f](double t) { return Eigen::Matrix<double, 1, 1>(amp * std::sin(2 * M_PI * f * t)); };
  OpenLoopRhs<ShaketableModel<double>> rt(mt, drive);
  OpenLoopRhs<ShaketableChamberModel<double>> rc(mc, drive);
  std::vector<double> times;
  for (int k = 0; k <= 400; ++k) times.push_back(0.005 * k);
  IntegratorOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const double Pm = 0.5 * (kTable.Ps + kTable.Pr);
  const Eigen::MatrixXd Xt = integrateOnGrid(rt, Eigen::Vector4d::Zero(), times, mt.stateScale(), opt);
  const Eigen::MatrixXd Xc = integrateOnGrid(rc, Eigen::Vector4d(0, 0, Pm, Pm), times, mc.stateScale(), opt);
  // Relative to each state's peak over the run.
  Eigen::Vector4d peak = Eigen::Vector4d::Zero();
  Eigen::MatrixXd Xct(4, Xc.cols());
  for (Eigen::Index k = 0; k < Xc.cols(); ++k) Xct.col(k) = toTransformed(Xc.col(k), kTable);
  for (int i = 0; i < 4; ++i) peak(i) = Xct.row(i).cwiseAbs().maxCoeff();
  EXPECT_GT(peak(0), 1e-3);  // the table really moved
  for (int i = 0; i < 4; ++i) {
    const double err = (Xt.row(i) - Xct.row(i)).cwiseAbs().maxCoeff() / peak(i);
    EXPECT_LT(err, 1e-6) << ShaketableModel<double>::state_names[static_cast<std::size_t>(i)];
  }
}
