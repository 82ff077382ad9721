#pragma once
/// \file pronto.hpp
/// PRONTO, the projection operator Newton method (Hauser 2002), on SUNDIALS CVODES, for
/// the tracking problems of tracking_problem.hpp.
///
/// Every iterate is an exact trajectory of the model: the projection P(eta) maps a curve
/// eta = (alpha, mu) to the trajectory of x' = f(x, u, t), u = mu(t) + K_r(t)(alpha(t) - x),
/// with K_r a time-varying LQR gain along the current trajectory. Per iteration:
///  1. one backward CVODES sweep integrates together the regulator Riccati equation (K_r),
///     the co-state lambda of h o P along the closed loop, the Riccati equation of the LQ
///     problem on the tangent space (gain K_o; with the second-order terms
///     l_xx + sum lambda_k f^k_xx etc. for a Newton step, or without them) and its
///     feed-forward r (RESEARCH §1.3);
///  2. forward CVODES runs of the projection of xi + gamma zeta, each integrating the
///     direction z (z' = A z + B v, v = v_o - K_o z), the cost and Dh(xi) zeta as
///     quadratures; Armijo backtracking on gamma.
/// The Newton direction falls back to first order when the input Hessian of the LQ
/// problem is not positive definite or its Riccati solution escapes; the log says so.
/// Constraints a'(x,u) <= b enter as the approximate barrier of Hauser & Saccon (2006),
/// with continuation on its weight epsilon.
///
/// Internally everything is scaled by the model's nominal state and input magnitudes
/// (pressures ~1e7 Pa, positions ~0.1 m); the interface is SI. Trajectories, gains and
/// the feed-forward are stored on a uniform grid (ProntoOptions::grid_dt) as C1 cubic
/// Hermite interpolants (states with their exact slopes f(x, u)).

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/solvers/integrator.hpp"
#include "shaketraj/solvers/knot_series.hpp"
#include "shaketraj/solvers/pronto_types.hpp"

namespace shaketraj {

/// The approximate log barrier beta_delta(s) (Hauser & Saccon 2006, k = 2): -log s for
/// s >= delta, a quadratic below, C2 at delta and finite for infeasible s.
struct ApproximateBarrier {
  double delta = 0.1;
  /// beta_delta(s).
  double value(double s) const {
    if (s >= delta) return -std::log(s);
    const double q = (s - 2 * delta) / delta;
    return 0.5 * (q * q - 1.0) - std::log(delta);
  }
  /// d beta_delta / ds.
  double d1(double s) const { return s >= delta ? -1.0 / s : (s - 2 * delta) / (delta * delta); }
  /// d^2 beta_delta / ds^2.
  double d2(double s) const { return s >= delta ? 1.0 / (s * s) : 1.0 / (delta * delta); }
};

/// Raised inside a backward sweep when the Newton LQ problem is not well posed.
class NewtonBreakdownError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <class Model>
struct ProntoTestAccess;  // the unit tests' window on the internals (tests/test_pronto.cpp)

/// PRONTO (SPEC §3) on CVODES for any model of the DynamicsModel concept: the projection
/// operator Newton method on a TrackingProblem, constraints by the approximate barrier;
/// see the file comment.
template <class Model>
class Pronto {
  friend struct ProntoTestAccess<Model>;

 public:
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NY = NX + NU;
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using MatX = Eigen::Matrix<double, NX, NX>;
  using MatU = Eigen::Matrix<double, NU, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using VecY = Eigen::Matrix<double, NY, 1>;
  using MatY = Eigen::Matrix<double, NY, NY>;

  /// An optimal (or last) trajectory on the storage grid, SI units.
  struct Solution {
    std::vector<double> t;
    std::vector<State> x;
    std::vector<Input> u;
    std::vector<State> x_desired;
    std::vector<Input> u_desired;
    std::vector<ActiveConstraint> active;
    ProntoSummary summary;
    /// The second-order LQ problem at the solution (ProntoOptions::solution_lq), SI units.
    /// Perturbing x0 by dx0 moves the optimum, to first order, along dx' = (A - B K) dx,
    /// du = -K dx; the optimal cost changes by costate0' dx0 + 1/2 dx0' riccati0 dx0.
    struct LqAtSolution {
      bool available = false;  ///< false unless requested, converged and the Newton sweep succeeded
      bool newton = false;     ///< the second-order terms were kept everywhere (else partly faded)
      KnotSeries<MatUX> K;     ///< feedback gain K_o(t) [input units per state unit]
      /// B R2^-1 B' (R2 the input Hessian of the LQ problem, as in K): a feed-forward v on
      /// top of -K dx moves dx' by B v, and the optimal v answering a terminal co-state
      /// perturbation ds is -R2^-1 B' Phi(T, t)' ds, so M gives the closed loop's response
      /// to terminal data (periodic_optimum.hpp) [state units^2 per cost unit per second].
      KnotSeries<MatX> M;
      State costate0 = State::Zero();  ///< lambda(0) = d(optimal cost)/d x0
      MatX riccati0 = MatX::Zero();    ///< P(0) = d^2(optimal cost)/d x0^2
      /// The solution on the projection integrator's own steps (denser where it varies
      /// fast than the output grid, which the sensitivities need to follow it).
      std::vector<double> t;
      std::vector<State> x;
      std::vector<Input> u;
    } lq;
  };

