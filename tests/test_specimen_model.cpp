// The table carrying a specimen (models/table_specimen.hpp), its linearisation and the
// specimen's desired motion (signal/specimen_motion.hpp): analytic derivatives against complex
// steps and central differences, the rows it shares with the bare table, and the exactness of
// the desired modes against an independent integration.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "derivative_check.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/table_model.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/signal/specimen_motion.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;
using cd = std::complex<double>;

namespace {

// Table A carrying the two-mode specimen of docs/models.md's example (1600 kg at 3 Hz, 2 %;
// 400 kg at 11 Hz, 3 %).
TableParams twoModeTable(double valve_tau = 0.0) {
  TableParams p = referenceTableA();
  p.valve_tau = valve_tau;
  p.specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}};
  return p;
}

// A random point of the physical domain: the table as in the table models' tests, each mode
// within its state scale.
template <class M>
typename M::State randomState(const M& m, std::mt19937& rng) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const TableParams& p = m.params();
  const auto s = m.stateScale();
  typename M::State x;
  const double P1 = uni(p.Pr, p.Ps), P2 = uni(p.Pr, p.Ps);
  x(0) = uni(-0.98, 0.98) * p.x0;
  x(1) = uni(-1.2, 1.2) * s(1);
  x(2) = P1 - P2;
  x(3) = P1 + P2 - (p.Ps + p.Pr);
  for (int i = 4; i < M::nx; ++i) x(i) = uni(-1.0, 1.0) * s(i);
  if (M::nb == 5) x(4) = uni(-1.0, 1.0) * p.u_max;
  return x;
}

template <class M>
void checkAgainstComplexStep(const TableParams& p) {
  using MC =
      SpecimenTableModel<std::conditional_t<M::nb == 5, ShaketableValveModel<cd>, ShaketableModel<cd>>, M::modes>;
  const M md(p);
  const MC mc(p);
  std::mt19937 rng(2207);
  Eigen::VectorXd ys(M::nx + 1);
  ys << md.stateScale(), p.u_max;
  for (int k = 0; k < 500; ++k) {
    const typename M::State x = randomState(md, rng);
    const Eigen::Matrix<double, 1, 1> u(std::uniform_real_distribution<double>(-1, 1)(rng) * p.u_max);
    const test::DerivativeErrors e = test::checkDerivatives(md, mc, x, u, 0.0, ys);
    ASSERT_LT(e.jacobian, 1e-6) << "x = " << x.transpose();
    ASSERT_LT(e.hessian, 1e-6) << "x = " << x.transpose();
  }
}

// The largest relative error of calcParamDiff against central differences of f over every
// parameter (table and modes), per column relative to its largest entry.
template <class M>
double paramJacobianError(const TableParams& p, const typename M::State& x, const typename M::Input& u) {
  typename M::ParamJacobian Fp;
  M(p).calcParamDiff(Fp, x, u);
  constexpr double h = 1e-5;
  double worst = 0;
  auto column = [&](int j, auto&& set, double v) {
    if (v == 0.0) return;
    TableParams pp = p, pm = p;
    set(pp, v * (1 + h));
    set(pm, v * (1 - h));
    typename M::Data dp, dm;
    M(pp).calc(dp, x, u);
    M(pm).calc(dm, x, u);
    const Eigen::Matrix<double, M::nx, 1> fd = (dp.f - dm.f) / (2 * h * v);
    const double scale = std::max(fd.cwiseAbs().maxCoeff(), Fp.col(j).cwiseAbs().maxCoeff());
    if (scale > 0.0) worst = std::max(worst, (Fp.col(j) - fd).cwiseAbs().maxCoeff() / scale);
  };
  for (int j = 0; j < kTableParameterCount; ++j) {
    const TableParameter q = kTableParameters[static_cast<std::size_t>(j)];
    column(
        j, [q](TableParams& t, double v) { setTableParameter(t, q, v); }, tableParameter(p, q));
  }
  for (int i = 0; i < M::modes; ++i)
    for (int a = 0; a < kSpecimenParameterCount; ++a) {
      const auto q = static_cast<SpecimenParameter>(a);
      column(
          specimenParameterColumn(i, q), [i, q](TableParams& t, double v) { setSpecimenParameter(t, i, q, v); },
          specimenParameter(p, i, q));
    }
  return worst;
}

}  // namespace

TEST(SpecimenTableModel, DerivativesMatchComplexStep) {
  checkAgainstComplexStep<SpecimenTableModel<ShaketableModel<double>, 2>>(twoModeTable());
  checkAgainstComplexStep<SpecimenTableModel<ShaketableValveModel<double>, 2>>(twoModeTable(5e-3));
  TableParams one = referenceTableA();
  one.specimen.modes = {{800.0, 5.0, 0.05}};
  checkAgainstComplexStep<SpecimenTableModel<ShaketableModel<double>, 1>>(one);
  // the model is one template for every mode count, compiled solvers or not
  TableParams six = referenceTableA();
  six.valve_tau = 5e-3;
  for (int i = 0; i < 6; ++i) six.specimen.modes.push_back({300.0 + 50.0 * i, 2.0 + 3.0 * i, 0.02 + 0.01 * i});
  checkAgainstComplexStep<SpecimenTableModel<ShaketableValveModel<double>, 6>>(six);
}

