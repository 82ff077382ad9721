#pragma once
/// \file discrete_pronto.hpp
/// Discrete-time PRONTO (Hauser's discrete version of the projection operator Newton
/// method) on a fixed grid, for the tracking problems of tracking_problem.hpp.
///
/// The problem is discretised first, then optimised exactly. On the grid t_k = k h
/// (k = 0..N, h = T/N, N = ceil(T / step)) the input is held over each step (u_k on
/// [t_k, t_k+1)) and one classical Runge–Kutta step (RK4) gives the step map
///   x_k+1 = Phi_k(x_k, u_k),
/// and, from the same four stages, the step cost c_k(x_k, u_k) = h/6 (l_1 + 2 l_2 + 2 l_3 + l_4),
/// l_i the running cost (tracking + barrier) at stage i. The discrete problem is
///   min sum_k c_k(x_k, u_k) + 1/2 ||x_N - x_d(T)||_P1^2,  x_0 given.
/// Every quantity the iteration compares (costs, decrements) is a deterministic smooth
/// function of the iterate: there is no integration noise, so Newton converges to
/// rounding-level decrements, and a projection is N steps of four model evaluations.
///
/// Per iteration (everything in the models' scaled variables, as in pronto.hpp):
///  1. one backward sweep along the current trajectory: the linearisation A_k = Phi_x,
///     B_k = Phi_u and the step-cost gradient; the discrete time-varying LQR Riccati
///     recursion of the regulator (weights h Q_r, h R_r; its gain K_r,k defines the
///     projection); the co-state lambda_k of h o P along the closed loop; and the Riccati
///     recursion of the LQ problem on the tangent space with the second-order terms
///     W_k = Hessian over (x_k, u_k) of c_k + lambda_k+1' Phi_k. W_k is exact: the model's
///     calcHess at the four stages, carried through the stages by their forward tangents and
///     a second-order adjoint (see Rk4StepMap::contract);
///  2. the direction (z, v) and Dh(xi) zeta by one linear forward pass;
///  3. Armijo backtracking on the projected curve: each trial is the closed-loop roll-out
///     u_k = u_k^xi + gamma v_k + K_r,k (x_k^xi + gamma z_k - x_k), x_k+1 = Phi_k(x_k, u_k).
/// Where the input Hessian R h + lambda' Phi_uu of a step falls below newton_blend_high of
/// R h, that step's second-order terms of the dynamics are faded out (entirely below
/// newton_blend_low), as pronto.hpp does in continuous time; when the LQ problem is still not
/// positive definite, or its Riccati solution escapes, the whole sweep is redone first order
/// (Gauss–Newton: cost Hessians only) and the log says so. Constraints a'(x,u) <= b enter as
/// the approximate barrier of Hauser & Saccon (2006) with continuation on its weight
/// (BarrierOptions), the stopping test is that of pronto.hpp, and the result is the same
/// Pronto<Model>::Solution.
///
/// Stability of the explicit scheme: RK4's stability region reaches h |lambda| = 2.8 on the
/// imaginary and 2.79 on the negative real axis. Table A's oil column at mid-stroke
/// (eigenvalues about -6 +- 231i rad/s) gives h |lambda| = 0.23 at h = 1 ms, and along the
/// El Centro solution (pressures well inside [Pr, Ps], |x| < 0.1 m) every step is inside the
/// region. But the admissible set is larger than that: with a chamber pressure within 1 % of
/// the supply or return pressure the orifice law is steep (h |lambda| up to 1 at mid-stroke,
/// 4.8 at |x| = 0.2 m, 48 at the 0.245 m stroke bound: tests/test_discrete_pronto.cpp), and
/// there explicit RK4 at 1 ms is unstable. The solver does not return such a trajectory as
/// converged: after convergence every step of the solution is checked (rk4Amplification,
/// the eigenvalues of h f_x at the step's start, computed only where ||h f_x|| in scaled
/// variables exceeds 1) and a step outside the region makes the status IntegratorFailed
/// with the time and h |lambda| in the message (appended to the message of any other stop):
/// use a smaller step or PRONTO on CVODES (whose BDF is implicit). A roll-out that blows up during the iteration has a
/// non-finite cost, which the line search rejects.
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
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/pronto_types.hpp"

