#pragma once
/// \file periodic_fixed_point.hpp
/// Periodic optimal trajectories of a tracking problem over one period T (paper §VI.D,
/// docs/problems.md), for any model satisfying the DynamicsModel concept:
///
///  - the period map pi: x0 -> x(T), where x(.) is the optimal trajectory of the problem
///    with x(0) = x0 (free end, terminal weight P1), and its Jacobian d pi / d x0;
///  - the fixed point pi(x0) = x0, by the paper's plain (Picard) iteration x0 <- pi(x0) or
///    by Newton on pi(x0) - x0 (solvePeriodicFixedPoint);
/// The periodic optimum (start and end optimised jointly under x(T) = x(0)) is a different
/// problem (docs/problems.md): periodic_optimum.hpp.
///
/// d pi / d x0 comes from the sensitivities of the *optimal* solution, not from finite
/// differences: perturbing x0 by dx0 moves the optimum, to first order, along the solution
/// of the second-order LQ problem at the optimum, dx' = (A - B K_o(t)) dx with K_o the LQ
/// feedback of PRONTO's Newton sweep there, so d pi / d x0 is the state-transition matrix
/// Phi(T, 0) of that closed loop (Solution::sensitivity, from either PRONTO back end: the
/// exact product of the discrete closed-loop steps, or CVODES along the continuous one).
///
/// Residuals and steps are measured in the model's state scale: ||(pi(x0) - x0) ./ s||_2.

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/solvers/pronto.hpp"

namespace shaketraj {

/// How the fixed point of the period map is sought.
enum class FixedPointMethod {
  Picard,  ///< x0 <- pi(x0) (the paper's iteration; linear, rate = spectral radius of d pi/d x0)
  Newton,  ///< x0 <- x0 - (d pi/d x0 - I)^-1 (pi(x0) - x0) (quadratic)
};
const char* toString(FixedPointMethod m);

/// The discrete step of the period map [s]. The cost of Example II is flat in dP(T), so
/// the fixed point's dP0 needs a fine step (docs/performance.md, Example II): 2.3e-3
/// relative off the CVODES value at 0.25 ms, 13 % at 1 ms.
inline constexpr double kPeriodicDiscreteStep = 2.5e-4;

/// The fixed-point iteration's own settings (FixedPointOptions adds the method, PRONTO's
/// settings and the progress; PeriodicSolveOptions holds these beside its one PRONTO set).
struct FixedPointSettings {
  double tolerance = 1e-8;   ///< stop when ||(pi(x0) - x0) ./ state scale||_2 is below this [-]
  int max_iterations = 100;  ///< evaluations of the period map at most
  /// Largest Newton step in scaled units; longer steps are shortened to it (a safeguard far
  /// from the fixed point, where the linearisation may not hold) [-].
  double max_newton_step = 0.5;
  bool warm_start = true;  ///< seed each PRONTO solve with the previous period's solution
};

/// Settings of the period map and of the fixed-point iteration.
struct FixedPointOptions : FixedPointSettings {
  FixedPointMethod method = FixedPointMethod::Newton;
  /// PRONTO for each period (back end and settings): defaultPronto().
  ProntoSolverOptions pronto = defaultPronto();
  /// One line per period-map evaluation (PRONTO's own lines: pronto.driver.progress).
  ProgressFn progress;

  /// PRONTO's defaults (the discrete back end, at kPeriodicDiscreteStep) with a relative
  /// stop only, the last Newton step always taken, and for the continuous back end tighter
  /// integration: the period map must be resolved far below `tolerance`. On Example II the
  /// cost is flat in dP(T) (scaled curvature ~0.1), so x(T) is only as good as the optimum.
  static ProntoSolverOptions defaultPronto() {
    ProntoSolverOptions o;
    o.discrete.step = kPeriodicDiscreteStep;
    o.driver.tolerance = 0.0;
    o.driver.relative_tolerance = 1e-10;
    o.driver.accept_final_newton_step = true;
    o.continuous.accuracy_floor = 1e-10;
    o.continuous.integrator.rtol = 1e-12;
    o.continuous.integrator.atol = 1e-12;
    o.continuous.backward_integrator.rtol = 1e-10;
    o.continuous.backward_integrator.atol = 1e-10;
    return o;
  }
};

/// One evaluation of the period map.
struct FixedPointIteration {
  int index = 0;              ///< 0 for the first x0
  Eigen::VectorXd x0;         ///< the initial state [SI]
  Eigen::VectorXd xT;         ///< pi(x0) [SI]
  double residual = 0.0;      ///< ||(pi(x0) - x0) ./ s||_2 [-]
  double step = 0.0;          ///< ||(x0_next - x0) ./ s||_2 of the update that followed [-]
  double objective = 0.0;     ///< the period's objective (tracking cost without barrier)
  int pronto_iterations = 0;  ///< PRONTO iterations of this period
  double time_s = 0.0;        ///< wall time of the evaluation (PRONTO + sensitivities)
};

/// Why the fixed-point iteration stopped.
enum class FixedPointStatus { Converged, MaxIterations, SolverFailed, SensitivityFailed, SingularJacobian };
const char* toString(FixedPointStatus s);

/// Why the fixed-point iteration stopped, and how it got there.
struct FixedPointSummary {
  FixedPointStatus status = FixedPointStatus::MaxIterations;
  FixedPointMethod method = FixedPointMethod::Newton;
  std::string message;
  std::vector<FixedPointIteration> iterations;
  double residual = 0.0;  ///< final residual [-]
  double time_s = 0.0;
  int pronto_iterations = 0;  ///< in all

