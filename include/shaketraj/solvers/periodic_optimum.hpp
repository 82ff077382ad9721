#pragma once
/// \file periodic_optimum.hpp
/// The *periodic optimum* of a tracking problem over one period T (docs/problems.md): start
/// and end optimised jointly under x(T) = x(0),
///
///   min_{x0, u} 1/2 int_0^T ||x - x_d||_Q^2 + ||u - u_d||_R^2 dt   s.t. x' = f(x, u, t),
///                                                                     x(0) = x(T) = x0,
/// (plus the problem's constraints, by PRONTO's barrier), for any DynamicsModel.
///
/// The terminal term. On a periodic trajectory the end is the next period's start: the
/// cost of the repeating motion is the running cost per period, and the terminal term of
/// the fixed-start problem (a cost-to-go surrogate, 1/2 ||x(T) - x_d(T)||_P1^2) would
/// only weight the one instant where the cycle happens to be cut, making the optimum
/// depend on that phase. So the periodic optimum has **no terminal term**: its objective
/// is the running cost alone. The fixed point of the period map (periodic_fixed_point.hpp)
/// keeps it; compare the two on the running cost (PeriodicOptimumSummary reports both).
///
/// Optimality conditions (Pontryagin, x(0) and x(T) tied by a multiplier nu):
/// the state and co-state equations, x(T) = x(0) and lambda(T) = lambda(0) (= nu).
/// The method: each PRONTO solve is the fixed-start problem with x(0) = x0 and a terminal
/// term 1/2 ||x(T) - c||_W^2 (W = problem.P1, which must be positive definite; target c).
/// Its solution satisfies every optimality condition but the two at the ends, and
/// lambda(T) = W (x(T) - c), lambda(0) = PRONTO's co-state at t = 0 (Solution::sensitivity). The
/// ends are met by Newton on the 2 nx unknowns (x0, c):
///
///   g(x0, c) = [ x(T) - x0 ;  W (x(T) - c) - lambda(0) ] = 0.
///
/// Its Jacobian is exact, from the second-order LQ problem at each optimum (the
/// sensitivities of the optimal solution, Solution::sensitivity, as d pi/d x0 of the fixed
/// point): with Phi the state transition of the closed loop dx' = (A - B K) dx and the
/// Gramian G = int_0^T Phi(T, t) B R2^-1 B' Phi(T, t)' dt (R2 the LQ input Hessian, K = K_o),
///   d x(T)/d x0 = Phi,  d x(T)/d c = G W,  d lambda(0)/d x0 = P(0),  d lambda(0)/d c = -Phi' W
/// (a terminal-target move dc is a terminal co-state change -W dc, which reaches t by
/// Phi(T, t)' and the input through -R2^-1 B'). Steps and residuals are in the model's state scale s:
/// periodicity ||(x(T) - x0) ./ s||_2, stationarity ||s .* (lambda(T) - lambda(0))||_2
/// relative to the objective.
///
/// The start: problem.x0 and the problem's own terminal target (x_d(T) unless set), i.e.
/// the first solve is the fixed-start problem itself; from the fixed point of pi (where
/// x(T) = x0 already) Newton needs a few steps.

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/pronto.hpp"

