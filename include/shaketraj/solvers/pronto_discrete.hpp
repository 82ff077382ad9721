#pragma once
/// \file pronto_discrete.hpp
/// The discrete back end of PRONTO (docs/algorithms.md#discrete-back-end): the problem is
/// discretised first, then optimised exactly by the driver (solvers/pronto_driver.hpp).
///
/// On the grid t_k = k h (k = 0..N) the input is linear over each step, from its value u_k
/// at the step's start to u_k+1 at its end (a first-order hold: the drive is continuous and
/// represented to O(h^2), so the optimum's cost is O(h^4) from the continuous one's for a
/// smooth drive). One classical Runge-Kutta step (RK4, its stages at the inputs of their
/// times) gives the step map x_k+1 = Phi_k(x_k, u_k, u_k+1) and, from the same four stages,
/// the step cost c_k = h/6 (l_1 + 2 l_2 + 2 l_3 + l_4), l_i the running cost (tracking +
/// barrier) at stage i. The discrete problem is
///   min sum_k c_k(x_k, u_k, u_k+1) + 1/2 ||x_N - x_T||_P1^2  over u_0..u_N,  x_0 given.
/// Every quantity the driver compares (costs, decrements) is a deterministic smooth
/// function of the iterate: there is no integration noise, so Newton converges to
/// rounding-level decrements.
///
/// The optimisation runs on the augmented state xi_k = (x_k, u_k) with the input
/// w_k = u_k+1: xi_k+1 = (Phi_k(x_k, u_k, w_k), w_k), a system of the form PRONTO takes, with
/// one more step in front, xi_0 = (x_0, w_-1), that chooses u_0 (x_0 is fixed). What the back
/// end does for the driver (everything in the model's scaled variables):
///  - the backward sweep along the current trajectory: the step Jacobians and the step-cost
///    gradient; the discrete time-varying LQR Riccati recursion of the regulator (weights
///    h Q_r, h R_r; its gain K_r,k defines the projection); the co-state lambda_k of h o P
///    along the closed loop; and the Riccati recursion of the LQ problem on the tangent
///    space with the second-order terms W_k = Hessian of c_k + lambda_k+1' Phi_k over
///    (x_k, u_k, u_k+1). W_k is exact: the model's calcHess at the four stages, carried
///    through the stages by their forward tangents and a second-order adjoint
///    (Rk4StepMap::contract). Where a step's Hessian over its end input falls below
///    newton_blend_high of the input cost's own share, R h / 3 (kEndInputShare), that
///    step's second-order terms of the dynamics fade out (entirely below
///    newton_blend_low), as in the continuous back end's test on R + lambda f_uu against
///    R, whatever the step; and an LQ input Hessian that the second-order terms
///    carried in from later steps make smaller than newton_blend_low x R h is raised to that
///    floor; a Riccati escape is a breakdown the driver answers with a first-order sweep;
///  - the barrier's multiplier estimates at the RK4 stages (BarrierMultipliers,
///    core/barrier.hpp), updated at every accepted step, give the sweep's barrier Hessians
///    (primal-dual; BarrierOptions::primal_dual);
///  - the direction (z, v) and Dh(xi) zeta by one linear forward pass;
///  - the trials: the closed-loop roll-out w_k = w_k^xi + gamma v_k + K_r,k (xi_k^xi +
///    gamma z_k - xi_k), x_k+1 = Phi_k(x_k, u_k, w_k).
///
/// The grid: N = ceil(T / step) equal steps; when the problem gives a reference period (the
/// record's sampling step, TrackingProblem::reference_period) and T is a whole number of
/// periods, h divides the period (or is a whole number of periods, for periods shorter than
/// the step), so that the reference's knots are step ends.
///
/// Stability of the explicit scheme: RK4's stability region reaches h |lambda| = 2.8 on the
/// imaginary and 2.79 on the negative real axis. Table A's oil column at mid-stroke
/// (eigenvalues about -6 +- 231i rad/s) gives h |lambda| = 0.46 at h = 2 ms; with a chamber
/// pressure near the supply or return pressure the orifice law is steep and a step can fall
/// outside. So the back end verifies the result: every step is checked (rk4Amplification,
/// the eigenvalues of h f_x at the step's start, computed only where ||h f_x|| in scaled
/// variables exceeds kRk4SafeRadius), and a step outside the region makes the status IntegratorFailed
/// with the time and h |lambda| in the message: use a smaller step or the continuous back
/// end. A roll-out that blows up during the iteration has a non-finite cost, which the line
/// search rejects.
///
/// Storage: the trajectory, gains, linearisation and direction on the grid, preallocated
/// once per solve; the inner loops allocate nothing (the list of the stage points near a bound,
/// Iterate::near, grows only when more points come near than ever before). The matrix
/// products of the step map and the Riccati recursions, and their matrix-vector products, are
/// lazy (coefficient-based): Eigen would hand a fixed-size product of more than 20 rows,
/// columns and depth in all (the table with a specimen's 8 to 11 states) to its blocked GEMM
/// kernel, and a matrix-vector product of more than 8 rows and depth to its GEMV kernel,
/// whose set-up costs more than the product at these sizes. The products use the operands'
/// structure: the augmented step's rows of the next input are zero in A (that input is w), the
/// step map's first stage has the identity for its state tangent, a stage's input is a fixed
/// blend of u_k and u_k+1, and of a symmetric result (W, P, P_r) only the lower triangle is
/// formed.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/core/scaled_problem.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/solvers/pronto_driver.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// The number of equal steps of `problem`'s horizon for a target step: ceil(T / step), or,
/// when the problem has a reference period p and T is a whole number of periods, the count
/// whose step divides p (p / ceil(p / step)) or is a whole number of periods
/// (p floor(step / p), for p shorter than the step).
template <class Model>
int discreteSteps(const TrackingProblem<Model>& problem, double step) {
  const double T = problem.T, p = problem.reference_period;
  if (p > 0.0) {
    const double periods = T / p;
    if (std::abs(periods - std::round(periods)) <= 1e-9 * std::max(1.0, periods)) {
      const double h = p >= step ? p / std::ceil(p / step - 1e-9) : p * std::floor(step / p + 1e-9);
      return std::max(1, static_cast<int>(std::lround(T / h)));
    }
  }
  return std::max(1, static_cast<int>(std::ceil(T / step - 1e-9)));
}