  /// The status is Converged.
  bool converged() const { return status == FixedPointStatus::Converged; }
  /// Mean of log(r_{k+1}/r_k) over the last iterations before the stop, as a factor: the
  /// observed contraction of a linearly converging iteration (Picard) [-]; NaN with fewer
  /// than three residuals.
  double contractionEstimate(int last = 3) const;
  /// r_{k+1} / r_k^2 of step k (index k + 1), the constant of quadratic convergence; NaN
  /// when undefined. Meaningful only while r_{k+1} is above the period map's accuracy.
  double quadraticRatio(std::size_t k) const;
  std::string briefReport() const;
  std::string fullReport() const;
};

/// How an evaluation of the period map ended.
enum class PeriodMapStatus {
  SolverFailed,   ///< PRONTO did not converge from x0
  NoSensitivity,  ///< converged, but d pi / d x0 was asked and is not available
  Converged,      ///< pi(x0) (and d pi / d x0, when asked) are available
};

/// The period map at one x0: the optimal period and, when asked, d pi / d x0.
template <DynamicsModel Model>
struct PeriodMapValue {
  Solution<Model> solution;  ///< the optimal period from x0
  Eigen::VectorXd xT;        ///< pi(x0) = x(T) [SI]
  Eigen::MatrixXd jacobian;  ///< d pi / d x0 (empty unless asked) [SI]
  PeriodMapStatus status = PeriodMapStatus::SolverFailed;
  std::string message;  ///< why not (empty when converged)
  bool converged() const { return status == PeriodMapStatus::Converged; }
};

/// Evaluates pi(x0) for `problem` (its x0 is replaced) and, with `jacobian`, d pi/d x0.
template <DynamicsModel Model>
PeriodMapValue<Model> evaluatePeriodMap(TrackingProblem<Model> problem, const typename Model::State& x0, bool jacobian,
                                        const FixedPointOptions& options, const Solution<Model>* warm_start = nullptr) {
  PeriodMapValue<Model> v;
  problem.x0 = x0;
  ProntoSolverOptions po = options.pronto;
  po.driver.sensitivity = po.driver.sensitivity || jacobian;
  v.solution = solvePronto(problem, po, warm_start);
  const auto& sol = v.solution;
  v.xT = sol.x.empty() ? Eigen::VectorXd(x0) : Eigen::VectorXd(sol.x.back());
  if (!sol.summary.converged()) {
    v.message = std::string("PRONTO did not converge: ") + toString(sol.summary.status) + ": " + sol.summary.message;
    return v;
  }
  if (jacobian) {
    if (!sol.sensitivity.available) {
      v.status = PeriodMapStatus::NoSensitivity;
      v.message = "the Newton LQ problem at the optimum broke down (no feedback gain for d pi/d x0)";
      return v;
    }
    v.jacobian = sol.sensitivity.transition;
  }
  v.status = PeriodMapStatus::Converged;
  return v;
}

/// The fixed point of the period map, its optimal period, and how it was found.
template <DynamicsModel Model>
struct FixedPointResult {
  typename Model::State x0 = Model::State::Zero();  ///< the periodic initial state [SI]
  Solution<Model> solution;                         ///< the optimal period from x0 (x(T) = x0 within the tolerance)
  Solution<Model> first;                            ///< the optimal period from the first x0 (paper Fig. 5 a, b)
  Eigen::MatrixXd jacobian;                         ///< d pi/d x0 at the last Newton evaluation (empty for Picard)
  FixedPointSummary summary;
};

/// Seeks x0 with pi(x0) = x0, starting from problem.x0.
template <DynamicsModel Model>
FixedPointResult<Model> solvePeriodicFixedPoint(const TrackingProblem<Model>& problem,
                                                const FixedPointOptions& options = {}) {
  using State = typename Model::State;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  FixedPointResult<Model> res;
  FixedPointSummary& sum = res.summary;
  sum.method = options.method;
  const Eigen::Matrix<double, Model::nx, 1> s = problem.model->stateScale();
  const bool newton = options.method == FixedPointMethod::Newton;
  State x0 = problem.x0;
  PeriodMapValue<Model> v;
  for (int k = 0;; ++k) {
    const auto tk = std::chrono::steady_clock::now();
    const bool warm = options.warm_start && k > 0;
    v = evaluatePeriodMap<Model>(problem, x0, newton, options, warm ? &v.solution : nullptr);
    FixedPointIteration it;
    it.index = k;
    it.x0 = x0;
    it.xT = v.xT;
    const State r = v.xT - x0;
    it.residual = r.cwiseQuotient(s).norm();
    it.objective = v.solution.summary.objective;
    it.pronto_iterations = v.solution.summary.pronto ? v.solution.summary.pronto->iterations : 0;
    sum.pronto_iterations += it.pronto_iterations;
    if (k == 0) res.first = v.solution;
    auto finish = [&](FixedPointStatus st, std::string msg) {
      it.time_s = since(tk);
      sum.iterations.push_back(it);
      sum.status = st;
      sum.message = std::move(msg);
      sum.residual = it.residual;
      res.x0 = x0;
      res.solution = v.solution;
      res.jacobian = v.jacobian;
    };
    auto report = [&] {
      if (!options.progress) return;
      std::ostringstream o;
      o.precision(10);
      o << "periodic: " << toString(options.method) << " iter " << k << "  x0 = [";
      for (int i = 0; i < Model::nx; ++i) o << (i ? ", " : "") << x0(i);
      char b[200];
      std::snprintf(b, sizeof b, "]  residual %.3e  objective %.10g  pronto %d it  %.2fs", it.residual, it.objective,
                    it.pronto_iterations, it.time_s);
      options.progress(o.str() + b);
    };
    if (!v.converged()) {
      finish(v.status == PeriodMapStatus::NoSensitivity ? FixedPointStatus::SensitivityFailed
                                                        : FixedPointStatus::SolverFailed,
             v.message);
      report();
      break;
    }
    if (it.residual < options.tolerance) {
      finish(FixedPointStatus::Converged, "||pi(x0) - x0|| below the tolerance");
      report();
      break;
    }
    if (k + 1 >= options.max_iterations) {
      finish(FixedPointStatus::MaxIterations,
             "no fixed point within " + std::to_string(options.max_iterations) + " evaluations");
      report();
      break;
    }
    State dx;
    if (newton) {
      // Newton on g(x0) = pi(x0) - x0, in scaled units (pressures and positions differ by 1e8)
      const Eigen::MatrixXd J =
          s.cwiseInverse().asDiagonal() * v.jacobian * s.asDiagonal() - Eigen::MatrixXd::Identity(Model::nx, Model::nx);
      const Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
      if (!lu.isInvertible()) {
        finish(FixedPointStatus::SingularJacobian, "d pi/d x0 - I is singular (no isolated fixed point)");
        report();
        break;
      }
      Eigen::VectorXd ds = -lu.solve(r.cwiseQuotient(s));
      const double n = ds.norm();
      if (n > options.max_newton_step) ds *= options.max_newton_step / n;
      dx = ds.cwiseProduct(s);
    } else {
      dx = r;
    }
    it.step = dx.cwiseQuotient(s).norm();
    it.time_s = since(tk);
    sum.iterations.push_back(it);
    report();
    x0 += dx;
  }
  sum.time_s = since(t0);
  return res;
}

}  // namespace shaketraj

// Compiled once for the hybrid model, in src/solvers/periodic_hybrid.cpp.
#include "shaketraj/models/hybrid_pressure.hpp"

namespace shaketraj {
extern template PeriodMapValue<HybridPressureModel<double>> evaluatePeriodMap<HybridPressureModel<double>>(
    TrackingProblem<HybridPressureModel<double>>, const HybridPressureModel<double>::State&, bool,
    const FixedPointOptions&, const Solution<HybridPressureModel<double>>*);
extern template FixedPointResult<HybridPressureModel<double>> solvePeriodicFixedPoint<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const FixedPointOptions&);
}  // namespace shaketraj
