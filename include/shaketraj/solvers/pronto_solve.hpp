#pragma once
/// \file pronto_solve.hpp
/// The definition of solvePronto (solvers/pronto.hpp) for any model of the DynamicsModel
/// concept: include this to solve a model of your own.

#include <cstdio>
#include <string>

#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/pronto_continuous.hpp"
#include "shaketraj/solvers/pronto_discrete.hpp"

namespace shaketraj {

namespace detail {

/// A stop that a finer grid or tighter integration can remove.
inline bool refinable(SolverStatus st) {
  return st == SolverStatus::NoDescent || st == SolverStatus::LineSearchFailed || st == SolverStatus::IntegratorFailed;
}

/// solve() again after refine() while the stop is refinable, at most `times` times; each
/// retry is noted (refine() returns the note) in the summary's message and the progress.
template <class Model, class Solve, class Refine>
Solution<Model> solveRefined(int times, const ProntoOptions& driver, Solve&& solve, Refine&& refine) {
  Solution<Model> sol = solve();
  std::string history;
  for (int k = 0; k < times && refinable(sol.summary.status); ++k) {
    const std::string line = std::string(toString(sol.summary.status)) + refine() + "; ";
    history += line;
    if (driver.progress) driver.progress("pronto: " + line);
    sol = solve();
  }
  if (!history.empty()) sol.summary.message = history + sol.summary.message;
  return sol;
}

}  // namespace detail

template <class Model>
Solution<Model> solvePronto(const TrackingProblem<Model>& problem, const ProntoSolverOptions& options,
                            const Solution<Model>* warm_start) {
  if (options.backend == ProntoBackend::Continuous) {
    // tighter tolerances while the integration is what stops it
    // (ContinuousBackendOptions::max_tightenings)
    ContinuousBackendOptions c = options.continuous;
    return detail::solveRefined<Model>(
        c.max_tightenings, options.driver,
        [&] { return solveProntoContinuous(problem, options.driver, c, warm_start); },
        [&] {
          char line[160];
          std::snprintf(line, sizeof line, " at rtol %.3g (sweeps %.3g), so the tolerances were tightened",
                        c.integrator.rtol, c.backward_integrator.rtol);
          c.integrator.rtol *= c.tightening;
          c.integrator.atol *= c.tightening;
          c.backward_integrator.rtol *= c.tightening;
          c.backward_integrator.atol *= c.tightening;
          if (c.accuracy_floor > 0.0) c.accuracy_floor *= c.tightening;
          return std::string(line);
        });
  }
  // the discrete back end, with the step halved while the grid is what stops it
  // (DiscreteBackendOptions::max_step_halvings)
  DiscreteBackendOptions d = options.discrete;
  return detail::solveRefined<Model>(
      d.max_step_halvings, options.driver,
      [&] { return solveProntoDiscrete(problem, options.driver, d, warm_start); },
      [&] {
        char line[160];
        std::snprintf(line, sizeof line, " at h = %.4g s, so the step was halved", problem.T / discreteSteps(problem, d.step));
        d.step *= 0.5;
        return std::string(line);
      });
}

}  // namespace shaketraj