namespace shaketraj {

/// The periodic optimum's own settings (PeriodicOptimumOptions adds PRONTO's settings and
/// the progress; PeriodicSolveOptions holds these beside its one PRONTO set).
struct PeriodicOptimumSettings {
  double tolerance = 1e-8;  ///< stop when ||(x(T) - x0) ./ state scale||_2 is below this [-] ...
  /// ... and ||s .* (lambda(T) - lambda(0))||_2 / |objective| below this: the relative cost
  /// change per unit scaled move of the joint start and end [-].
  double stationarity_tolerance = 1e-6;
  int max_iterations = 30;  ///< PRONTO solves (Newton iterations) at most
  /// Largest Newton step on (x0, c) in scaled units; longer steps are shortened [-].
  double max_newton_step = 0.5;
  bool warm_start = true;  ///< seed each PRONTO solve with the previous solution
};

/// Settings of the periodic optimum.
struct PeriodicOptimumOptions : PeriodicOptimumSettings {
  /// PRONTO for each solve (back end and settings): the fixed point's defaults (tight: the
  /// ends must be resolved far below `tolerance`).
  ProntoSolverOptions pronto = FixedPointOptions::defaultPronto();
  /// One line per PRONTO solve (PRONTO's own lines: pronto.driver.progress).
  ProgressFn progress;
};

/// One Newton iteration (one PRONTO solve).
struct PeriodicOptimumIteration {
  int index = 0;              ///< 0 for the first (x0, c)
  Eigen::VectorXd x0;         ///< start [SI]
  Eigen::VectorXd target;     ///< terminal target c of the solve [SI]
  Eigen::VectorXd xT;         ///< x(T) [SI]
  double periodicity = 0.0;   ///< ||(x(T) - x0) ./ s||_2 [-]
  double stationarity = 0.0;  ///< ||s .* (lambda(T) - lambda(0))||_2 / |objective| [-]
  double step = 0.0;          ///< ||d(x0, c) ./ s||_2 of the update that followed [-]
  double objective = 0.0;     ///< running cost of the period (no terminal term, no barrier)
  int pronto_iterations = 0;  ///< PRONTO iterations of this solve
  double time_s = 0.0;        ///< wall time (PRONTO + linearisation)
};

/// Why the periodic optimum stopped.
enum class PeriodicOptimumStatus {
  Converged,
  MaxIterations,
  SolverFailed,         ///< a PRONTO solve did not converge
  LinearisationFailed,  ///< no LQ problem at the optimum, or its integration failed
  SingularJacobian,
  InvalidProblem,  ///< e.g. P1 not positive definite
};
const char* toString(PeriodicOptimumStatus s);

/// Why the periodic optimum stopped, and how it got there.
struct PeriodicOptimumSummary {
  PeriodicOptimumStatus status = PeriodicOptimumStatus::MaxIterations;
  std::string message;
  std::vector<PeriodicOptimumIteration> iterations;
  double periodicity = 0.0;   ///< final ||(x(T) - x0) ./ s||_2 [-]
  double stationarity = 0.0;  ///< final ||s .* (lambda(T) - lambda(0))||_2 / |objective| [-]
  double objective = 0.0;     ///< final running cost (the periodic optimum's objective)
  double time_s = 0.0;
  int pronto_iterations = 0;  ///< in all

