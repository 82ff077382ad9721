#pragma once
/// \file adjoint.hpp
/// Cost functionals and their gradients by CVODES adjoint sensitivity analysis.
///
/// For J = integral_{t0}^{T} l(t, x, u) dt + m(T, x(T)), x' = f(t, x, u), x(t0) = x0, and an
/// input linear in node values, u(t) = sum_k u_k psi_k(t) on a grid t0 = t_0 < ... < t_N = T
/// (NodalInput: PiecewiseLinearInput or CubicHermiteInput), the co-state lambda solves,
/// backward from lambda(T) = m_x',
///   lambda' = -f_x' lambda - l_x',
/// and the gradients are
///   dJ/dx0 = lambda(t0),   dJ/du_k = integral psi_k(t) (l_u' + f_u' lambda) dt.
///
/// How it is computed (CVODES 6.4 ASA): the forward pass (CVodeF, checkpoints every
/// AdjointOptions::checkpoint_steps steps, CV_HERMITE interpolation of the forward
/// solution) runs with a single stop time at T; J's integral is a forward quadrature
/// (CVodeQuadInit). It does not stop at every grid time: CVodeB replays the forward pass
/// from each checkpoint re-applying only the last stop time given to CVodeF, so stops per
/// interval would make the replay differ from the recorded pass (with 6.4.1 it overruns the
/// checkpoint's storage and crashes). The error test resolves the kinks of u instead.
/// The backward problem (CVodeCreateB/CVodeInitB) carries lambda and F = 2 r quadrature
/// blocks (CVodeQuadInitB), r the basis support radius: Q_f(t) = integral_t^T of the sum
/// over k = f mod F of psi_k (l_u' + f_u' lambda). Basis functions of one family have
/// disjoint supports [t_{k-r}, t_{k+r}], so dJ/du_k = Q_f(t_{k-r}) - Q_f(t_{k+r}), read at
/// every grid time; the backward work is independent of the number of nodes.
/// Sign convention (easy to get wrong: the CVODES examples read two ways): CVODES integrates qB' = rhs from T down
/// to t, so qB(t) = -integral_t^T rhs; the quadrature rhs here is -(psi g), giving
/// qB(t) = +integral_t^T psi g.
///
/// States are scaled by the model's state scale D internally (lambda_s = D lambda) and
/// inputs by the input scale; everything returned is SI.

#include <Eigen/Core>
#include <functional>

#include "shaketraj/solvers/dynamics.hpp"
#include "shaketraj/solvers/integrator.hpp"
#include "shaketraj/solvers/trajectory.hpp"

namespace shaketraj {

/// A cost J = integral l(t, x, u) dt + m(T, x(T)) with its first derivatives.
/// Implementations may keep workspaces (one object per solve at a time).
class CostFunction {
 public:
  virtual ~CostFunction() = default;
  /// Running cost l(t, x, u).
  virtual double running(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& u) = 0;
  /// Its gradients l_x' (nx) and l_u' (nu).
  virtual void runningGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> lx,
                               Eigen::Ref<Eigen::VectorXd> lu) = 0;
  /// Terminal cost m(T, x(T)).
  virtual double terminal(double t, const Eigen::Ref<const Eigen::VectorXd>& x) = 0;
  /// Its gradient m_x' (nx).
  virtual void terminalGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                Eigen::Ref<Eigen::VectorXd> mx) = 0;
};

/// The tracking cost of paper eq. 14:
///   l = 1/2 (x - x_d)' Q (x - x_d) + 1/2 (u - u_d)' R (u - u_d),
///   m = 1/2 (x(T) - x_d(T))' P1 (x(T) - x_d(T)).
/// The desired curves are functions of t (evaluated exactly where the integrator asks,
/// docs/problems.md); an empty function means zero.
class QuadraticTrackingCost final : public CostFunction {
 public:
  using Curve = std::function<void(double, Eigen::Ref<Eigen::VectorXd>)>;
  QuadraticTrackingCost(Eigen::MatrixXd Q, Eigen::MatrixXd R, Eigen::MatrixXd P1, Curve desired_state = {},
                        Curve desired_input = {});
  double running(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u) override;
  void runningGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                       Eigen::Ref<Eigen::VectorXd> lx, Eigen::Ref<Eigen::VectorXd> lu) override;
  double terminal(double t, const Eigen::Ref<const Eigen::VectorXd>& x) override;
  void terminalGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> mx) override;

 private:
  void errors(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>* u);
  Eigen::MatrixXd Q_, R_, P1_;
  Curve xd_, ud_;
  Eigen::VectorXd ex_, eu_;
};

