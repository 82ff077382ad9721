#include "shaketraj/solvers/sensitivity.hpp"

#include <stdexcept>

#include "solvers/cvodes_support.hpp"

namespace shaketraj {

namespace {

using detail::view;

// State + forward sensitivities in scaled coordinates y = D^-1 x.
struct ForwardSensitivity {
  DynamicsFunction& f;
  InputLaw& law;
  int nx, nu, ns;
  Eigen::VectorXd D;
  // Workspaces of the callbacks.
  Eigen::VectorXd x, u, xdot;
  Eigen::MatrixXd fx, fu, dudx, Js;

  detail::Diagnostics diag;
  detail::ContextPtr ctx;  // first: outlives every SUNDIALS object below
  detail::VectorPtr y, atol;
  detail::VectorArrayPtr yS;
  detail::MatrixPtr A;
  detail::LinSolPtr LS;
  detail::CvodePtr mem;  // last: freed first

  ForwardSensitivity(DynamicsFunction& fn, InputLaw& il, int n_sens)
      : f(fn),
        law(il),
        nx(fn.stateDimension()),
        nu(fn.inputDimension()),
        ns(n_sens),
        D(fn.stateScale()),
        x(nx),
        u(nu),
        xdot(nx),
        fx(nx, nx),
        fu(nx, nu),
        dudx(nu, nx),
        Js(nx, nx) {
    diag.what = "forward sensitivities";
  }

  // Scaled closed-loop Jacobian D^-1 (f_x + f_u du/dx) D at (t, y).
  void scaledJacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& ys) {
    x = D.cwiseProduct(ys);
    law.evaluate(t, x, u);
    f.linearize(t, x, u, xdot, fx, fu);
    if (law.stateJacobian(t, x, dudx)) fx.noalias() += fu * dudx;
    Js = D.cwiseInverse().asDiagonal() * fx * D.asDiagonal();
  }

  static int rhs(realtype t, N_Vector yy, N_Vector yd, void* data) {
    auto* self = static_cast<ForwardSensitivity*>(data);
    return detail::guarded(self->diag, [&] {
      self->x = self->D.cwiseProduct(view(yy));
      self->law.evaluate(t, self->x, self->u);
      self->f.evaluate(t, self->x, self->u, self->xdot);
      auto out = view(yd);
      out = self->xdot.cwiseQuotient(self->D);
      return out.allFinite() ? 0 : 1;  // 1: recoverable, CVODES retries with a smaller step
    });
  }

  static int jac(realtype t, N_Vector yy, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<ForwardSensitivity*>(data);
    return detail::guarded(self->diag, [&] {
      self->scaledJacobian(t, view(yy));
      view(J) = self->Js;
      return self->Js.allFinite() ? 0 : 1;
    });
  }

  static int sensRhs(int Ns, realtype t, N_Vector yy, N_Vector, N_Vector* yS, N_Vector* ySdot, void* data, N_Vector,
                     N_Vector) {
    auto* self = static_cast<ForwardSensitivity*>(data);
    return detail::guarded(self->diag, [&] {
      self->scaledJacobian(t, view(yy));
      for (int j = 0; j < Ns; ++j) view(ySdot[j]).noalias() = self->Js * view(yS[j]);
      return self->Js.allFinite() ? 0 : 1;
    });
  }
};

}  // namespace

StateTransition computeStateTransition(DynamicsFunction& f, InputLaw& input,
                                       const Eigen::Ref<const Eigen::VectorXd>& x0, double t0, double tf,
                                       const SensitivityOptions& options) {
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(f.stateDimension(), f.stateDimension());
  return computeStateTransition(f, input, x0, t0, tf, I, options);
}