  /// A solver with `options` (documented defaults in pronto_types.hpp).
  explicit Pronto(ProntoOptions options = {}) : opt_(std::move(options)) {}

  /// Solves `problem`; `warm_start` (a previous solution on any grid) seeds the first
  /// projection instead of the desired curve.
  Solution solve(const TrackingProblem<Model>& problem, const Solution* warm_start = nullptr);

 private:
  // ---- the problem in scaled coordinates ----
  struct Scaled {
    const TrackingProblem<Model>* p = nullptr;
    State sx;  // x = sx .* xs
    Input su;
    VecY sy;
    MatX Q, P1, Qr;
    MatU R, Rr;
    std::vector<VecY> ca;  // constraint normals (scaled, normalised)
    std::vector<double> cb;
    double epsilon = 0.0;
    ApproximateBarrier barrier;

    void reference(double t, State& xd, Input& ud) const {
      p->reference(t, xd, ud);
      xd = xd.cwiseQuotient(sx);
      ud = ud.cwiseQuotient(su);
    }
    // the target of the terminal term (scaled)
    State terminalTarget() const { return p->terminalTarget().cwiseQuotient(sx); }
    // scaled model evaluation; order 0, 1, 2
    template <int Order>
    void model(typename Model::Data& d, const State& xs, const Input& us, double t, State& f, MatX& A, MatXU& B,
               std::array<MatY, NX>* H) const {
      const State x = xs.cwiseProduct(sx);
      const Input u = us.cwiseProduct(su);
      if constexpr (Order == 0) p->model->calc(d, x, u, t);
      if constexpr (Order == 1) p->model->calcDiff(d, x, u, t);
      if constexpr (Order == 2) p->model->calcHess(d, x, u, t);
      f = d.f.cwiseQuotient(sx);
      if constexpr (Order >= 1) {
        A = sx.cwiseInverse().asDiagonal() * d.Fx * sx.asDiagonal();
        B = sx.cwiseInverse().asDiagonal() * d.Fu * su.asDiagonal();
      }
      if constexpr (Order >= 2) {
        for (int i = 0; i < NX; ++i)
          (*H)[static_cast<std::size_t>(i)] =
              (sy.asDiagonal() * d.H[static_cast<std::size_t>(i)] * sy.asDiagonal()) / sx(i);
      }
    }
    double slack(std::size_t j, const State& x, const Input& u) const {
      return cb[j] - ca[j].template head<NX>().dot(x) - ca[j].template tail<NU>().dot(u);
    }
    // running cost with the barrier; optionally its tracking part, the unweighted barrier
    // sum and the smallest slack
    double cost(const State& x, const Input& u, const State& xd, const Input& ud, double* tracking = nullptr,
                double* barrier_sum = nullptr, double* min_slack = nullptr) const {
      const State e = x - xd;
      const Input w = u - ud;
      const double track = 0.5 * e.dot(Q * e) + 0.5 * w.dot(R * w);
      if (tracking) *tracking = track;
      double bar = 0.0;
      for (std::size_t j = 0; j < cb.size(); ++j) {
        const double s = slack(j, x, u);
        bar += barrier.value(s);
        if (min_slack) *min_slack = std::min(*min_slack, s);
      }
      if (barrier_sum) *barrier_sum = bar;
      return track + epsilon * bar;
    }
    // derivatives of the running cost
    void costDiff(const State& x, const Input& u, const State& xd, const Input& ud, State& lx, Input& lu, MatX& lxx,
                  MatXU& lxu, MatU& luu) const {
      lx = Q * (x - xd);
      lu = R * (u - ud);
      lxx = Q;
      lxu.setZero();
      luu = R;
      for (std::size_t j = 0; j < cb.size(); ++j) {
        const double s = slack(j, x, u);
        const double g1 = epsilon * barrier.d1(s), g2 = epsilon * barrier.d2(s);
        const auto ax = ca[j].template head<NX>();
        const auto au = ca[j].template tail<NU>();
        lx -= g1 * ax;
        lu -= g1 * au;
        lxx += g2 * ax * ax.transpose();
        lxu += g2 * ax * au.transpose();
        luu += g2 * au * au.transpose();
      }
    }
  };

  // ---- stored objects on the grid (scaled) ----
  struct Iterate {
    KnotSeries<State> x;  // with exact slopes f(x, u)
    KnotSeries<Input> u;
    double cost = 0.0;      // h(xi) with the barrier
    double tracking = 0.0;  // without
    double barrier = 0.0;   // integral of the unweighted barrier sum (cost = tracking + epsilon barrier)
    double min_slack = std::numeric_limits<double>::infinity();  // smallest slack the quadratures saw
  };
  struct Direction {
    KnotSeries<MatUX> Kr, Ko;
    KnotSeries<Input> vo;
    KnotSeries<MatX> M;             // B R2^-1 B' of the LQ problem (input Hessian R2 as in Ko)
    State mx;                       // terminal cost gradient at the current x(T)
    State lambda0 = State::Zero();  // co-state at t0
    MatX P0 = MatX::Zero();         // Riccati matrix of the LQ problem at t0
    long first_order_evals = 0;     // right-hand sides that faded the second-order terms
  };

