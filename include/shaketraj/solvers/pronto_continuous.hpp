#pragma once
/// \file pronto_continuous.hpp
/// The continuous back end of PRONTO (docs/algorithms.md#continuous-back-end): the
/// continuous-time problem, integrated by SUNDIALS CVODES, for the driver of
/// solvers/pronto_driver.hpp.
///
/// Every iterate is a trajectory of the model: the projection P(eta) maps a curve
/// eta = (alpha, mu) to the trajectory of x' = f(x, u, t), u = mu(t) + K_r(t)(alpha(t) - x),
/// with K_r a time-varying LQR gain along the current trajectory. What the back end does:
///  - one backward CVODES sweep integrates together the regulator Riccati equation (K_r),
///    the co-state lambda of h o P along the closed loop, the Riccati equation of the LQ
///    problem on the tangent space (gain K_o; with the second-order terms
///    l_xx + sum lambda_k f^k_xx etc. for a Newton direction, or without them) and its
///    feed-forward r. Where the input Hessian R + lambda f_uu falls below the driver's blend
///    thresholds the second-order terms fade out continuously in time; a Riccati escape is
///    a breakdown the driver answers with a first-order direction;
///  - forward CVODES runs of the projection of xi + gamma zeta, each integrating the
///    direction z (z' = A z + B v, v = v_o - K_o z), the cost and Dh(xi) zeta as
///    quadratures. The run with gamma = 1 gives the direction's decrement and is the
///    driver's first trial. A trial that crosses a bound under the exact barrier stops
///    there, with an infinite cost.
///
/// Internally everything is scaled by the model's nominal state and input magnitudes; the
/// interface is SI. Trajectories, gains and the feed-forward are stored on the steps CVODES
/// took as C1 cubic Hermite interpolants (states with their exact slopes f(x, u)); the
/// solution is resampled on a uniform grid (ContinuousBackendOptions::grid_dt).

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/core/scaled_problem.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/solvers/integrator.hpp"
#include "shaketraj/solvers/knot_series.hpp"
#include "shaketraj/solvers/pronto_driver.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// The continuous back end (see the file comment).
template <class Model_>
class ContinuousBackend {
 public:
  using Model = Model_;
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NY = NX + NU;
  using Problem = ScaledProblem<Model>;
  using State = typename Problem::State;
  using Input = typename Problem::Input;
  using MatX = typename Problem::MatX;
  using MatU = typename Problem::MatU;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatXU = typename Problem::MatXU;
  using VecY = typename Problem::VecY;
  using MatY = typename Problem::MatY;

  /// A trajectory on the integrator's steps (scaled), and its cost.
  struct Iterate {
    KnotSeries<State> x;  // with exact slopes f(x, u)
    KnotSeries<Input> u;
    ProntoCost c;
  };
  /// The direction of a backward sweep: gains and feed-forward on the sweep's steps.
  struct Direction {
    KnotSeries<MatUX> Kr, Ko;
    KnotSeries<Input> vo;
    KnotSeries<MatX> M;             // B R2^-1 B' of the LQ problem (input Hessian R2 as in Ko)
    State mx = State::Zero();       // terminal cost gradient at the current x(T)
    State lambda0 = State::Zero();  // co-state at t0
    MatX P0 = MatX::Zero();         // Riccati matrix of the LQ problem at t0
    long first_order_evals = 0;     // right-hand sides that faded the second-order terms
  };
  /// Raised inside a backward sweep when the Newton LQ problem is not well posed.
  class BreakdownError : public std::runtime_error {
   public:
    using std::runtime_error::runtime_error;
  };

  /// The back end with the driver's options and its own (both must outlive it).
  ContinuousBackend(const ProntoOptions& driver, const ContinuousBackendOptions& options)
      : po_(driver), opt_(options) {}

