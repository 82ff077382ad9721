#pragma once
/// \file shooting.hpp
/// Single shooting on a control parametrisation, solved with NLopt: the second independent
/// back end for the tracking problem (tracking_problem.hpp).
///
/// The input is a nodal signal (dynamics.hpp) on a uniform grid of step <= node_dt, its
/// node values scaled by the model's input scale are the variables; the cost of paper eq. 14
/// and its gradient come from one CVODES forward pass and one adjoint pass
/// (computeCostGradient, adjoint.hpp). Constraints of the problem:
///  - on the input alone (|u| <= u_max): bounds on the node values, passed to NLopt. With a
///    piecewise-linear input they bound u(t) everywhere; the default C1 cubic may overshoot
///    them slightly between nodes where they are active;
///  - involving the state (stroke, chamber pressures): an exterior quadratic penalty
///    1/2 w sum_j max(0, (a_j'y - b_j)/scale_j)^2 added to the running cost. It is zero where
///    the bounds hold, so it leaves a solution that meets them unchanged; where the problem
///    asks the impossible it lets the bound be crossed slightly (reported as a violated
///    active constraint, as PRONTO's approximate barrier does).

#include <Eigen/Core>
#include <functional>
#include <string>

#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/ocp/tracking_problem.hpp"
#include "shaketraj/solvers/adjoint.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/pronto_types.hpp"

namespace shaketraj {

/// Settings of the NLopt back end.
struct ShootingOptions {
  /// The NLopt algorithm.
  enum class Algorithm {
    LBFGS,  ///< NLOPT_LD_LBFGS: low-storage BFGS with bounds (the default)
    MMA     ///< NLOPT_LD_MMA: method of moving asymptotes, bounds only
  };
  /// How the spool is parametrised between its nodes.
  enum class Parametrisation {
    /// C1 cubic through the nodes (the default): far fewer integrator steps than kinks at
    /// every node, but where the bound is active u(t) may overshoot it slightly between
    /// nodes (reported as a violated active constraint)
    CubicHermite,
    PiecewiseLinear  ///< hat functions: the node bounds bound u(t) everywhere
  };
  double node_dt = 2e-3;    ///< largest spacing of the input nodes [s]
  double output_dt = 1e-3;  ///< grid of the reported solution [s]
  Algorithm algorithm = Algorithm::LBFGS;
  Parametrisation parametrisation = Parametrisation::CubicHermite;
  int max_evaluations = 3000;         ///< cost + gradient evaluations at most (NLopt maxeval)
  double relative_tolerance = 1e-10;  ///< NLopt ftol_rel: stop when a step changes the cost by less
  int lbfgs_memory = 20;              ///< stored correction pairs of L-BFGS
  /// When the line search fails (NLopt's generic failure: no decrease within the noise of
  /// the integrated cost), the best point is taken as converged to that accuracy if the
  /// infinity norm of its projected gradient over the scaled nodes (the change of J for a
  /// node moved by its full scale) is below this fraction of |J|, as PRONTO's accuracy_floor.
  double accuracy_floor = 1e-3;
  /// A trial point where CVODES fails (a line-search step into a stiff corner: pressures at
  /// the tanh transition, say) is reported to NLopt as cost = failure_cost_factor x the cost
  /// of the first guess with a zero gradient, so that the line search backtracks; after
  /// max_failed_evaluations such points the solve stops with IntegratorFailed.
  double failure_cost_factor = 1e3;
  int max_failed_evaluations = 10;
  /// Weight w of the penalty on the state constraints [cost units per second per unit of
  /// squared normalised violation].
  double penalty_weight = 1e3;
  /// Cost and gradient integrations (CVODES BDF): their accuracy is the noise floor of the
  /// cost that ftol_rel compares.
  AdjointOptions adjoint{IntegratorOptions::Method::BDF, 1e-9, 1e-11, 1000000, 500, 1.0};
  double active_threshold = 1e-2;  ///< as TranscriptionOptions::active_threshold
  /// Called after every evaluation with a one-line progress report.
  std::function<void(const std::string&)> progress;
};

/// The state-constraint penalty of shooting.hpp added to a tracking cost (both given as
/// CostFunction). `constraints` are those of the problem that involve the state.
template <int NX, int NU>
class PenalizedCost final : public CostFunction {
 public:
  PenalizedCost(CostFunction& base, std::vector<LinearConstraint<NX, NU>> constraints, double weight)
      : base_(base), c_(std::move(constraints)), w_(weight) {}
  double running(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u) override {
    double l = base_.running(t, x, u);
    for (const auto& c : c_) {
      const double v = violation(c, x, u);
      l += 0.5 * w_ * v * v;
    }
    return l;
  }
  void runningGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                       Eigen::Ref<Eigen::VectorXd> lx, Eigen::Ref<Eigen::VectorXd> lu) override {
    base_.runningGradient(t, x, u, lx, lu);
    for (const auto& c : c_) {
      const double v = violation(c, x, u);
      if (v <= 0.0) continue;
      lx += (w_ * v / c.scale) * c.a.template head<NX>();
      lu += (w_ * v / c.scale) * c.a.template tail<NU>();
    }
  }
  double terminal(double t, const Eigen::Ref<const Eigen::VectorXd>& x) override { return base_.terminal(t, x); }
  void terminalGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> mx) override {
    base_.terminalGradient(t, x, mx);
  }

 private:
  static double violation(const LinearConstraint<NX, NU>& c, const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& u) {
    return std::max(0.0, (c.a.template head<NX>().dot(x) + c.a.template tail<NU>().dot(u) - c.b) / c.scale);
  }
  CostFunction& base_;
  std::vector<LinearConstraint<NX, NU>> c_;
  double w_;
};

/// Solves `problem` by single shooting with NLopt. The solution is a simulation of the
/// optimal input on the output grid, SI; its summary has PRONTO's shape (STYLE.md), with
/// one `iterations` entry per NLopt evaluation (cost + adjoint gradient): `cost` the
/// penalised cost, `decrement` the infinity norm of the projected gradient over the scaled
/// nodes, `step` 0; `simulations` = evaluations, `backward_sweeps` = adjoint passes;
/// `decrement` of the summary = that of the best point; `objective` the eq. 14 cost
/// without the penalty. Status: NLopt's ftol/xtol/stopval success -> Converged; maxeval or
/// maxtime -> MaxIterations; roundoff-limited -> Converged (message says so); NLopt's
/// generic failure (the L-BFGS line search finds no decrease, typically at the noise floor of
/// the integrated cost) -> Converged if the projected gradient is below accuracy_floor |J|,
/// LineSearchFailed otherwise; a CVODES
/// failure -> IntegratorFailed; any other failure -> InvalidProblem.
template <DynamicsModel Model>
typename Pronto<Model>::Solution solveByShooting(const TrackingProblem<Model>& problem,
                                                 const ShootingOptions& options = {});

extern template Pronto<ShaketableModel<double>>::Solution solveByShooting<ShaketableModel<double>>(
    const TrackingProblem<ShaketableModel<double>>&, const ShootingOptions&);
extern template Pronto<HybridPressureModel<double>>::Solution solveByShooting<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const ShootingOptions&);

}  // namespace shaketraj
