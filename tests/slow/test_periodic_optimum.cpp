// The periodic optimum of paper Example II (eq. 17, docs/problems.md): the end sensitivities its
// Newton step uses against central differences of re-solved optima, and the optimum
// against the Ipopt transcription with x(0) free and x(T) = x(0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "shaketraj/problems/hybrid.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/periodic_optimum.hpp"
#include "shaketraj/solvers/transcription.hpp"

using namespace shaketraj;
using M = HybridPeriodicProblem::Model;

namespace {

HybridProblemSpec exampleSpec() {
  HybridProblemSpec s;
  s.table = referenceTableA();
  return s;  // docs/models.md#table-a: the building and the 2 Hz shaker force are the defaults
}

// The fixed-point tests' PRONTO settings on `backend`: the barrier started at its last
// weight (the bounds are far from active on this problem), the sensitivities computed.
ProntoSolverOptions testPronto(ProntoBackend backend) {
  ProntoSolverOptions o = FixedPointOptions::defaultPronto();
  o.backend = backend;
  o.driver.barrier.epsilon0 = o.driver.barrier.epsilon_min;
  o.driver.sensitivity = true;
  return o;
}

// Near the fixed point of pi for data/hybrid.yaml (docs/hybrid.md) [Pa].
const Eigen::Vector2d kNearFixedPoint(-3.9e4, -770.0);

}  // namespace

// The sensitivities of an optimum to its terminal data, on both back ends: d x(T)/d c = G W
// and d lambda(0)/d c = -Phi' W against central differences of re-solved optima.
TEST(PeriodicOptimum, EndSensitivitiesMatchCentralDifferences) {
  for (const ProntoBackend backend : {ProntoBackend::Discrete, ProntoBackend::Continuous}) {
    SCOPED_TRACE(toString(backend));
    const HybridPeriodicProblem hp(exampleSpec());
    auto pr = hp.problem(kNearFixedPoint);
    const Eigen::Vector2d s = hp.model().stateScale();
    // a terminal target away from x_d(T), so that the terminal co-state is not small
    const Eigen::Vector2d c0 = pr.terminalTarget() + Eigen::Vector2d(2e-3, -1e-3).cwiseProduct(s);
    pr.terminal_target = c0;
    const ProntoSolverOptions po = testPronto(backend);
    const auto sol = solvePronto(pr, po);
    ASSERT_TRUE(sol.summary.converged()) << sol.summary.fullReport();
    ASSERT_TRUE(sol.sensitivity.available && sol.sensitivity.newton);
    const Eigen::Matrix2d Phi = sol.sensitivity.transition, G = sol.sensitivity.gramian;
    const Eigen::Matrix2d W = pr.P1;
    // Central differences in the terminal target c (cold starts: each solve independent).
    const double rel_step = 1e-3;  // of the pressure scale, as the period-map test
    Eigen::Matrix2d fd_xT, fd_lam0;
    for (int j = 0; j < 2; ++j) {
      auto pp = pr, pm = pr;
      (*pp.terminal_target)(j) += rel_step * s(j);
      (*pm.terminal_target)(j) -= rel_step * s(j);
      const auto sp = solvePronto(pp, po), sm = solvePronto(pm, po);
      ASSERT_TRUE(sp.summary.converged() && sm.summary.converged());
      ASSERT_TRUE(sp.sensitivity.available && sm.sensitivity.available);
      fd_xT.col(j) = (sp.x.back() - sm.x.back()) / (2 * rel_step * s(j));
      fd_lam0.col(j) = (sp.sensitivity.costate0 - sm.sensitivity.costate0) / (2 * rel_step * s(j));
    }
    // compared in scaled units (pressures in the state scale, co-states times it)
    const Eigen::Matrix2d S = s.asDiagonal(), Si = s.cwiseInverse().asDiagonal();
    const Eigen::Matrix2d dxT = Si * G * W * S, dxT_fd = Si * fd_xT * S;
    const Eigen::Matrix2d dlam = S * (-Phi.transpose() * W) * S, dlam_fd = S * fd_lam0 * S;
    const double xT_err = (dxT - dxT_fd).cwiseAbs().maxCoeff() / dxT_fd.cwiseAbs().maxCoeff();
    const double lam_err = (dlam - dlam_fd).cwiseAbs().maxCoeff() / dlam_fd.cwiseAbs().maxCoeff();
    std::ostringstream rep;
    rep << toString(backend) << ": d x(T)/d c (scaled): G W\n"
        << dxT << "\ncentral differences\n"
        << dxT_fd << "\nerror " << xT_err << "\nd lambda(0)/d c (scaled): -Phi' W\n"
        << dlam << "\ncentral differences\n"
        << dlam_fd << "\nerror " << lam_err;
    RecordProperty(std::string("end_sensitivities_") + toString(backend), rep.str());
    std::printf("%s\n", rep.str().c_str());
    EXPECT_LT(xT_err, 1e-3);
    EXPECT_LT(lam_err, 1e-3);
    // G is a Gramian: symmetric positive semidefinite
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Si * G * Si).eigenvalues().minCoeff(), -1e-12);
  }
}

