#pragma once
/// \file scalar.hpp
/// Scalar-type helpers shared by the models. Every model is a template on the
/// scalar type `S` so that `double`, `std::complex<double>` (complex-step
/// derivative checks) and automatic-differentiation types all work. Branches
/// (the orifice-area pieces) are decided on the real part only, which is what
/// makes complex-step differentiation exact.

#include <cmath>
#include <complex>

namespace shaketraj {

/// Real part of a scalar, used to choose branches.
inline double realPart(double v) { return v; }
template <class T>
double realPart(const std::complex<T>& v) {
  return static_cast<double>(v.real());
}

}  // namespace shaketraj