namespace shaketraj {

/// Settings of the discrete-time PRONTO. The stopping, line-search and barrier settings
/// mean what they mean in ProntoOptions.
struct DiscreteProntoOptions {
  /// The one-step map of the discretisation.
  enum class Scheme {
    RK4  ///< classical 4th-order Runge–Kutta, input held over the step
  };
  Scheme scheme = Scheme::RK4;
  /// Target step [s]; the horizon T is split into N = ceil(T / step) equal steps. 1 ms puts
  /// 20 steps in each 20 ms sample interval of a typical record, so the grid hits the
  /// record's knots (where the desired pressure has kinks).
  double step = 1e-3;
  int max_iterations = 100;           ///< Newton iterations per barrier stage
  double tolerance = 1e-8;            ///< stop when the decrement -Dh(xi) zeta is below this [cost units]
  double relative_tolerance = 1e-12;  ///< ... or below this times the cost
  /// A decrement below this fraction of the cost that no step can realise is taken as
  /// converged to rounding (sums of N step costs carry about N x 1e-16 relative error).
  double accuracy_floor = 1e-11;
  bool newton = true;                   ///< second-order terms (false: Gauss–Newton directions only)
  double armijo_alpha = 0.4;            ///< sufficient-decrease fraction
  double armijo_beta = 0.7;             ///< step reduction factor
  int armijo_max = 25;                  ///< backtracking steps at most
  double regulator_weight_scale = 1.0;  ///< projection regulator weights = scale x (Q, R) of the problem
  /// The regulator that projects the first curve (the desired one, or a warm start) from the
  /// Jacobians of a second-order Taylor step, A = I + hF + (hF)^2/2, B = hG + h^2 F G/2 with
  /// F, G = f_x, f_u at the step's start, instead of the RK4 step's own Jacobians (4 model
  /// Jacobians and the stage tangents per step). Any stabilising gain defines a projection
  /// and the optimum does not depend on it; the later regulators, computed in the sweeps
  /// that linearise the RK4 step anyway, are exact. On El Centro (full record, h = 1 ms) the
  /// solve takes 4.5 % fewer instructions (callgrind: 3.98 G instead of 4.17 G), with the
  /// same 3 iterations and optimum.
  bool taylor_first_regulator = true;
  double newton_blend_low = 0.1;   ///< see the file comment: fading of the dynamics' second-order terms
  double newton_blend_high = 0.5;  ///< ... between these fractions of R h
  BarrierOptions barrier;
  /// Called after every iteration with a one-line progress report (e.g. print to stderr).
  std::function<void(const std::string&)> progress;
};

/// "rk4".
inline const char* toString(DiscreteProntoOptions::Scheme s) {
  switch (s) {
    case DiscreteProntoOptions::Scheme::RK4:
      return "rk4";
  }
  return "unknown";
}

/// A tracking problem in the model's scaled variables (x = sx .* x_s, u = su .* u_s), with
/// its reference sampled on the half-step grid of the discretisation, and the running cost
/// with the approximate barrier and its derivatives.
template <class Model>
struct ScaledDiscreteProblem {
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NY = NX + NU;
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using MatX = Eigen::Matrix<double, NX, NX>;
  using MatU = Eigen::Matrix<double, NU, NU>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using VecY = Eigen::Matrix<double, NY, 1>;
  using MatY = Eigen::Matrix<double, NY, NY>;

  const TrackingProblem<Model>* p = nullptr;
  State sx;
  Input su;
  VecY sy;
  MatX Q, P1;
  MatU R;
  std::vector<VecY> ca;  ///< constraint normals (scaled, normalised by the constraint's scale)
  std::vector<double> cb;
  /// Nonzero components of each normal (bounds have one, the pressure limits two): the
  /// barrier's gradient and Hessian touch only these, four times per step.
  std::vector<std::vector<int>> nz;
  double epsilon = 0.0;  ///< barrier weight
  ApproximateBarrier barrier;
  int steps = 0;          ///< N
  double h = 0.0;         ///< step [s]
  std::vector<State> xd;  ///< scaled reference at t = j h / 2, j = 0..2N
  std::vector<Input> ud;
  static constexpr double kProductMin = 1e-150;  ///< the barrier's product of slacks is logged before leaving
  static constexpr double kProductMax = 1e150;   ///< ... [kProductMin, kProductMax]

