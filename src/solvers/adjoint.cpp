#include "shaketraj/solvers/adjoint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "solvers/cvodes_support.hpp"

namespace shaketraj {

// ---- the quadratic tracking cost ----

QuadraticTrackingCost::QuadraticTrackingCost(Eigen::MatrixXd Q, Eigen::MatrixXd R, Eigen::MatrixXd P1,
                                             Curve desired_state, Curve desired_input)
    : Q_(std::move(Q)),
      R_(std::move(R)),
      P1_(std::move(P1)),
      xd_(std::move(desired_state)),
      ud_(std::move(desired_input)) {
  if (Q_.rows() != Q_.cols() || P1_.rows() != Q_.rows() || P1_.cols() != Q_.rows() || R_.rows() != R_.cols())
    throw std::invalid_argument("QuadraticTrackingCost: Q, P1 must be nx x nx and R nu x nu");
  ex_.resize(Q_.rows());
  eu_.resize(R_.rows());
}

void QuadraticTrackingCost::errors(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const Eigen::Ref<const Eigen::VectorXd>* u) {
  if (xd_) {
    xd_(t, ex_);
    ex_ = x - ex_;
  } else {
    ex_ = x;
  }
  if (!u) return;
  if (ud_) {
    ud_(t, eu_);
    eu_ = *u - eu_;
  } else {
    eu_ = *u;
  }
}

double QuadraticTrackingCost::running(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& u) {
  errors(t, x, &u);
  return 0.5 * ex_.dot(Q_ * ex_) + 0.5 * eu_.dot(R_ * eu_);
}

void QuadraticTrackingCost::runningGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                            const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> lx,
                                            Eigen::Ref<Eigen::VectorXd> lu) {
  errors(t, x, &u);
  // Symmetric parts, so that a non-symmetric Q or R still gives the gradient of the form.
  lx.noalias() = 0.5 * (Q_ + Q_.transpose()) * ex_;
  lu.noalias() = 0.5 * (R_ + R_.transpose()) * eu_;
}

double QuadraticTrackingCost::terminal(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  errors(t, x, nullptr);
  return 0.5 * ex_.dot(P1_ * ex_);
}

void QuadraticTrackingCost::terminalGradient(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                             Eigen::Ref<Eigen::VectorXd> mx) {
  errors(t, x, nullptr);
  mx.noalias() = 0.5 * (P1_ + P1_.transpose()) * ex_;
}

// ---- CVODES ASA ----

namespace {

using detail::view;

struct AdjointProblem {
  DynamicsFunction& f;
  CostFunction& cost;
  NodalInput& input;
  int families;  // basis functions k = f mod families have disjoint supports
  int nx, nu;
  Eigen::VectorXd D, Du;
  // Callback workspaces.
  Eigen::VectorXd x, u, xdot, lx, lu, lambda, g;
  Eigen::MatrixXd fx, fu, Js;

  detail::Diagnostics diag;
  detail::ContextPtr ctx;  // first: outlives every SUNDIALS object below
  detail::VectorPtr y, atol, q, yB, qB, ybdot;
  detail::MatrixPtr A, AB;
  detail::LinSolPtr LS, LSB;
  detail::CvodePtr mem;  // last: freed first (it owns the backward memories too)

  AdjointProblem(DynamicsFunction& fn, CostFunction& c, NodalInput& in)
      : f(fn),
        cost(c),
        input(in),
        families(2 * in.supportRadius()),
        nx(fn.stateDimension()),
        nu(fn.inputDimension()),
        D(fn.stateScale()),
        Du(fn.inputScale()),
        x(nx),
        u(nu),
        xdot(nx),
        lx(nx),
        lu(nu),
        lambda(nx),
        g(nu),
        fx(nx, nx),
        fu(nx, nu),
        Js(nx, nx) {
    diag.what = "adjoint gradient";
  }

  void setPoint(double t, N_Vector yy) {
    x = D.cwiseProduct(view(yy));
    input.evaluate(t, x, u);
  }