/// A tracking problem in the model's scaled variables (core/scaled_problem.hpp) with its
/// grid: N steps of h = T / N (discreteSteps), and the reference sampled on the half-step
/// grid (the RK4 stages are at the steps' ends and middles).
template <class Model>
struct DiscreteProblem : ScaledProblem<Model> {
  using Base = ScaledProblem<Model>;
  using typename Base::Input;
  using typename Base::State;
  int steps = 0;          ///< N
  double h = 0.0;         ///< step [s]
  std::vector<State> xd;  ///< scaled reference at t = j h / 2, j = 0..2N
  std::vector<Input> ud;
  State target = State::Zero();  ///< scaled target of the terminal term

  DiscreteProblem() = default;
  /// Scales `problem` (which must outlive this) and samples its reference on the grid of
  /// discreteSteps(problem, step).
  DiscreteProblem(const TrackingProblem<Model>& problem, double step) : Base(problem) {
    steps = discreteSteps(problem, step);
    h = problem.T / steps;
    xd.resize(2 * static_cast<std::size_t>(steps) + 1);
    ud.resize(xd.size());
    for (std::size_t j = 0; j < xd.size(); ++j) {
      const double t = j + 1 == xd.size() ? problem.T : 0.5 * h * static_cast<double>(j);
      this->reference(t, xd[j], ud[j]);
    }
    target = this->terminalTarget();
  }
  /// Time of grid point k.
  double time(int k) const { return k == steps ? this->p->T : h * k; }
  /// Terminal cost 1/2 ||x - x_T||_P1^2 (scaled).
  double terminal(const State& x) const { return Base::terminal(x, target); }
};

/// One RK4 step of the scaled model with the input linear over the step, and the step
/// cost from the same stages: x+ = Phi(y), c(y) with y = (x, u0, u1), the state at the
/// step's start and the input at its start and end; stage i is at time t + c_i h with the
/// input (1 - c_i) u0 + c_i u1. Its derivatives: `linearize` gives Phi_y, c_y by forward
/// tangents of the stages; `contract` the Hessian over y of lambda' Phi + c by a second-order
/// adjoint of the stages: with Y_i = (X_i, u_i) the stage points, J_i = dY_i/dy and rho_i the
/// adjoint of the stage slope k_i,
///   Hess(lambda' Phi + c) = sum_i J_i' (sum_j rho_i,j Hess f_j(Y_i) + h w_i Hess l(Y_i)) J_i,
/// exact because every other operation of the step is linear.
template <class Model>
class Rk4StepMap {
 public:
  using Problem = DiscreteProblem<Model>;
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NP = NX + NU;      ///< a stage point (X_i, u_i)
  static constexpr int NY = NX + 2 * NU;  ///< the step's variables (x, u0, u1)
  using State = typename Problem::State;
  using Input = typename Problem::Input;
  using MatX = typename Problem::MatX;
  using MatXU = typename Problem::MatXU;
  using MatU = typename Problem::MatU;
  using MatP = Eigen::Matrix<double, NP, NP>;  // Hessian at a stage point
  using MatY = Eigen::Matrix<double, NY, NY>;  // Hessian over the step's variables
  using MatXY = Eigen::Matrix<double, NX, NY>;
  using MatPY = Eigen::Matrix<double, NP, NY>;
  using RowY = Eigen::Matrix<double, 1, NY>;
  using MatUUY = Eigen::Matrix<double, NU, NY>;

  /// Running-cost parts of one step.
  struct StepCost {
    double cost = 0.0;      ///< with the barrier
    double tracking = 0.0;  ///< without
    double barrier = 0.0;   ///< h-weighted unweighted barrier sum (cost = tracking + epsilon barrier)
  };

  /// The step map of the discretised `S` (which must outlive it).
  explicit Rk4StepMap(const Problem& S) : S_(S) {
    for (int i = 0; i < 4; ++i) {
      MatUUY& du = du_[static_cast<std::size_t>(i)];
      du.setZero();
      du.template middleCols<NU>(NX) = (1.0 - kC[i]) * MatU::Identity();
      du.template rightCols<NU>() = kC[i] * MatU::Identity();
    }
  }

  /// x+ = Phi_k(x, u0, u1) and the step cost of step k; `min_slack` is lowered to the
  /// smallest slack of the stages; `stage_slacks`, when given, receives the slack of every
  /// constraint at every stage (stage-major: 4 x the constraint count). Returns false when a
  /// stage is not finite.
  bool advance(int k, const State& x, const Input& u0, const Input& u1, State& xn, StepCost& c, double& min_slack,
               double* stage_slacks = nullptr) {
    const double h = S_.h, t = S_.h * k;
    const std::size_t j = 2 * static_cast<std::size_t>(k);
    State X = x, f;
    c = StepCost{};
    xn = x;
    for (int i = 0; i < 4; ++i) {
      const Input u = stageInput(i, u0, u1);
      S_.template model<0>(d_, X, u, t + kC[i] * h, f, nullptr, nullptr, nullptr);
      const std::size_t r = j + kRef[i];
      double tr = 0.0, br = 0.0;
      const double l = S_.cost(X, u, S_.xd[r], S_.ud[r], &tr, &br, &min_slack,
                               stage_slacks ? stage_slacks + static_cast<std::size_t>(i) * S_.constraints() : nullptr);
      c.cost += kW[i] * h * l;
      c.tracking += kW[i] * h * tr;
      c.barrier += kW[i] * h * br;
      xn += (kW[i] * h) * f;
      if (i < 3) X = x + (kC[i + 1] * h) * f;
    }
    return xn.allFinite() && std::isfinite(c.cost);
  }