  struct NewtonBreakdown {
    bool happened = false;
    std::string why;
  };

  class BackwardSweep;
  class ForwardTrial;

  struct TrialResult {
    Iterate next;
    double decrement_dh = 0.0;  // Dh(xi) zeta (negative for descent)
  };

  void backward(const Scaled& S, const Iterate& xi, bool regulator_only, bool newton, Direction& dir,
                NewtonBreakdown& nb, ProntoSummary& sum) const;
  TrialResult forward(const Scaled& S, const Iterate& xi, const Direction& dir, double gamma, bool with_direction,
                      ProntoSummary& sum) const;
  std::vector<ActiveConstraint> activeConstraints(const Scaled& S, const Iterate& xi) const;
  void solutionLq(const Scaled& S, const Iterate& xi, typename Solution::LqAtSolution& lq, ProntoSummary& sum) const;
  Scaled scale(const TrackingProblem<Model>& problem) const;
  /// The first curve on the output grid t (and sol's desired curves): the desired one, or the warm start.
  Iterate firstCurve(const Scaled& S, Solution& sol, const Solution* warm_start) const;

  ProntoOptions opt_;
};

// ======================= implementation =======================

template <class Model>
class Pronto<Model>::BackwardSweep final : public OdeRhs {
 public:
  // w = [Pr (NX*NX) | lambda (NX) | P (NX*NX) | r (NX)]
  static constexpr int kDim = 2 * NX * NX + 2 * NX;
  BackwardSweep(const Scaled& S, const Iterate& xi, bool regulator_only, bool newton, double blend_lo, double blend_hi,
                NewtonBreakdown& nb)
      : S_(S), xi_(xi), reg_only_(regulator_only), newton_(newton), blend_lo_(blend_lo), blend_hi_(blend_hi), nb_(nb) {}

  // Gains and feed-forward at time t for the sweep state w.
  void gains(double t, const Eigen::Ref<const Eigen::VectorXd>& w, MatUX& Kr, MatUX& Ko, Input& vo) {
    evaluate(t, w, nullptr);
    Kr = Kr_;
    Ko = Ko_;
    vo = vo_;
  }
  /// B R2^-1 B' of the LQ problem at the last gains() / rhs() time (zero for the regulator only).
  const MatX& inputGramianRate() const { return Minv_; }

  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> wdot) override {
    return evaluate(t, w, &wdot);
  }
  /// Right-hand-side evaluations that used the first-order blocks.
  long firstOrderEvaluations() const { return first_order_evals_; }

