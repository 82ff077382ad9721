// The periodic drivers for the hybrid model, compiled once (declared extern at the end of
// periodic_fixed_point.hpp and periodic_optimum.hpp).
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/periodic_optimum.hpp"

namespace shaketraj {

template PeriodMapValue<HybridPressureModel<double>> evaluatePeriodMap<HybridPressureModel<double>>(
    TrackingProblem<HybridPressureModel<double>>, const HybridPressureModel<double>::State&, bool,
    const FixedPointOptions&, const Solution<HybridPressureModel<double>>*);
template FixedPointResult<HybridPressureModel<double>> solvePeriodicFixedPoint<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const FixedPointOptions&);
template PeriodicOptimumResult<HybridPressureModel<double>> solvePeriodicOptimum<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const PeriodicOptimumOptions&);

}  // namespace shaketraj
