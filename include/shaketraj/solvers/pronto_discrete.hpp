#pragma once
/// \file pronto_discrete.hpp
/// The discrete back end of PRONTO (docs/algorithms.md#discrete-back-end): the problem is
/// discretised first, then optimised exactly by the driver (solvers/pronto_driver.hpp).
///
/// On the grid t_k = k h (k = 0..N, h = T/N, N = ceil(T / step)) the input is held over
/// each step (u_k on [t_k, t_k+1)) and one classical Runge-Kutta step (RK4) gives the step
/// map x_k+1 = Phi_k(x_k, u_k) and, from the same four stages, the step cost
/// c_k(x_k, u_k) = h/6 (l_1 + 2 l_2 + 2 l_3 + l_4), l_i the running cost (tracking +
/// barrier) at stage i. The discrete problem is
///   min sum_k c_k(x_k, u_k) + 1/2 ||x_N - x_T||_P1^2,  x_0 given.
/// Every quantity the driver compares (costs, decrements) is a deterministic smooth
/// function of the iterate: there is no integration noise, so Newton converges to
/// rounding-level decrements, and a projection is N steps of four model evaluations.
///
/// What the back end does for the driver (everything in the model's scaled variables):
///  - the backward sweep along the current trajectory: the linearisation A_k = Phi_x,
///    B_k = Phi_u and the step-cost gradient; the discrete time-varying LQR Riccati
///    recursion of the regulator (weights h Q_r, h R_r; its gain K_r,k defines the
///    projection); the co-state lambda_k of h o P along the closed loop; and the Riccati
///    recursion of the LQ problem on the tangent space with the second-order terms
///    W_k = Hessian over (x_k, u_k) of c_k + lambda_k+1' Phi_k. W_k is exact: the model's
///    calcHess at the four stages, carried through the stages by their forward tangents and
///    a second-order adjoint (Rk4StepMap::contract). Where the input Hessian R h +
///    lambda' Phi_uu of a step falls below newton_blend_high of R h, that step's
///    second-order terms are faded out (entirely below newton_blend_low); when the LQ
///    problem is still not positive definite, or its Riccati solution escapes, the sweep
///    reports a breakdown and the driver asks for the first-order one;
///  - the direction (z, v) and Dh(xi) zeta by one linear forward pass;
///  - the trials: the closed-loop roll-out u_k = u_k^xi + gamma v_k + K_r,k (x_k^xi +
///    gamma z_k - x_k), x_k+1 = Phi_k(x_k, u_k).
///
/// Stability of the explicit scheme: RK4's stability region reaches h |lambda| = 2.8 on the
/// imaginary and 2.79 on the negative real axis. Table A's oil column at mid-stroke
/// (eigenvalues about -6 +- 231i rad/s) gives h |lambda| = 0.23 at h = 1 ms, and along the
/// El Centro solution every step is inside the region. But with a chamber pressure within
/// 1 % of the supply or return pressure the orifice law is steep (h |lambda| up to 1 at
/// mid-stroke, 4.8 at |x| = 0.2 m, 48 at the 0.245 m stroke bound), and there explicit RK4
/// at 1 ms is unstable. So the back end verifies the result: every step is checked
/// (rk4Amplification, the eigenvalues of h f_x at the step's start, computed only where
/// ||h f_x|| in scaled variables exceeds 1), and a step outside the region makes the
/// status IntegratorFailed with the time and h |lambda| in the message: use a smaller step
/// or the continuous back end (whose BDF is implicit). A roll-out that blows up during the
/// iteration has a non-finite cost, which the line search rejects.
///
/// Storage: the trajectory, gains, linearisation and direction on the grid, preallocated
/// once per solve; the inner loops allocate nothing.

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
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

