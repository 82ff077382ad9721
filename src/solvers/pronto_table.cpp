// PRONTO for the table model, compiled once (declared extern in solvers/pronto.hpp).
#include "shaketraj/solvers/pronto_solve.hpp"

namespace shaketraj {

template Solution<ShaketableModel<double>> solvePronto(const TrackingProblem<ShaketableModel<double>>&,
                                                       const ProntoSolverOptions&,
                                                       const Solution<ShaketableModel<double>>*);

}  // namespace shaketraj