  // x_s' = D^-1 f(t, D x_s, u(t)).
  static int rhs(realtype t, N_Vector yy, N_Vector yd, void* data) {
    auto* self = static_cast<AdjointProblem*>(data);
    return detail::guarded(self->diag, [&] {
      self->setPoint(t, yy);
      self->f.evaluate(t, self->x, self->u, self->xdot);
      auto out = view(yd);
      out = self->xdot.cwiseQuotient(self->D);
      return out.allFinite() ? 0 : 1;
    });
  }

  static int jac(realtype t, N_Vector yy, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<AdjointProblem*>(data);
    return detail::guarded(self->diag, [&] {
      self->setPoint(t, yy);
      self->f.linearize(t, self->x, self->u, self->xdot, self->fx, self->fu);
      view(J) = self->D.cwiseInverse().asDiagonal() * self->fx * self->D.asDiagonal();
      return self->fx.allFinite() ? 0 : 1;
    });
  }

  // Forward quadrature: J's running part.
  static int quad(realtype t, N_Vector yy, N_Vector qd, void* data) {
    auto* self = static_cast<AdjointProblem*>(data);
    return detail::guarded(self->diag, [&] {
      self->setPoint(t, yy);
      const double l = self->cost.running(t, self->x, self->u);
      view(qd)(0) = l;
      return std::isfinite(l) ? 0 : 1;
    });
  }

  // The forward point, its linearisation, the cost gradient and the unscaled co-state at
  // time t: what the backward right-hand side and the gradient quadratures both need.
  void backwardPoint(realtype t, N_Vector yy, N_Vector yb) {
    setPoint(t, yy);
    f.linearize(t, x, u, xdot, fx, fu);
    cost.runningGradient(t, x, u, lx, lu);
    lambda = view(yb).cwiseQuotient(D);
  }

  // lambda_s = D lambda: lambda_s' = -D (f_x' lambda + l_x').
  static int rhsB(realtype t, N_Vector yy, N_Vector yb, N_Vector ybd, void* data) {
    auto* self = static_cast<AdjointProblem*>(data);
    return detail::guarded(self->diag, [&] {
      self->backwardPoint(t, yy, yb);
      auto out = view(ybd);
      out = -self->D.cwiseProduct(self->fx.transpose() * self->lambda + self->lx);
      return out.allFinite() ? 0 : 1;
    });
  }

  static int jacB(realtype t, N_Vector yy, N_Vector, N_Vector, SUNMatrix JB, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<AdjointProblem*>(data);
    return detail::guarded(self->diag, [&] {
      self->setPoint(t, yy);
      self->f.linearize(t, self->x, self->u, self->xdot, self->fx, self->fu);
      // d(lambda_s')/d(lambda_s) = -(D^-1 f_x D)'.
      view(JB) = -(self->D.asDiagonal() * self->fx.transpose() * self->D.cwiseInverse().asDiagonal());
      return self->fx.allFinite() ? 0 : 1;
    });
  }

