// The explicit instantiations for the hybrid model declared at the end of pronto.hpp,
// periodic_fixed_point.hpp and periodic_optimum.hpp: compiled once here (see
// instances_pronto.cpp).
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/periodic_optimum.hpp"

namespace shaketraj {

template class Pronto<HybridPressureModel<double>>;

template PeriodMapValue<HybridPressureModel<double>> evaluatePeriodMap<HybridPressureModel<double>>(
    TrackingProblem<HybridPressureModel<double>>, const HybridPressureModel<double>::State&, bool,
    const FixedPointOptions&, const Pronto<HybridPressureModel<double>>::Solution*);
template FixedPointResult<HybridPressureModel<double>> solvePeriodicFixedPoint<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const FixedPointOptions&);
template PeriodicOptimumResult<HybridPressureModel<double>> solvePeriodicOptimum<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const PeriodicOptimumOptions&);

}  // namespace shaketraj