  /// Scales `problem` and samples its reference for N = ceil(T / step) steps.
  ScaledDiscreteProblem(const TrackingProblem<Model>& problem, double step) : p(&problem) {
    sx = problem.model->stateScale();
    su = problem.model->inputScale();
    sy << sx, su;
    Q = sx.asDiagonal() * problem.Q * sx.asDiagonal();
    R = su.asDiagonal() * problem.R * su.asDiagonal();
    P1 = sx.asDiagonal() * problem.P1 * sx.asDiagonal();
    for (const auto& c : problem.constraints) {
      ca.push_back(c.a.cwiseProduct(sy) / c.scale);
      cb.push_back(c.b / c.scale);
      nz.emplace_back();
      for (int i = 0; i < NY; ++i)
        if (ca.back()(i) != 0.0) nz.back().push_back(i);
    }
    steps = std::max(1, static_cast<int>(std::ceil(problem.T / step - 1e-9)));
    h = problem.T / steps;
    xd.resize(2 * static_cast<std::size_t>(steps) + 1);
    ud.resize(xd.size());
    for (std::size_t j = 0; j < xd.size(); ++j) {
      const double t = j + 1 == xd.size() ? problem.T : 0.5 * h * static_cast<double>(j);
      State x;
      Input u;
      problem.reference(t, x, u);
      xd[j] = x.cwiseQuotient(sx);
      ud[j] = u.cwiseQuotient(su);
    }
  }
  /// Time of grid point k.
  double time(int k) const { return k == steps ? p->T : h * k; }

  /// Scaled model f_s = f / sx and, for Order >= 1, its Jacobians and for Order 2 the
  /// Hessians H[i] of f_s,i over y_s = (x_s, u_s) (left in d.H unscaled, SI, when H is null:
  /// a contraction sum_i w_i H[i] is then scaled once, see scaledContraction).
  template <int Order>
  void model(typename Model::Data& d, const State& xs, const Input& us, double t, State& f, MatX* A, MatXU* B,
             std::array<MatY, NX>* H) const {
    const State x = xs.cwiseProduct(sx);
    const Input u = us.cwiseProduct(su);
    if constexpr (Order == 0) p->model->calc(d, x, u, t);
    if constexpr (Order == 1) p->model->calcDiff(d, x, u, t);
    if constexpr (Order == 2) p->model->calcHess(d, x, u, t);
    f = d.f.cwiseQuotient(sx);
    if constexpr (Order >= 1) {
      *A = sx.cwiseInverse().asDiagonal() * d.Fx * sx.asDiagonal();
      *B = sx.cwiseInverse().asDiagonal() * d.Fu * su.asDiagonal();
    }
    if constexpr (Order >= 2) {
      if (H)
        for (int i = 0; i < NX; ++i)
          (*H)[static_cast<std::size_t>(i)] =
              (sy.asDiagonal() * d.H[static_cast<std::size_t>(i)] * sy.asDiagonal()) / sx(i);
    }
  }
  /// sum_i w_i H_s[i] from the unscaled Hessians of the model data (H_s[i] = S H[i] S / sx_i);
  /// the components the model declares affine (hessianMayBeNonzero, model.hpp) are skipped.
  MatY scaledContraction(const std::array<MatY, NX>& Hraw, const State& w) const {
    MatY out = MatY::Zero();
    for (int i = 0; i < NX; ++i)
      if (hessianMayBeNonzero<Model>(i)) out += (w(i) / sx(i)) * Hraw[static_cast<std::size_t>(i)];
    return sy.asDiagonal() * out * sy.asDiagonal();
  }
  /// Normalised slack b_j - a_j' (x, u) of constraint j (scaled variables).
  double slack(std::size_t j, const State& x, const Input& u) const {
    double s = cb[j];
    for (const int i : nz[j]) s -= ca[j](i) * (i < NX ? x(i) : u(i - NX));
    return s;
  }
  /// Running cost (tracking + epsilon x barrier); optionally its parts and the smallest slack.
  double cost(const State& x, const Input& u, const State& xr, const Input& ur, double* tracking = nullptr,
              double* barrier_sum = nullptr, double* min_slack = nullptr) const {
    const State e = x - xr;
    const Input w = u - ur;
    const double track = 0.5 * e.dot(Q * e) + 0.5 * w.dot(R * w);
    // sum_j beta(s_j): the -log s_j of the slacks above delta as one -log of their product
    // (a roll-out evaluates this four times per step, and the logs were a twentieth of a solve)
    double bar = 0.0, prod = 1.0;
    for (std::size_t j = 0; j < cb.size(); ++j) {
      const double s = slack(j, x, u);
      if (s >= barrier.delta) {
        prod *= s;
        if (!(prod > kProductMin && prod < kProductMax)) {  // keep the product representable
          bar -= std::log(prod);
          prod = 1.0;
        }
      } else {
        bar += barrier.value(s);
      }
      if (min_slack) *min_slack = std::min(*min_slack, s);
    }
    if (prod != 1.0) bar -= std::log(prod);
    if (tracking) *tracking = track;
    if (barrier_sum) *barrier_sum = bar;
    return track + epsilon * bar;
  }
  /// Gradient (lx, lu) and Hessian over y = (x, u) of the running cost.
  void costDiff(const State& x, const Input& u, const State& xr, const Input& ur, State& lx, Input& lu,
                MatY* lyy) const {
    lx = Q * (x - xr);
    lu = R * (u - ur);
    if (lyy) {
      lyy->setZero();
      lyy->template topLeftCorner<NX, NX>() = Q;
      lyy->template bottomRightCorner<NU, NU>() = R;
    }
    for (std::size_t j = 0; j < cb.size(); ++j) {
      const double s = slack(j, x, u);
      const double g1 = epsilon * barrier.d1(s), g2 = epsilon * barrier.d2(s);
      for (const int p : nz[j]) {
        const double ap = ca[j](p);
        if (p < NX)
          lx(p) -= g1 * ap;
        else
          lu(p - NX) -= g1 * ap;
        if (lyy)
          for (const int q : nz[j]) (*lyy)(p, q) += g2 * ap * ca[j](q);
      }
    }
  }
  /// Terminal cost 1/2 e' P1 e, e = x - x_d(T).
  double terminal(const State& x) const {
    const State e = x - xd.back();
    return 0.5 * e.dot(P1 * e);
  }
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
  using Problem = ScaledDiscreteProblem<Model>;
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

/// Discrete-time PRONTO (see the file comment). Solves a TrackingProblem on a fixed grid and
/// returns the Pronto<Model>::Solution shape (ProntoSummary::solver names the scheme and step;
/// forward_stats / backward_stats count RK4 steps and model evaluations).
template <class Model>
class DiscretePronto {
 public:
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NY = NX + NU;
  using Problem = ScaledDiscreteProblem<Model>;
  using StepMap = Rk4StepMap<Model>;
  using State = typename Problem::State;
  using Input = typename Problem::Input;
  using MatX = typename Problem::MatX;
  using MatU = typename Problem::MatU;
  using MatXU = typename Problem::MatXU;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatY = typename Problem::MatY;
  using Solution = typename Pronto<Model>::Solution;

