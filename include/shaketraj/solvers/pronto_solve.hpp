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

template <class Model>
Solution<Model> solvePronto(const TrackingProblem<Model>& problem, const ProntoSolverOptions& options,
                            const Solution<Model>* warm_start) {
  switch (options.backend) {
    case ProntoBackend::Continuous:
      return solveProntoContinuous(problem, options.driver, options.continuous, warm_start);
    case ProntoBackend::Discrete:
      break;
  }
  // The discrete back end, with the step halved while the grid is what stops it
  // (DiscreteBackendOptions::max_step_halvings).
  DiscreteBackendOptions discrete = options.discrete;
  Solution<Model> sol = solveProntoDiscrete(problem, options.driver, discrete, warm_start);
  std::string history;
  for (int halving = 0; halving < options.discrete.max_step_halvings; ++halving) {
    const SolverStatus st = sol.summary.status;
    if (st != SolverStatus::NoDescent && st != SolverStatus::LineSearchFailed && st != SolverStatus::IntegratorFailed)
      break;
    char line[160];
    std::snprintf(line, sizeof line, "%s at h = %.4g s, so the step was halved; ", toString(st),
                  problem.T / discreteSteps(problem, discrete.step));
    history += line;
    if (options.driver.progress) options.driver.progress(std::string("pronto: ") + line);
    discrete.step *= 0.5;
    sol = solveProntoDiscrete(problem, options.driver, discrete, warm_start);
  }
  if (!history.empty()) sol.summary.message = history + sol.summary.message;
  return sol;
}

}  // namespace shaketraj