TEST(PeriodicOptimum, AgreesWithTheIpoptTranscriptionAndDiffersFromTheFixedPoint) {
  const HybridPeriodicProblem hp(exampleSpec());
  const auto pr = hp.problem(kNearFixedPoint);
  const Eigen::Vector2d s = hp.model().stateScale();

  // against Ipopt: PRONTO on the continuous back end, as exact as the transcription
  PeriodicOptimumOptions o;
  o.pronto = testPronto(ProntoBackend::Continuous);
  const auto opt = solvePeriodicOptimum(pr, o);
  RecordProperty("optimum", opt.summary.fullReport());
  std::printf("%s\n", opt.summary.fullReport().c_str());
  ASSERT_TRUE(opt.summary.converged()) << opt.summary.fullReport();
  EXPECT_LT(opt.summary.periodicity, 1e-8);
  EXPECT_LT((opt.solution.x.back() - opt.solution.x.front()).cwiseQuotient(s).norm(), 1e-8);
  EXPECT_LE(opt.summary.iterations.size(), 8u);  // Newton: a few steps
  const auto& its = opt.summary.iterations;
  ASSERT_GE(its.size(), 3u);
  // the exact Jacobian: each step takes the end conditions down by orders
  EXPECT_LT(its[1].stationarity, 1e-3 * its[0].stationarity);
  EXPECT_LT(its[2].stationarity, 1e-2 * its[1].stationarity);

  // Ipopt, Hermite–Simpson on 1 ms intervals: x(0) free, x(T) = x(0), no terminal term.
  auto prp = pr;
  prp.P1.setZero();
  TranscriptionOptions to;
  to.periodic = true;
  to.grid_dt = 1e-3;
  const auto ip = solveByTranscription(prp, to);
  ASSERT_TRUE(ip.summary.converged()) << ip.summary.message;
  const Eigen::Vector2d x0_ip = ip.x.front();
  EXPECT_LT((ip.x.back() - x0_ip).cwiseQuotient(s).norm(), 1e-8);
  const double dJ = std::abs(opt.summary.objective - ip.summary.objective) / ip.summary.objective;
  const double dx0 = (opt.x0 - x0_ip).cwiseQuotient(s).norm();
  std::printf(
      "periodic optimum: PRONTO x0 [%.6f, %.6f] Pa objective %.10e (%.2f s); Ipopt x0 [%.6f, %.6f] Pa objective "
      "%.10e (%d iterations, %.2f s)\nrelative objective difference %.3e, ||dx0 ./ s|| %.3e\n",
      opt.x0(0), opt.x0(1), opt.summary.objective, opt.summary.time_s, x0_ip(0), x0_ip(1), ip.summary.objective,
      ip.summary.ipopt->iterations, ip.summary.time_s, dJ, dx0);
  // Measured: 1e-10 both (the bounds are inactive, so barrier and hard bounds agree).
  EXPECT_LT(dJ, 1e-6);   // the issue asks for 1e-3
  EXPECT_LT(dx0, 1e-8);  // of the pressure scale (Ps - Pr): 0.2 Pa; the fixed point is 1.9e-3 away

  // The auxiliary end weight W only parametrises the ends: another one, the same optimum.
  auto pr10 = pr;
  pr10.P1 *= 10.0;
  const auto opt10 = solvePeriodicOptimum(pr10, o);
  ASSERT_TRUE(opt10.summary.converged()) << opt10.summary.fullReport();
  EXPECT_LT((opt10.x0 - opt.x0).cwiseQuotient(s).norm(), 1e-8) << opt10.x0.transpose();
  EXPECT_LT(std::abs(opt10.summary.objective - opt.summary.objective), 1e-9 * opt.summary.objective);

  // The fixed point of pi is periodic too, so feasible here: its running cost is no lower.
  FixedPointOptions fo;
  fo.pronto = testPronto(ProntoBackend::Continuous);
  const auto fp = solvePeriodicFixedPoint(pr, fo);
  ASSERT_TRUE(fp.summary.converged()) << fp.summary.fullReport();
  const double fp_running = fp.solution.summary.objective - terminalCost(pr, Eigen::Vector2d(fp.solution.x.back()));
  std::printf("fixed point x0 [%.6f, %.6f] Pa, objective %.10e (running %.10e, %.2f s); optimum %.10e\n", fp.x0(0),
              fp.x0(1), fp.solution.summary.objective, fp_running, fp.summary.time_s, opt.summary.objective);
  EXPECT_LE(opt.summary.objective, fp_running * (1 + 1e-9));
  EXPECT_GT((opt.x0 - fp.x0).cwiseQuotient(s).norm(), 10 * o.tolerance) << "a different problem, a different start";
}