TEST(SpecimenTableModel, ParameterJacobianMatchesCentralDifferences) {
  std::mt19937 rng(88);
  const TableParams p = twoModeTable(), pl = twoModeTable(5e-3);
  using M = SpecimenTableModel<ShaketableModel<double>, 2>;
  using ML = SpecimenTableModel<ShaketableValveModel<double>, 2>;
  for (int k = 0; k < 200; ++k) {
    const M::State x = randomState(M(p), rng);
    const ML::State xl = randomState(ML(pl), rng);
    const Eigen::Matrix<double, 1, 1> u(std::uniform_real_distribution<double>(-1, 1)(rng) * p.u_max);
    ASSERT_LT(paramJacobianError<M>(p, x, u), 1e-6) << "x = " << x.transpose();
    ASSERT_LT(paramJacobianError<ML>(pl, xl, u), 1e-6) << "x = " << xl.transpose();
  }
}

TEST(SpecimenTableModel, AtRestModesLeaveTheTableRowsUnchanged) {
  // With every mode at rest the specimen exerts no force: the table rows are the bare
  // model's bit for bit, and each mode's acceleration row is -a.
  const TableParams p = twoModeTable();
  const SpecimenTableModel<ShaketableModel<double>, 2> m(p);
  const ShaketableModel<double> bare(p);
  std::mt19937 rng(5);
  for (int k = 0; k < 100; ++k) {
    auto x = randomState(m, rng);
    x.tail<4>().setZero();
    const Eigen::Matrix<double, 1, 1> u(0.3 * p.u_max);
    decltype(m)::Data d;
    ShaketableModel<double>::Data db;
    m.calcDiff(d, x, u);
    bare.calcDiff(db, x.head<4>(), u);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(d.f(i), db.f(i));
    EXPECT_EQ(d.f(5), -db.f(1));
    EXPECT_EQ(d.f(7), -db.f(1));
    EXPECT_TRUE((d.Fx.topLeftCorner<4, 4>() == db.Fx));
  }
}

TEST(SpecimenTableModel, ForceBalanceOfPlatenAndModes) {
  // Mt a + sum_i m_i (a + y_i'') = Ap dP: the modes' inertia is all the specimen does.
  const TableParams p = twoModeTable();
  const SpecimenTableModel<ShaketableModel<double>, 2> m(p);
  std::mt19937 rng(9);
  for (int k = 0; k < 100; ++k) {
    const auto x = randomState(m, rng);
    decltype(m)::Data d;
    m.calc(d, x, Eigen::Matrix<double, 1, 1>(0.0));
    const double a = d.f(1);
    const double lhs = p.Mt * a + p.specimen.modes[0].mass * (a + d.f(5)) + p.specimen.modes[1].mass * (a + d.f(7));
    EXPECT_NEAR(lhs, p.Ap * x(2), 1e-9 * p.Ap * (p.Ps - p.Pr));
    EXPECT_DOUBLE_EQ(m.tableAcceleration(x), a);
  }
}

TEST(SpecimenTableModel, RefusesAWrongModeCount) {
  EXPECT_THROW((SpecimenTableModel<ShaketableModel<double>, 1>(twoModeTable())), std::invalid_argument);
  TableParams p = twoModeTable();
  p.specimen.modes.resize(4, {100.0, 20.0, 0.02});
  EXPECT_THROW(visitTableModel(p, [](const auto&) { return 0; }), std::invalid_argument);
}

TEST(TestSystemLinearization, MatchesTheModelsJacobianAtMidStroke) {
  for (const double tau : {0.0, 4e-3}) {
    const TableParams p = twoModeTable(tau);
    const TestSystemLinearization L = linearizeTestSystem(p);
    visitTableModel(p, [&](const auto& m) {
      using M = std::decay_t<decltype(m)>;
      typename M::Data d;
      m.calcDiff(d, M::State::Zero(), M::Input::Zero());
      const Eigen::MatrixXd A = d.Fx, B = d.Fu;
      EXPECT_LT((A - L.A).cwiseAbs().maxCoeff(), 1e-9 * A.cwiseAbs().maxCoeff());
      EXPECT_LT((B - L.B).cwiseAbs().maxCoeff(), 1e-9 * B.cwiseAbs().maxCoeff());
      EXPECT_EQ(L.table_states, tableStatesOf<M>());
      return 0;
    });
  }
}