/// A tracking problem in the model's scaled variables (core/scaled_problem.hpp) with its
/// grid: N = ceil(T / step) steps of h = T / N, and the reference sampled on the half-step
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
  /// Scales `problem` (which must outlive this) and samples its reference for
  /// N = ceil(T / step) steps.
  DiscreteProblem(const TrackingProblem<Model>& problem, double step) : Base(problem) {
    steps = std::max(1, static_cast<int>(std::ceil(problem.T / step - 1e-9)));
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

/// One RK4 step of the scaled model with the input held, and the step cost from the same
/// stages: x+ = Phi(x, u), c(x, u). Its derivatives: `linearize` gives Phi_y, c_y
/// (y = (x, u)) by forward tangents of the stages; `contract` the Hessian over y of
/// lambda' Phi + c by a second-order adjoint of the stages: with Y_i = (X_i, u) the stage
/// points, J_i = dY_i/dy and rho_i the adjoint of the stage slope k_i,
///   Hess(lambda' Phi + c) = sum_i J_i' (sum_j rho_i,j Hess f_j(Y_i) + h w_i Hess l(Y_i)) J_i,
/// exact because every other operation of the step is linear.
template <class Model>
class Rk4StepMap {
 public:
  using Problem = DiscreteProblem<Model>;
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NY = NX + NU;
  using State = typename Problem::State;
  using Input = typename Problem::Input;
  using MatX = typename Problem::MatX;
  using MatXU = typename Problem::MatXU;
  using MatU = typename Problem::MatU;
  using MatY = typename Problem::MatY;
  using MatXY = Eigen::Matrix<double, NX, NY>;

  /// Running-cost parts of one step.
  struct StepCost {
    double cost = 0.0;      ///< with the barrier
    double tracking = 0.0;  ///< without
    double barrier = 0.0;   ///< h-weighted unweighted barrier sum (cost = tracking + epsilon barrier)
  };

  /// The step map of the discretised `S` (which must outlive it).
  explicit Rk4StepMap(const Problem& S) : S_(S) {}

  /// x+ = Phi_k(x, u) and the step cost of step k; `min_slack` is lowered to the smallest
  /// slack of the stages. Returns false when a stage is not finite.
  bool advance(int k, const State& x, const Input& u, State& xn, StepCost& c, double& min_slack) {
    const double h = S_.h, t = S_.h * k;
    const std::size_t j = 2 * static_cast<std::size_t>(k);
    State X = x, f;
    c = StepCost{};
    xn = x;
    for (int i = 0; i < 4; ++i) {
      S_.template model<0>(d_, X, u, t + kC[i] * h, f, nullptr, nullptr, nullptr);
      const std::size_t r = j + kRef[i];
      double tr = 0.0, br = 0.0;
      const double l = S_.cost(X, u, S_.xd[r], S_.ud[r], &tr, &br, &min_slack);
      c.cost += kW[i] * h * l;
      c.tracking += kW[i] * h * tr;
      c.barrier += kW[i] * h * br;
      xn += (kW[i] * h) * f;
      if (i < 3) X = x + (kC[i + 1] * h) * f;
    }
    return xn.allFinite() && std::isfinite(c.cost);
  }

  /// Phi_k(x, u), its Jacobians A = Phi_x, B = Phi_u, and the step cost's gradient (cx, cu).
  /// With `second_order` the stage Hessians are kept for contract().
  void linearize(int k, const State& x, const Input& u, bool second_order, MatX& A, MatXU& B, State& cx, Input& cu) {
    const double h = S_.h, t = S_.h * k;
    const std::size_t j = 2 * static_cast<std::size_t>(k);
    second_ = second_order;
    State X = x, f;
    MatXY dX = MatXY::Zero();  // dX_i / dy
    dX.template leftCols<NX>().setIdentity();
    MatXY dPhi = dX;
    Eigen::Matrix<double, 1, NY> dc = Eigen::Matrix<double, 1, NY>::Zero();
    MatX fx;
    MatXU fu;
    State lx;
    Input lu;
    for (int i = 0; i < 4; ++i) {
      Stage& s = st_[static_cast<std::size_t>(i)];
      const double ti = t + kC[i] * h;
      const std::size_t r = j + kRef[i];
      if (second_order) {
        S_.template model<2>(s.d, X, u, ti, f, &fx, &fu, nullptr);  // its Hessians stay in s.d.H
      } else {
        S_.template model<1>(s.d, X, u, ti, f, &fx, &fu, nullptr);
      }
      S_.costDiff(X, u, S_.xd[r], S_.ud[r], lx, lu, &s.lyy);
      s.J.setZero();
      s.J.template topRows<NX>() = dX;
      s.J.template bottomRightCorner<NU, NU>().setIdentity();
      s.fx = fx;
      s.lx = lx;
      MatXY dk;      // dk_i / dy
      if (i == 0) {  // dX_1 = [I 0]: the tangents are f's Jacobians themselves
        dk.template leftCols<NX>() = fx;
        dk.template rightCols<NU>() = fu;
        dc.template leftCols<NX>() += (kW[i] * h) * lx.transpose();
        dc.template rightCols<NU>() += (kW[i] * h) * lu.transpose();
      } else {
        dk.noalias() = fx * dX;
        dk.template rightCols<NU>() += fu;
        dc.template leftCols<NX>() += (kW[i] * h) * (lx.transpose() * dX.template leftCols<NX>());
        dc.template rightCols<NU>() += (kW[i] * h) * (lx.transpose() * dX.template rightCols<NU>() + lu.transpose());
      }
      dPhi += (kW[i] * h) * dk;
      if (i < 3) {
        dX.template leftCols<NX>().setIdentity();
        dX.template rightCols<NU>().setZero();
        dX += (kC[i + 1] * h) * dk;
        X = x + (kC[i + 1] * h) * f;
      }
    }
    A = dPhi.template leftCols<NX>();
    B = dPhi.template rightCols<NU>();
    cx = dc.template leftCols<NX>().transpose();
    cu = dc.template rightCols<NU>().transpose();
  }

  /// Phi_k's Jacobians A = Phi_x and B = Phi_u only, as linearize() gives them (the same
  /// operations), without the cost's derivatives and keeping nothing for contract(): what the
  /// projection's regulator needs.
  void jacobians(int k, const State& x, const Input& u, MatX& A, MatXU& B) {
    const double h = S_.h, t = S_.h * k;
    State X = x, f;
    MatXY dX = MatXY::Zero();
    dX.template leftCols<NX>().setIdentity();
    MatXY dPhi = dX;
    MatX fx;
    MatXU fu;
    for (int i = 0; i < 4; ++i) {
      S_.template model<1>(d_, X, u, t + kC[i] * h, f, &fx, &fu, nullptr);
      MatXY dk;
      if (i == 0) {
        dk.template leftCols<NX>() = fx;
        dk.template rightCols<NU>() = fu;
      } else {
        dk.noalias() = fx * dX;
        dk.template rightCols<NU>() += fu;
      }
      dPhi += (kW[i] * h) * dk;
      if (i < 3) {
        dX.template leftCols<NX>().setIdentity();
        dX.template rightCols<NU>().setZero();
        dX += (kC[i + 1] * h) * dk;
        X = x + (kC[i + 1] * h) * f;
      }
    }
    A = dPhi.template leftCols<NX>();
    B = dPhi.template rightCols<NU>();
  }

  /// After linearize(): the Hessian W over y = (x, u) of lambda' Phi + c, as G + theta D:
  /// G = sum_i J_i' (h w_i Hess l(Y_i)) J_i the Gauss–Newton part (cost Hessians only), D the
  /// part with the dynamics' second derivatives (needs linearize(second_order = true); else
  /// theta is 0). `theta(Guu, Duu)` picks the weight in [0, 1] from the input blocks of G and
  /// D (cheap quadratic forms in the last columns of J_i); W is then formed with one product
  /// per stage. Returns theta.
  template <class Theta>
  double contract(const State& lambda, Theta&& theta, MatY& W) const {
    const double h = S_.h;
    std::array<MatY, 4> G, D;
    MatU Guu = MatU::Zero(), Duu = MatU::Zero();
    State sigma = State::Zero();  // adjoint of the next stage point X_i+1
    for (int i = 3; i >= 0; --i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      const Stage& s = st_[ii];
      // adjoint of k_i: directly in Phi, and through X_i+1 = x + c_i+1 h k_i
      const State rho = (kW[i] * h) * lambda + (i < 3 ? kC[i + 1] * h : 0.0) * sigma;
      const auto Ju = s.J.template rightCols<NU>();
      G[ii] = (kW[i] * h) * s.lyy;
      Guu.noalias() += Ju.transpose() * G[ii] * Ju;
      if (second_) {
        D[ii] = S_.scaledContraction(s.d.H, rho);
        Duu.noalias() += Ju.transpose() * D[ii] * Ju;
      }
      sigma = s.fx.transpose() * rho + (kW[i] * h) * s.lx;
    }
    const double th = second_ ? theta(Guu, Duu) : 0.0;
    W.setZero();
    for (std::size_t i = 0; i < 4; ++i) {
      const MatY M = th > 0.0 ? MatY(G[i] + th * D[i]) : G[i];
      if (i == 0)
        W += M;  // J_1 = I: the first stage is at (x, u) itself
      else
        addCongruence(st_[i].J, M, W);
    }
    return th;
  }

 private:
  /// W += J' M J for a stage Jacobian J = [X_x X_u; 0 I] (the input is held over the step)
  /// and a symmetric M, with the zero and identity blocks of J skipped: with
  /// T = M_xx [X_x X_u] + [0 M_xu], the (x, x) and (x, u) blocks are X_x' T, the (u, x)
  /// block their transpose and the (u, u) block X_u' T_u + M_ux X_u + M_uu.
  static void addCongruence(const MatY& J, const MatY& M, MatY& W) {
    const auto X = J.template topRows<NX>();
    MatXY T;
    T.noalias() = M.template topLeftCorner<NX, NX>() * X;
    T.template rightCols<NU>() += M.template topRightCorner<NX, NU>();
    MatXY WT;
    WT.noalias() = X.template leftCols<NX>().transpose() * T;
    W.template topRows<NX>() += WT;
    W.template bottomLeftCorner<NU, NX>() += WT.template rightCols<NU>().transpose();
    W.template bottomRightCorner<NU, NU>() += X.template rightCols<NU>().transpose() * T.template rightCols<NU>() +
                                              M.template bottomLeftCorner<NU, NX>() * X.template rightCols<NU>() +
                                              M.template bottomRightCorner<NU, NU>();
  }

  struct Stage {
    typename Model::Data d;  // the model at the stage point, with its (unscaled) Hessians
    MatY lyy;
    MatY J;  // dY_i / dy
    MatX fx;
    State lx;
  };
  static constexpr double kC[4] = {0.0, 0.5, 0.5, 1.0};
  static constexpr double kW[4] = {1.0 / 6, 2.0 / 6, 2.0 / 6, 1.0 / 6};
  static constexpr std::size_t kRef[4] = {0, 1, 1, 2};  // reference sample of stage i (half steps)
  const Problem& S_;
  typename Model::Data d_;
  std::array<Stage, 4> st_;
  bool second_ = false;
};

/// Largest amplification |R(z)| of RK4, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, over the
/// eigenvalues z of `hA` (h times a Jacobian f_x) with Re z <= 0, i.e. over the modes that
/// the exact flow does not amplify; above 1 the step is numerically unstable there. Returns
/// 0 when ||hA||_inf <= 1 (the eigenvalues then lie in the half disk |z| <= 1, Re z <= 0,
/// inside RK4's region: no eigenvalue computation needed). `h_lambda` receives the largest
/// |z| of the eigenvalues examined.
template <int NX>
double rk4Amplification(const Eigen::Matrix<double, NX, NX>& hA, double* h_lambda = nullptr) {
  if (h_lambda) *h_lambda = 0.0;
  if (hA.cwiseAbs().rowwise().sum().maxCoeff() <= 1.0) return 0.0;
  const Eigen::Matrix<std::complex<double>, NX, 1> z =
      Eigen::EigenSolver<Eigen::Matrix<double, NX, NX>>(hA, false).eigenvalues();
  double amp = 0.0;
  for (int i = 0; i < NX; ++i) {
    if (h_lambda) *h_lambda = std::max(*h_lambda, std::abs(z(i)));
    if (z(i).real() > 0.0) continue;
    const std::complex<double> R = 1.0 + z(i) * (1.0 + z(i) * (0.5 + z(i) * (1.0 / 6 + z(i) / 24.0)));
    amp = std::max(amp, std::abs(R));
  }
  return amp;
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
  static constexpr int NY = NX + NU;
  using Problem = DiscreteProblem<Model>;
  using StepMap = Rk4StepMap<Model>;
  using State = typename Problem::State;
  using Input = typename Problem::Input;
  using MatX = typename Problem::MatX;
  using MatU = typename Problem::MatU;
  using MatXU = typename Problem::MatXU;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatY = typename Problem::MatY;

  /// A trajectory of the discrete system (scaled): x_0..x_N, u_0..u_N-1 (u_k held over
  /// [t_k, t_k+1)), and its cost. (Solution::u at t_k is the mean of u_k-1 and u_k.)
  struct Iterate {
    std::vector<State> x;
    std::vector<Input> u;
    ProntoCost c;
  };

  /// The back end with the driver's options (the regulator weights, the Newton blend) and
  /// its own; both must outlive it.
  DiscreteBackend(const ProntoOptions& driver, const DiscreteBackendOptions& options) : po_(driver), opt_(options) {}

  // ---- the building blocks ----
  /// Roll-out of the discrete closed loop u_k = u_k^xi + gamma v_k + K_r,k (x_k^xi + gamma z_k - x_k)
  /// from x_0 (gamma = 0 and no direction: the projection of xi itself). False if not finite.
  bool rollout(const Problem& S, const Iterate& xi, double gamma, bool with_direction, Iterate& out);
  /// Backward sweep: linearisation, regulator, co-state and (unless regulator_only) the LQ
  /// problem with (newton) or without the second-order terms. False on a Newton breakdown
  /// (positive definiteness lost or the Riccati solution escapes), with the reason in `why`.
  bool backward(const Problem& S, const Iterate& xi, bool regulator_only, bool newton, std::string* why);
  /// The direction of the last backward sweep from z_0 = 0; returns Dh(xi) zeta.
  double direction(const Problem& S);
  /// Gradient of the open-loop cost sum c_k + m(x_N) over u_0..u_N-1 along the trajectory xi
  /// (discrete adjoint lambda_k = A_k' lambda_k+1 + c_x,k); g[k] = B_k' lambda_k+1 + c_u,k.
  void openLoopGradient(const Problem& S, const Iterate& xi, std::vector<Input>& g);
  /// Steps whose second-order terms were (partly) faded in the last Newton sweep.
  long fadedSteps() const { return faded_; }
  /// The problem of the running solve.
  const Problem& problem() const { return S_; }
  /// The iterate of the running solve.
  const Iterate& iterate() const { return xi_; }

  // ---- the driver's interface (solvers/pronto_driver.hpp) ----
  std::string name() const;
  std::string setup(const TrackingProblem<Model>& problem, ProntoDetails& details);
  ScaledProblem<Model>& scaled() { return S_; }
  void firstCurve(const Solution<Model>* warm_start);
  void regulate() { backward(S_, xi_, /*regulator_only=*/true, false, nullptr); }
  ProntoCost project() {
    rollout(S_, xi_, 0.0, false, trial_);
    return trial_.c;
  }
  ProntoDirection direction(ProntoOrder order);
  ProntoCost tryStep(double gamma) {
    rollout(S_, xi_, gamma, true, trial_);
    return trial_.c;
  }
  void accept() { std::swap(xi_, trial_); }
  ProntoCost& current() { return xi_.c; }
  double accuracyFloor() const { return opt_.accuracy_floor; }
  /// The bounds are checked at every grid point with the held input of its step (the last
  /// point with the last step's).
  std::size_t points() const { return xi_.x.size(); }
  double pointTime(std::size_t k) const { return S_.time(static_cast<int>(k)); }
  double pointSlack(std::size_t j, std::size_t k) const {
    return S_.slack(j, xi_.x[k], xi_.u[std::min(k, xi_.u.size() - 1)]);
  }
  std::string verify() const;
  bool sensitivity(OptimumSensitivity<NX>& out);
  void output(Solution<Model>& sol) const;

 private:
  struct StepStore {
    MatX A;
    MatXU B;
    MatUX Kr, Ko;
    Input vo;
    State a;
    Input b;
    MatU Ruu_inv;  // inverse input Hessian of the LQ problem (for the sensitivities)
  };
  void allocate(const Problem& S);

  static constexpr double kEscape = 1e12;               // |P| beyond this multiple of the weights is an escape
  static constexpr double kAmplificationSlack = 1e-12;  // rounding allowance on |R(z)| <= 1
  const ProntoOptions& po_;
  const DiscreteBackendOptions& opt_;
  Problem S_;
  Iterate xi_, trial_;
  std::vector<StepStore> store_;
  std::vector<State> z_;
  std::vector<Input> v_;
  State mx_ = State::Zero();
  State lambda0_ = State::Zero();  // co-state at k = 0 of the last full sweep
  MatX P0_ = MatX::Zero();         // Riccati matrix of the LQ problem at k = 0 of the last full sweep
  long faded_ = 0;                 // steps whose second-order terms were faded in the last Newton sweep
  long raised_ = 0;                // steps whose LQ input Hessian was raised to its floor in the last Newton sweep
  ProntoDetails* det_ = nullptr;   // counters of the running solve
};

// ======================= implementation =======================

template <class Model>
void DiscreteBackend<Model>::allocate(const Problem& S) {
  const std::size_t N = static_cast<std::size_t>(S.steps);
  store_.resize(N);
  z_.resize(N + 1);
  v_.resize(N);
}

template <class Model>
std::string DiscreteBackend<Model>::name() const {
  char b[96];
  std::snprintf(b, sizeof b, "PRONTO (discrete, rk4, %s hold, h = %g s)", toString(opt_.hold), opt_.step);
  return b;
}

template <class Model>
std::string DiscreteBackend<Model>::setup(const TrackingProblem<Model>& problem, ProntoDetails& details) {
  if (!(opt_.step > 0) || !(opt_.step <= problem.T)) return "the discrete back end needs 0 < step <= T";
  det_ = &details;
  det_->fixed_step = true;
  S_ = Problem(problem, opt_.step);
  allocate(S_);
  return {};
}

template <class Model>
void DiscreteBackend<Model>::firstCurve(const Solution<Model>* warm_start) {
  const std::size_t NN = static_cast<std::size_t>(S_.steps);
  xi_.x.resize(NN + 1);
  xi_.u.resize(NN);
  for (std::size_t k = 0; k <= NN; ++k) {
    if (warm_start && !warm_start->t.empty()) {
      // nearest earlier sample of the warm start (its grid may differ)
      const double t = S_.time(static_cast<int>(k));
      const auto it = std::upper_bound(warm_start->t.begin(), warm_start->t.end(), t);
      const std::size_t j = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - warm_start->t.begin()) - 1));
      xi_.x[k] = warm_start->x[j].cwiseQuotient(S_.sx);
      if (k < NN) xi_.u[k] = warm_start->u[j].cwiseQuotient(S_.su);
    } else {
      xi_.x[k] = S_.xd[2 * k];
      if (k < NN) xi_.u[k] = S_.ud[2 * k];
    }
  }
}

