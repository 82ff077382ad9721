#pragma once
/// \file pronto.hpp
/// PRONTO, the projection operator Newton method (Hauser 2002; docs/algorithms.md#pronto),
/// for the tracking problems of core/tracking_problem.hpp: one driver
/// (solvers/pronto_driver.hpp) over two integrator back ends, the discrete one (the problem
/// discretised on a fixed grid first, solvers/pronto_discrete.hpp; the default) and the
/// continuous one (CVODES, solvers/pronto_continuous.hpp).
///
/// This header declares the entry point; the library compiles it for its models
/// (ShaketableModel<double>, HybridPressureModel<double>, the table carrying a specimen of 1 to
/// kMaxSpecimenModes modes with and without the spool lag; ShaketableValveModel<double> in
/// problems/seismic_valve.cpp). For another model include solvers/pronto_solve.hpp, which
/// defines it.

#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/shaketable_valve.hpp"
#include "shaketraj/models/specimen_modes.hpp"
#include "shaketraj/models/table_specimen.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// Solves `problem` by PRONTO on the back end that `options` selects; `warm_start` (a
/// previous solution on any grid) seeds the first projection instead of the desired curve.
/// Never throws for a numerical failure: the summary says why it stopped.
template <class Model>
Solution<Model> solvePronto(const TrackingProblem<Model>& problem, const ProntoSolverOptions& options = {},
                            const Solution<Model>* warm_start = nullptr);

extern template Solution<ShaketableModel<double>> solvePronto(const TrackingProblem<ShaketableModel<double>>&,
                                                              const ProntoSolverOptions&,
                                                              const Solution<ShaketableModel<double>>*);
extern template Solution<HybridPressureModel<double>> solvePronto(const TrackingProblem<HybridPressureModel<double>>&,
                                                                  const ProntoSolverOptions&,
                                                                  const Solution<HybridPressureModel<double>>*);
// The table carrying a specimen of 1 to kMaxSpecimenModes modes, with and without the spool
// lag (one model per file, written by CMake from src/solvers/pronto_specimen.cpp.in).
#define SHAKETRAJ_EXTERN_PRONTO_SPECIMEN(N)                                                                    \
  extern template Solution<SpecimenTableModel<ShaketableModel<double>, N>> solvePronto(                        \
      const TrackingProblem<SpecimenTableModel<ShaketableModel<double>, N>>&, const ProntoSolverOptions&,      \
      const Solution<SpecimenTableModel<ShaketableModel<double>, N>>*);                                        \
  extern template Solution<SpecimenTableModel<ShaketableValveModel<double>, N>> solvePronto(                   \
      const TrackingProblem<SpecimenTableModel<ShaketableValveModel<double>, N>>&, const ProntoSolverOptions&, \
      const Solution<SpecimenTableModel<ShaketableValveModel<double>, N>>*);
SHAKETRAJ_FOR_EACH_SPECIMEN_MODES(SHAKETRAJ_EXTERN_PRONTO_SPECIMEN)
#undef SHAKETRAJ_EXTERN_PRONTO_SPECIMEN

}  // namespace shaketraj