 private:
  bool evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd>* wdot) {
    const State x = xi_.x(t);
    const Input u = xi_.u(t);
    State f, xd;
    Input ud;
    MatX A;
    MatXU B;
    S_.reference(t, xd, ud);
    const bool second = newton_ && !reg_only_;
    if (second)
      S_.template model<2>(d_, x, u, t, f, A, B, &H_);
    else
      S_.template model<1>(d_, x, u, t, f, A, B, nullptr);
    const MatX Pr = Eigen::Map<const MatX>(w.data());
    Kr_ = S_.Rr.ldlt().solve(B.transpose() * Pr);
    if (wdot) {
      Eigen::Map<MatX>(wdot->data()) = -(A.transpose() * Pr + Pr * A - Pr * B * Kr_ + S_.Qr);
    }
    if (reg_only_) {
      Ko_.setZero();
      vo_.setZero();
      Minv_.setZero();
      if (wdot) wdot->tail(kDim - NX * NX).setZero();
      return Kr_.allFinite();
    }
    State a;
    Input b;
    MatX lxx;
    MatXU lxu;
    MatU luu;
    S_.costDiff(x, u, xd, ud, a, b, lxx, lxu, luu);
    const State lam = w.template segment<NX>(NX * NX);
    const MatX P = Eigen::Map<const MatX>(w.data() + NX * NX + NX);
    const State r = w.template segment<NX>(2 * NX * NX + NX);
    MatX Q2 = lxx;
    MatXU S2 = lxu;
    MatU R2 = luu;
    if (second) {
      MatX Qh = MatX::Zero();
      MatXU Sh = MatXU::Zero();
      MatU Rh = MatU::Zero();
      for (int k = 0; k < NX; ++k) {
        const MatY& Hk = H_[static_cast<std::size_t>(k)];
        Qh += lam(k) * Hk.template topLeftCorner<NX, NX>();
        Sh += lam(k) * Hk.template topRightCorner<NX, NU>();
        Rh += lam(k) * Hk.template bottomRightCorner<NU, NU>();
      }
      // Newton needs a positive definite input Hessian. Where lambda f_uu eats into R
      // (the spool crossing the area blend near u = 0, where f_uu is large) the
      // second-order terms are faded out continuously in time: a hard switch would make
      // the gains jump and the projections step on every jump.
      const double rmin = S_.R.diagonal().minCoeff();
      const double curv =
          Eigen::SelfAdjointEigenSolver<MatU>(0.5 * (luu + Rh + (luu + Rh).transpose())).eigenvalues().minCoeff() /
          rmin;
      const double theta = std::clamp((curv - blend_lo_) / (blend_hi_ - blend_lo_), 0.0, 1.0);
      if (theta < 1.0) ++first_order_evals_;
      Q2 += theta * Qh;
      S2 += theta * Sh;
      R2 += theta * Rh;
    }
    Eigen::LDLT<MatU> R2f(R2);
    Ko_ = R2f.solve(S2.transpose() + B.transpose() * P);
    vo_ = -R2f.solve(B.transpose() * r + b);
    Minv_ = B * R2f.solve(B.transpose());
    if (!Ko_.allFinite() || P.norm() > kEscape * (1.0 + S_.P1.norm() + S_.Q.norm())) {
      flagBreakdown(t, "Riccati solution of the LQ problem escapes");
    }
    if (wdot) {
      const MatUX Kr = Kr_;
      wdot->template segment<NX>(NX * NX) = -((A - B * Kr).transpose() * lam + a - Kr.transpose() * b);
      Eigen::Map<MatX>(wdot->data() + NX * NX + NX) = -(A.transpose() * P + P * A - Ko_.transpose() * R2 * Ko_ + Q2);
      wdot->template segment<NX>(2 * NX * NX + NX) = -((A - B * Ko_).transpose() * r + a - Ko_.transpose() * b);
    }
    return true;
  }

  // Aborts the sweep at once (CVODES sees an unrecoverable right-hand-side failure).
  [[noreturn]] void flagBreakdown(double t, const char* why) {
    if (!nb_.happened) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s at t = %.4f s", why, t);
      nb_.why = buf;
    }
    nb_.happened = true;
    throw NewtonBreakdownError(nb_.why);
  }

  static constexpr double kEscape = 1e12;  // |P| beyond this multiple of the weights is an escape
  const Scaled& S_;
  const Iterate& xi_;
  bool reg_only_, newton_;
  double blend_lo_, blend_hi_;
  NewtonBreakdown& nb_;
  typename Model::Data d_;
  std::array<MatY, NX> H_;
  MatUX Kr_, Ko_;
  MatX Minv_ = MatX::Zero();
  Input vo_;
  long first_order_evals_ = 0;
};

template <class Model>
class Pronto<Model>::ForwardTrial final : public OdeRhs {
 public:
  // States y = [x (NX) | z (NX)], z only with a direction; quadratures
  // [J | J_tracking | D | integral of the unweighted barrier].
  // The costs and Dh(xi) zeta are quadratures, not states: CVODES keeps them in its error
  // test but out of the Newton system, and evaluates them once per step instead of at
  // every Newton iteration. z does not depend on x (z' = A z + B v along xi), x depends on
  // z through the control law, so the Jacobian is block upper triangular.
  static constexpr int kQuad = 4;
  ForwardTrial(const Scaled& S, const Iterate& xi, const Direction& dir, double gamma, bool with_direction)
      : S_(S), xi_(xi), dir_(dir), gamma_(gamma), dirn_(with_direction) {}

  int dimension() const { return dirn_ ? 2 * NX : NX; }

