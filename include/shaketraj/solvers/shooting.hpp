#pragma once
/// \file shooting.hpp
/// Single shooting on a control parametrisation, solved with NLopt: the second independent
/// back end for the tracking problem (tracking_problem.hpp).
///
/// By default (ShootingOptions::Feedback::Lqr) the optimisation variable is not u but the
/// feedforward v of u = v + K (x_d(t) - x), K a fixed LQR gain of the model linearised at
/// x0: the same optimum, but single shooting on u is ill-conditioned (an early node moves
/// the whole later trajectory), and in v the linearised problem's curvature is R alone. The
/// dynamics and cost the adjoint sees are those of the closed loop (FeedbackDynamics,
/// FeedbackCost). Where a bound on u is active the solve finishes open loop (below).
///
/// The input (u, or v) is a nodal signal (dynamics.hpp) on a grid of spacing <= node_dt, refined
/// geometrically towards both ends down to end_node_dt (shootingNodeGrid), where u has
/// boundary layers of about a millisecond (a fixed start, the terminal weight, against the
/// fast pressure mode). The variables are the node values over the model's input scale
/// (NodeScaling). The cost of paper eq. 14 and its gradient come from one CVODES forward
/// pass and one adjoint pass (computeCostGradient, adjoint.hpp); L-BFGS keeps a long memory
/// (lbfgs_memory) and restarts with rescaled integration tolerances as the cost drops
/// (rescale_factor). Optionally the solve is a continuation (continuation_levels): first on
/// nodes 2^L, ..., 2 times further apart at a looser integration tolerance, each solution
/// interpolated onto the next grid as its start, then on the final nodes.
/// Constraints of the problem:
///  - on the input alone (|u| <= u_max): open loop, bounds on the node values, passed to
///    NLopt. With a piecewise-linear input they bound u(t) everywhere; the default C1 cubic
///    may overshoot them slightly between nodes where they are active. With the feedback
///    they involve the state and go to the penalty below; where one is active at the
///    closed-loop solution (or that solve stops unconverged after feedback_max_evaluations),
///    the solve continues open loop from its input, with the bounds on the nodes;
///  - involving the state (stroke, chamber pressures): an exterior quadratic penalty
///    1/2 w sum_j max(0, (a_j'y - b_j)/scale_j)^2 added to the running cost. It is zero where
///    the bounds hold, so it leaves a solution that meets them unchanged; where the problem
///    asks the impossible it lets the bound be crossed slightly (reported as a violated
///    active constraint, as PRONTO's approximate barrier does).

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/specimen_modes.hpp"
#include "shaketraj/models/table_specimen.hpp"
#include "shaketraj/solvers/adjoint.hpp"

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
  /// How the node values are scaled into the optimisation variables.
  enum class NodeScaling {
    /// u_k / s_u, s_u the model's input scale (the default)
    InputScale,
    /// u_k / (s_u sqrt(w_k / node_dt)), w_k = (t_{k+1} - t_{k-1})/2 the node's share of the
    /// horizon: the Euclidean norm of the variables approximates the L2 norm of u / s_u
    /// over node_dt whatever the spacing (equal to InputScale on a uniform grid)
    Spacing
  };
  /// What the nodes parametrise.
  enum class Feedback {
    /// u itself (open-loop single shooting)
    None,
    /// the feedforward v of u = v + K (x_d(t) - x), K the LQR gain of the model linearised
    /// at (x0, u = 0) for the problem's Q and R (the default): a reparametrisation, the
    /// optimum u is the same. Without it, an early node moves the whole later trajectory
    /// (the table integrates the spool flow) and the cost's curvature spans many orders;
    /// with it the curvature of the linearised problem in v is R alone where P1 is that
    /// LQR's Riccati solution (FeedbackDynamics). The bounds on u then involve the state
    /// and go to the penalty with the state constraints; where one is active at the
    /// closed-loop solution, or that solve has not converged within
    /// feedback_max_evaluations, the solve goes on open loop (as None) from its input, with
    /// the bounds on the nodes. If the Riccati equation has no stabilising solution the
    /// solve is open loop from the start (said in the message).
    Lqr
  };
  Feedback feedback = Feedback::Lqr;
  /// Evaluations of the closed-loop phase at most (Feedback::Lqr), default 100. An active
  /// input bound goes to the penalty in the closed loop, which slows L-BFGS down; after this
  /// many evaluations the open loop finishes from the closed loop's input, with the bounds
  /// on the nodes (docs/performance.md has the figures).
  int feedback_max_evaluations = 100;
  double node_dt = 2e-3;  ///< largest spacing of the input nodes [s]
  /// Smallest spacing of the nodes, at t = 0 and at t = T [s]: from there the spacing grows
  /// by grading_ratio per interval up to node_dt (shootingNodeGrid). The default resolves
  /// the ~1 ms boundary layers of u at a fixed start and under the terminal weight; a value
  /// >= node_dt gives the uniform grid.
  double end_node_dt = 1.25e-4;
  double grading_ratio = 1.5;  ///< ratio of neighbouring spacings in the refined ends (> 1)
  double output_dt = 1e-3;     ///< grid of the reported solution [s]
  Algorithm algorithm = Algorithm::LBFGS;
  Parametrisation parametrisation = Parametrisation::CubicHermite;
  NodeScaling node_scaling = NodeScaling::InputScale;
  /// Coarse solves before the final one: level l = L, ..., 1 on the grid of node_dt 2^l
  /// (end_node_dt and grading_ratio unchanged), each started from the previous level's
  /// input evaluated at its nodes (the first from u = 0). Each level restarts L-BFGS
  /// without its memory. Default 0: a single solve.
  int continuation_levels = 0;
  /// Relative tolerance of the integrations on the coarse levels (their absolute
  /// tolerances scaled by continuation_rtol / adjoint.rtol): they need only a start.
  double continuation_rtol = 1e-7;
  /// NLopt ftol_rel of the coarse levels.
  double continuation_relative_tolerance = 1e-7;
  int max_evaluations = 3000;         ///< cost + gradient evaluations at most, all levels (NLopt maxeval)
  double relative_tolerance = 1e-10;  ///< NLopt ftol_rel of the final level: stop when a step changes the cost by less
  /// Stored correction pairs of L-BFGS, default 400. The tracking problems are
  /// ill-conditioned (the weak curvature R of the fast, boundary-layer components of u
  /// against the strong curvature of the pressure tracking), and one evaluation costs far
  /// more than the O(m n) work of the update, so a long memory pays (docs/performance.md).
  int lbfgs_memory = 400;
  /// The absolute tolerances of the cost quadrature and of the co-state are relative to the
  /// cost (AdjointOptions::cost_scale, set to the cost of a solve's start). When the cost
  /// falls below rescale_factor x that scale (NLopt stopval), L-BFGS restarts from its best
  /// point with the scale of the new cost, so that the gradient stays accurate relative to
  /// the cost as it drops by orders of magnitude from u = 0. 0: no restarts.
  double rescale_factor = 1e-2;
  /// When the final level stops on a small change of the cost or of the nodes, on roundoff,
  /// or because the line search fails (NLopt's generic failure: no decrease within the noise
  /// of the integrated cost), its best point is reported converged only if the infinity norm
  /// of its projected gradient over the variables (the change of J for a variable moved by
  /// one unit) is below this fraction of |J|, as PRONTO's accuracy_floor; otherwise the
  /// status is LineSearchFailed.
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
  /// A bound counts as crossed where its normalised slack is below -violation_tolerance
  /// (the state bounds are exterior penalties here, met only approximately).
  double violation_tolerance = 1e-7;
  /// Called after every evaluation with a one-line progress report.
  ProgressFn progress;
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