/// Settings of the cost and gradient computation.
struct AdjointOptions {
  IntegratorOptions::Method method = IntegratorOptions::Method::BDF;  ///< forward and backward method
  double rtol = 1e-8;                                                 ///< relative tolerance, forward and backward
  /// Absolute tolerance: forward per unit of state scale; backward (co-state and gradient
  /// quadratures) per unit of the cost scale max(|J|, |D m_x|), because the scaled co-state
  /// is a cost per unit of scaled state and the library knows no other unit of J.
  double atol = 1e-10;
  long max_steps = 1000000;  ///< steps allowed: forward over the whole horizon, backward per grid interval
  /// Forward steps between checkpoints (CVodeAdjInit Nd). The backward pass replays the
  /// forward pass once per checkpoint interval and holds y, y' of one interval's steps:
  /// 500 keeps that storage small (n = 4..6) while checkpoints stay a small overhead.
  long checkpoint_steps = 500;
  /// Nominal magnitude of J [cost units]: the absolute tolerance of the cost quadrature is
  /// atol * cost_scale. The cost quadrature is always in the error test, because l depends
  /// on t through the desired curves, which the state's error test knows nothing about.
  /// Set it to the expected order of J (e.g. the previous iterate's cost).
  double cost_scale = 1.0;
};

/// Counters of one cost/gradient computation.
struct AdjointStats {
  IntegratorStats forward;   ///< forward pass
  IntegratorStats backward;  ///< backward pass (zeros when only the cost was evaluated)
  int checkpoints = 0;       ///< checkpoints stored by CVodeF
};

/// J and its gradients.
struct CostGradient {
  double cost = 0.0;                       ///< J
  Eigen::VectorXd final_state;             ///< x(T) [SI]
  Eigen::MatrixXd input_gradient;          ///< dJ/du_k, one column per grid node (nu x (N+1))
  Eigen::VectorXd initial_state_gradient;  ///< dJ/dx0 = lambda(t0) (nx)
  /// The co-state lambda(t) = dJ/dx(t) [SI] at the grid times with its exact slopes
  /// -(f_x' lambda + l_x'), as a cubic Hermite curve (trajectory.hpp) that is accurate to
  /// O(h^4) between nodes; empty when only the cost was evaluated.
  HermiteTrajectory costate;
  AdjointStats stats;
};

/// J, dJ/du_k and dJ/dx0 on the horizon [grid front, grid back] of `input`.
/// The input's interval cursor is used, so `input` serves one computation at a time.
/// Throws IntegrationError (time, CVODES call, flag name) when CVODES fails.
CostGradient computeCostGradient(DynamicsFunction& f, CostFunction& cost, NodalInput& input,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& options = {});

/// J alone, by the same forward pass (same CVODES calls, checkpointing included, and
/// tolerances) as computeCostGradient, so that finite differences of it are consistent
/// with the adjoint gradient.
CostGradient evaluateCost(DynamicsFunction& f, CostFunction& cost, NodalInput& input,
                          const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& options = {});

/// The same for a DynamicsModel (builds the adapter; safe to call concurrently on one model).
template <DynamicsModel M>
CostGradient computeCostGradient(const M& model, CostFunction& cost, NodalInput& input,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& options = {}) {
  ModelDynamics<M> f(model);
  return computeCostGradient(f, cost, input, x0, options);
}
template <DynamicsModel M>
CostGradient evaluateCost(const M& model, CostFunction& cost, NodalInput& input,
                          const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& options = {}) {
  ModelDynamics<M> f(model);
  return evaluateCost(f, cost, input, x0, options);
}

}  // namespace shaketraj
