#pragma once
/// \file step_counters.hpp
/// Counters of an integration: the steps taken and the model evaluations they cost. The
/// CVODES wrappers fill them from the integrator; the fixed-step back ends count their own
/// steps and evaluations in the same fields.

namespace shaketraj {

/// Counters of one integration, or of many summed.
struct IntegratorStats {
  long steps = 0;      ///< steps taken
  long rhs_evals = 0;  ///< right-hand-side (model) evaluations
  long jac_evals = 0;  ///< Jacobian evaluations (fixed-step back ends: evaluations with derivatives)
  long error_test_failures = 0;
  long nonlinear_failures = 0;
  /// Right-hand-side evaluations of the difference-quotient Jacobians (not in rhs_evals).
  long jac_rhs_evals = 0;
  IntegratorStats& operator+=(const IntegratorStats& o) {
    steps += o.steps;
    rhs_evals += o.rhs_evals;
    jac_evals += o.jac_evals;
    error_test_failures += o.error_test_failures;
    nonlinear_failures += o.nonlinear_failures;
    jac_rhs_evals += o.jac_rhs_evals;
    return *this;
  }
};

}  // namespace shaketraj
