// Paper Example II (docs/problems.md): the pressure model of eq. 17, the period map, its
// Jacobian from the optimal solution's sensitivities, and the fixed point by Picard and
// Newton.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>

#include "derivative_check.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/problems/hybrid.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"

using namespace shaketraj;

namespace {

HybridProblemSpec exampleSpec() {
  HybridProblemSpec s;
  s.table = referenceTableA();
  return s;  // docs/models.md#table-a: the building and the 2 Hz shaker force are the defaults
}

}  // namespace

TEST(HybridPressureModel, DerivativesMatchComplexStep) {
  const TableParams p = referenceTableA();
  const HybridDesiredMotion motion(p, BuildingParams{}, SineForce{});
  const HybridPressureModel<double> md(p, motion);
  const HybridPressureModel<std::complex<double>> mc(p, motion);
  const Eigen::VectorXd yscale = (Eigen::Vector3d() << md.stateScale(), md.inputScale()).finished();
  // Points on and off the area blend (|u| < delta), over the period.
  const double us[] = {-4e-4, -3e-6, 0.0, 7e-6, 2.5e-4};
  for (double t : {0.0, 0.11, 0.37}) {
    for (double u : us) {
      const Eigen::Vector2d x(3.1e5, -4.2e5);
      const auto e = test::checkDerivatives(md, mc, x, Eigen::Matrix<double, 1, 1>(u), t, yscale);
      EXPECT_LT(e.jacobian, 1e-8) << "t " << t << " u " << u;
      EXPECT_LT(e.hessian, 1e-6) << "t " << t << " u " << u;
    }
  }
}

TEST(HybridPressureModel, IsTheTableRowsAtThePrescribedMotion) {
  const TableParams p = referenceTableA();
  const HybridDesiredMotion motion(p, BuildingParams{}, SineForce{});
  const HybridPressureModel<double> m(p, motion);
  const ShaketableModel<double> table(p);
  const double t = 0.23;
  const auto q = motion(t);
  HybridPressureModel<double>::Data d;
  ShaketableModel<double>::Data td;
  const Eigen::Matrix<double, 1, 1> u(1.2e-4);
  m.calcDiff(d, Eigen::Vector2d(2e5, -1e5), u, t);
  table.calcDiff(td, Eigen::Vector4d(q.x1, q.x2, 2e5, -1e5), u, t);
  EXPECT_EQ(d.f(0), td.f(2));
  EXPECT_EQ(d.f(1), td.f(3));
  EXPECT_EQ(d.Fx(0, 1), td.Fx(2, 3));
  EXPECT_EQ(d.Fu(1), td.Fu(3));
}

TEST(HybridDesiredMotion, SatisfiesTheBuildingAndTableEquations) {
  const TableParams p = referenceTableA();
  const BuildingParams b;
  const SineForce w;
  const HybridDesiredMotion m(p, b, w);
  // Central differences of the analytic curves against eq. 15 and the table force balance.
  const double h = 1e-5;
  for (double t : {0.0, 0.13, 0.31}) {
    const auto q = m(t), qp = m(t + h), qm = m(t - h);
    const double a1 = (qp.x2 - qm.x2) / (2 * h), a2 = (qp.x6 - qm.x6) / (2 * h);
    EXPECT_NEAR((qp.x1 - qm.x1) / (2 * h), q.x2, 1e-8);
    EXPECT_NEAR(a1, q.a1, 1e-6 * std::abs(w.Omega * w.Omega * std::abs(m.floor1Amplitude())));
    // floor 2 of eq. 15
    const double rhs2 = (b.c2 * (q.x2 - q.x6) + b.k2 * (q.x1 - q.x5) + q.w) / b.m2;
    EXPECT_NEAR(a2, rhs2, 1e-6 * std::abs(rhs2) + 1e-9);
    // floor 1 of eq. 15: m1 a1 = -(c1 + c2) x2 + c2 x6 - (k1 + k2) x1 + k2 x5
    const double rhs1 = (-(b.c1 + b.c2) * q.x2 + b.c2 * q.x6 - (b.k1 + b.k2) * q.x1 + b.k2 * q.x5) / b.m1;
    EXPECT_NEAR(q.a1, rhs1, 1e-9 * std::abs(rhs1) + 1e-12);
    // the table force balance with the story's reaction
    EXPECT_NEAR(p.Mt * q.a1, p.Ap * q.dP - b.c2 * (q.x2 - q.x6) - b.k2 * (q.x1 - q.x5), 1e-9 * std::abs(p.Ap * q.dP));
  }
}