  /// Phi_k(x, u0, u1)'s Jacobian Phi_y and the step cost's gradient c_y. With
  /// `second_order` the stage Hessians are kept for contract(). `multipliers`, when given, are
  /// the barrier's multiplier estimates at the step's stages (as advance() orders its slacks):
  /// the cost Hessians are then the primal-dual ones (ScaledProblem::costDiff).
  void linearize(int k, const State& x, const Input& u0, const Input& u1, bool second_order, MatXY& dPhi, RowY& dc,
                 const double* multipliers = nullptr) {
    const double h = S_.h, t = S_.h * k;
    const std::size_t j = 2 * static_cast<std::size_t>(k);
    second_ = second_order;
    State X = x, f;
    MatXY dX = MatXY::Zero();  // dX_i / dy
    dX.template leftCols<NX>().setIdentity();
    dPhi = dX;
    dc.setZero();
    MatX fx;
    MatXU fu;
    State lx;
    Input lu;
    for (int i = 0; i < 4; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      Stage& s = st_[ii];
      const Input u = stageInput(i, u0, u1);
      const double ti = t + kC[i] * h;
      const std::size_t r = j + kRef[i];
      if (second_order) {
        S_.template model<2>(s.d, X, u, ti, f, &fx, &fu, nullptr);  // its Hessians stay in s.d.H
      } else {
        S_.template model<1>(s.d, X, u, ti, f, &fx, &fu, nullptr);
      }
      S_.costDiff(X, u, S_.xd[r], S_.ud[r], lx, lu, &s.lyy,
                  multipliers ? multipliers + ii * S_.constraints() : nullptr);
      s.J.template topRows<NX>() = dX;
      s.J.template bottomRows<NU>() = du_[ii];
      s.fx = fx;
      s.lx = lx;
      MatXY dk;  // dk_i / dy
      slopeTangent(i, fx, fu, dX, dk);
      dc.noalias() += (kW[i] * h) * (lx.transpose().lazyProduct(dX) + lu.transpose() * du_[ii]);
      dPhi += (kW[i] * h) * dk;
      if (i < 3) {
        dX.setZero();
        dX.template leftCols<NX>().setIdentity();
        dX += (kC[i + 1] * h) * dk;
        X = x + (kC[i + 1] * h) * f;
      }
    }
  }

  /// Phi_k's Jacobian Phi_y only, as linearize() gives it (the same operations), without the
  /// cost's derivatives and keeping nothing for contract(): what the regulator needs.
  void jacobian(int k, const State& x, const Input& u0, const Input& u1, MatXY& dPhi) {
    const double h = S_.h, t = S_.h * k;
    State X = x, f;
    MatXY dX = MatXY::Zero();
    dX.template leftCols<NX>().setIdentity();
    dPhi = dX;
    MatX fx;
    MatXU fu;
    for (int i = 0; i < 4; ++i) {
      S_.template model<1>(d_, X, stageInput(i, u0, u1), t + kC[i] * h, f, &fx, &fu, nullptr);
      MatXY dk;
      slopeTangent(i, fx, fu, dX, dk);
      dPhi += (kW[i] * h) * dk;
      if (i < 3) {
        dX.setZero();
        dX.template leftCols<NX>().setIdentity();
        dX += (kC[i + 1] * h) * dk;
        X = x + (kC[i + 1] * h) * f;
      }
    }
  }

  /// After linearize(): the Hessian W over y of lambda' Phi + c, as G + theta D: G =
  /// sum_i J_i' (h w_i Hess l(Y_i)) J_i the Gauss-Newton part (cost Hessians only), D the part
  /// with the dynamics' second derivatives (needs linearize(second_order = true); else theta
  /// is 0). `theta(Guu, Duu)` picks the weight in [0, 1] from the blocks of G and D over the
  /// step's last input (its end value, the input the LQ problem solves for); W is then formed
  /// with one congruence per stage. Returns theta.
  template <class Theta>
  double contract(const State& lambda, Theta&& theta, MatY& W) const {
    const double h = S_.h;
    std::array<MatP, 4> G, D;
    MatU Guu = MatU::Zero(), Duu = MatU::Zero();
    State sigma = State::Zero();  // adjoint of the next stage point X_i+1
    for (int i = 3; i >= 0; --i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const Stage& s = st_[ii];
      // adjoint of k_i: directly in Phi, and through X_i+1 = x + c_i+1 h k_i
      const State rho = (kW[i] * h) * lambda + (i < 3 ? kC[i + 1] * h : 0.0) * sigma;
      const auto Ju = s.J.template rightCols<NU>();
      G[ii] = (kW[i] * h) * s.lyy;
      Guu.noalias() += Ju.transpose() * G[ii].lazyProduct(Ju);
      if (second_) {
        D[ii] = S_.scaledContraction(s.d.H, rho);
        Duu.noalias() += Ju.transpose() * D[ii].lazyProduct(Ju);
      }
      sigma.noalias() = s.fx.transpose().lazyProduct(rho);
      sigma += (kW[i] * h) * s.lx;
    }
    const double th = second_ ? theta(Guu, Duu) : 0.0;
    // W = sum_i J_i' M_i J_i, M_i = G_i + th D_i, with J_i = (dX_i; du_i): the first stage is
    // the step's start, J_0 = (I, 0, 0; 0, I, 0), so its term is M_0 on (x, u0); for the others
    // M_i J_i = M_i,x dX_i + M_i,u du_i (du_i = (0, (1 - c_i) I, c_i I)) and, W being symmetric,
    // only its lower triangle is formed, then mirrored
    W.setZero();
    const auto stageM = [&](std::size_t i) { return th > 0.0 ? MatP(G[i] + th * D[i]) : G[i]; };
    {
      const MatP M = stageM(0);
      W.template topLeftCorner<NP, NP>() = M;
    }
    for (std::size_t i = 1; i < 4; ++i) {
      const MatP M = stageM(i);
      const MatPY& J = st_[i].J;
      MatPY MJ;
      MJ.noalias() = M.template leftCols<NX>().lazyProduct(J.template topRows<NX>());
      MJ.template middleCols<NU>(NX) += (1.0 - kC[i]) * M.template rightCols<NU>();
      MJ.template rightCols<NU>() += kC[i] * M.template rightCols<NU>();
      W.template triangularView<Eigen::Lower>() += J.transpose().lazyProduct(MJ);
    }
    W.template triangularView<Eigen::StrictlyUpper>() = W.transpose();
    return th;
  }

 private:
  static Input stageInput(int i, const Input& u0, const Input& u1) { return (1.0 - kC[i]) * u0 + kC[i] * u1; }
  /// dk_i / dy = f_x dX_i + f_u du_i of stage i's slope; at the first stage dX_0 = (I, 0, 0).
  void slopeTangent(int i, const MatX& fx, const MatXU& fu, const MatXY& dX, MatXY& dk) const {
    if (i == 0) {
      dk.setZero();
      dk.template leftCols<NX>() = fx;
    } else {
      dk.noalias() = fx.lazyProduct(dX);
    }
    dk.noalias() += fu * du_[static_cast<std::size_t>(i)];
  }