  Input law(double t, const State& x, const State& z) const {
    Along a;
    along(t, a);
    return law(a, x, z);
  }

  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> yd) override {
    at(t);
    const State x = y.template head<NX>();
    const State z = dirn_ ? State(y.template segment<NX>(NX)) : State::Zero();
    const Input u = law(a_, x, z);
    State f;
    MatX A;
    MatXU B;
    S_.template model<0>(d_, x, u, t, f, A, B, nullptr);
    yd.template head<NX>() = f;
    if (dirn_) yd.template segment<NX>(NX) = Ai_ * z + Bi_ * (a_.vo - a_.Ko * z);
    return yd.allFinite();
  }

  bool jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> J) override {
    at(t);
    const State x = y.template head<NX>();
    const State z = dirn_ ? State(y.template segment<NX>(NX)) : State::Zero();
    const Input u = law(a_, x, z);
    State f;
    MatX A;
    MatXU B;
    // u = u_i + gamma (v_o - K_o z) - K_r (x - x_i - gamma z)
    S_.template model<1>(d_, x, u, t, f, A, B, nullptr);
    J.setZero();
    J.template topLeftCorner<NX, NX>() = A - B * a_.Kr;
    if (dirn_) {
      J.template topRightCorner<NX, NX>() = gamma_ * B * (a_.Kr - a_.Ko);
      J.template bottomRightCorner<NX, NX>() = Ai_ - Bi_ * a_.Ko;
    }
    return J.allFinite();
  }

  bool quadrature(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> qd) override {
    at(t);
    const State x = y.template head<NX>();
    const State z = dirn_ ? State(y.template segment<NX>(NX)) : State::Zero();
    const Input u = law(a_, x, z);
    State xd;
    Input ud;
    S_.reference(t, xd, ud);
    double track = 0.0, bar = 0.0;
    qd(0) = S_.cost(x, u, xd, ud, &track, &bar, &min_slack_);
    qd(1) = track;
    qd(3) = bar;
    if (dirn_) {
      State a;
      Input b;
      MatX lxx;
      MatXU lxu;
      MatU luu;
      S_.costDiff(a_.xi, a_.ui, xd, ud, a, b, lxx, lxu, luu);
      qd(2) = a.dot(z) + b.dot(a_.vo - a_.Ko * z);
    } else {
      qd(2) = 0.0;
    }
    return qd.allFinite();
  }
  /// Smallest constraint slack at the points the quadratures were evaluated.
  double minSlack() const { return min_slack_; }

 private:
  // The current iterate, its regulator and the direction's gains at one time.
  struct Along {
    State xi;
    Input ui;
    MatUX Kr, Ko;
    Input vo;
  };
  void along(double t, Along& a) const {
    a.xi = xi_.x(t);
    a.ui = xi_.u(t);
    a.Kr = dir_.Kr(t);
    if (dirn_) {
      a.Ko = dir_.Ko(t);
      a.vo = dir_.vo(t);
    }
  }
  // The Newton iterations of a step, its Jacobian and its quadratures all evaluate at the
  // same t: the iterate, the gains and the linearisation along xi are computed once for it.
  void at(double t) {
    if (t == t_) return;
    along(t, a_);
    if (dirn_) {
      State f;
      S_.template model<1>(d_, a_.xi, a_.ui, t, f, Ai_, Bi_, nullptr);
    }
    t_ = t;
  }
  Input law(const Along& a, const State& x, const State& z) const {
    if (!dirn_) return a.ui - a.Kr * (x - a.xi);
    const Input v = a.vo - a.Ko * z;
    return a.ui + gamma_ * v - a.Kr * (x - a.xi - gamma_ * z);
  }

  const Scaled& S_;
  const Iterate& xi_;
  const Direction& dir_;
  double gamma_;
  bool dirn_;
  typename Model::Data d_;
  double t_ = std::numeric_limits<double>::quiet_NaN();  // time of a_, Ai_, Bi_
  Along a_;
  MatX Ai_;  // f_x, f_u along xi at t_
  MatXU Bi_;
  double min_slack_ = std::numeric_limits<double>::infinity();
};

template <class Model>
void Pronto<Model>::backward(const Scaled& S, const Iterate& xi, bool regulator_only, bool newton, Direction& dir,
                             NewtonBreakdown& nb, ProntoSummary& sum) const {
  const auto clock0 = std::chrono::steady_clock::now();
  const std::size_t N = xi.x.size();
  const double T = xi.x.time(N - 1), t0 = xi.x.time(0);
  BackwardSweep sweep(S, xi, regulator_only, newton, opt_.newton_blend_low, opt_.newton_blend_high, nb);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(BackwardSweep::kDim);
  // terminal conditions: lambda(T) = r(T) = m_x, P(T) = m_xx = P1
  const State xT = S.terminalTarget();
  const State mx = S.P1 * (xi.x[N - 1] - xT);
  // The regulator starts from the ARE of the linearisation at the final point (as
  // PRONTO.jl does): any other P_r(T) makes K_r change on the oil-column time scale just
  // before T, a boundary layer the projection would turn into a spike of the drive.
  MatX PrT = S.P1;
  {
    typename Model::Data d;
    State f;
    MatX A;
    MatXU B;
    S.template model<1>(d, xi.x[N - 1], xi.u[N - 1], T, f, A, B, nullptr);
    try {
      PrT = solveContinuousAre(A, B, S.Qr, S.Rr);
    } catch (const std::runtime_error&) {
      if (PrT.norm() == 0.0) PrT = S.Qr;  // not stabilisable there: fall back on the weights
    }
  }
  Eigen::Map<MatX>(w.data()) = PrT;
  w.template segment<NX>(NX * NX) = mx;
  Eigen::Map<MatX>(w.data() + NX * NX + NX) = S.P1;
  w.template segment<NX>(2 * NX * NX + NX) = mx;
  dir.mx = mx;
  dir.Kr = KnotSeries<MatUX>();
  dir.Ko = KnotSeries<MatUX>();
  dir.vo = KnotSeries<Input>();
  dir.M = KnotSeries<MatX>();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(BackwardSweep::kDim);
  Integrator integ(scale, opt_.backward_integrator);
  integ.reset(sweep, T, w);
  MatUX Kr, Ko;
  Input vo;
  // Gains on the integrator's own steps (and at T).
  auto record = [&](double t, const Eigen::VectorXd& wt) {
    sweep.gains(t, wt, Kr, Ko, vo);
    dir.Kr.push(t, Kr);
    dir.Ko.push(t, Ko);
    dir.vo.push(t, vo);
    dir.M.push(t, sweep.inputGramianRate());
  };
  record(T, w);
  double t = T;
  while (t > t0) {
    t = integ.step(t0, w);
    record(t, w);
  }
  dir.Kr.finalize();
  dir.Ko.finalize();
  dir.vo.finalize();
  dir.M.finalize();
  dir.lambda0 = w.template segment<NX>(NX * NX);
  dir.P0 = Eigen::Map<const MatX>(w.data() + NX * NX + NX);
  dir.first_order_evals = sweep.firstOrderEvaluations();
  sum.backward_sweeps += 1;
  sum.backward_stats += integ.stats();
  sum.time_backward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
}