  /// A solver with the given settings.
  explicit DiscretePronto(DiscreteProntoOptions options = {}) : opt_(std::move(options)) {}

  /// Solves `problem`; `warm_start` (a previous solution on any grid) seeds the first
  /// projection instead of the desired curve.
  Solution solve(const TrackingProblem<Model>& problem, const Solution* warm_start = nullptr);

  /// A trajectory of the discrete system (scaled): x_0..x_N, u_0..u_N-1 (u_k held over
  /// [t_k, t_k+1)), and its cost. (Solution::u at t_k is the mean of u_k-1 and u_k.)
  struct Iterate {
    std::vector<State> x;
    std::vector<Input> u;
    double cost = 0.0;      ///< with the barrier
    double tracking = 0.0;  ///< without
    double barrier = 0.0;   ///< sum of the h-weighted unweighted barrier (cost = tracking + epsilon barrier)
    double min_slack = std::numeric_limits<double>::infinity();
  };

  /// The building blocks, public for the tests and for users of the discrete map.
  /// Roll-out of the discrete closed loop u_k = u_k^xi + gamma v_k + K_r,k (x_k^xi + gamma z_k - x_k)
  /// from x_0 (gamma = 0 and no direction: the projection of xi itself). False if not finite.
  bool rollout(const Problem& S, const Iterate& xi, double gamma, bool with_direction, Iterate& out);
  /// Backward sweep: linearisation, regulator, co-state and (unless regulator_only) the LQ
  /// problem with (newton) or without the second-order terms. False on a Newton breakdown
  /// (positive definiteness lost or the Riccati solution escapes), with the reason in `why`.
  bool backward(const Problem& S, const Iterate& xi, bool regulator_only, bool newton, std::string* why);
  /// The direction of the last backward sweep from z_0 = 0; returns Dh(xi) zeta.
  double direction(const Problem& S, const Iterate& xi);
  /// Gradient of the open-loop cost sum c_k + m(x_N) over u_0..u_N-1 along the trajectory xi
  /// (discrete adjoint lambda_k = A_k' lambda_k+1 + c_x,k); g[k] = B_k' lambda_k+1 + c_u,k.
  void openLoopGradient(const Problem& S, const Iterate& xi, std::vector<Input>& g);
  /// Steps whose second-order terms were (partly) faded in the last Newton sweep.
  long fadedSteps() const { return faded_; }