  struct Stage {
    typename Model::Data d;  // the model at the stage point, with its (unscaled) Hessians
    MatP lyy;
    MatPY J;  // dY_i / dy
    MatX fx;
    State lx;
  };
  static constexpr double kC[4] = {0.0, 0.5, 0.5, 1.0};
  static constexpr double kW[4] = {1.0 / 6, 2.0 / 6, 2.0 / 6, 1.0 / 6};

 public:
  /// The share of a step's input cost curvature that falls on its end input u_k+1:
  /// sum_i w_i c_i^2 = 1/3 (the cost integral of h R over the step, input linear in
  /// the stages' c_i). The step's Hessian over u_k+1 is compared with h R times this.
  static constexpr double kEndInputShare =
      kW[0] * kC[0] * kC[0] + kW[1] * kC[1] * kC[1] + kW[2] * kC[2] * kC[2] + kW[3] * kC[3] * kC[3];

 private:
  static constexpr std::size_t kRef[4] = {0, 1, 1, 2};  // reference sample of stage i (half steps)
  const Problem& S_;
  typename Model::Data d_;
  std::array<Stage, 4> st_;
  std::array<MatUUY, 4> du_;  // d u_i / dy
  bool second_ = false;
};

/// Largest amplification |R(z)| of RK4, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, over the
/// eigenvalues z of `hA` (h times a Jacobian f_x, square) with Re z <= 0, i.e. over the modes
/// that the exact flow does not amplify; above 1 the step is numerically unstable there.
/// `h_lambda` receives the largest |z| of the eigenvalues. Compiled once for every size (the
/// eigenvalues of a dynamic matrix: an eigen-solver per fixed size costs more compilation than
/// the rest of a back end's checks; this runs only on the steps the test below lets through).
double rk4AmplificationOfEigenvalues(const Eigen::Ref<const Eigen::MatrixXd>& hA, double* h_lambda = nullptr);

/// A half disk |z| <= kRk4SafeRadius, Re z <= 0, that lies inside RK4's stability region
/// |R(z)| <= 1: the region's boundary comes nearest to 0 in the left half plane at |z| = 2.6156
/// (it meets the imaginary axis at 2.83 and the negative real axis at 2.79); tested.
inline constexpr double kRk4SafeRadius = 2.5;

/// rk4AmplificationOfEigenvalues, or 0 when ||hA||_inf <= kRk4SafeRadius (every eigenvalue
/// then has |z| <= ||hA||_inf, so those with Re z <= 0 lie in the safe half disk: no
/// eigenvalue computation needed, and `h_lambda` is set to 0).
template <int NX>
double rk4Amplification(const Eigen::Matrix<double, NX, NX>& hA, double* h_lambda = nullptr) {
  if (h_lambda) *h_lambda = 0.0;
  if (hA.cwiseAbs().rowwise().sum().maxCoeff() <= kRk4SafeRadius) return 0.0;
  return rk4AmplificationOfEigenvalues(hA, h_lambda);
}

/// The discrete back end (see the file comment) for the PRONTO driver; its building blocks
/// (rollout, backward, direction, openLoopGradient) are public for the tests and for users
/// of the discrete map.
template <class Model_>
class DiscreteBackend {
 public:
  using Model = Model_;
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NS = NX + NU;  ///< the augmented state xi = (x, u)
  using Problem = DiscreteProblem<Model>;
  using StepMap = Rk4StepMap<Model>;
  using State = typename Problem::State;
  using Input = typename Problem::Input;
  using MatX = typename Problem::MatX;
  using MatU = typename Problem::MatU;
  using MatXU = typename Problem::MatXU;
  using Aug = Eigen::Matrix<double, NS, 1>;
  using MatS = Eigen::Matrix<double, NS, NS>;
  using MatSU = Eigen::Matrix<double, NS, NU>;
  using MatUS = Eigen::Matrix<double, NU, NS>;
  using MatY = typename StepMap::MatY;

  /// A trajectory of the discrete system (scaled): x_0..x_N and the inputs u_0..u_N at the
  /// grid points (linear between them), its cost, and (with the primal-dual Hessians) the
  /// slacks below BarrierOptions::multiplier_slack of the constraints at the RK4 stages, the
  /// points the multiplier estimates are kept at: index (4 k + stage) x constraints +
  /// constraint, increasing.
  struct Iterate {
    std::vector<State> x;
    std::vector<Input> u;
    ProntoCost c;
    std::vector<PointSlack> near;
  };

  /// The back end with the driver's options (the regulator weights, the Newton blend) and
  /// its own; both must outlive it.
  DiscreteBackend(const ProntoOptions& driver, const DiscreteBackendOptions& options) : po_(driver), opt_(options) {}

  // ---- the building blocks ----
  /// Roll-out of the discrete closed loop from x_0: u_0 = u_0^xi + gamma v_-1 and
  /// u_k+1 = u_k+1^xi + gamma v_k + K_r,k (xi_k^xi + gamma z_k - xi_k) (gamma = 0 and no
  /// direction: the projection of xi itself). False if not finite.
  bool rollout(const Problem& S, const Iterate& xi, double gamma, bool with_direction, Iterate& out);
  /// Backward sweep: linearisation, regulator, co-state and (unless regulator_only) the LQ
  /// problem with (newton) or without the second-order terms. False on a Newton breakdown
  /// (its Riccati solution escapes, or its input Hessian is not positive definite), with the
  /// reason in `why`. `second_weight` multiplies the second-order terms of a Newton sweep
  /// (the driver's damping after a breakdown).
  bool backward(const Problem& S, const Iterate& xi, bool regulator_only, bool newton, std::string* why,
                double second_weight = 1.0);
  /// The direction of the last backward sweep; returns Dh(xi) zeta.
  double direction(const Problem& S);
  /// Gradient of the open-loop cost sum c_k + m(x_N) over u_0..u_N along the trajectory xi
  /// (the discrete adjoint of the steps).
  void openLoopGradient(const Problem& S, const Iterate& xi, std::vector<Input>& g);
  /// Steps whose second-order terms were (partly) faded in the last Newton sweep.
  long fadedSteps() const { return faded_; }
  /// The problem of the running solve.
  const Problem& problem() const { return S_; }
  /// The iterate of the running solve.
  const Iterate& iterate() const { return xi_; }