/// The state feedback of pre-stabilised shooting (ShootingOptions::Feedback::Lqr):
/// u = v + K (x_d(t) - x), x_d the desired state.
struct StateFeedback {
  using Curve = QuadraticTrackingCost::Curve;
  Eigen::MatrixXd K;  ///< nu x nx [SI]
  Curve desired_state;
  /// u from the feedforward v at (t, x).
  void input(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
             Eigen::Ref<Eigen::VectorXd> u) {
    if (t != t_ || xd_.size() != x.size()) {  // the closed-loop dynamics and cost ask at the same t
      xd_.resize(x.size());
      desired_state(t, xd_);
      t_ = t;
    }
    u = v;
    u.noalias() += K * (xd_ - x);
  }

 private:
  Eigen::VectorXd xd_;
  double t_ = std::numeric_limits<double>::quiet_NaN();  // the time of xd_
};

/// The closed loop x' = f(t, x, v + K (x_d(t) - x)) as a system with input v: Jacobians
/// f_x - f_u K and f_u. `f` and `feedback` must outlive it.
class FeedbackDynamics final : public DynamicsFunction {
 public:
  FeedbackDynamics(DynamicsFunction& f, StateFeedback& feedback) : f_(f), fb_(feedback), u_(f.inputDimension()) {}
  int stateDimension() const override { return f_.stateDimension(); }
  int inputDimension() const override { return f_.inputDimension(); }
  Eigen::VectorXd stateScale() const override { return f_.stateScale(); }
  Eigen::VectorXd inputScale() const override { return f_.inputScale(); }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                Eigen::Ref<Eigen::VectorXd> xdot) override {
    fb_.input(t, x, v, u_);
    f_.evaluate(t, x, u_, xdot);
  }
  void linearize(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                 Eigen::Ref<Eigen::VectorXd> xdot, Eigen::Ref<Eigen::MatrixXd> fx,
                 Eigen::Ref<Eigen::MatrixXd> fu) override {
    fb_.input(t, x, v, u_);
    f_.linearize(t, x, u_, xdot, fx, fu);
    fx.noalias() -= fu * fb_.K;
  }

 private:
  DynamicsFunction& f_;
  StateFeedback& fb_;
  Eigen::VectorXd u_;
};

