#pragma once
/// \file pronto_solve.hpp
/// The definition of solvePronto (solvers/pronto.hpp) for any model of the DynamicsModel
/// concept: include this to solve a model of your own.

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
  return solveProntoDiscrete(problem, options.driver, options.discrete, warm_start);
}

}  // namespace shaketraj