  // ---- the driver's interface (solvers/pronto_driver.hpp) ----
  std::string name() const;
  std::string setup(const TrackingProblem<Model>& problem, SolverSummary& summary);
  ScaledProblem<Model>& scaled() { return S_; }
  void firstCurve(const Solution<Model>* warm_start);
  void regulate() { backward(S_, xi_, /*regulator_only=*/true, false, nullptr); }
  ProntoCost project() {
    gamma_ = 0.0;
    rollout(S_, xi_, 0.0, false, trial_);
    return trial_.c;
  }
  ProntoDirection direction(ProntoOrder order, double second_order_weight = 1.0);
  ProntoCost tryStep(double gamma) {
    gamma_ = gamma;
    rollout(S_, xi_, gamma, true, trial_);
    return trial_.c;
  }
  /// The trial becomes the iterate; with BarrierOptions::primal_dual the multiplier estimates
  /// follow the step that led to it (core/barrier.hpp).
  void accept() {
    std::swap(xi_, trial_);
    if (po_.barrier.primal_dual && S_.constraints() > 0)
      multipliers_.update(xi_.near, gamma_, S_.epsilon, S_.barrier, po_.barrier);
  }
  ProntoCost& current() { return xi_.c; }
  double accuracyFloor() const { return opt_.accuracy_floor; }
  /// Deterministic costs: a line search verifies any step down to rounding.
  double resolvableDecrement() const { return 0.0; }
  /// The barrier's Hessian is the primal-dual one (BarrierOptions::primal_dual, with bounds).
  bool primalDual() const { return po_.barrier.primal_dual && S_.constraints() > 0; }
  /// The bounds are checked at every grid point (the input is linear between them).
  std::size_t points() const { return xi_.x.size(); }
  double pointTime(std::size_t k) const { return S_.time(static_cast<int>(k)); }
  double pointSlack(std::size_t j, std::size_t k) const { return S_.slack(j, xi_.x[k], xi_.u[k]); }
  std::string verify() const;
  bool sensitivity(OptimumSensitivity<NX>& out);
  void output(Solution<Model>& sol) const;

 private:
  // One step of the augmented system: xi_j+1 = A xi_j + B w (linearised), index j = k + 1
  // for the step k of the grid, j = 0 for the step that chooses u_0.
  struct StepStore {
    MatS A;  // its rows of the next input state are zero (that state is w)
    MatSU B;
    MatUS Kr, Ko;
    Input vo;
    Aug a;
    Input b;
    MatU Ruu_inv;  // inverse input Hessian of the LQ problem (for the sensitivities)
  };
  void allocate(const Problem& S);
  static Aug aug(const State& x, const Input& u) {
    Aug y;
    y << x, u;
    return y;
  }

  static constexpr double kEscape = 1e12;  // |P| beyond this multiple of the weights and curvature is an escape
  static constexpr double kAmplificationSlack = 1e-12;  // rounding allowance on |R(z)| <= 1
  const ProntoOptions& po_;
  const DiscreteBackendOptions& opt_;
  Problem S_;
  Iterate xi_, trial_;
  std::vector<StepStore> store_;  // N + 1 steps
  std::vector<Aug> z_;            // z_j of xi_j-1, j = 0..N+1 (z_0 = 0: x_0 and the dummy u_-1 fixed)
  std::vector<Input> v_;          // v_j, j = 0..N
  State mx_ = State::Zero();
  State lambda0_ = State::Zero();    // co-state of x_0 of the last full sweep
  MatX P0_ = MatX::Zero();           // Riccati matrix of x_0 (u_0 optimised) of the last full sweep
  long faded_ = 0;                   // steps whose second-order terms were faded in the last Newton sweep
  long raised_ = 0;                  // steps whose LQ input Hessian was raised to its floor in the last Newton sweep
  BarrierMultipliers multipliers_;   // at the RK4 stages of the iterate (Iterate::near's order)
  std::vector<double> stage_slack_;  // one step's slacks (rollout) or estimates (backward): 4 x constraints
  double gamma_ = 0.0;               // the length of the last trial step (0: a projection)
  bool primal_dual_sweep_ = false;   // the sweep of direction() uses the multiplier estimates
  SolverSummary* sum_ = nullptr;     // the running solve's summary (evaluations) ...
  ProntoDetails* det_ = nullptr;     // ... and its PRONTO counters
};

// ======================= implementation =======================

template <class Model>
void DiscreteBackend<Model>::allocate(const Problem& S) {
  const std::size_t N = static_cast<std::size_t>(S.steps);
  store_.resize(N + 1);
  z_.resize(N + 2);
  v_.resize(N + 1);
}

template <class Model>
std::string DiscreteBackend<Model>::name() const {
  char b[96];
  std::snprintf(b, sizeof b, "PRONTO (discrete, rk4, linear input, h = %g s)", S_.h > 0 ? S_.h : opt_.step);
  return b;
}

template <class Model>
std::string DiscreteBackend<Model>::setup(const TrackingProblem<Model>& problem, SolverSummary& summary) {
  if (!(opt_.step > 0) || !(opt_.step <= problem.T)) return "the discrete back end needs 0 < step <= T";
  sum_ = &summary;
  det_ = &summary.pronto.value();
  det_->fixed_step = true;
  S_ = Problem(problem, opt_.step);
  allocate(S_);
  return {};
}

template <class Model>
void DiscreteBackend<Model>::firstCurve(const Solution<Model>* warm_start) {
  const std::size_t NN = static_cast<std::size_t>(S_.steps);
  multipliers_.reset();
  xi_.x.resize(NN + 1);
  xi_.u.resize(NN + 1);
  for (std::size_t k = 0; k <= NN; ++k) {
    if (warm_start && !warm_start->t.empty()) {
      // the warm start linearly interpolated (its grid may differ)
      const double t = S_.time(static_cast<int>(k));
      const auto& ts = warm_start->t;
      const auto it = std::upper_bound(ts.begin(), ts.end(), t);
      const std::size_t j =
          ts.size() < 2
              ? 0
              : std::min<std::size_t>(ts.size() - 2,
                                      static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - ts.begin()) - 1)));
      const double s = ts.size() < 2 ? 0.0 : std::clamp((t - ts[j]) / (ts[j + 1] - ts[j]), 0.0, 1.0);
      const std::size_t j1 = ts.size() < 2 ? j : j + 1;
      xi_.x[k] = ((1 - s) * warm_start->x[j] + s * warm_start->x[j1]).cwiseQuotient(S_.sx);
      xi_.u[k] = ((1 - s) * warm_start->u[j] + s * warm_start->u[j1]).cwiseQuotient(S_.su);
    } else {
      xi_.x[k] = S_.xd[2 * k];
      xi_.u[k] = S_.ud[2 * k];
    }
  }
}