  // ---- the building blocks (public for the tests) ----
  /// The backward sweep along xi: regulator only, or with the LQ problem (Newton or first
  /// order). Returns false on a Newton breakdown, with the reason in `why`.
  /// `second_weight` multiplies the second-order terms of a Newton sweep (the driver's
  /// damping after a breakdown).
  bool backward(const Iterate& xi, bool regulator_only, bool newton, Direction& dir, std::string* why,
                double second_weight = 1.0);
  /// The projection of xi + gamma zeta (zeta the direction `dir`; none: the projection of
  /// xi), and Dh(xi) zeta in `dh` when with the direction.
  Iterate forward(const Iterate& xi, const Direction& dir, double gamma, bool with_direction, double* dh);
  /// The right-hand side of a projection (states x and the direction's z, quadratures
  /// the costs and Dh), public for the tests of its Jacobian.
  class ForwardTrial;
  /// The iterate and last direction of the running solve.
  const Iterate& iterate() const { return xi_; }
  const Direction& lastDirection() const { return dir_; }

  // ---- the driver's interface (solvers/pronto_driver.hpp) ----
  std::string name() const { return "PRONTO (continuous, CVODES)"; }
  std::string setup(const TrackingProblem<Model>& problem, SolverSummary& summary);
  ScaledProblem<Model>& scaled() { return S_; }
  void firstCurve(const Solution<Model>* warm_start);
  void regulate() {
    std::string why;
    backward(xi_, /*regulator_only=*/true, false, dir_, &why);
  }
  ProntoCost project() {
    trial_ = forward(xi_, dir_, 0.0, false, nullptr);
    trial_gamma_ = -1.0;
    return trial_.c;
  }
  ProntoDirection direction(ProntoOrder order, double second_order_weight = 1.0);
  ProntoCost tryStep(double gamma);
  void accept() {
    std::swap(xi_, trial_);
    trial_gamma_ = -1.0;
  }
  ProntoCost& current() { return xi_.c; }
  double accuracyFloor() const { return opt_.effectiveAccuracyFloor(); }
  /// A decrement below the projections' accuracy is convergence to it, without a line search.
  double resolvableDecrement() const { return opt_.effectiveAccuracyFloor(); }
  /// The barrier's Hessian is the primal one (no multiplier estimates).
  bool primalDual() const { return false; }
  /// The bounds are checked at the integrator's steps of the iterate and at the points of
  /// the output grid (after output()).
  std::size_t points() const { return xi_.x.size() + grid_x_.size(); }
  double pointTime(std::size_t k) const { return k < xi_.x.size() ? xi_.x.time(k) : grid_t_[k - xi_.x.size()]; }
  double pointSlack(std::size_t j, std::size_t k) const {
    const std::size_t n = xi_.x.size();
    return k < n ? S_.slack(j, xi_.x[k], xi_.u[k]) : S_.slack(j, grid_x_[k - n], grid_u_[k - n]);
  }
  std::string verify() const { return {}; }
  bool sensitivity(OptimumSensitivity<NX>& out);
  void output(Solution<Model>& sol);

 private:
  class BackwardSweep;
  class LinearisationRhs;

  const ProntoOptions& po_;
  const ContinuousBackendOptions& opt_;
  Problem S_;
  MatX Qr_;  // regulator weights (scaled)
  MatU Rr_;
  Iterate xi_, trial_;
  double trial_gamma_ = -1.0;  // gamma of the trial held in trial_ (the direction's first run), or -1
  Direction dir_;
  std::vector<double> grid_t_;  // the output grid (uniform, grid_dt)
  std::vector<State> grid_x_;   // the iterate on it (scaled), after output()
  std::vector<Input> grid_u_;
  SolverSummary* sum_ = nullptr;  // the running solve's summary (evaluations) ...
  ProntoDetails* det_ = nullptr;  // ... and its PRONTO counters
};

// ======================= implementation =======================