StateTransition computeStateTransition(DynamicsFunction& f, InputLaw& input,
                                       const Eigen::Ref<const Eigen::VectorXd>& x0, double t0, double tf,
                                       const Eigen::Ref<const Eigen::MatrixXd>& seed,
                                       const SensitivityOptions& options) {
  const int nx = f.stateDimension();
  if (x0.size() != nx || seed.rows() != nx) throw std::invalid_argument("computeStateTransition: wrong dimensions");
  if (input.inputDimension() != f.inputDimension())
    throw std::invalid_argument("computeStateTransition: input law and model disagree on nu");
  if (!(tf > t0)) throw std::invalid_argument("computeStateTransition: need tf > t0");
  const int ns = static_cast<int>(seed.cols());
  ForwardSensitivity S(f, input, ns);
  const IntegratorOptions& io = options.integrator;
  detail::Diagnostics& d = S.diag;

  S.ctx = detail::makeContext(d);
  SUNContext ctx = S.ctx.get();
  S.y = detail::makeVector(d, nx, ctx);
  S.atol = detail::makeVector(d, nx, ctx);
  S.yS = detail::makeVectorArray(d, ns, S.y.get());
  S.A.reset(SUNDenseMatrix(nx, nx, ctx));
  d.require(S.A, "SUNDenseMatrix");
  S.LS.reset(SUNLinSol_Dense(S.y.get(), S.A.get(), ctx));
  d.require(S.LS, "SUNLinSol_Dense");
  S.mem.reset(CVodeCreate(io.method == IntegratorOptions::Method::BDF ? CV_BDF : CV_ADAMS, ctx));
  d.require(S.mem, "CVodeCreate");
  void* mem = S.mem.get();

  // Scaled initial state and seeds; each seed normalised to unit max-norm in scaled units.
  view(S.y.get()) = x0.cwiseQuotient(S.D);
  view(S.atol.get()).setConstant(io.atol);
  Eigen::VectorXd seed_norm(ns);
  for (int j = 0; j < ns; ++j) {
    const Eigen::VectorXd s = seed.col(j).cwiseQuotient(S.D);
    const double nrm = s.lpNorm<Eigen::Infinity>();
    seed_norm(j) = nrm > 0 ? nrm : 1.0;
    view(S.yS[j]) = s / seed_norm(j);
  }

  d.check(CVodeSetErrHandlerFn(mem, &detail::Diagnostics::handler, &d), "CVodeSetErrHandlerFn", t0);
  d.check(CVodeInit(mem, &ForwardSensitivity::rhs, t0, S.y.get()), "CVodeInit", t0);
  d.check(CVodeSetUserData(mem, &S), "CVodeSetUserData", t0);
  d.check(CVodeSVtolerances(mem, io.rtol, S.atol.get()), "CVodeSVtolerances", t0);
  d.check(CVodeSetLinearSolver(mem, S.LS.get(), S.A.get()), "CVodeSetLinearSolver", t0);
  d.check(CVodeSetJacFn(mem, &ForwardSensitivity::jac), "CVodeSetJacFn", t0);
  d.check(CVodeSetMaxNumSteps(mem, io.max_steps), "CVodeSetMaxNumSteps", t0);
  if (io.max_step > 0) d.check(CVodeSetMaxStep(mem, io.max_step), "CVodeSetMaxStep", t0);
  if (ns > 0) {
    d.check(CVodeSensInit(mem, ns, options.staggered_corrector ? CV_STAGGERED : CV_SIMULTANEOUS,
                          &ForwardSensitivity::sensRhs, S.yS.get()),
            "CVodeSensInit", t0);
    // The seeds are O(1) in scaled units, so they share the state's tolerances.
    d.check(CVodeSensEEtolerances(mem), "CVodeSensEEtolerances", t0);
    d.check(CVodeSetSensErrCon(mem, options.sensitivity_error_control ? SUNTRUE : SUNFALSE), "CVodeSetSensErrCon", t0);
  }
  d.check(CVodeSetStopTime(mem, tf), "CVodeSetStopTime", t0);
  realtype t = t0;
  d.checkSolve(CVode(mem, tf, S.y.get(), &t, CV_NORMAL), "CVode", mem, t);

  StateTransition out;
  out.final_state = S.D.cwiseProduct(view(S.y.get()));
  out.sensitivity.resize(nx, ns);
  if (ns > 0) {
    d.check(CVodeGetSens(mem, &t, S.yS.get()), "CVodeGetSens", t);
    for (int j = 0; j < ns; ++j) out.sensitivity.col(j) = S.D.cwiseProduct(view(S.yS[j])) * seed_norm(j);
  }
  out.stats = detail::readStats(mem);
  return out;
}

}  // namespace shaketraj