template <class Model>
bool DiscreteBackend<Model>::rollout(const Problem& S, const Iterate& xi, double gamma, bool with_direction,
                                     Iterate& out) {
  const auto clock0 = std::chrono::steady_clock::now();
  allocate(S);
  const int N = S.steps;
  const std::size_t NN = static_cast<std::size_t>(N);
  StepMap phi(S);
  out.x.resize(NN + 1);
  out.u.resize(NN + 1);
  const std::size_t nc = S.constraints();
  const bool keep_near = po_.barrier.primal_dual && nc > 0;
  out.near.clear();
  stage_slack_.resize(4 * nc);
  out.x[0] = S.p->x0.cwiseQuotient(S.sx);
  out.u[0] = with_direction ? Input(xi.u[0] + gamma * v_[0]) : xi.u[0];
  out.c = ProntoCost{};
  out.c.cost = 0.0;
  bool ok = true;
  typename StepMap::StepCost c;
  for (int k = 0; k < N && ok; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const StepStore& s = store_[kk + 1];
    const Aug dev = aug(xi.x[kk] - out.x[kk], xi.u[kk] - out.u[kk]);
    if (with_direction)
      out.u[kk + 1] = xi.u[kk + 1] + gamma * v_[kk + 1] + s.Kr * (dev + gamma * z_[kk + 1]);
    else
      out.u[kk + 1] = xi.u[kk + 1] + s.Kr * dev;
    ok = phi.advance(k, out.x[kk], out.u[kk], out.u[kk + 1], out.x[kk + 1], c, out.c.min_slack,
                     keep_near ? stage_slack_.data() : nullptr);
    if (keep_near)
      for (std::size_t i = 0; i < 4 * nc; ++i)
        if (stage_slack_[i] < po_.barrier.multiplier_slack)
          out.near.push_back(PointSlack{4 * kk * nc + i, stage_slack_[i]});
    out.c.cost += c.cost;
    out.c.tracking += c.tracking;
    out.c.barrier += c.barrier;
  }
  if (ok) {
    const double mT = S.terminal(out.x.back());
    out.c.cost += mT;
    out.c.tracking += mT;
  } else {
    out.c.cost = out.c.tracking = std::numeric_limits<double>::infinity();
  }
  if (det_) {
    sum_->evaluations += 1;
    det_->forward_stats.steps += N;
    det_->forward_stats.rhs_evals += 4L * N;
    det_->time_forward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
  return ok;
}

template <class Model>
bool DiscreteBackend<Model>::backward(const Problem& S, const Iterate& xi, bool regulator_only, bool newton,
                                      std::string* why, double second_weight) {
  const auto clock0 = std::chrono::steady_clock::now();
  allocate(S);
  const int N = S.steps;
  const double h = S.h;
  StepMap phi(S);
  // regulator weights on the augmented state (the input state is not weighted: the
  // regulator acts on it through w) and on w
  MatS Qr = MatS::Zero();
  Qr.template topLeftCorner<NX, NX>() = (po_.regulator_weight_scale * h) * S.Q;
  const MatU Rr = (po_.regulator_weight_scale * h) * S.R;
  // Terminal conditions: lambda_N = r_N = (m_x, 0), P_N = (P1, 0); the regulator from the ARE
  // of the linearisation at the final point (any other P_r,N makes K_r change within the
  // last steps, and the projection would turn that into a spike of the drive).
  const State xN = xi.x.back();
  mx_ = S.P1 * (xN - S.target);
  MatS Pr = MatS::Zero();
  {
    typename Model::Data d;
    State f;
    MatX A;
    MatXU B;
    S.template model<1>(d, xN, xi.u.back(), S.p->T, f, &A, &B, nullptr);
    try {
      Pr.template topLeftCorner<NX, NX>() =
          solveContinuousAre(A, B, S.Q * po_.regulator_weight_scale, S.R * po_.regulator_weight_scale);
    } catch (const std::runtime_error&) {
      Pr.template topLeftCorner<NX, NX>() = po_.regulator_weight_scale * S.Q;
    }
  }
  Aug lambda = aug(mx_, Input::Zero()), r = lambda;
  MatS P = MatS::Zero();
  P.template topLeftCorner<NX, NX>() = S.P1;
  // The escape threshold grows with the largest step Hessian met so far (per unit time):
  // near an active bound the barrier's curvature makes P legitimately that large.
  const double weights = 1.0 + S.P1.norm() + S.Q.norm();
  double curvature = 0.0;
  const double rmin = h * S.R.diagonal().minCoeff();
  const bool second = newton && !regulator_only;
  // the primal-dual Hessians: only along the running iterate, whose multipliers these are
  const std::size_t nc = S.constraints();
  const bool multipliers = primal_dual_sweep_ && &xi == &xi_ && nc > 0 && multipliers_.ready();
  if (multipliers) stage_slack_.resize(4 * nc);
  faded_ = 0;
  raised_ = 0;
  typename Model::Data dreg;  // the model workspace of the Taylor regulator
  typename StepMap::MatXY dPhi;
  typename StepMap::RowY dc;
  bool ok = true;
  for (int j = N; j >= 0; --j) {  // step j: the grid's step k = j - 1; j = 0 chooses u_0
    const std::size_t jj = static_cast<std::size_t>(j);
    StepStore& s = store_[jj];
    s.A.setZero();
    s.B.setZero();
    s.a.setZero();
    s.b.setZero();
    s.B.template bottomRows<NU>().setIdentity();  // the input state of xi_j+1 is w
    MatY W = MatY::Zero();
    if (j == 0) {
      s.A.template topLeftCorner<NX, NX>().setIdentity();  // x_0 passes; u_0 = w
    } else {
      const std::size_t k = jj - 1;
      if (regulator_only && opt_.taylor_first_regulator) {
        // Taylor steps of the linearised dynamics with the input linear over the step
        State f;
        MatX F;
        MatXU G;
        S.template model<1>(dreg, xi.x[k], xi.u[k], S.time(static_cast<int>(k)), f, &F, &G, nullptr);
        const MatX hF = h * F;
        dPhi.template leftCols<NX>() = MatX::Identity() + hF + 0.5 * hF * hF;
        dPhi.template middleCols<NU>(NX) = (0.5 * h) * G + (h * h / 3.0) * (F * G);
        dPhi.template rightCols<NU>() = (0.5 * h) * G + (h * h / 6.0) * (F * G);
      } else if (regulator_only) {
        phi.jacobian(static_cast<int>(k), xi.x[k], xi.u[k], xi.u[k + 1], dPhi);
      } else {
        if (multipliers) multipliers_.gather(4 * k * nc, 4 * nc, stage_slack_.data());
        phi.linearize(static_cast<int>(k), xi.x[k], xi.u[k], xi.u[k + 1], second, dPhi, dc,
                      multipliers ? stage_slack_.data() : nullptr);
        s.a = dc.template leftCols<NS>().transpose();
        s.b = dc.template rightCols<NU>().transpose();
      }
      s.A.template topRows<NX>() = dPhi.template leftCols<NS>();
      s.B.template topRows<NX>() = dPhi.template rightCols<NU>();
    }
    const MatS& A = s.A;
    const MatSU& B = s.B;
    const auto Ax = A.template topRows<NX>();  // A's other rows, of the next input state w, are zero
    // discrete LQR of the regulator
    const MatSU PrB = Pr.lazyProduct(B);
    const MatU Rr2 = Rr + B.transpose() * PrB;
    const MatUS PrBA = PrB.template topRows<NX>().transpose().lazyProduct(Ax);
    if constexpr (NU == 1)
      s.Kr = PrBA / Rr2(0, 0);
    else
      s.Kr = Rr2.ldlt().solve(PrBA);
    if (!regulator_only) {
      // the LQ problem on the tangent space with W = Hess(c_k + lambda_k+1' Phi_k)
      double theta = 0.0;
      if (j > 0) {
        theta = phi.contract(
            lambda.template head<NX>(),
            [&](const MatU& Guu, const MatU& Duu) {
              const MatU Wuu = Guu + Duu;
              double lmin;
              if constexpr (NU == 1)
                lmin = Wuu(0, 0);
              else
                lmin = Eigen::SelfAdjointEigenSolver<MatU>(0.5 * (Wuu + Wuu.transpose())).eigenvalues().minCoeff();
              const double curv = lmin / (StepMap::kEndInputShare * rmin);
              return second_weight *
                     std::clamp((curv - po_.newton_blend_low) / (po_.newton_blend_high - po_.newton_blend_low), 0.0,
                                1.0);
            },
            W);
        if (second && theta < 1.0) ++faded_;
      }
      const MatSU PB = P.lazyProduct(B);
      MatU Ruu = W.template bottomRightCorner<NU, NU>() + B.transpose() * PB;
      const MatUS Rux = W.template bottomLeftCorner<NU, NS>() + PB.template topRows<NX>().transpose().lazyProduct(Ax);
      const Input g = s.b + B.transpose() * r;
      // The LQ problem on the tangent space has a unique minimiser, a descent direction,
      // when every step's input Hessian is positive definite; where the second-order terms
      // (carried in P from the later steps) make it smaller than newton_blend_low x R h, it
      // is raised to that floor: the direction then minimises a slightly stiffer quadratic
      // model, and near a regular optimum (where the Newton model is positive definite) no
      // step is raised.
      const double floor = po_.newton_blend_low * rmin;
      bool pd = true;
      if constexpr (NU == 1) {
        if (second && Ruu(0, 0) < floor) {
          Ruu(0, 0) = floor;
          ++raised_;
        }
        pd = Ruu(0, 0) > 0.0;
        if (pd) {
          s.Ruu_inv(0, 0) = 1.0 / Ruu(0, 0);
          s.Ko = Rux * s.Ruu_inv(0, 0);
          s.vo = -g * s.Ruu_inv(0, 0);
        }
      } else {
        MatU Rs = 0.5 * (Ruu + Ruu.transpose());
        if (second) {
          const Eigen::SelfAdjointEigenSolver<MatU> es(Rs);
          if (es.eigenvalues().minCoeff() < floor) {
            Rs = es.eigenvectors() * es.eigenvalues().cwiseMax(floor).asDiagonal() * es.eigenvectors().transpose();
            ++raised_;
          }
        }
        const Eigen::LLT<MatU> Rf(Rs);
        pd = Rf.info() == Eigen::Success;
        if (pd) {
          s.Ko = Rf.solve(Rux);
          s.vo = -Rf.solve(g);
          s.Ruu_inv = Rf.solve(MatU::Identity());
        }
      }
      if (!pd) {
        if (why)
          *why = "LQ input Hessian not positive definite at t = " + std::to_string(S.time(std::max(0, j - 1))) + " s";
        ok = false;
        break;
      }
      // P = W_xx + A' P A - Rux' Ko, symmetric: its lower triangle, mirrored
      const MatS PA = P.template leftCols<NX>().lazyProduct(Ax);
      P.template triangularView<Eigen::Lower>() = W.template topLeftCorner<NS, NS>() +
                                                  Ax.transpose().lazyProduct(PA.template topRows<NX>()) -
                                                  Rux.transpose() * s.Ko;
      P.template triangularView<Eigen::StrictlyUpper>() = P.transpose();
      const Aug Ar = Ax.transpose().lazyProduct(r.template head<NX>());
      r = s.a + Ar - s.Ko.transpose() * g;
      curvature = std::max(curvature, W.norm() / h);
      if (!s.Ko.allFinite() || P.norm() > kEscape * (weights + curvature)) {
        if (why)
          *why =
              "Riccati solution of the LQ problem escapes at t = " + std::to_string(S.time(std::max(0, j - 1))) + " s";
        ok = false;
        break;
      }
      // co-state of h o P along the closed loop
      const Aug Al = Ax.transpose().lazyProduct(lambda.template head<NX>());
      lambda = Al + s.a - s.Kr.transpose() * (s.b + B.transpose() * lambda);
    }
    const MatS PrA = Pr.template leftCols<NX>().lazyProduct(Ax);
    Pr.template triangularView<Eigen::Lower>() =
        Qr + Ax.transpose().lazyProduct(PrA.template topRows<NX>()) - s.Kr.transpose() * PrBA;
    Pr.template triangularView<Eigen::StrictlyUpper>() = Pr.transpose();
  }
  if (ok && !regulator_only) {
    // after the step that chooses u_0: the value function of x_0 alone
    lambda0_ = lambda.template head<NX>();
    P0_ = P.template topLeftCorner<NX, NX>();
  }
  if (det_) {
    det_->backward_sweeps += 1;
    det_->backward_stats.steps += N;
    det_->backward_stats.rhs_evals += 4L * N;
    det_->backward_stats.jac_evals += 4L * N;
    det_->time_backward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
  return ok;
}

template <class Model>
double DiscreteBackend<Model>::direction(const Problem& S) {
  const int N = S.steps;
  double dh = 0.0;
  z_[0].setZero();
  for (int j = 0; j <= N; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    const StepStore& s = store_[jj];
    v_[jj] = s.vo - s.Ko * z_[jj];
    dh += s.a.dot(z_[jj]) + s.b.dot(v_[jj]);
    z_[jj + 1].noalias() = s.B * v_[jj];
    z_[jj + 1].template head<NX>() += s.A.template topRows<NX>().lazyProduct(z_[jj]);
  }
  return dh + mx_.dot(z_[static_cast<std::size_t>(N) + 1].template head<NX>());
}

template <class Model>
void DiscreteBackend<Model>::openLoopGradient(const Problem& S, const Iterate& xi, std::vector<Input>& g) {
  const int N = S.steps;
  StepMap phi(S);
  g.assign(static_cast<std::size_t>(N) + 1, Input::Zero());
  State lambda = S.P1 * (xi.x.back() - S.target);
  typename StepMap::MatXY dPhi;
  typename StepMap::RowY dc;
  for (int k = N - 1; k >= 0; --k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    phi.linearize(k, xi.x[kk], xi.u[kk], xi.u[kk + 1], false, dPhi, dc);
    const Eigen::Matrix<double, StepMap::NY, 1> gy = dPhi.transpose() * lambda + dc.transpose();
    g[kk] += gy.template segment<NU>(NX);
    g[kk + 1] += gy.template tail<NU>();
    lambda = gy.template head<NX>();
  }
}

template <class Model>
ProntoDirection DiscreteBackend<Model>::direction(ProntoOrder order, double second_order_weight) {
  ProntoDirection d;
  const bool newton = order == ProntoOrder::Newton;
  primal_dual_sweep_ = true;
  d.ok = backward(S_, xi_, false, newton, &d.why, second_order_weight);
  primal_dual_sweep_ = false;
  if (!d.ok) return d;
  d.dh = direction(S_);
  if (newton && faded_ > 0) d.note = "second-order terms faded on " + std::to_string(faded_) + " steps";
  if (newton && raised_ > 0)
    d.note +=
        (d.note.empty() ? "" : ", ") + std::string("input Hessian raised on ") + std::to_string(raised_) + " steps";
  return d;
}

template <class Model>
std::string DiscreteBackend<Model>::verify() const {
  typename Model::Data d;
  State f;
  MatX A;
  MatXU B;
  for (int k = 0; k < S_.steps; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    S_.template model<1>(d, xi_.x[kk], xi_.u[kk], S_.time(k), f, &A, &B, nullptr);
    double hl = 0.0;
    if (rk4Amplification<NX>((S_.h * A).eval(), &hl) > 1.0 + kAmplificationSlack) {
      char b[320];
      std::snprintf(b, sizeof b,
                    "the RK4 step h = %g s is outside its stability region at t = %.4f s (h |lambda| = %.3g): "
                    "use a smaller step or the continuous back end",
                    S_.h, S_.time(k), hl);
      return b;
    }
  }
  return {};
}

template <class Model>
bool DiscreteBackend<Model>::sensitivity(OptimumSensitivity<NX>& out) {
  out = OptimumSensitivity<NX>{};
  std::string why;
  if (!backward(S_, xi_, false, true, &why)) return false;
  // the closed loop of the LQ feedback on the augmented state, from (dx_0, 0) through the
  // step that chooses u_0: dxi_j+1 = (A_j - B_j K_o,j) dxi_j; its response to a terminal
  // co-state change ds (in x): dx_N = -G ds, G the x block of
  // sum_j Phi(N, j+1) B_j Ruu_j^-1 B_j' Phi(N, j+1)'
  Eigen::Matrix<double, NS, NX> Phi = Eigen::Matrix<double, NS, NX>::Zero();
  Phi.template topRows<NX>().setIdentity();
  MatS G = MatS::Zero();
  for (int j = 0; j <= S_.steps; ++j) {
    const StepStore& s = store_[static_cast<std::size_t>(j)];
    const MatS Acl = s.A - s.B * s.Ko;
    Phi = (Acl * Phi).eval();
    G = (Acl * G * Acl.transpose() + s.B * s.Ruu_inv * s.B.transpose()).eval();
  }
  // scaled x_s = x / sx: Phi = Sx Phi_s Sx^-1, G = Sx G_s Sx, lambda = lambda_s / sx, P = P_s / (sx sx')
  const MatX D = S_.sx.asDiagonal(), Dinv = S_.sx.cwiseInverse().asDiagonal();
  const MatX Gx = G.template topLeftCorner<NX, NX>();
  out.transition = D * Phi.template topRows<NX>() * Dinv;
  out.gramian = D * (0.5 * (Gx + Gx.transpose())) * D;
  out.costate0 = Dinv * lambda0_;
  out.riccati0 = Dinv * P0_ * Dinv;
  out.newton = faded_ == 0 && raised_ == 0;
  out.available = true;
  return true;
}

template <class Model>
void DiscreteBackend<Model>::output(Solution<Model>& sol) const {
  const std::size_t NN = static_cast<std::size_t>(S_.steps);
  sol.t.resize(NN + 1);
  sol.x.resize(NN + 1);
  sol.u.resize(NN + 1);
  sol.x_desired.resize(NN + 1);
  sol.u_desired.resize(NN + 1);
  for (std::size_t k = 0; k <= NN; ++k) {
    sol.t[k] = S_.time(static_cast<int>(k));
    sol.x_desired[k] = S_.xd[2 * k].cwiseProduct(S_.sx);
    sol.u_desired[k] = S_.ud[2 * k].cwiseProduct(S_.su);
    sol.x[k] = xi_.x[k].cwiseProduct(S_.sx);
    sol.u[k] = xi_.u[k].cwiseProduct(S_.su);
  }
}

/// PRONTO on the discrete back end.
template <class Model>
Solution<Model> solveProntoDiscrete(const TrackingProblem<Model>& problem, const ProntoOptions& driver,
                                    const DiscreteBackendOptions& options,
                                    const Solution<Model>* warm_start = nullptr) {
  DiscreteBackend<Model> backend(driver, options);
  return ProntoDriver<DiscreteBackend<Model>>(driver, backend).solve(problem, warm_start);
}

}  // namespace shaketraj
