#pragma once
/// \file sensitivity.hpp
/// Forward sensitivities of the final state to the initial state: the state-transition
/// (monodromy) matrix Phi = d x(tf) / d x(t0) of x' = f(t, x, u(t, x)).
///
/// CVODES forward sensitivity analysis (CVodeSensInit) with the analytic sensitivity
/// right-hand side s' = (f_x + f_u du/dx) s, the staggered corrector by default, and the
/// sensitivities inside the error test (CVodeSensEEtolerances). Internally the states are
/// scaled by the model's state scale D and each seed direction is normalised in those
/// units, so that all sensitivities are O(1) and share the state's tolerances; results
/// are returned in SI units.

#include <Eigen/Core>

#include "shaketraj/solvers/dynamics.hpp"
#include "shaketraj/solvers/integrator.hpp"

namespace shaketraj {

/// Settings of the forward sensitivity integration.
struct SensitivityOptions {
  IntegratorOptions integrator;           ///< method, rtol, atol (per unit of state scale), step limits
  bool staggered_corrector = true;        ///< CV_STAGGERED (default) or CV_SIMULTANEOUS Newton corrector
  bool sensitivity_error_control = true;  ///< include the sensitivities in the local error test
};

/// Final state and its sensitivities.
struct StateTransition {
  Eigen::VectorXd final_state;  ///< x(tf) [SI]
  Eigen::MatrixXd sensitivity;  ///< d x(tf)/d x(t0) times the seed (Phi itself for the identity seed) [SI]
  IntegratorStats stats;        ///< CVODES counters of the combined state + sensitivity integration
};

/// Phi = d x(tf) / d x0 (nx x nx).
StateTransition computeStateTransition(DynamicsFunction& f, InputLaw& input,
                                       const Eigen::Ref<const Eigen::VectorXd>& x0, double t0, double tf,
                                       const SensitivityOptions& options = {});

/// Phi * seed (nx x ns): the directional sensitivities along the columns of `seed` [SI].
StateTransition computeStateTransition(DynamicsFunction& f, InputLaw& input,
                                       const Eigen::Ref<const Eigen::VectorXd>& x0, double t0, double tf,
                                       const Eigen::Ref<const Eigen::MatrixXd>& seed,
                                       const SensitivityOptions& options = {});

/// The same for a DynamicsModel (builds the adapter; safe to call concurrently on one model).
template <DynamicsModel M>
StateTransition computeStateTransition(const M& model, InputLaw& input, const Eigen::Ref<const Eigen::VectorXd>& x0,
                                       double t0, double tf, const SensitivityOptions& options = {}) {
  ModelDynamics<M> f(model);
  return computeStateTransition(f, input, x0, t0, tf, options);
}

}  // namespace shaketraj