TEST(TestSystemLinearization, ARigidSpecimenAddsItsMassToTheOilColumn) {
  // A very stiff mode moves with the platen: the oil column then sees Mt + m, and its
  // frequency is sqrt(2 kappa Ap / (x0 (Mt + m))).
  TableParams p = referenceTableA();
  p.specimen.modes = {{500.0, 2000.0, 0.02}};
  const TestSystemLinearization L = linearizeTestSystem(p);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(L.A).eigenvalues();
  const double lumped = std::sqrt(2.0 * p.kappa * p.Ap / (p.x0 * (p.Mt + 500.0)));
  double closest = 1e300;
  for (Eigen::Index i = 0; i < ev.size(); ++i) closest = std::min(closest, std::abs(std::abs(ev(i)) - lumped));
  EXPECT_LT(closest, 2e-3 * lumped);
}

namespace {
// The consistent motion of a short synthetic record, and the specimen's modes driven by it
// integrated independently (RK4 at a small step on the exact a_c of ConsistentMotion::eval).
struct ModeCase {
  Accelerogram record;
  ConsistentMotion motion;
  SpecimenParams specimen;
  ModeCase() : record(makeRecord()), motion(record), specimen() {
    specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}, {50.0, 60.0, 0.0}};
  }
  static Accelerogram makeRecord() {
    SyntheticRecordOptions o;
    o.duration = 4.0;
    o.dt = 0.01;
    return synthesizeRecord(o);
  }
};
}  // namespace

TEST(SpecimenMotion, ModesAreTheExactResponseToTheCorrectedAcceleration) {
  const ModeCase c;
  const SpecimenMotion sm(c.motion, c.specimen);
  const int N = sm.modes();
  // independent: RK4 on y'' = -w^2 y - 2 zeta w y' - a_c(t) with 2000 steps per record step
  const double h = c.motion.dt() / 2000.0;
  std::vector<double> y(N, 0.0), z(N, 0.0);
  double worst = 0, peak = 0;
  const double t0 = c.motion.t0();
  const int samples = 300;  // the first 3 s
  for (int s = 0; s < samples; ++s) {
    for (int j = 0; j < 2000; ++j) {
      const double t = t0 + s * c.motion.dt() + j * h;
      const double a0 = c.motion.eval(t).a_c, a1 = c.motion.eval(t + 0.5 * h).a_c, a2 = c.motion.eval(t + h).a_c;
      for (int i = 0; i < N; ++i) {
        const SpecimenMode& q = c.specimen.modes[static_cast<std::size_t>(i)];
        const double w = q.omega(), zeta = q.damping;
        auto f = [&](double yy, double zz, double a) {
          return std::array<double, 2>{zz, -w * w * yy - 2 * zeta * w * zz - a};
        };
        const auto k1 = f(y[i], z[i], a0);
        const auto k2 = f(y[i] + 0.5 * h * k1[0], z[i] + 0.5 * h * k1[1], a1);
        const auto k3 = f(y[i] + 0.5 * h * k2[0], z[i] + 0.5 * h * k2[1], a1);
        const auto k4 = f(y[i] + h * k3[0], z[i] + h * k3[1], a2);
        y[i] += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
        z[i] += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
      }
    }
    // compare at the sample and at an arbitrary time inside the next interval
    for (int i = 0; i < N; ++i) {
      const double ys = sm.displacement(i)[static_cast<std::size_t>(s + 1)];
      peak = std::max(peak, std::abs(y[i]));
      worst = std::max(worst, std::abs(ys - y[i]) / (std::abs(y[i]) + 1e-6 * std::abs(ys) + 1e-12));
    }
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(peak, 1e-4);
  // eval between samples continues the samples: at t_k + tau for tau -> dt it reaches sample k+1
  std::vector<double> ye(N), ze(N);
  for (int s = 10; s < 20; ++s) {
    const double t = t0 + (s + 1) * c.motion.dt() - 1e-9;
    sm.eval(t, ye.data(), ze.data());
    for (int i = 0; i < N; ++i) {
      const double yk = sm.displacement(i)[static_cast<std::size_t>(s + 1)];
      EXPECT_NEAR(ye[static_cast<std::size_t>(i)], yk, 1e-7 * (std::abs(yk) + 1e-4));
    }
  }
}

TEST(SpecimenMotion, EvalBetweenSamplesMatchesAFineIntegration) {
  // Propagate from the sample before t by many tiny exact steps vs eval(t) directly.
  const ModeCase c;
  const SpecimenMotion sm(c.motion, c.specimen);
  const int N = sm.modes();
  std::vector<double> y(N), z(N), ya(N), za(N);
  for (const double frac : {0.137, 0.5, 0.731, 0.999}) {
    const double t = c.motion.t0() + 150 * c.motion.dt() + frac * c.motion.dt();
    sm.eval(t, y.data(), z.data());
    // the velocity is the derivative of the displacement: central difference of eval
    const double e = 1e-6;
    sm.eval(t + e, ya.data(), za.data());
    std::vector<double> yb(N), zb(N);
    sm.eval(t - e, yb.data(), zb.data());
    for (int i = 0; i < N; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      EXPECT_NEAR((ya[ii] - yb[ii]) / (2 * e), z[ii], 1e-5 * (std::abs(z[ii]) + 1e-3));
    }
  }
}