template <class Model>
class ContinuousBackend<Model>::BackwardSweep final : public OdeRhs {
 public:
  // w = [Pr (NX*NX) | lambda (NX) | P (NX*NX) | r (NX)]
  static constexpr int kDim = 2 * NX * NX + 2 * NX;
  BackwardSweep(const Problem& S, const MatX& Qr, const MatU& Rr, const Iterate& xi, bool regulator_only, bool newton,
                double blend_lo, double blend_hi, double weight)
      : S_(S),
        Qr_(Qr),
        Rr_(Rr),
        xi_(xi),
        reg_only_(regulator_only),
        newton_(newton),
        blend_lo_(blend_lo),
        blend_hi_(blend_hi),
        weight_(weight) {}
  /// The breakdown, after a sweep that raised BreakdownError.
  const std::string& breakdown() const { return why_; }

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
      S_.template model<2>(d_, x, u, t, f, &A, &B, &H_);
    else
      S_.template model<1>(d_, x, u, t, f, &A, &B, nullptr);
    const MatX Pr = Eigen::Map<const MatX>(w.data());
    Kr_ = Rr_.ldlt().solve(B.transpose() * Pr);
    if (wdot) {
      Eigen::Map<MatX>(wdot->data()) = -(A.transpose() * Pr + Pr * A - Pr * B * Kr_ + Qr_);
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
    MatY lyy;
    S_.costDiff(x, u, xd, ud, a, b, &lyy);
    curvature_ = std::max(curvature_, lyy.norm());
    const MatX lxx = lyy.template topLeftCorner<NX, NX>();
    const MatXU lxu = lyy.template topRightCorner<NX, NU>();
    const MatU luu = lyy.template bottomRightCorner<NU, NU>();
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
      const double theta = weight_ * std::clamp((curv - blend_lo_) / (blend_hi_ - blend_lo_), 0.0, 1.0);
      if (theta < 1.0) ++first_order_evals_;
      Q2 += theta * Qh;
      S2 += theta * Sh;
      R2 += theta * Rh;
    }
    Eigen::LDLT<MatU> R2f(R2);
    Ko_ = R2f.solve(S2.transpose() + B.transpose() * P);
    vo_ = -R2f.solve(B.transpose() * r + b);
    Minv_ = B * R2f.solve(B.transpose());
    // the threshold grows with the largest cost curvature met so far: near an active bound
    // the barrier's curvature makes P legitimately that large
    if (!Ko_.allFinite() || P.norm() > kEscape * (1.0 + S_.P1.norm() + S_.Q.norm() + curvature_)) {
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
    if (why_.empty()) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s at t = %.4f s", why, t);
      why_ = buf;
    }
    throw BreakdownError(why_);
  }

  static constexpr double kEscape = 1e12;  // |P| beyond this multiple of the weights and curvature is an escape
  const Problem& S_;
  const MatX& Qr_;
  const MatU& Rr_;
  const Iterate& xi_;
  bool reg_only_, newton_;
  double blend_lo_, blend_hi_;
  double weight_;  // weight of the second-order terms (ProntoDriver's damping after a breakdown)
  std::string why_;
  typename Model::Data d_;
  std::array<MatY, NX> H_;
  MatUX Kr_, Ko_;
  MatX Minv_ = MatX::Zero();
  Input vo_;
  long first_order_evals_ = 0;
  double curvature_ = 0.0;  // largest |l_yy| met in this sweep
};

template <class Model>
class ContinuousBackend<Model>::ForwardTrial final : public OdeRhs {
 public:
  // States y = [x (NX) | z (NX)], z only with a direction; quadratures
  // [J | J_tracking | D | integral of the unweighted barrier].
  // The costs and Dh(xi) zeta are quadratures, not states: CVODES keeps them in its error
  // test but out of the Newton system, and evaluates them once per step instead of at
  // every Newton iteration. z does not depend on x (z' = A z + B v along xi), x depends on
  // z through the control law, so the Jacobian is block upper triangular.
  static constexpr int kQuad = 4;
  ForwardTrial(const Problem& S, const Iterate& xi, const Direction& dir, double gamma, bool with_direction)
      : S_(S), xi_(xi), dir_(dir), gamma_(gamma), dirn_(with_direction) {}

  int dimension() const { return dirn_ ? 2 * NX : NX; }

  Input law(double t, const State& x, const State& z) const {
    Along a;
    along(t, a);
    return law(a, x, z);
  }