template <class Model>
typename Pronto<Model>::TrialResult Pronto<Model>::forward(const Scaled& S, const Iterate& xi, const Direction& dir,
                                                           double gamma, bool with_direction,
                                                           ProntoSummary& sum) const {
  const auto clock0 = std::chrono::steady_clock::now();
  const double T = xi.x.time(xi.x.size() - 1), t0 = xi.x.time(0);
  ForwardTrial trial(S, xi, dir, gamma, with_direction);
  const int n = trial.dimension();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  y.template head<NX>() = S.p->x0.cwiseQuotient(S.sx);
  // The quadratures (costs, Dh) need absolute accuracy far below the cost differences
  // that Armijo and the stopping test compare. Dh(xi) zeta tends to 0 as the iteration
  // converges, so its absolute tolerance alone sets its error test there: it is tied to
  // the stopping tolerance it is compared with, not to the cost scale (a cost-scale
  // tolerance on it set the step of the whole projection and doubled its cost).
  const Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd qscale = Eigen::VectorXd::Constant(ForwardTrial::kQuad, opt_.quadrature_scale);
  qscale(2) = std::max(opt_.quadrature_scale, 1e-5 * opt_.tolerance / opt_.integrator.atol);
  Integrator integ(scale, opt_.integrator, qscale);
  integ.reset(trial, t0, y);
  TrialResult res;
  res.next.x.reserve(xi.x.size());
  res.next.u.reserve(xi.x.size());
  typename Model::Data d;
  // The new trajectory on the integrator's own steps, states with their exact slopes.
  auto record = [&](double tk, const Eigen::VectorXd& yk) {
    const State x = yk.template head<NX>();
    const State z = with_direction ? State(yk.template segment<NX>(NX)) : State::Zero();
    const Input u = trial.law(tk, x, z);
    State f;
    MatX A;
    MatXU B;
    S.template model<0>(d, x, u, tk, f, A, B, nullptr);
    res.next.x.push(tk, x, f);
    res.next.u.push(tk, u);
  };
  record(t0, y);
  double t = t0;
  while (t < T) {
    t = integ.step(T, y);
    record(t, y);
  }
  res.next.x.finalize();
  res.next.u.finalize();
  Eigen::Matrix<double, ForwardTrial::kQuad, 1> q;
  integ.quadratures(q);
  const State eT = y.template head<NX>() - S.terminalTarget();
  const double mT = 0.5 * eT.dot(S.P1 * eT);
  res.next.cost = q(0) + mT;
  res.next.tracking = q(1) + mT;
  res.next.barrier = q(3);
  res.next.min_slack = trial.minSlack();
  res.decrement_dh = with_direction ? q(2) + dir.mx.dot(y.template segment<NX>(NX)) : 0.0;
  sum.simulations += 1;
  sum.forward_stats += integ.stats();
  sum.time_forward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  return res;
}

template <class Model>
std::vector<ActiveConstraint> Pronto<Model>::activeConstraints(const Scaled& S, const Iterate& xi) const {
  std::vector<ActiveConstraint> out;
  for (std::size_t j = 0; j < S.cb.size(); ++j)
    appendActiveStretches(
        S.p->constraints[j].name, xi.x.size(), [&](std::size_t k) { return S.slack(j, xi.x[k], xi.u[k]); },
        [&](std::size_t k) { return xi.x.time(k); }, opt_.barrier.active_threshold, out);
  return out;
}

template <class Model>
void Pronto<Model>::solutionLq(const Scaled& S, const Iterate& xi, typename Solution::LqAtSolution& lq,
                               ProntoSummary& sum) const {
  Direction dir;
  NewtonBreakdown nb;
  try {
    backward(S, xi, false, true, dir, nb, sum);
  } catch (const IntegrationError&) {
    if (!nb.happened) throw;
  } catch (const NewtonBreakdownError&) {
  }
  if (nb.happened) return;
  // scaled x_s = x / sx, u_s = u / su:  K = su K_s / sx, lambda = lambda_s / sx, P = P_s / (sx sx')
  const MatX Dinv = S.sx.cwiseInverse().asDiagonal();
  const MatX D = S.sx.asDiagonal();
  for (std::size_t k = 0; k < dir.Ko.size(); ++k) {
    lq.K.push(dir.Ko.time(k), (S.su.asDiagonal() * dir.Ko[k] * Dinv).eval());
    lq.M.push(dir.M.time(k), (D * dir.M[k] * D).eval());
  }
  lq.K.finalize();
  lq.M.finalize();
  for (std::size_t k = 0; k < xi.x.size(); ++k) {
    lq.t.push_back(xi.x.time(k));
    lq.x.push_back(xi.x[k].cwiseProduct(S.sx));
    lq.u.push_back(xi.u[k].cwiseProduct(S.su));
  }
  lq.costate0 = Dinv * dir.lambda0;
  lq.riccati0 = Dinv * dir.P0 * Dinv;
  lq.newton = dir.first_order_evals == 0;
  lq.available = true;
}

