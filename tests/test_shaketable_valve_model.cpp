// The table with a spool lag (models/shaketable_valve.hpp) and the parameter Jacobians of
// both table models: analytic derivatives against complex steps and central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "derivative_check.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/shaketable_valve.hpp"
#include "shaketraj/solvers/integrator.hpp"

using namespace shaketraj;
using cd = std::complex<double>;

namespace {

TableParams laggedTable() {
  TableParams p = referenceTableA();
  p.valve_tau = 5e-3;
  return p;
}

// A random point of the physical domain (|x| < x0, Pr < P1, P2 < Ps, |u| <= u_max, a third
// of the spool positions within delta of 0), in transformed coordinates, with a spool state.
struct Sampler {
  std::mt19937 rng{715};
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  double spool(const TableParams& p, int k) {
    return (k % 3 == 0) ? uniform(-2.0, 2.0) * p.orifice.delta : uniform(-1.0, 1.0) * p.u_max;
  }
  Eigen::Vector4d table(const TableParams& p) {
    const double vmax = tableStateScale(p)(1);
    const double P1 = uniform(p.Pr, p.Ps), P2 = uniform(p.Pr, p.Ps);
    return {uniform(-0.98, 0.98) * p.x0, uniform(-1.2, 1.2) * vmax, P1 - P2, P1 + P2 - (p.Ps + p.Pr)};
  }
};

// Relative error of an analytic parameter Jacobian against central differences of f over
// each parameter (relative step h), per column relative to the column's largest entry. The
// step 1e-4 balances the differences' truncation error (~h^2) against their rounding error
// (~1e-16 |f| / (h |p df/dp|)), which matters for the columns that move f little (Rtr).
template <class M, class Make>
double paramJacobianError(const TableParams& p, const typename M::State& x, const typename M::Input& u, Make make,
                          double h = 1e-4) {
  typename M::ParamJacobian Fp;
  make(p).calcParamDiff(Fp, x, u);
  double worst = 0;
  for (int j = 0; j < kTableParameterCount; ++j) {
    const TableParameter q = kTableParameters[static_cast<std::size_t>(j)];
    const double v = tableParameter(p, q);
    if (v == 0.0) continue;
    TableParams pp = p, pm = p;
    setTableParameter(pp, q, v * (1 + h));
    setTableParameter(pm, q, v * (1 - h));
    typename M::Data dp, dm;
    make(pp).calc(dp, x, u);
    make(pm).calc(dm, x, u);
    const Eigen::Matrix<double, M::nx, 1> fd = (dp.f - dm.f) / (2 * h * v);
    const double scale = std::max(fd.cwiseAbs().maxCoeff(), Fp.col(j).cwiseAbs().maxCoeff());
    if (scale == 0.0) continue;
    worst = std::max(worst, (Fp.col(j) - fd).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace

TEST(ShaketableValveModel, DerivativesMatchComplexStepAt1000Points) {
  const TableParams p = laggedTable();
  const ShaketableValveModel<double> md(p);
  const ShaketableValveModel<cd> mc(p);
  Sampler s;
  Eigen::VectorXd ys(6);
  ys << md.stateScale(), p.u_max;
  for (int k = 0; k < 1000; ++k) {
    Eigen::Matrix<double, 5, 1> x;
    x << s.table(p), s.spool(p, k);
    const Eigen::Matrix<double, 1, 1> u(s.spool(p, k + 1));
    const test::DerivativeErrors e = test::checkDerivatives(md, mc, x, u, 0.0, ys);
    ASSERT_LT(e.jacobian, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
    ASSERT_LT(e.hessian, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
  }
}

TEST(ShaketableValveModel, TableRowsAreTheTableModelAtTheSpool) {
  const TableParams p = laggedTable();
  const ShaketableValveModel<double> mv(p);
  const ShaketableModel<double> mt(p);
  Sampler s;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector4d xt = s.table(p);
    const double spool = s.spool(p, k), cmd = s.spool(p, k + 1);
    Eigen::Matrix<double, 5, 1> x;
    x << xt, spool;
    ShaketableValveModel<double>::Data dv;
    ShaketableModel<double>::Data dt;
    mv.calcDiff(dv, x, Eigen::Matrix<double, 1, 1>(cmd));
    mt.calcDiff(dt, xt, Eigen::Matrix<double, 1, 1>(spool));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(dv.f(i), dt.f(i));
    EXPECT_DOUBLE_EQ(dv.f(4), (cmd - spool) / p.valve_tau);
    EXPECT_TRUE((dv.Fx.block<4, 1>(0, 4) == dt.Fu));
    EXPECT_EQ(dv.Fu(4, 0), 1.0 / p.valve_tau);
  }
}

TEST(ShaketableValveModel, SpoolStepIsFirstOrder) {
  // A 0.2 u_max command step from rest: the spool follows u_cmd (1 - exp(-t/valve_tau)).
  const TableParams p = laggedTable();
  const ShaketableValveModel<double> m(p);
  const double cmd = 0.2 * p.u_max;
  OpenLoopRhs<ShaketableValveModel<double>> rhs(m, [cmd](double) { return Eigen::Matrix<double, 1, 1>(cmd); });
  std::vector<double> times;
  for (int k = 0; k <= 50; ++k) times.push_back(4e-4 * k);
  IntegratorOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const Eigen::MatrixXd X = integrateOnGrid(rhs, Eigen::Matrix<double, 5, 1>::Zero(), times, m.stateScale(), opt);
  for (std::size_t k = 0; k < times.size(); ++k)
    EXPECT_NEAR(X(4, static_cast<Eigen::Index>(k)), cmd * (1 - std::exp(-times[k] / p.valve_tau)), 1e-8 * cmd);
  EXPECT_GT(X(0, X.cols() - 1), 0.0);  // the table moved with the opening spool
}

TEST(ShaketableValveModel, RefusesAZeroLag) {
  const TableParams p = referenceTableA();
  EXPECT_THROW(ShaketableValveModel<double>{p}, std::invalid_argument);
}

TEST(TableParamJacobian, ShaketableModelMatchesCentralDifferences) {
  const TableParams p = referenceTableA();
  Sampler s;
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector4d x = s.table(p);
    const Eigen::Matrix<double, 1, 1> u(s.spool(p, k));
    const double e = paramJacobianError<ShaketableModel<double>>(
        p, x, u, [](const TableParams& q) { return ShaketableModel<double>(q); });
    worst = std::max(worst, e);
    ASSERT_LT(e, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
  }
  RecordProperty("worst_param_jacobian_error", std::to_string(worst));
}

TEST(TableParamJacobian, ValveModelMatchesCentralDifferences) {
  const TableParams p = laggedTable();
  Sampler s;
  for (int k = 0; k < 300; ++k) {
    Eigen::Matrix<double, 5, 1> x;
    x << s.table(p), s.spool(p, k);
    const Eigen::Matrix<double, 1, 1> u(s.spool(p, k + 1));
    const double e = paramJacobianError<ShaketableValveModel<double>>(
        p, x, u, [](const TableParams& q) { return ShaketableValveModel<double>(q); });
    ASSERT_LT(e, 1e-6) << "x = " << x.transpose() << " u = " << u(0);
  }
}

TEST(TableParamJacobian, EveryParameterMovesTheModel) {
  // Each column is nonzero somewhere in the domain (no parameter silently ignored).
  const TableParams p = laggedTable();
  const ShaketableValveModel<double> m(p);
  Sampler s;
  Eigen::Matrix<double, 1, kTableParameterCount> seen = Eigen::Matrix<double, 1, kTableParameterCount>::Zero();
  for (int k = 0; k < 100; ++k) {
    Eigen::Matrix<double, 5, 1> x;
    x << s.table(p), s.spool(p, k);
    ShaketableValveModel<double>::ParamJacobian Fp;
    m.calcParamDiff(Fp, x, Eigen::Matrix<double, 1, 1>(s.spool(p, k + 1)));
    seen += Fp.cwiseAbs().colwise().sum();
  }
  for (int j = 0; j < kTableParameterCount; ++j) EXPECT_GT(seen(j), 0.0) << toString(kTableParameters[j]);
}