 private:
  struct StepStore {
    MatX A;
    MatXU B;
    MatUX Kr, Ko;
    Input vo;
    State a;
    Input b;
  };
  void allocate(const Problem& S);
  std::vector<ActiveConstraint> activeConstraints(const Problem& S, const Iterate& xi) const;

  static constexpr double kEscape = 1e12;               // |P| beyond this multiple of the weights is an escape
  static constexpr double kAmplificationSlack = 1e-12;  // rounding allowance on |R(z)| <= 1
  DiscreteProntoOptions opt_;
  std::vector<StepStore> store_;
  std::vector<State> z_;
  std::vector<Input> v_;
  State mx_ = State::Zero();
  long faded_ = 0;
  ProntoSummary* sum_ = nullptr;  // counters of the running solve
};

// ======================= implementation =======================

template <class Model>
void DiscretePronto<Model>::allocate(const Problem& S) {
  const std::size_t N = static_cast<std::size_t>(S.steps);
  store_.resize(N);
  z_.resize(N + 1);
  v_.resize(N);
}

template <class Model>
bool DiscretePronto<Model>::rollout(const Problem& S, const Iterate& xi, double gamma, bool with_direction,
                                    Iterate& out) {
  const auto clock0 = std::chrono::steady_clock::now();
  allocate(S);
  const int N = S.steps;
  StepMap phi(S);
  out.x.resize(static_cast<std::size_t>(N) + 1);
  out.u.resize(static_cast<std::size_t>(N));
  out.x[0] = S.p->x0.cwiseQuotient(S.sx);
  out.cost = out.tracking = out.barrier = 0.0;
  out.min_slack = std::numeric_limits<double>::infinity();
  bool ok = true;
  typename StepMap::StepCost c;
  for (int k = 0; k < N && ok; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const StepStore& s = store_[kk];
    if (with_direction)
      out.u[kk] = xi.u[kk] + gamma * v_[kk] + s.Kr * (xi.x[kk] + gamma * z_[kk] - out.x[kk]);
    else
      out.u[kk] = xi.u[kk] + s.Kr * (xi.x[kk] - out.x[kk]);
    ok = phi.advance(k, out.x[kk], out.u[kk], out.x[kk + 1], c, out.min_slack);
    out.cost += c.cost;
    out.tracking += c.tracking;
    out.barrier += c.barrier;
  }
  if (ok) {
    const double mT = S.terminal(out.x.back());
    out.cost += mT;
    out.tracking += mT;
  } else {
    out.cost = out.tracking = std::numeric_limits<double>::infinity();
  }
  if (sum_) {
    sum_->simulations += 1;
    sum_->forward_stats.steps += N;
    sum_->forward_stats.rhs_evals += 4L * N;
    sum_->time_forward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
  return ok;
}

template <class Model>
bool DiscretePronto<Model>::backward(const Problem& S, const Iterate& xi, bool regulator_only, bool newton,
                                     std::string* why) {
  const auto clock0 = std::chrono::steady_clock::now();
  allocate(S);
  const int N = S.steps;
  const double h = S.h;
  StepMap phi(S);
  const MatX Qr = (opt_.regulator_weight_scale * h) * S.Q;
  const MatU Rr = (opt_.regulator_weight_scale * h) * S.R;
  // Terminal conditions: lambda_N = r_N = m_x, P_N = P1; the regulator from the ARE of the
  // linearisation at the final point (as pronto.hpp: any other P_r,N makes K_r change
  // within the last steps, and the projection would turn that into a spike of the drive).
  const State xN = xi.x.back();
  mx_ = S.P1 * (xN - S.xd.back());
  MatX Pr = S.P1;
  {
    typename Model::Data d;
    State f;
    MatX A;
    MatXU B;
    S.template model<1>(d, xN, xi.u.back(), S.p->T, f, &A, &B, nullptr);
    try {
      Pr = solveContinuousAre(A, B, S.Q * opt_.regulator_weight_scale, S.R * opt_.regulator_weight_scale);
    } catch (const std::runtime_error&) {
      Pr = opt_.regulator_weight_scale * S.Q;
    }
  }
  State lambda = mx_, r = mx_;
  MatX P = S.P1;
  const double escape = kEscape * (1.0 + S.P1.norm() + S.Q.norm());
  const double rmin = h * S.R.diagonal().minCoeff();
  const bool second = newton && !regulator_only;
  faded_ = 0;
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
            return std::clamp((curv - opt_.newton_blend_low) / (opt_.newton_blend_high - opt_.newton_blend_low), 0.0,
                              1.0);
          },
          W);
      if (second && theta < 1.0) ++faded_;
      const MatXU PB = P * B;
      const MatU Ruu = W.template bottomRightCorner<NU, NU>() + B.transpose() * PB;
      const MatUX Rux = W.template bottomLeftCorner<NU, NX>() + PB.transpose() * A;
      const Input g = s.b + B.transpose() * r;
      bool pd;
      if constexpr (NU == 1) {
        pd = Ruu(0, 0) > 0.0;  // what Eigen's LLT of a 1 x 1 matrix tests
        if (pd) {
          s.Ko = Rux / Ruu(0, 0);
          s.vo = -g / Ruu(0, 0);
        }
      } else {
        const Eigen::LLT<MatU> Rf(0.5 * (Ruu + Ruu.transpose()));
        pd = Rf.info() == Eigen::Success;
        if (pd) {
          s.Ko = Rf.solve(Rux);
          s.vo = -Rf.solve(g);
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
  if (sum_) {
    sum_->backward_sweeps += 1;
    sum_->backward_stats.steps += N;
    sum_->backward_stats.rhs_evals += 4L * N;
    sum_->backward_stats.jac_evals += 4L * N;
    sum_->time_backward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
  return ok;
}

template <class Model>
double DiscretePronto<Model>::direction(const Problem& S, const Iterate&) {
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
void DiscretePronto<Model>::openLoopGradient(const Problem& S, const Iterate& xi, std::vector<Input>& g) {
  const int N = S.steps;
  StepMap phi(S);
  g.resize(static_cast<std::size_t>(N));
  State lambda = S.P1 * (xi.x.back() - S.xd.back());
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
std::vector<ActiveConstraint> DiscretePronto<Model>::activeConstraints(const Problem& S, const Iterate& xi) const {
  std::vector<ActiveConstraint> out;
  const std::size_t N = xi.u.size();
  for (std::size_t j = 0; j < S.cb.size(); ++j)
    appendActiveStretches(
        S.p->constraints[j].name, N + 1, [&](std::size_t k) { return S.slack(j, xi.x[k], xi.u[std::min(k, N - 1)]); },
        [&](std::size_t k) { return S.time(static_cast<int>(k)); }, opt_.barrier.active_threshold, out);
  return out;
}

template <class Model>
typename DiscretePronto<Model>::Solution DiscretePronto<Model>::solve(const TrackingProblem<Model>& problem,
                                                                      const Solution* warm_start) {
  const auto t_start = std::chrono::steady_clock::now();
  Solution sol;
  ProntoSummary& sum = sol.summary;
  auto seconds = [](auto t0) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  {
    char b[96];
    std::snprintf(b, sizeof b, "PRONTO (discrete, %s, h = %g s)", toString(opt_.scheme), opt_.step);
    sum.solver = b;
  }
  if (!problem.model || !problem.reference || !(problem.T > 0) || !(opt_.step > 0) || !(opt_.step <= problem.T)) {
    sum.status = ProntoStatus::InvalidProblem;
    sum.message = "the problem needs a model, a reference, T > 0 and 0 < step <= T";
    return sol;
  }
  sum_ = &sum;
  Problem S(problem, opt_.step);
  BarrierContinuation bc(opt_.barrier, !S.cb.empty());
  S.epsilon = bc.epsilon();
  S.barrier.delta = bc.delta();
  const int N = S.steps;
  const std::size_t NN = static_cast<std::size_t>(N);
  // ---- the first curve: the desired one, or a warm start, on the grid ----
  Iterate xi, trial;
  xi.x.resize(NN + 1);
  xi.u.resize(NN);
  sol.t.resize(NN + 1);
  sol.x_desired.resize(NN + 1);
  sol.u_desired.resize(NN + 1);
  for (std::size_t k = 0; k <= NN; ++k) {
    const double t = S.time(static_cast<int>(k));
    sol.t[k] = t;
    sol.x_desired[k] = S.xd[2 * k].cwiseProduct(S.sx);
    sol.u_desired[k] = S.ud[2 * k].cwiseProduct(S.su);
    if (warm_start && !warm_start->t.empty()) {
      const auto it = std::upper_bound(warm_start->t.begin(), warm_start->t.end(), t);
      const std::size_t j = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - warm_start->t.begin()) - 1));
      xi.x[k] = warm_start->x[j].cwiseQuotient(S.sx);
      if (k < NN) xi.u[k] = warm_start->u[j].cwiseQuotient(S.su);
    } else {
      xi.x[k] = S.xd[2 * k];
      if (k < NN) xi.u[k] = S.ud[2 * k];
    }
  }
  int index = 0;
  std::string why;
  // the cost of the current trajectory under the current stage's weight, after a change of
  // stage from one with threshold delta_old: by its barrier sum when that is unchanged, else
  // by a roll-out with gamma = 0 (which reproduces the trajectory exactly)
  auto restage = [&](double delta_old) {
    S.epsilon = bc.epsilon();
    S.barrier.delta = bc.delta();
    if (bc.barrierUnchanged(xi.min_slack, delta_old)) {
      xi.cost = xi.tracking + S.epsilon * xi.barrier;
    } else {
      rollout(S, xi, 0.0, false, trial);
      std::swap(xi, trial);
    }
  };
  backward(S, xi, /*regulator_only=*/true, false, nullptr);
  if (!rollout(S, xi, 0.0, false, trial)) {
    sum.status = ProntoStatus::IntegratorFailed;
    sum.message = "the first projection is not finite (the step is too large for the scheme's stability?)";
    sum_ = nullptr;
    return sol;
  }
  std::swap(xi, trial);
  {
    const double delta0 = bc.delta();
    if (bc.start(xi.min_slack)) restage(delta0);
  }
  sum.initial_cost = xi.cost;
  if (opt_.progress) {
    char b[200];
    std::snprintf(b, sizeof b, "pronto: %s, initial projection, cost %.10g", sum.solver.c_str(), xi.cost);
    opt_.progress(b);
  }
  sum.status = ProntoStatus::MaxIterations;
  bool failed = false;
  for (;;) {  // barrier continuation stages
    bool stage_converged = false;
    for (int it = 0; it < opt_.max_iterations && !failed; ++it) {
      const auto t_it = std::chrono::steady_clock::now();
      ProntoIteration log;
      log.index = ++index;
      log.stage = bc.stage();
      log.epsilon = S.epsilon;
      bool use_newton = opt_.newton;
      if (use_newton && !backward(S, xi, false, true, &why)) {
        use_newton = false;
        log.fallback = why;
      }
      if (!use_newton) backward(S, xi, false, false, nullptr);
      double dh = direction(S, xi);
      if (dh >= 0.0 && use_newton) {
        log.fallback = "Newton direction is not a descent direction";
        use_newton = false;
        backward(S, xi, false, false, nullptr);
        dh = direction(S, xi);
      }
      if (use_newton && faded_ > 0 && log.fallback.empty())
        log.fallback = "second-order terms faded on " + std::to_string(faded_) + " steps";
      log.newton = use_newton;
      log.decrement = -dh;
      sum.decrement = -dh;
      if (dh >= 0.0 && -dh > opt_.tolerance) {
        sum.status = ProntoStatus::NoDescent;
        sum.message = "the first-order direction is not a descent direction (Dh = " + std::to_string(dh) + ")";
        log.cost = xi.cost;
        sum.iterations.push_back(log);
        failed = true;
        break;
      }
      const bool small = -dh < opt_.tolerance || -dh < opt_.relative_tolerance * std::abs(xi.cost);
      double gamma = 1.0;
      rollout(S, xi, gamma, true, trial);
      log.projections = 1;
      int ls = 0;
      while (!(trial.cost <= xi.cost + opt_.armijo_alpha * gamma * dh) && !small) {
        if (++ls > opt_.armijo_max) break;
        gamma *= opt_.armijo_beta;
        rollout(S, xi, gamma, true, trial);
        log.projections += 1;
      }
      if (ls > opt_.armijo_max) {
        log.cost = xi.cost;
        log.step = 0.0;
        log.time_s = seconds(t_it);
        sum.iterations.push_back(log);
        if (-dh <= opt_.accuracy_floor * std::abs(xi.cost)) {
          sum.message = "decrement " + std::to_string(-dh) + " at the rounding level of the cost";
          stage_converged = true;
          break;
        }
        sum.status = ProntoStatus::LineSearchFailed;
        sum.message = "no sufficient decrease after " + std::to_string(opt_.armijo_max) + " step reductions";
        failed = true;
        break;
      }
      if (trial.cost <= xi.cost) std::swap(xi, trial);
      log.step = gamma;
      log.cost = xi.cost;
      log.time_s = seconds(t_it);
      sum.iterations.push_back(log);
      if (opt_.progress) {
        char b[300];
        std::snprintf(b, sizeof b, "pronto: iter %3d  cost %.12g  decrement %.3e  step %.4f  %s  sims %d  %.3fs%s%s",
                      log.index, log.cost, log.decrement, log.step, log.newton ? "newton" : "first-order",
                      log.projections, log.time_s, log.fallback.empty() ? "" : "  (",
                      log.fallback.empty() ? "" : (log.fallback + ")").c_str());
        opt_.progress(b);
      }
      if (small) {
        stage_converged = true;
        break;
      }
    }
    if (failed) break;
    if (!stage_converged) {
      sum.status = ProntoStatus::MaxIterations;
      sum.message = "no convergence within " + std::to_string(opt_.max_iterations) + " iterations";
      break;
    }
    if (bc.last()) {
      sum.status = ProntoStatus::Converged;
      break;
    }
    restage(bc.next(xi.min_slack));  // the next barrier stage
  }
  // ---- the explicit scheme's stability along the result (see the file comment) ----
  {
    typename Model::Data d;
    State f;
    MatX A;
    MatXU B;
    for (int k = 0; k < N; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      S.template model<1>(d, xi.x[kk], xi.u[kk], S.time(k), f, &A, &B, nullptr);
      double hl = 0.0;
      if (rk4Amplification<NX>((S.h * A).eval(), &hl) > 1.0 + kAmplificationSlack) {
        char b[320];
        std::snprintf(b, sizeof b,
                      "the RK4 step h = %g s is outside its stability region at t = %.4f s (h |lambda| = %.3g): "
                      "use a smaller step or PRONTO on CVODES",
                      S.h, S.time(k), hl);
        // a converged result is no result; any other stop gets the likely reason appended
        if (sum.status == ProntoStatus::Converged) {
          sum.status = ProntoStatus::IntegratorFailed;
          sum.message = b;
        } else {
          sum.message += std::string(sum.message.empty() ? "" : "; ") + b;
        }
        break;
      }
    }
  }
  // ---- results in SI, on the grid ----
  // The held u_k approximates the continuous optimal input at the middle of its step,
  // u*(t_k + h/2), to O(h^2); the input reported at the grid point t_k is therefore the mean
  // of the two held values around it (u_0 and u_N-1 at the ends), a continuous drive without
  // the half-step lag that sampling the held values at the step starts would give.
  sol.x.resize(NN + 1);
  sol.u.resize(NN + 1);
  for (std::size_t k = 0; k <= NN; ++k) {
    sol.x[k] = xi.x[k].cwiseProduct(S.sx);
    const Input ub = k == 0 ? xi.u[0] : k == NN ? xi.u[NN - 1] : Input(0.5 * (xi.u[k - 1] + xi.u[k]));
    sol.u[k] = ub.cwiseProduct(S.su);
  }
  sum.cost = xi.cost;
  sum.objective = xi.tracking;
  sol.active = activeConstraints(S, xi);
  sum.time_s = seconds(t_start);
  sum_ = nullptr;
  return sol;
}

}  // namespace shaketraj

// Compiled once for the table model, in src/solvers/instances_*.cpp (see pronto.hpp).
#include "shaketraj/models/shaketable.hpp"

namespace shaketraj {
extern template struct ScaledDiscreteProblem<ShaketableModel<double>>;
extern template class Rk4StepMap<ShaketableModel<double>>;
extern template class DiscretePronto<ShaketableModel<double>>;
}  // namespace shaketraj