template <class Model>
typename Pronto<Model>::Scaled Pronto<Model>::scale(const TrackingProblem<Model>& problem) const {
  Scaled S;
  S.p = &problem;
  S.sx = problem.model->stateScale();
  S.su = problem.model->inputScale();
  S.sy << S.sx, S.su;
  S.Q = S.sx.asDiagonal() * problem.Q * S.sx.asDiagonal();
  S.R = S.su.asDiagonal() * problem.R * S.su.asDiagonal();
  S.P1 = S.sx.asDiagonal() * problem.P1 * S.sx.asDiagonal();
  S.Qr = opt_.regulator_weight_scale * S.Q;
  S.Rr = opt_.regulator_weight_scale * S.R;
  for (const auto& c : problem.constraints) {
    S.ca.push_back(c.a.cwiseProduct(S.sy) / c.scale);
    S.cb.push_back(c.b / c.scale);
  }
  return S;
}

template <class Model>
typename Pronto<Model>::Iterate Pronto<Model>::firstCurve(const Scaled& S, Solution& sol,
                                                          const Solution* warm_start) const {
  const TrackingProblem<Model>& problem = *S.p;
  const std::size_t N = static_cast<std::size_t>(std::ceil(problem.T / opt_.grid_dt - 1e-9)) + 1;
  const double h = problem.T / static_cast<double>(N - 1);
  Iterate xi;
  sol.t.resize(N);
  sol.x_desired.resize(N);
  sol.u_desired.resize(N);
  for (std::size_t k = 0; k < N; ++k) {
    const double t = (k + 1 == N) ? problem.T : h * static_cast<double>(k);
    sol.t[k] = t;
    problem.reference(t, sol.x_desired[k], sol.u_desired[k]);
    if (warm_start && !warm_start->t.empty()) {
      // nearest earlier sample of the warm start (its grid may differ)
      const auto it = std::upper_bound(warm_start->t.begin(), warm_start->t.end(), t);
      const std::size_t j = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - warm_start->t.begin()) - 1));
      xi.x.push(t, warm_start->x[j].cwiseQuotient(S.sx));
      xi.u.push(t, warm_start->u[j].cwiseQuotient(S.su));
    } else {
      xi.x.push(t, sol.x_desired[k].cwiseQuotient(S.sx));
      xi.u.push(t, sol.u_desired[k].cwiseQuotient(S.su));
    }
  }
  xi.x.finalize();
  xi.u.finalize();
  return xi;
}

