// Mid-stroke linearisation (paper eq. 11, docs/models.md#linearisation-about-mid-stroke) and the table-A derived
// figures.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/table_summary.hpp"

using namespace shaketraj;

namespace {
const TableParams kTable = referenceTableA();

std::vector<std::complex<double>> sorted(std::vector<std::complex<double>> v) {
  std::sort(v.begin(), v.end(),
            [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return v;
}
}  // namespace

TEST(Linearization, NumericalJacobianEqualsEq11) {
  const TableLinearization L = linearizeAtMidStroke(kTable);
  const ShaketableChamberModel<double> m(kTable);
  ShaketableChamberModel<double>::Data d;
  const double Pm = 0.5 * (kTable.Ps + kTable.Pr);
  const Eigen::Vector4d x0(0, 0, Pm, Pm);
  const Eigen::Vector4d s = m.stateScale();
  Eigen::Matrix4d J;
  Eigen::Vector4d Bn;
  for (int j = 0; j < 5; ++j) {  // central differences, step 1e-6 of the nominal scale
    const double h = 1e-6 * (j < 4 ? s(j) : kTable.u_max);
    Eigen::Vector4d xp = x0, xm = x0;
    Eigen::Matrix<double, 1, 1> up(0.0), um(0.0);
    if (j < 4) {
      xp(j) += h;
      xm(j) -= h;
    } else {
      up(0) = h;
      um(0) = -h;
    }
    m.calc(d, xp, up);
    const Eigen::Vector4d fp = d.f;
    m.calc(d, xm, um);
    const Eigen::Vector4d col = (fp - d.f) / (2 * h);
    if (j < 4)
      J.col(j) = col;
    else
      Bn = col;
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(J(i, j), L.A_chamber(i, j), 1e-6 * L.A_chamber.row(i).cwiseAbs().maxCoeff()) << i << "," << j;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(Bn(i), L.B_chamber(i), 1e-6 * L.B_chamber.cwiseAbs().maxCoeff());
  // and the analytic Jacobian of both models agrees with eq. 11 in its coordinates
  m.calcDiff(d, x0, Eigen::Matrix<double, 1, 1>(0.0));
  EXPECT_LT((d.Fx - L.A_chamber).norm(), 1e-12 * L.A_chamber.norm());
  const ShaketableModel<double> mt(kTable);
  ShaketableModel<double>::Data dt;
  mt.calcDiff(dt, Eigen::Vector4d::Zero(), Eigen::Matrix<double, 1, 1>(0.0));
  EXPECT_LT((dt.Fx - L.A).norm(), 1e-12 * L.A.norm());
  EXPECT_LT((dt.Fu - L.B).norm(), 1e-12 * L.B.norm());
}

TEST(Linearization, EigenvaluesEqualClosedForm) {
  const TableLinearization L = linearizeAtMidStroke(kTable);
  const Eigen::Vector4cd ev = L.A_chamber.eigenvalues();
  const auto num = sorted({ev(0), ev(1), ev(2), ev(3)});
  const auto closed = sorted({L.eigenvalues.begin(), L.eigenvalues.end()});
  for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(num[i] - closed[i]), 1e-9 * L.omega) << num[i] << " vs " << closed[i];
  // the oscillatory pair: omega_n^2 = |lambda|^2 and damping ratio xi = (c + 2d)/(2 omega)
  EXPECT_NEAR(std::abs(L.eigenvalues[1]), std::sqrt(L.omega * L.omega), 1e-6 * L.omega);
  EXPECT_NEAR(-L.eigenvalues[1].real() / L.omega, L.xi, 1e-12);
}

TEST(Linearization, TableAFigures) {
  const TableSummary s = summarizeTable(kTable);
  EXPECT_NEAR(s.oil_column_hz, 36.8, 0.1);
  EXPECT_NEAR(s.no_load_flow * 60000.0, 424.0, 0.01 * 424.0);
  EXPECT_NEAR(s.no_load_velocity, 0.71, 0.01);
  EXPECT_DOUBLE_EQ(s.force_capacity, kTable.Ap * (kTable.Ps - kTable.Pr));
}

TEST(Linearization, SumPressureModeIsUncontrollable) {
  // Paper §IV.C: in the eigenbasis, the row of Phi^-1 B of the mode v4 = (0,0,1,1) is zero;
  // equivalently sP is unaffected by u in the linearisation.
  const TableLinearization L = linearizeAtMidStroke(kTable);
  EXPECT_EQ(L.B(3), 0.0);
  EXPECT_EQ(L.A.row(3).head<3>().norm(), 0.0);
}