  // The trial's state x, the direction's z (zero without one) and the control law's input
  // at t, from the integrator's y; moves the interpolation cursor to t.
  Input unpack(double t, const Eigen::Ref<const Eigen::VectorXd>& y, State& x, State& z) {
    at(t);
    x = y.template head<NX>();
    z = dirn_ ? State(y.template segment<NX>(NX)) : State::Zero();
    return law(a_, x, z);
  }

  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> yd) override {
    State x, z;
    const Input u = unpack(t, y, x, z);
    State f;
    S_.template model<0>(d_, x, u, t, f, nullptr, nullptr, nullptr);
    yd.template head<NX>() = f;
    if (dirn_) yd.template segment<NX>(NX) = Ai_ * z + Bi_ * (a_.vo - a_.Ko * z);
    return yd.allFinite();
  }

  bool jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> J) override {
    State x, z;
    const Input u = unpack(t, y, x, z);
    State f;
    MatX A;
    MatXU B;
    // u = u_i + gamma (v_o - K_o z) - K_r (x - x_i - gamma z)
    S_.template model<1>(d_, x, u, t, f, &A, &B, nullptr);
    J.setZero();
    J.template topLeftCorner<NX, NX>() = A - B * a_.Kr;
    if (dirn_) {
      J.template topRightCorner<NX, NX>() = gamma_ * B * (a_.Kr - a_.Ko);
      J.template bottomRightCorner<NX, NX>() = Ai_ - Bi_ * a_.Ko;
    }
    return J.allFinite();
  }

  bool quadrature(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> qd) override {
    State x, z;
    const Input u = unpack(t, y, x, z);
    State xd;
    Input ud;
    S_.reference(t, xd, ud);
    double track = 0.0, bar = 0.0;
    const double l = S_.cost(x, u, xd, ud, &track, &bar, &min_slack_);
    if (!std::isfinite(l)) {
      // across a bound under the exact barrier: the trial is lost; finite integrands keep
      // CVODES on its step until the caller sees crossed() and stops
      crossed_ = true;
      bar = 0.0;
    }
    qd(0) = track + S_.epsilon * bar;
    qd(1) = track;
    qd(3) = bar;
    if (dirn_) {
      State a;
      Input b;
      S_.costDiff(a_.xi, a_.ui, xd, ud, a, b, nullptr);
      qd(2) = a.dot(z) + b.dot(a_.vo - a_.Ko * z);
    } else {
      qd(2) = 0.0;
    }
    return qd.allFinite();
  }
  /// Smallest constraint slack at the points the quadratures were evaluated.
  double minSlack() const { return min_slack_; }
  /// The trajectory crossed a bound under the exact barrier (its cost is infinite).
  bool crossed() const { return crossed_; }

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
      S_.template model<1>(d_, a_.xi, a_.ui, t, f, &Ai_, &Bi_, nullptr);
    }
    t_ = t;
  }
  Input law(const Along& a, const State& x, const State& z) const {
    if (!dirn_) return a.ui - a.Kr * (x - a.xi);
    const Input v = a.vo - a.Ko * z;
    return a.ui + gamma_ * v - a.Kr * (x - a.xi - gamma_ * z);
  }

  const Problem& S_;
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
  bool crossed_ = false;
};

template <class Model>
std::string ContinuousBackend<Model>::setup(const TrackingProblem<Model>& problem, SolverSummary& summary) {
  if (!(opt_.grid_dt > 0)) return "the continuous back end needs grid_dt > 0";
  sum_ = &summary;
  det_ = &summary.pronto.value();
  S_ = Problem(problem);
  Qr_ = po_.regulator_weight_scale * S_.Q;
  Rr_ = po_.regulator_weight_scale * S_.R;
  const std::size_t N = static_cast<std::size_t>(std::ceil(problem.T / opt_.grid_dt - 1e-9)) + 1;
  const double h = problem.T / static_cast<double>(N - 1);
  grid_t_.resize(N);
  for (std::size_t k = 0; k < N; ++k) grid_t_[k] = (k + 1 == N) ? problem.T : h * static_cast<double>(k);
  grid_x_.clear();
  grid_u_.clear();
  return {};
}