template <class Model>
bool DiscreteBackend<Model>::rollout(const Problem& S, const Iterate& xi, double gamma, bool with_direction,
                                     Iterate& out) {
  const auto clock0 = std::chrono::steady_clock::now();
  allocate(S);
  const int N = S.steps;
  StepMap phi(S);
  out.x.resize(static_cast<std::size_t>(N) + 1);
  out.u.resize(static_cast<std::size_t>(N));
  out.x[0] = S.p->x0.cwiseQuotient(S.sx);
  out.c = ProntoCost{};
  out.c.cost = 0.0;
  bool ok = true;
  typename StepMap::StepCost c;
  for (int k = 0; k < N && ok; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const StepStore& s = store_[kk];
    if (with_direction)
      out.u[kk] = xi.u[kk] + gamma * v_[kk] + s.Kr * (xi.x[kk] + gamma * z_[kk] - out.x[kk]);
    else
      out.u[kk] = xi.u[kk] + s.Kr * (xi.x[kk] - out.x[kk]);
    ok = phi.advance(k, out.x[kk], out.u[kk], out.x[kk + 1], c, out.c.min_slack);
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
    det_->simulations += 1;
    det_->forward_stats.steps += N;
    det_->forward_stats.rhs_evals += 4L * N;
    det_->time_forward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
  return ok;
}

template <class Model>
bool DiscreteBackend<Model>::backward(const Problem& S, const Iterate& xi, bool regulator_only, bool newton,
                                      std::string* why) {
  const auto clock0 = std::chrono::steady_clock::now();
  allocate(S);
  const int N = S.steps;
  const double h = S.h;
  StepMap phi(S);
  const MatX Qr = (po_.regulator_weight_scale * h) * S.Q;
  const MatU Rr = (po_.regulator_weight_scale * h) * S.R;
  // Terminal conditions: lambda_N = r_N = m_x, P_N = P1; the regulator from the ARE of the
  // linearisation at the final point (as pronto.hpp: any other P_r,N makes K_r change
  // within the last steps, and the projection would turn that into a spike of the drive).
  const State xN = xi.x.back();
  mx_ = S.P1 * (xN - S.target);
  MatX Pr = S.P1;
  {
    typename Model::Data d;
    State f;
    MatX A;
    MatXU B;
    S.template model<1>(d, xN, xi.u.back(), S.p->T, f, &A, &B, nullptr);
    try {
      Pr = solveContinuousAre(A, B, S.Q * po_.regulator_weight_scale, S.R * po_.regulator_weight_scale);
    } catch (const std::runtime_error&) {
      Pr = po_.regulator_weight_scale * S.Q;
    }
  }
  State lambda = mx_, r = mx_;
  MatX P = S.P1;
  const double escape = kEscape * (1.0 + S.P1.norm() + S.Q.norm());
  const double rmin = h * S.R.diagonal().minCoeff();
  const bool second = newton && !regulator_only;
  faded_ = 0;
  raised_ = 0;
  typename Model::Data dreg;  // the model workspace of the Taylor regulator
  bool ok = true;
  for (int k = N - 1; k >= 0; --k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    StepStore& s = store_[kk];
    if (regulator_only && opt_.taylor_first_regulator) {
      State f;
      MatX F;
      MatXU G;
      S.template model<1>(dreg, xi.x[kk], xi.u[kk], S.time(k), f, &F, &G, nullptr);
      const MatX hF = h * F;
      s.A = MatX::Identity() + hF + 0.5 * hF * hF;
      s.B = h * G + (0.5 * h) * (hF * G);
    } else if (regulator_only)
      phi.jacobians(k, xi.x[kk], xi.u[kk], s.A, s.B);
    else
      phi.linearize(k, xi.x[kk], xi.u[kk], second, s.A, s.B, s.a, s.b);
    const MatX& A = s.A;
    const MatXU& B = s.B;
    // discrete LQR of the regulator: weights h Q_r, h R_r
    const MatXU PrB = Pr * B;
    const MatU Rr2 = Rr + B.transpose() * PrB;
    // a 1 x 1 system is a division (Eigen's LDLT/LLT solve with a 1 x NX right-hand side
    // goes through its blocked triangular solver: about 5 % of a solve's instructions)
    if constexpr (NU == 1)
      s.Kr = (PrB.transpose() * A) / Rr2(0, 0);
    else
      s.Kr = Rr2.ldlt().solve(PrB.transpose() * A);
    if (!regulator_only) {
      // the LQ problem on the tangent space with W = Hess(c_k + lambda_k+1' Phi_k)
      MatY W;
      const double theta = phi.contract(
          lambda,
          [&](const MatU& Guu, const MatU& Duu) {
            const MatU Wuu = Guu + Duu;
            double lmin;
            if constexpr (NU == 1)
              lmin = Wuu(0, 0);
            else
              lmin = Eigen::SelfAdjointEigenSolver<MatU>(0.5 * (Wuu + Wuu.transpose())).eigenvalues().minCoeff();
            const double curv = lmin / rmin;
            return std::clamp((curv - po_.newton_blend_low) / (po_.newton_blend_high - po_.newton_blend_low), 0.0, 1.0);
          },
          W);
      if (second && theta < 1.0) ++faded_;
      const MatXU PB = P * B;
      MatU Ruu;
      MatUX Rux;
      const Input g = s.b + B.transpose() * r;
      const double floor = po_.newton_blend_low * rmin;
      // The step's LQ input system. The LQ problem on the tangent space has a unique
      // minimiser, a descent direction, when every step's input Hessian Ruu is positive
      // definite; where the second-order terms (carried in P from the later steps) make it
      // smaller than newton_blend_low x R h, it is raised to that floor: the direction then
      // minimises a slightly stiffer quadratic model, and near a regular optimum (where the
      // Newton model is positive definite) no step is raised.
      Ruu = W.template bottomRightCorner<NU, NU>() + B.transpose() * PB;
      Rux = W.template bottomLeftCorner<NU, NX>() + PB.transpose() * A;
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
            Ruu = Rs;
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
        if (why) *why = "LQ input Hessian not positive definite at t = " + std::to_string(S.time(k)) + " s";
        ok = false;
        break;
      }
      P = W.template topLeftCorner<NX, NX>() + A.transpose() * P * A - Rux.transpose() * s.Ko;
      P = 0.5 * (P + P.transpose()).eval();
      r = s.a + A.transpose() * r - s.Ko.transpose() * g;
      if (!s.Ko.allFinite() || P.norm() > escape) {
        if (why) *why = "Riccati solution of the LQ problem escapes at t = " + std::to_string(S.time(k)) + " s";
        ok = false;
        break;
      }
      // co-state of h o P along the closed loop
      lambda = A.transpose() * lambda + s.a - s.Kr.transpose() * (s.b + B.transpose() * lambda);
    }
    Pr = Qr + A.transpose() * Pr * A - s.Kr.transpose() * (PrB.transpose() * A);
    Pr = 0.5 * (Pr + Pr.transpose()).eval();
  }
  if (ok && !regulator_only) {
    lambda0_ = lambda;
    P0_ = P;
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
  for (int k = 0; k < N; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const StepStore& s = store_[kk];
    v_[kk] = s.vo - s.Ko * z_[kk];
    dh += s.a.dot(z_[kk]) + s.b.dot(v_[kk]);
    z_[kk + 1] = s.A * z_[kk] + s.B * v_[kk];
  }
  return dh + mx_.dot(z_[static_cast<std::size_t>(N)]);
}

template <class Model>
void DiscreteBackend<Model>::openLoopGradient(const Problem& S, const Iterate& xi, std::vector<Input>& g) {
  const int N = S.steps;
  StepMap phi(S);
  g.resize(static_cast<std::size_t>(N));
  State lambda = S.P1 * (xi.x.back() - S.target);
  MatX A;
  MatXU B;
  State a;
  Input b;
  for (int k = N - 1; k >= 0; --k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    phi.linearize(k, xi.x[kk], xi.u[kk], false, A, B, a, b);
    g[kk] = B.transpose() * lambda + b;
    lambda = A.transpose() * lambda + a;
  }
}

template <class Model>
ProntoDirection DiscreteBackend<Model>::direction(ProntoOrder order) {
  ProntoDirection d;
  const bool newton = order == ProntoOrder::Newton;
  d.ok = backward(S_, xi_, false, newton, &d.why);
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
  // the closed loop of the LQ feedback: dx_k+1 = (A_k - B_k K_o,k) dx_k; its response to a
  // terminal co-state change ds: dx_N = -G ds, G = sum_k Phi(N, k+1) B_k Ruu_k^-1 B_k' Phi(N, k+1)'
  MatX Phi = MatX::Identity(), G = MatX::Zero();
  for (int k = 0; k < S_.steps; ++k) {
    const StepStore& s = store_[static_cast<std::size_t>(k)];
    const MatX Acl = s.A - s.B * s.Ko;
    Phi = (Acl * Phi).eval();
    G = (Acl * G * Acl.transpose() + s.B * s.Ruu_inv * s.B.transpose()).eval();
  }
  // scaled x_s = x / sx: Phi = Sx Phi_s Sx^-1, G = Sx G_s Sx, lambda = lambda_s / sx, P = P_s / (sx sx')
  const MatX D = S_.sx.asDiagonal(), Dinv = S_.sx.cwiseInverse().asDiagonal();
  out.transition = D * Phi * Dinv;
  out.gramian = D * (0.5 * (G + G.transpose())) * D;
  out.costate0 = Dinv * lambda0_;
  out.riccati0 = Dinv * P0_ * Dinv;
  out.newton = faded_ == 0 && raised_ == 0;
  out.available = true;
  return true;
}

template <class Model>
void DiscreteBackend<Model>::output(Solution<Model>& sol) const {
  // The held u_k approximates the continuous optimal input at the middle of its step,
  // u*(t_k + h/2), to O(h^2); the input reported at the grid point t_k is therefore the mean
  // of the two held values around it (u_0 and u_N-1 at the ends), a continuous drive without
  // the half-step lag that sampling the held values at the step starts would give.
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
    const Input ub = k == 0 ? xi_.u[0] : k == NN ? xi_.u[NN - 1] : Input(0.5 * (xi_.u[k - 1] + xi_.u[k]));
    sol.u[k] = ub.cwiseProduct(S_.su);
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