template <class Model>
typename Pronto<Model>::Solution Pronto<Model>::solve(const TrackingProblem<Model>& problem,
                                                      const Solution* warm_start) {
  const auto t_start = std::chrono::steady_clock::now();
  Solution sol;
  ProntoSummary& sum = sol.summary;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  if (!problem.model || !problem.reference || !(problem.T > 0) || !(opt_.grid_dt > 0)) {
    sum.status = ProntoStatus::InvalidProblem;
    sum.message = "the problem needs a model, a reference, T > 0 and grid_dt > 0";
    return sol;
  }
  Scaled S = scale(problem);
  BarrierContinuation bc(opt_.barrier, !S.cb.empty());
  S.epsilon = bc.epsilon();
  S.barrier.delta = bc.delta();
  Iterate xi = firstCurve(S, sol, warm_start);
  const std::size_t N = sol.t.size();
  Direction dir;
  int index = 0;
  try {
    NewtonBreakdown nb;
    // the cost of the current trajectory under the current stage's weight, after a change of
    // stage from one with threshold delta_old: by the barrier sum when it is unchanged, else
    // by re-projecting
    auto restage = [&](double delta_old) {
      S.epsilon = bc.epsilon();
      S.barrier.delta = bc.delta();
      if (bc.barrierUnchanged(xi.min_slack, delta_old)) {
        // Re-projecting would only reproduce xi and this figure up to integration noise, at
        // the price of a sweep and a projection.
        xi.cost = xi.tracking + S.epsilon * xi.barrier;
      } else {
        NewtonBreakdown nb2;
        backward(S, xi, true, false, dir, nb2, sum);
        xi = forward(S, xi, dir, 0.0, false, sum).next;
      }
    };
    backward(S, xi, /*regulator_only=*/true, false, dir, nb, sum);
    xi = forward(S, xi, dir, 0.0, false, sum).next;
    {
      const double delta0 = bc.delta();
      if (bc.start(xi.min_slack)) restage(delta0);
    }
    sum.initial_cost = xi.cost;
    if (opt_.progress) {
      char b[200];
      std::snprintf(b, sizeof b, "pronto: initial projection, cost %.10g", xi.cost);
      opt_.progress(b);
    }
    sum.status = ProntoStatus::MaxIterations;
    for (;;) {  // barrier continuation stages
      bool stage_converged = false;
      for (int it = 0; it < opt_.max_iterations; ++it) {
        const auto t_it = std::chrono::steady_clock::now();
        ProntoIteration log;
        log.index = ++index;
        log.stage = bc.stage();
        log.epsilon = S.epsilon;
        bool use_newton = opt_.newton;
        nb = NewtonBreakdown{};
        if (use_newton) {
          try {
            backward(S, xi, false, true, dir, nb, sum);
          } catch (const IntegrationError&) {
            if (!nb.happened) throw;
          } catch (const NewtonBreakdownError&) {
          }
          if (nb.happened) {
            use_newton = false;
            log.fallback = nb.why;
          }
        }
        if (!use_newton) backward(S, xi, false, false, dir, nb, sum);
        double gamma = 1.0;
        TrialResult tr = forward(S, xi, dir, gamma, true, sum);
        log.projections = 1;
        if (tr.decrement_dh >= 0.0 && use_newton) {
          // not a descent direction: the Hessian is indefinite somewhere; take first order
          log.fallback = "Newton direction is not a descent direction";
          use_newton = false;
          backward(S, xi, false, false, dir, nb, sum);
          tr = forward(S, xi, dir, gamma, true, sum);
          log.projections += 1;
        }
        log.newton = use_newton;
        const double dh = tr.decrement_dh;
        log.decrement = -dh;
        sum.decrement = -dh;
        if (dh >= 0.0 && -dh > opt_.tolerance) {
          sum.status = ProntoStatus::NoDescent;
          sum.message = "the first-order direction is not a descent direction (Dh = " + std::to_string(dh) + ")";
          log.cost = xi.cost;
          sum.iterations.push_back(log);
          throw std::runtime_error("no descent");
        }
        const bool small = -dh < opt_.tolerance || -dh < opt_.relative_tolerance * std::abs(xi.cost);
        // Armijo on the projected curve
        int ls = 0;
        while (!(tr.next.cost <= xi.cost + opt_.armijo_alpha * gamma * dh) && !small) {
          if (++ls > opt_.armijo_max) break;
          gamma *= opt_.armijo_beta;
          tr = forward(S, xi, dir, gamma, true, sum);
          log.projections += 1;
        }
        if (ls > opt_.armijo_max && -dh <= opt_.accuracy_floor * std::abs(xi.cost)) {
          // The decrement is below what the projections resolve: the cost differences that
          // Armijo compares are integration noise. Stop here, converged to that accuracy.
          log.cost = xi.cost;
          log.step = 0.0;
          log.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_it).count();
          sum.iterations.push_back(log);
          sum.message = "decrement " + std::to_string(-dh) + " at the integration accuracy";
          stage_converged = true;
          break;
        }
        if (ls > opt_.armijo_max) {
          log.cost = xi.cost;
          log.step = 0.0;
          sum.iterations.push_back(log);
          sum.status = ProntoStatus::LineSearchFailed;
          sum.message = "no sufficient decrease after " + std::to_string(opt_.armijo_max) + " step reductions";
          throw std::runtime_error("line search");
        }
        if (tr.next.cost <= xi.cost || (small && use_newton && opt_.accept_final_newton_step)) xi = std::move(tr.next);
        log.step = gamma;
        log.cost = xi.cost;
        log.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_it).count();
        sum.iterations.push_back(log);
        if (opt_.progress) {
          char b[300];
          std::snprintf(b, sizeof b, "pronto: iter %3d  cost %.12g  decrement %.3e  step %.4f  %s  sims %d  %.2fs%s%s",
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
  } catch (const IntegrationError& e) {
    sum.status = ProntoStatus::IntegratorFailed;
    sum.message = e.what();
  } catch (const std::runtime_error&) {
    // status and message already set
  }
  if (opt_.solution_lq && sum.converged()) solutionLq(S, xi, sol.lq, sum);
  // ---- results in SI ----
  sol.x.resize(N);
  sol.u.resize(N);
  for (std::size_t k = 0; k < N; ++k) {  // resampled on the output grid
    sol.x[k] = xi.x(sol.t[k]).cwiseProduct(S.sx);
    sol.u[k] = xi.u(sol.t[k]).cwiseProduct(S.su);
  }
  sum.cost = xi.cost;
  sum.objective = xi.tracking;
  sol.active = activeConstraints(S, xi);
  sum.time_s = elapsed();
  return sol;
}

}  // namespace shaketraj

// The library's two models get their PRONTO compiled once, in src/solvers/instances_*.cpp
// (explicit instantiation); other translation units link to it instead of instantiating
// it again, which was most of the build time of every file that solves.
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/models/shaketable.hpp"

namespace shaketraj {
extern template class Pronto<ShaketableModel<double>>;
extern template class Pronto<HybridPressureModel<double>>;
}  // namespace shaketraj