template <class Model>
void ContinuousBackend<Model>::firstCurve(const Solution<Model>* warm_start) {
  xi_ = Iterate{};
  for (const double t : grid_t_) {
    State x;
    Input u;
    if (warm_start && !warm_start->t.empty()) {
      // nearest earlier sample of the warm start (its grid may differ)
      const auto it = std::upper_bound(warm_start->t.begin(), warm_start->t.end(), t);
      const std::size_t j = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - warm_start->t.begin()) - 1));
      x = warm_start->x[j].cwiseQuotient(S_.sx);
      u = warm_start->u[j].cwiseQuotient(S_.su);
    } else {
      S_.reference(t, x, u);
    }
    xi_.x.push(t, x);
    xi_.u.push(t, u);
  }
  xi_.x.finalize();
  xi_.u.finalize();
}

template <class Model>
bool ContinuousBackend<Model>::backward(const Iterate& xi, bool regulator_only, bool newton, Direction& dir,
                                        std::string* why, double second_weight) {
  const auto clock0 = std::chrono::steady_clock::now();
  const Problem& S = S_;
  const std::size_t N = xi.x.size();
  const double T = xi.x.time(N - 1), t0 = xi.x.time(0);
  BackwardSweep sweep(S, Qr_, Rr_, xi, regulator_only, newton, po_.newton_blend_low, po_.newton_blend_high,
                      second_weight);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(BackwardSweep::kDim);
  // terminal conditions: lambda(T) = r(T) = m_x, P(T) = m_xx = P1
  const State mx = S.P1 * (xi.x[N - 1] - S.terminalTarget());
  // The regulator starts from the ARE of the linearisation at the final point: any other
  // P_r(T) makes K_r change on the oil-column time scale just before T, a boundary layer the
  // projection would turn into a spike of the drive.
  MatX PrT = S.P1;
  {
    typename Model::Data d;
    State f;
    MatX A;
    MatXU B;
    S.template model<1>(d, xi.x[N - 1], xi.u[N - 1], T, f, &A, &B, nullptr);
    try {
      PrT = solveContinuousAre(A, B, Qr_, Rr_);
    } catch (const std::runtime_error&) {
      if (PrT.norm() == 0.0) PrT = Qr_;  // not stabilisable there: fall back on the weights
    }
  }
  Eigen::Map<MatX>(w.data()) = PrT;
  w.template segment<NX>(NX * NX) = mx;
  Eigen::Map<MatX>(w.data() + NX * NX + NX) = S.P1;
  w.template segment<NX>(2 * NX * NX + NX) = mx;
  dir = Direction{};
  dir.mx = mx;
  const Eigen::VectorXd scale = Eigen::VectorXd::Ones(BackwardSweep::kDim);
  Integrator integ(scale, opt_.backward_integrator);
  bool ok = true;
  auto count = [&] {
    if (!det_) return;
    det_->backward_sweeps += 1;
    det_->backward_stats += integ.stats();
    det_->time_backward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  };
  try {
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
  } catch (const BreakdownError&) {
    ok = false;
  } catch (const IntegrationError&) {
    // a sweep that fails after a breakdown was flagged (CVODES saw the exception as a
    // failed right-hand side) is that breakdown; any other failure is the caller's
    if (sweep.breakdown().empty()) {
      count();
      throw;
    }
    ok = false;
  }
  count();
  if (!ok) {
    if (why) *why = sweep.breakdown();
    return false;
  }
  dir.Kr.finalize();
  dir.Ko.finalize();
  dir.vo.finalize();
  dir.M.finalize();
  dir.lambda0 = w.template segment<NX>(NX * NX);
  dir.P0 = Eigen::Map<const MatX>(w.data() + NX * NX + NX);
  dir.first_order_evals = sweep.firstOrderEvaluations();
  return true;
}

