#pragma once
/// \file simulation.hpp
/// Simulation of a model under an input law, recorded as a stored Trajectory.
///
/// CVODES takes single steps (CV_ONE_STEP with the stop time at the end of the horizon);
/// at every step t_k the state x_k, its exact slope f(t_k, x_k, u_k) and the input u_k are
/// recorded, so the trajectory is the cubic Hermite interpolant of trajectory.hpp on the
/// integrator's own steps. The closed-loop Jacobian f_x + f_u du/dx is analytic.

#include <Eigen/Core>

#include "shaketraj/solvers/dynamics.hpp"
#include "shaketraj/solvers/integrator.hpp"
#include "shaketraj/solvers/trajectory.hpp"

namespace shaketraj {

/// Settings of simulate(). Tolerances are relative to the model's state scale.
struct SimulationOptions {
  IntegratorOptions integrator;  ///< method, rtol, atol (per unit of state scale), step limits
};

/// A recorded simulation.
struct SimulationResult {
  Trajectory trajectory;  ///< states and inputs at the integrator's steps (t0 and tf included)
  IntegratorStats stats;  ///< CVODES counters
};

/// Integrates x' = f(t, x, u(t, x)) from x(t0) = x0 to tf > t0 and records the trajectory.
/// Throws IntegrationError (with time, CVODES call and flag) when CVODES fails.
SimulationResult simulate(DynamicsFunction& f, InputLaw& input, const Eigen::Ref<const Eigen::VectorXd>& x0, double t0,
                          double tf, const SimulationOptions& options = {});

/// The same for a DynamicsModel (builds the adapter; safe to call concurrently on one model).
template <DynamicsModel M>
SimulationResult simulate(const M& model, InputLaw& input, const Eigen::Ref<const Eigen::VectorXd>& x0, double t0,
                          double tf, const SimulationOptions& options = {}) {
  ModelDynamics<M> f(model);
  return simulate(f, input, x0, t0, tf, options);
}

}  // namespace shaketraj