namespace {

// The period map's settings for these tests: the library defaults, with the barrier
// started at its last weight (the bounds are far from active on this problem, so the
// continuation stages only cost iterations).
FixedPointOptions testOptions(FixedPointMethod method, ProntoBackend backend = ProntoBackend::Discrete) {
  FixedPointOptions o;
  o.method = method;
  o.pronto.backend = backend;
  o.pronto.driver.barrier.epsilon0 = o.pronto.driver.barrier.epsilon_min;
  return o;
}

}  // namespace

// d pi/d x0 and the optimal cost's gradient and Hessian in x0 (Solution::sensitivity) on
// both back ends against central differences of re-solved optima.
TEST(HybridPeriodic, PeriodMapJacobianMatchesCentralDifferences) {
  using M = HybridPeriodicProblem::Model;
  for (const ProntoBackend backend : {ProntoBackend::Discrete, ProntoBackend::Continuous}) {
    SCOPED_TRACE(toString(backend));
    const HybridPeriodicProblem hp(exampleSpec());
    const auto pr = hp.problem(Eigen::Vector2d(-3.9e4, -770.0));
    FixedPointOptions o = testOptions(FixedPointMethod::Newton, backend);
    o.pronto.driver.sensitivity = true;  // also the co-state and Riccati matrix at 0 of the re-solved optima
    const auto v = evaluatePeriodMap<M>(pr, pr.x0, true, o);
    ASSERT_TRUE(v.converged()) << v.message << "\n" << v.solution.summary.fullReport();
    ASSERT_TRUE(v.solution.sensitivity.newton);
    // Central differences of re-solved optima (cold starts, so each solve is independent).
    const Eigen::Vector2d s = hp.model().stateScale();
    const double rel_step = 1e-3;  // of the pressure scale: above PRONTO's x(T) noise, below the curvature
    Eigen::Matrix2d fd, fd_riccati;
    Eigen::Vector2d fd_costate;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d xp = pr.x0, xm = pr.x0;
      xp(j) += rel_step * s(j);
      xm(j) -= rel_step * s(j);
      const auto vp = evaluatePeriodMap<M>(pr, xp, false, o), vm = evaluatePeriodMap<M>(pr, xm, false, o);
      ASSERT_TRUE(vp.converged() && vm.converged()) << vp.message << vm.message;
      fd.col(j) = (vp.xT - vm.xT) / (2 * rel_step * s(j));
      fd_costate(j) = (vp.solution.summary.pronto->cost - vm.solution.summary.pronto->cost) / (2 * rel_step * s(j));
      ASSERT_TRUE(vp.solution.sensitivity.available && vm.solution.sensitivity.available);
      fd_riccati.col(j) = (vp.solution.sensitivity.costate0 - vm.solution.sensitivity.costate0) / (2 * rel_step * s(j));
    }
    // Envelope theorem: the optimal cost's gradient and Hessian in x0 are the co-state and
    // the Riccati matrix of the LQ problem at t = 0.
    const Eigen::Vector2d lam = v.solution.sensitivity.costate0;
    const Eigen::Matrix2d P0 = v.solution.sensitivity.riccati0;
    const double scaled_lam_err = (lam - fd_costate).cwiseProduct(s).norm() / fd_costate.cwiseProduct(s).norm();
    const Eigen::Matrix2d Ps = s.asDiagonal() * P0 * s.asDiagonal(), Pfd = s.asDiagonal() * fd_riccati * s.asDiagonal();
    const double scaled_P_err = (Ps - Pfd).cwiseAbs().maxCoeff() / Pfd.cwiseAbs().maxCoeff();
    std::printf("costate0 %.6e %.6e vs FD %.6e %.6e (err %.2e); riccati0 err %.2e\n", lam(0), lam(1), fd_costate(0),
                fd_costate(1), scaled_lam_err, scaled_P_err);
    EXPECT_LT(scaled_lam_err, 1e-3);
    EXPECT_LT(scaled_P_err, 1e-2);
    const Eigen::Matrix2d J = v.jacobian;
    const double err = (J - fd).cwiseAbs().maxCoeff() / J.cwiseAbs().maxCoeff();
    std::ostringstream rep;
    rep << "sensitivity\n" << J << "\ncentral differences\n" << fd << "\nmax error / max |J| = " << err;
    RecordProperty(std::string("jacobian_") + toString(backend), rep.str());
    std::printf("%s\n", rep.str().c_str());
    EXPECT_LT(err, 1e-3);
    // sP is barely controllable: its entry is the open-loop decay over the period, a
    // contraction; the dP error is regulated away well within the period.
    EXPECT_GT(J(1, 1), 0.0);
    EXPECT_LT(J(1, 1), 1.0);
    EXPECT_LT(std::abs(J(0, 0)), 1e-2 * std::abs(J(1, 1)));
  }
}