  // Gradient quadratures: -(psi_k g_s) summed into the block of k's family (see adjoint.hpp).
  static int quadB(realtype t, N_Vector yy, N_Vector yb, N_Vector qbd, void* data) {
    auto* self = static_cast<AdjointProblem*>(data);
    return detail::guarded(self->diag, [&] {
      self->backwardPoint(t, yy, yb);
      self->g = self->Du.cwiseProduct(self->lu + self->fu.transpose() * self->lambda);
      std::size_t index[NodalInput::max_active];
      double weight[NodalInput::max_active];
      const int active = self->input.basis(t, index, weight);
      auto out = view(qbd);
      out.setZero();
      for (int i = 0; i < active; ++i) {
        const auto family = static_cast<Eigen::Index>(index[i] % static_cast<std::size_t>(self->families));
        out.segment(family * self->nu, self->nu) -= weight[i] * self->g;
      }
      return out.allFinite() ? 0 : 1;
    });
  }
};

// What one run computes: the cost alone, or the cost and its adjoint gradient.
enum class Passes { CostOnly, CostAndGradient };

CostGradient run(DynamicsFunction& f, CostFunction& cost, NodalInput& input,
                 const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& opt, Passes passes) {
  const bool gradient = passes == Passes::CostAndGradient;
  const int nx = f.stateDimension(), nu = f.inputDimension();
  if (x0.size() != nx) throw std::invalid_argument("computeCostGradient: x0 has the wrong dimension");
  if (input.inputDimension() != nu) throw std::invalid_argument("computeCostGradient: input and model disagree on nu");
  const std::vector<double>& grid = input.grid();
  const std::size_t N = grid.size() - 1;
  const double t0 = grid.front(), T = grid.back();
  const int lmm = opt.method == IntegratorOptions::Method::BDF ? CV_BDF : CV_ADAMS;

  AdjointProblem P(f, cost, input);
  detail::Diagnostics& d = P.diag;
  P.ctx = detail::makeContext(d);
  SUNContext ctx = P.ctx.get();
  P.y = detail::makeVector(d, nx, ctx);
  P.atol = detail::makeVector(d, nx, ctx);
  P.q = detail::makeVector(d, 1, ctx);
  P.A.reset(SUNDenseMatrix(nx, nx, ctx));
  d.require(P.A, "SUNDenseMatrix");
  P.LS.reset(SUNLinSol_Dense(P.y.get(), P.A.get(), ctx));
  d.require(P.LS, "SUNLinSol_Dense");
  P.mem.reset(CVodeCreate(lmm, ctx));
  d.require(P.mem, "CVodeCreate");
  void* mem = P.mem.get();

  // ---- forward pass ----
  d.what = gradient ? "adjoint gradient (forward pass)" : "cost evaluation";
  view(P.y.get()) = x0.cwiseQuotient(P.D);
  view(P.atol.get()).setConstant(opt.atol);
  d.check(CVodeSetErrHandlerFn(mem, &detail::Diagnostics::handler, &d), "CVodeSetErrHandlerFn", t0);
  d.check(CVodeInit(mem, &AdjointProblem::rhs, t0, P.y.get()), "CVodeInit", t0);
  d.check(CVodeSetUserData(mem, &P), "CVodeSetUserData", t0);
  d.check(CVodeSVtolerances(mem, opt.rtol, P.atol.get()), "CVodeSVtolerances", t0);
  d.check(CVodeSetLinearSolver(mem, P.LS.get(), P.A.get()), "CVodeSetLinearSolver", t0);
  d.check(CVodeSetJacFn(mem, &AdjointProblem::jac), "CVodeSetJacFn", t0);
  d.check(CVodeSetMaxNumSteps(mem, opt.max_steps), "CVodeSetMaxNumSteps", t0);
  d.check(CVodeQuadInit(mem, &AdjointProblem::quad, P.q.get()), "CVodeQuadInit", t0);
  d.check(CVodeQuadSStolerances(mem, opt.rtol, opt.atol * opt.cost_scale), "CVodeQuadSStolerances", t0);
  d.check(CVodeSetQuadErrCon(mem, SUNTRUE), "CVodeSetQuadErrCon", t0);
  // Checkpointing also when only J is wanted, so that J is bit for bit the J of the
  // gradient computation (CVodeF steps as CVode does, but keeps its own bookkeeping).
  d.check(CVodeAdjInit(mem, opt.checkpoint_steps, CV_HERMITE), "CVodeAdjInit", t0);

  realtype t = t0;
  int ncheck = 0;
  // One stop time, at T. Not one per grid time: when CVodeB replays the forward pass from
  // a checkpoint it re-applies only the last stop time given to CVodeF, so per-interval
  // stops make the replay take other steps than the recorded pass (in 6.4.1 that overruns
  // the checkpoint's data array and crashes). The error test resolves the kinks of u.
  d.check(CVodeSetStopTime(mem, T), "CVodeSetStopTime", t);
  d.checkSolve(CVodeF(mem, T, P.y.get(), &t, CV_NORMAL, &ncheck), "CVodeF", mem, t);
  d.check(CVodeGetQuad(mem, &t, P.q.get()), "CVodeGetQuad", t);

  CostGradient out;
  out.final_state = P.D.cwiseProduct(view(P.y.get()));
  out.cost = view(P.q.get())(0) + cost.terminal(T, out.final_state);
  out.stats.forward = detail::readStats(mem);
  out.stats.checkpoints = ncheck;
  if (!gradient) return out;

  // ---- backward pass ----
  d.what = "adjoint gradient (backward pass)";
  P.yB = detail::makeVector(d, nx, ctx);
  const int F = P.families;
  if (input.supportRadius() < 1) throw std::invalid_argument("computeCostGradient: support radius must be >= 1");
  P.qB = detail::makeVector(d, static_cast<Eigen::Index>(F) * nu, ctx);
  Eigen::VectorXd mx(nx);
  cost.terminalGradient(T, out.final_state, mx);
  view(P.yB.get()) = P.D.cwiseProduct(mx);  // lambda_s(T) = D m_x'
  // Unit of the scaled co-state and the gradient quadratures (see AdjointOptions::atol).
  double cost_scale = std::max(std::abs(out.cost), view(P.yB.get()).lpNorm<Eigen::Infinity>());
  if (!(cost_scale > 0)) cost_scale = 1.0;  // J = 0 and m_x = 0: no scale to take, use cost units
  P.AB.reset(SUNDenseMatrix(nx, nx, ctx));
  d.require(P.AB, "SUNDenseMatrix");
  P.LSB.reset(SUNLinSol_Dense(P.yB.get(), P.AB.get(), ctx));
  d.require(P.LSB, "SUNLinSol_Dense");

  int which = -1;
  d.check(CVodeCreateB(mem, lmm, &which), "CVodeCreateB", T);
  void* memB = CVodeGetAdjCVodeBmem(mem, which);
  if (memB == nullptr) throw IntegrationError(d.what + ": CVodeGetAdjCVodeBmem returned null", T, CV_MEM_NULL);
  d.check(CVodeSetErrHandlerFn(memB, &detail::Diagnostics::handler, &d), "CVodeSetErrHandlerFn (backward)", T);
  d.check(CVodeInitB(mem, which, &AdjointProblem::rhsB, T, P.yB.get()), "CVodeInitB", T);
  d.check(CVodeSetUserDataB(mem, which, &P), "CVodeSetUserDataB", T);
  d.check(CVodeSStolerancesB(mem, which, opt.rtol, opt.atol * cost_scale), "CVodeSStolerancesB", T);
  d.check(CVodeSetLinearSolverB(mem, which, P.LSB.get(), P.AB.get()), "CVodeSetLinearSolverB", T);
  d.check(CVodeSetJacFnB(mem, which, &AdjointProblem::jacB), "CVodeSetJacFnB", T);
  d.check(CVodeSetMaxNumStepsB(mem, which, opt.max_steps), "CVodeSetMaxNumStepsB", T);
  d.check(CVodeQuadInitB(mem, which, &AdjointProblem::quadB, P.qB.get()), "CVodeQuadInitB", T);
  d.check(CVodeQuadSStolerancesB(mem, which, opt.rtol, opt.atol * cost_scale), "CVodeQuadSStolerancesB", T);
  d.check(CVodeSetQuadErrConB(mem, which, SUNTRUE), "CVodeSetQuadErrConB", T);

  // The co-state and its slope at grid time k, SI (lambda = D^-1 lambda_s), for `costate`.
  std::vector<Eigen::VectorXd> lambda_at(N + 1), slope_at(N + 1);
  Eigen::VectorXd ydot_s(nx);
  auto recordCostate = [&](std::size_t k) {
    const double tk = grid[k];
    if (k == N) {
      view(P.y.get()) = out.final_state.cwiseQuotient(P.D);
    } else {
      d.check(CVodeGetAdjY(mem, tk, P.y.get()), "CVodeGetAdjY", tk);
    }
    if (AdjointProblem::rhsB(tk, P.y.get(), P.yB.get(), P.ybdot.get(), &P) != 0)
      throw IntegrationError(d.what + ": co-state slope not finite at a grid time", tk, 0);
    lambda_at[k] = view(P.yB.get()).cwiseQuotient(P.D);
    slope_at[k] = view(P.ybdot.get()).cwiseQuotient(P.D);
  };
  P.ybdot = detail::makeVector(d, nx, ctx);
  recordCostate(N);

  // The family quadratures at every grid time (zero at T), one block of rows per family.
  Eigen::MatrixXd Qf = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(F) * nu, static_cast<Eigen::Index>(N + 1));
  for (std::size_t k = N; k-- > 0;) {
    d.checkSolve(CVodeB(mem, grid[k], CV_NORMAL), "CVodeB", memB, grid[k]);
    realtype tb = 0;
    d.check(CVodeGetQuadB(mem, which, &tb, P.qB.get()), "CVodeGetQuadB", grid[k]);
    // CVODES has returned backward solutions at times other than the requested output time
    // (with stop times, SUNDIALS 6.6): check them.
    const double tol = 4.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(t0), std::abs(T));
    if (std::abs(tb - grid[k]) > tol) {
      std::ostringstream s;
      s.precision(17);
      s << d.what << ": CVodeGetQuadB returned t = " << tb << " instead of the grid time " << grid[k];
      throw IntegrationError(s.str(), tb, 0);
    }
    Qf.col(static_cast<Eigen::Index>(k)) = view(P.qB.get());
    d.check(CVodeGetB(mem, which, &tb, P.yB.get()), "CVodeGetB", grid[k]);
    recordCostate(k);
  }
  realtype tb = 0;
  d.check(CVodeGetB(mem, which, &tb, P.yB.get()), "CVodeGetB", t0);
  out.initial_state_gradient = view(P.yB.get()).cwiseQuotient(P.D);
  out.costate = HermiteTrajectory(nx);
  out.costate.reserve(N + 1);
  for (std::size_t k = 0; k <= N; ++k) out.costate.append(grid[k], lambda_at[k], slope_at[k]);

  // dJ/du_k = Q_f(t_{k-r}) - Q_f(t_{k+r}), f = k mod F: only psi_k of its family lives there.
  const std::size_t r = static_cast<std::size_t>(input.supportRadius());
  out.input_gradient.resize(nu, static_cast<Eigen::Index>(N + 1));
  for (std::size_t k = 0; k <= N; ++k) {
    const auto lo = static_cast<Eigen::Index>(k >= r ? k - r : 0);
    const auto hi = static_cast<Eigen::Index>(std::min(k + r, N));
    const auto row = static_cast<Eigen::Index>(k % static_cast<std::size_t>(F)) * nu;
    out.input_gradient.col(static_cast<Eigen::Index>(k)) =
        (Qf.block(row, lo, nu, 1) - Qf.block(row, hi, nu, 1)).cwiseQuotient(P.Du);
  }
  out.stats.backward = detail::readStats(memB);
  return out;
}

}  // namespace

CostGradient computeCostGradient(DynamicsFunction& f, CostFunction& cost, NodalInput& input,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& options) {
  return run(f, cost, input, x0, options, Passes::CostAndGradient);
}

CostGradient evaluateCost(DynamicsFunction& f, CostFunction& cost, NodalInput& input,
                          const Eigen::Ref<const Eigen::VectorXd>& x0, const AdjointOptions& options) {
  return run(f, cost, input, x0, options, Passes::CostOnly);
}

}  // namespace shaketraj