template <class Model>
typename ContinuousBackend<Model>::Iterate ContinuousBackend<Model>::forward(const Iterate& xi, const Direction& dir,
                                                                             double gamma, bool with_direction,
                                                                             double* dh) {
  const auto clock0 = std::chrono::steady_clock::now();
  const Problem& S = S_;
  const double T = xi.x.time(xi.x.size() - 1), t0 = xi.x.time(0);
  ForwardTrial trial(S, xi, dir, gamma, with_direction);
  const int n = trial.dimension();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  y.template head<NX>() = S.p->x0.cwiseQuotient(S.sx);
  // The quadratures (costs, Dh) need absolute accuracy far below the cost differences
  // that Armijo and the stopping test compare. Dh(xi) zeta tends to 0 as the iteration
  // converges, so its absolute tolerance alone sets its error test there: it is tied to
  // the stopping tolerance it is compared with, not to the cost scale.
  const Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd qscale = Eigen::VectorXd::Constant(ForwardTrial::kQuad, opt_.quadrature_scale);
  qscale(2) = std::max(opt_.quadrature_scale, 1e-5 * po_.tolerance / opt_.integrator.atol);
  Integrator integ(scale, opt_.integrator, qscale);
  Iterate next;
  next.x.reserve(xi.x.size());
  next.u.reserve(xi.x.size());
  typename Model::Data d;
  // The new trajectory on the integrator's own steps, states with their exact slopes.
  auto record = [&](double tk, const Eigen::VectorXd& yk) {
    const State x = yk.template head<NX>();
    const State z = with_direction ? State(yk.template segment<NX>(NX)) : State::Zero();
    const Input u = trial.law(tk, x, z);
    State f;
    S.template model<0>(d, x, u, tk, f, nullptr, nullptr, nullptr);
    next.x.push(tk, x, f);
    next.u.push(tk, u);
  };
  bool failed = false;
  try {
    integ.reset(trial, t0, y);
    record(t0, y);
    double t = t0;
    while (t < T && !trial.crossed()) {
      t = integ.step(T, y);
      record(t, y);
    }
  } catch (const IntegrationError&) {
    failed = true;  // a trial the integrator cannot follow: rejected by its infinite cost
  }
  next.x.finalize();
  next.u.finalize();
  if (failed || trial.crossed()) {
    next.c = ProntoCost{};
    if (dh) *dh = std::numeric_limits<double>::quiet_NaN();
  } else {
    Eigen::Matrix<double, ForwardTrial::kQuad, 1> q;
    integ.quadratures(q);
    const double mT = S.terminal(y.template head<NX>(), S.terminalTarget());
    next.c.cost = q(0) + mT;
    next.c.tracking = q(1) + mT;
    next.c.barrier = q(3);
    next.c.min_slack = trial.minSlack();
    if (dh) *dh = with_direction ? q(2) + dir.mx.dot(y.template segment<NX>(NX)) : 0.0;
  }
  if (det_) {
    sum_->evaluations += 1;
    det_->forward_stats += integ.stats();
    det_->time_forward_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  }
  return next;
}

template <class Model>
ProntoDirection ContinuousBackend<Model>::direction(ProntoOrder order, double second_order_weight) {
  ProntoDirection d;
  const bool newton = order == ProntoOrder::Newton;
  d.ok = backward(xi_, false, newton, dir_, &d.why, second_order_weight);
  if (!d.ok) return d;
  // Dh(xi) zeta is a quadrature of the first trial (gamma = 1), the driver's first trial;
  // when that trial is lost (it crosses a bound under the exact barrier, or the integrator
  // cannot follow it), of the projection with gamma = 0, which follows xi itself
  trial_ = forward(xi_, dir_, 1.0, true, &d.dh);
  trial_gamma_ = 1.0;
  if (!std::isfinite(d.dh)) forward(xi_, dir_, 0.0, true, &d.dh);
  if (!std::isfinite(d.dh)) {
    d.ok = false;
    d.why = "the projection along the direction failed, so the decrement is unknown";
  }
  if (newton && dir_.first_order_evals > 0)
    d.note = "second-order terms faded in " + std::to_string(dir_.first_order_evals) + " evaluations";
  return d;
}

template <class Model>
ProntoCost ContinuousBackend<Model>::tryStep(double gamma) {
  if (gamma != trial_gamma_) {
    trial_ = forward(xi_, dir_, gamma, true, nullptr);
    trial_gamma_ = gamma;
  }
  return trial_.c;
}