TEST(HybridPeriodic, PicardAndNewtonReachTheSameFixedPoint) {
  const HybridPeriodicProblem hp(exampleSpec());
  const auto pr = hp.problem(Eigen::Vector2d(2.0e5, 0.0));  // the paper's first start, in Pa
  const auto newton = solvePeriodicFixedPoint(pr, testOptions(FixedPointMethod::Newton));
  const auto picard = solvePeriodicFixedPoint(pr, testOptions(FixedPointMethod::Picard));
  RecordProperty("newton", newton.summary.fullReport());
  RecordProperty("picard", picard.summary.fullReport());
  std::printf("%s\n%s\n", newton.summary.fullReport().c_str(), picard.summary.fullReport().c_str());
  ASSERT_TRUE(newton.summary.converged()) << newton.summary.fullReport();
  ASSERT_TRUE(picard.summary.converged()) << picard.summary.fullReport();
  EXPECT_LT(newton.summary.residual, 1e-8);
  EXPECT_LT(picard.summary.residual, 1e-8);
  // the same periodic start, to 1e-6 relative
  EXPECT_LT((newton.x0 - picard.x0).norm(), 1e-6 * newton.x0.norm())
      << newton.x0.transpose() << " vs " << picard.x0.transpose();
  // the converged period is periodic: x(T) = x(0)
  const Eigen::Vector2d s = hp.model().stateScale();
  EXPECT_LT((newton.solution.x.back() - newton.solution.x.front()).cwiseQuotient(s).norm(), 1e-8);
  // Newton: quadratic, so fewer evaluations; the first step already takes off >= 5 orders.
  EXPECT_LT(newton.summary.iterations.size(), picard.summary.iterations.size());
  const auto& ni = newton.summary.iterations;
  ASSERT_GE(ni.size(), 2u);
  EXPECT_LT(ni[1].residual, 1e2 * ni[0].residual * ni[0].residual);
  // Picard: linear, at the rate the sensitivities predict (the spectral radius of d pi/d x0)
  ASSERT_FALSE(newton.jacobian.size() == 0);
  const double rho = Eigen::EigenSolver<Eigen::MatrixXd>(newton.jacobian).eigenvalues().cwiseAbs().maxCoeff();
  const auto& pi = picard.summary.iterations;
  ASSERT_GE(pi.size(), 4u);
  const double observed = pi[pi.size() - 2].residual / pi[pi.size() - 3].residual;
  std::printf("spectral radius of d pi/d x0 %.4g, observed Picard contraction %.4g\n", rho, observed);
  EXPECT_GT(observed, 0.5 * rho);
  EXPECT_LT(observed, 2.0 * rho);
}

// The valve's flow against the desired motion's (problems/hybrid.hpp, ValveFlowDemand): the
// closed-form shortfall against a quadrature of Ap v(t) - Q over a half period, and the
// sweep's verdicts on data/hybrid.yaml's set-up: within the valve at 2 Hz and at 3.42 Hz
// (where the spool reaches u_max and the period converges), beyond it near the building's
// resonance (3.62 Hz: a peak velocity of 1.58 m/s against 1.04), where nothing is solved.
TEST(HybridPeriodic, AMotionBeyondTheValvesFlowIsNotSolved) {
  const double f_edge = 3.42359063, f_beyond = 3.622894657;
  for (const double f : {2.0, f_edge, f_beyond}) {
    HybridProblemSpec s = exampleSpec();
    s.excitation.Omega = 2.0 * M_PI * f;
    const ValveFlowDemand d = hybridFlowDemand(s);
    const HybridDesiredMotion m(s.table, s.building, s.excitation);
    const double V = s.excitation.Omega * std::abs(m.floor1Amplitude()), Ap = s.table.Ap;
    ASSERT_NEAR(d.peak_velocity, V, 1e-12 * V);
    const int n = 200000;
    double q = 0;
    for (int i = 0; i < n; ++i) {
      const double th = M_PI * (i + 0.5) / n;
      q += std::max(0.0, Ap * (V * std::sin(th) - d.valve_velocity)) * (M_PI / n) / s.excitation.Omega;
    }
    std::printf("%.4g Hz: %s\n", f, d.report().c_str());
    EXPECT_NEAR(d.shortfall, q, 1e-6 * q + 1e-15) << f;
    EXPECT_EQ(d.exceeded(), f == f_beyond) << f;
  }
  PeriodicSolveOptions o;
  o.initial << 2.0e5, 0.0;
  const PeriodicSweepPoint beyond = solvePeriodicAt(exampleSpec(), f_beyond, o);
  EXPECT_EQ(beyond.status, "flow");
  EXPECT_EQ(beyond.pronto_solves, 0);
  const PeriodicSweepPoint edge = solvePeriodicAt(exampleSpec(), f_edge, o);
  EXPECT_TRUE(edge.converged()) << edge.status;
  EXPECT_GT(edge.max_abs_u, 0.99 * exampleSpec().u_max);
}
