// The explicit instantiations declared at the end of discrete_pronto.hpp, for the table
// model: compiled once here (see instances_pronto.cpp).
#include "shaketraj/solvers/discrete_pronto.hpp"

namespace shaketraj {

template struct ScaledDiscreteProblem<ShaketableModel<double>>;
template class Rk4StepMap<ShaketableModel<double>>;
template class DiscretePronto<ShaketableModel<double>>;

}  // namespace shaketraj