  /// The status is Converged.
  bool converged() const { return status == PeriodicOptimumStatus::Converged; }
  std::string briefReport() const;
  std::string fullReport() const;
};

/// The terminal term 1/2 ||xT - problem.terminalTarget()||_P1^2 of `problem` at xT.
template <DynamicsModel Model>
double terminalCost(const TrackingProblem<Model>& problem, const typename Model::State& xT) {
  const typename Model::State e = xT - problem.terminalTarget();
  return 0.5 * e.dot(problem.P1 * e);
}

/// The periodic optimum, its period, and how it was found.
template <DynamicsModel Model>
struct PeriodicOptimumResult {
  typename Model::State x0 = Model::State::Zero();      ///< the periodic start [SI]
  typename Model::State target = Model::State::Zero();  ///< the terminal target c of the last solve [SI]
  Solution<Model> solution;  ///< the period from x0 (x(T) = x0 within the tolerance); its summary.objective includes
                             ///< the auxiliary terminal term, PeriodicOptimumSummary::objective does not
  Solution<Model> first;     ///< the period of the first solve (the fixed-start problem from problem.x0)
  Eigen::MatrixXd jacobian;  ///< d g/d (x0, c) at the last linearisation, SI (empty if none)
  PeriodicOptimumSummary summary;
};

/// Seeks the periodic optimum from problem.x0 and the problem's terminal target, with
/// W = problem.P1 as the auxiliary terminal weight (positive definite).
template <DynamicsModel Model>
PeriodicOptimumResult<Model> solvePeriodicOptimum(const TrackingProblem<Model>& problem,
                                                  const PeriodicOptimumOptions& options = {}) {
  constexpr int NX = Model::nx;
  using State = typename Model::State;
  using MatX = Eigen::Matrix<double, NX, NX>;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  PeriodicOptimumResult<Model> res;
  PeriodicOptimumSummary& sum = res.summary;
  const MatX W = 0.5 * (problem.P1 + problem.P1.transpose());
  const State s = problem.model->stateScale();
  {
    const MatX Ws = s.asDiagonal() * W * s.asDiagonal();
    if (!(Eigen::SelfAdjointEigenSolver<MatX>(Ws).eigenvalues().minCoeff() > 0)) {
      sum.status = PeriodicOptimumStatus::InvalidProblem;
      sum.message = "the terminal weight P1 must be positive definite (it is the auxiliary weight of the ends)";
      return res;
    }
  }
  TrackingProblem<Model> pr = problem;
  State x0 = problem.x0, c = problem.terminalTarget();
  ProntoSolverOptions po = options.pronto;
  po.driver.sensitivity = true;
  Solution<Model> sol;
  for (int k = 0;; ++k) {
    const auto tk = std::chrono::steady_clock::now();
    pr.x0 = x0;
    pr.terminal_target = c;
    const bool warm = options.warm_start && k > 0;
    sol = solvePronto(pr, po, warm ? &sol : nullptr);
    PeriodicOptimumIteration it;
    it.index = k;
    it.x0 = x0;
    it.target = c;
    const State xT = sol.x.back();
    it.xT = xT;
    it.pronto_iterations = sol.summary.pronto ? sol.summary.pronto->iterations : 0;
    sum.pronto_iterations += it.pronto_iterations;
    it.objective = sol.summary.objective - terminalCost(pr, xT);
    const State r1 = xT - x0;
    const State lamT = W * (xT - c);
    const State r2 = lamT - sol.sensitivity.costate0;
    it.periodicity = r1.cwiseQuotient(s).norm();
    it.stationarity = r2.cwiseProduct(s).norm() / std::max(std::abs(it.objective), 1e-300);
    if (k == 0) res.first = sol;
    auto finish = [&](PeriodicOptimumStatus st, std::string msg) {
      it.time_s = since(tk);
      sum.iterations.push_back(it);
      sum.status = st;
      sum.message = std::move(msg);
      sum.periodicity = it.periodicity;
      sum.stationarity = it.stationarity;
      sum.objective = it.objective;
      res.x0 = x0;
      res.target = c;
      res.solution = sol;
    };
    auto report = [&] {
      if (!options.progress) return;
      std::ostringstream o;
      o.precision(10);
      o << "periodic: optimum iter " << k << "  x0 = [";
      for (int i = 0; i < NX; ++i) o << (i ? ", " : "") << x0(i);
      char b[240];
      std::snprintf(b, sizeof b, "]  periodicity %.3e  stationarity %.3e  objective %.10g  pronto %d it  %.2fs",
                    it.periodicity, it.stationarity, it.objective, it.pronto_iterations, it.time_s);
      options.progress(o.str() + b);
    };
    if (!sol.summary.converged()) {
      finish(PeriodicOptimumStatus::SolverFailed,
             std::string("PRONTO did not converge: ") + toString(sol.summary.status) + ": " + sol.summary.message);
      report();
      break;
    }
    if (!sol.sensitivity.available) {
      finish(PeriodicOptimumStatus::LinearisationFailed,
             "the Newton LQ problem at the optimum broke down (no co-state or feedback gain)");
      report();
      break;
    }
    if (it.periodicity < options.tolerance && it.stationarity < options.stationarity_tolerance) {
      finish(PeriodicOptimumStatus::Converged, "x(T) = x(0) and lambda(T) = lambda(0) within the tolerances");
      report();
      break;
    }
    if (k + 1 >= options.max_iterations) {
      finish(PeriodicOptimumStatus::MaxIterations,
             "no periodic optimum within " + std::to_string(options.max_iterations) + " PRONTO solves");
      report();
      break;
    }
    const MatX Phi = sol.sensitivity.transition, G = sol.sensitivity.gramian, P0 = sol.sensitivity.riccati0,
               I = MatX::Identity();
    Eigen::MatrixXd J(2 * NX, 2 * NX);
    J.topLeftCorner(NX, NX) = Phi - I;
    J.topRightCorner(NX, NX) = G * W;
    J.bottomLeftCorner(NX, NX) = W * Phi - P0;
    J.bottomRightCorner(NX, NX) = W * G * W - W + Phi.transpose() * W;
    res.jacobian = J;
    // scaled: unknowns (x0, c) ./ s, residuals (r1 ./ s, r2 .* s)
    Eigen::VectorXd sl(2 * NX), sr(2 * NX);
    sl << s, s;
    sr << s.cwiseInverse(), s;
    const Eigen::MatrixXd Js = sr.asDiagonal() * J * sl.asDiagonal();
    Eigen::VectorXd rs(2 * NX);
    rs << r1.cwiseQuotient(s), r2.cwiseProduct(s);
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(Js);
    if (!lu.isInvertible()) {
      finish(PeriodicOptimumStatus::SingularJacobian, "the Jacobian of the end conditions is singular");
      report();
      break;
    }
    Eigen::VectorXd dz = -lu.solve(rs);
    const double n = dz.norm();
    if (n > options.max_newton_step) dz *= options.max_newton_step / n;
    it.step = dz.norm();
    it.time_s = since(tk);
    sum.iterations.push_back(it);
    report();
    x0 += dz.head(NX).cwiseProduct(s);
    c += dz.tail(NX).cwiseProduct(s);
  }
  sum.time_s = since(t0);
  return res;
}

}  // namespace shaketraj

// Compiled once for the hybrid model, in src/solvers/periodic_hybrid.cpp.
namespace shaketraj {
extern template PeriodicOptimumResult<HybridPressureModel<double>> solvePeriodicOptimum<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const PeriodicOptimumOptions&);
}  // namespace shaketraj
