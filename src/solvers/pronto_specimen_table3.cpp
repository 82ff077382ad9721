// PRONTO for the table carrying a specimen of 3 modes, compiled once (declared
// extern in solvers/pronto.hpp).
// GCC 12 reports -Warray-bounds inside Eigen's vectorised LDLT solve of a 1x1 matrix with a
// many-column right-hand side (the continuous back end's B R^-1 B'), as for the valve model
// (problems/seismic_valve.cpp): a false positive, off for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include "shaketraj/solvers/pronto_solve.hpp"

namespace shaketraj {

template Solution<SpecimenTableModel<ShaketableModel<double>, 3>> solvePronto(
    const TrackingProblem<SpecimenTableModel<ShaketableModel<double>, 3>>&, const ProntoSolverOptions&,
    const Solution<SpecimenTableModel<ShaketableModel<double>, 3>>*);

}  // namespace shaketraj