/// A cost l(t, x, u), m(T, x) seen through the same feedback: l(t, x, v + K (x_d - x)), with
/// gradients l_x - K' l_u and l_u. `base` and `feedback` must outlive it.
class FeedbackCost final : public CostFunction {
 public:
  FeedbackCost(CostFunction& base, StateFeedback& feedback) : base_(base), fb_(feedback) {}
  double running(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v) override {
    u_.resize(v.size());
    fb_.input(t, x, v, u_);
    return base_.running(t, x, u_);
  }
  void runningGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                       Eigen::Ref<Eigen::VectorXd> lx, Eigen::Ref<Eigen::VectorXd> lu) override {
    u_.resize(v.size());
    fb_.input(t, x, v, u_);
    base_.runningGradient(t, x, u_, lx, lu);
    lx.noalias() -= fb_.K.transpose() * lu;
  }
  double terminal(double t, const Eigen::Ref<const Eigen::VectorXd>& x) override { return base_.terminal(t, x); }
  void terminalGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> mx) override {
    base_.terminalGradient(t, x, mx);
  }

 private:
  CostFunction& base_;
  StateFeedback& fb_;
  Eigen::VectorXd u_;
};

/// u(t, x) = v(t) + K (x_d(t) - x) for simulate(): `v` and `feedback` must outlive it.
class FeedbackLaw final : public InputLaw {
 public:
  FeedbackLaw(InputLaw& v, StateFeedback& feedback) : v_(v), fb_(feedback), vt_(v.inputDimension()) {}
  int inputDimension() const override { return v_.inputDimension(); }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override {
    v_.evaluate(t, x, vt_);
    fb_.input(t, x, vt_, u);
  }
  bool stateJacobian(double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> dudx) override {
    dudx = -fb_.K;
    return true;
  }

 private:
  InputLaw& v_;
  StateFeedback& fb_;
  Eigen::VectorXd vt_;
};

/// The node times of the shooting back end on [0, T]: spacings end_node_dt,
/// end_node_dt r, end_node_dt r^2, ... (r = grading_ratio) from each end while below
/// node_dt and while both refined ends fit in T with room left between them, and between
/// them the fewest equal intervals of at most node_dt. end_node_dt >= node_dt gives the
/// uniform grid of ceil(T / node_dt) (at least 2) intervals. The first and last times are
/// exactly 0 and T. Throws std::invalid_argument for T, node_dt or end_node_dt not
/// positive, or grading_ratio <= 1 where the ends are refined.
std::vector<double> shootingNodeGrid(double T, double node_dt, double end_node_dt, double grading_ratio);

/// Solves `problem` by single shooting with NLopt. The solution is a simulation of the
/// optimal input on the output grid, SI; its summary has PRONTO's shape, with
/// one `iterations` entry per NLopt evaluation (cost + adjoint gradient): `cost` the
/// penalised cost, `decrement` the infinity norm of the projected gradient over the scaled
/// nodes, `step` 0; `simulations` = evaluations, `backward_sweeps` = adjoint passes;
/// `decrement` of the summary = that of the best point of the final level; `objective` the
/// eq. 14 cost without the penalty. The counters cover all continuation levels; the message
/// gives the evaluations per level and the restarts (rescale_factor). Status, from the final
/// level: NLopt's success, ftol/xtol stop, roundoff limit or generic failure (the L-BFGS line
/// search finds no decrease, typically at the noise floor of the integrated cost) ->
/// Converged if the projected gradient is below accuracy_floor |J|, LineSearchFailed
/// otherwise; maxeval or maxtime -> MaxIterations; a CVODES failure -> IntegratorFailed; any
/// other failure -> InvalidProblem.
template <DynamicsModel Model>
Solution<Model> solveByShooting(const TrackingProblem<Model>& problem, const ShootingOptions& options = {});

extern template Solution<ShaketableModel<double>> solveByShooting<ShaketableModel<double>>(
    const TrackingProblem<ShaketableModel<double>>&, const ShootingOptions&);
extern template Solution<HybridPressureModel<double>> solveByShooting<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const ShootingOptions&);
// The table carrying a specimen of 1 to kMaxSpecimenModes modes (models/table_model.hpp).
#define SHAKETRAJ_EXTERN_SHOOTING_SPECIMEN(N)                                               \
  extern template Solution<SpecimenTableModel<ShaketableModel<double>, N>> solveByShooting( \
      const TrackingProblem<SpecimenTableModel<ShaketableModel<double>, N>>&, const ShootingOptions&);
SHAKETRAJ_FOR_EACH_SPECIMEN_MODES(SHAKETRAJ_EXTERN_SHOOTING_SPECIMEN)
#undef SHAKETRAJ_EXTERN_SHOOTING_SPECIMEN

}  // namespace shaketraj