template <class Model>
void ContinuousBackend<Model>::output(Solution<Model>& sol) {
  const std::size_t N = grid_t_.size();
  sol.t = grid_t_;
  sol.x.resize(N);
  sol.u.resize(N);
  sol.x_desired.resize(N);
  sol.u_desired.resize(N);
  grid_x_.resize(N);
  grid_u_.resize(N);
  for (std::size_t k = 0; k < N; ++k) {
    S_.p->reference(grid_t_[k], sol.x_desired[k], sol.u_desired[k]);
    grid_x_[k] = xi_.x(grid_t_[k]);
    grid_u_[k] = xi_.u(grid_t_[k]);
    sol.x[k] = grid_x_[k].cwiseProduct(S_.sx);
    sol.u[k] = grid_u_[k].cwiseProduct(S_.su);
  }
}

/// Phi' = (A - B K) Phi and G' = (A - B K) G + G (A - B K)' + M along the optimum (scaled
/// variables): the transition of the LQ closed loop and its Gramian (the sensitivities).
template <class Model>
class ContinuousBackend<Model>::LinearisationRhs final : public OdeRhs {
 public:
  LinearisationRhs(const Problem& S, const Iterate& xi, const Direction& dir) : S_(S), xi_(xi), dir_(dir) {}
  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> wdot) override {
    State f;
    MatX A;
    MatXU B;
    S_.template model<1>(d_, xi_.x(t), xi_.u(t), t, f, &A, &B, nullptr);
    const MatX Acl = A - B * dir_.Ko(t);
    const MatX Phi = Eigen::Map<const MatX>(w.data()), G = Eigen::Map<const MatX>(w.data() + NX * NX);
    Eigen::Map<MatX>(wdot.data()) = Acl * Phi;
    Eigen::Map<MatX>(wdot.data() + NX * NX) = Acl * G + G * Acl.transpose() + dir_.M(t);
    return wdot.allFinite();
  }

 private:
  const Problem& S_;
  const Iterate& xi_;
  const Direction& dir_;
  typename Model::Data d_;
};

template <class Model>
bool ContinuousBackend<Model>::sensitivity(OptimumSensitivity<NX>& out) {
  out = OptimumSensitivity<NX>{};
  Direction dir;
  std::string why;
  try {
    if (!backward(xi_, false, true, dir, &why)) return false;
    LinearisationRhs rhs(S_, xi_, dir);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(2 * NX * NX);
    Eigen::Map<MatX>(w.data()).setIdentity();
    Integrator integ(Eigen::VectorXd::Ones(2 * NX * NX), opt_.sensitivity_integrator);
    integ.reset(rhs, xi_.x.time(0), w);
    integ.advance(xi_.x.time(xi_.x.size() - 1), w);
    const MatX Phi = Eigen::Map<const MatX>(w.data()), Gs = Eigen::Map<const MatX>(w.data() + NX * NX);
    // scaled x_s = x / sx: Phi = Sx Phi_s Sx^-1, G = Sx G_s Sx, lambda = lambda_s / sx, P = P_s / (sx sx')
    const MatX D = S_.sx.asDiagonal(), Dinv = S_.sx.cwiseInverse().asDiagonal();
    out.transition = D * Phi * Dinv;
    out.gramian = D * (0.5 * (Gs + Gs.transpose())) * D;
    out.costate0 = Dinv * dir.lambda0;
    out.riccati0 = Dinv * dir.P0 * Dinv;
    out.newton = dir.first_order_evals == 0;
    out.available = true;
  } catch (const IntegrationError&) {
    return false;
  }
  return true;
}

/// PRONTO on the continuous back end.
template <class Model>
Solution<Model> solveProntoContinuous(const TrackingProblem<Model>& problem, const ProntoOptions& driver,
                                      const ContinuousBackendOptions& options,
                                      const Solution<Model>* warm_start = nullptr) {
  ContinuousBackend<Model> backend(driver, options);
  return ProntoDriver<ContinuousBackend<Model>>(driver, backend).solve(problem, warm_start);
}

}  // namespace shaketraj
