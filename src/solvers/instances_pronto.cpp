// The explicit instantiation of PRONTO for the table model declared at the end of
// pronto.hpp: compiled once here (the library's solver templates are split over the
// instances_*.cpp files so that a parallel build compiles them side by side).
#include "shaketraj/solvers/pronto.hpp"

namespace shaketraj {

template class Pronto<ShaketableModel<double>>;

}  // namespace shaketraj
