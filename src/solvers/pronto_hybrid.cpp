// PRONTO for the hybrid model, compiled once (declared extern in solvers/pronto.hpp).
#include "shaketraj/solvers/pronto_solve.hpp"

namespace shaketraj {

template Solution<HybridPressureModel<double>> solvePronto(const TrackingProblem<HybridPressureModel<double>>&,
                                                           const ProntoSolverOptions&,
                                                           const Solution<HybridPressureModel<double>>*);

}  // namespace shaketraj
