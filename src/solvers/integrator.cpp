#include "shaketraj/solvers/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "solvers/cvodes_support.hpp"

namespace shaketraj {

using detail::ContextPtr;
using detail::CvodePtr;
using detail::LinSolPtr;
using detail::MatrixPtr;
using detail::VectorPtr;
using detail::view;

struct Integrator::Impl {
  int n = 0;
  IntegratorOptions opt;
  Eigen::VectorXd scale;
  ContextPtr ctx;
  VectorPtr y, atol, tmp;
  int nq = 0;
  VectorPtr q, atolq;  // quadratures, if any
  MatrixPtr A;
  LinSolPtr LS;
  CvodePtr mem;
  OdeRhs* f = nullptr;
  double t = 0.0;
  bool initialised = false;
  std::string callback_error;  // message of an exception caught in a callback
  std::string cvodes_message;  // CVODES's own text of its last error, kept for the diagnosis
  Eigen::MatrixXd jac_tmp;
  Eigen::VectorXd dq_y, dq_f;  // difference-quotient workspace
  long dq_rhs_evals = 0;

  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    std::ostringstream s;
    s << "CVODES " << call << " failed at t = " << t << " s: " << detail::flagName(flag);
    if (!cvodes_message.empty()) s << " [" << cvodes_message << "]";
    if (!callback_error.empty()) s << " (" << callback_error << ")";
    throw IntegrationError(s.str(), t, flag);
  }

  static void errorHandler(int code, const char* module, const char* function, char* msg, void* data) {
    if (code >= 0) return;  // warnings
    static_cast<Impl*>(data)->cvodes_message =
        std::string(module ? module : "") + "/" + (function ? function : "") + ": " + (msg ? msg : "");
  }

  static int rhsCb(realtype tt, N_Vector yy, N_Vector yd, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      Eigen::Map<Eigen::VectorXd> yv = view(yy), ydv = view(yd);
      if (!self->f->rhs(tt, yv, ydv)) return 1;  // recoverable: CVODES cuts the step
      return ydv.allFinite() ? 0 : 1;
    } catch (const std::exception& e) {
      self->callback_error = e.what();
      return -1;
    }
  }

  static int quadCb(realtype tt, N_Vector yy, N_Vector qd, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      Eigen::Map<Eigen::VectorXd> qdv = view(qd);
      if (!self->f->quadrature(tt, view(yy), qdv)) return 1;
      return qdv.allFinite() ? 0 : 1;
    } catch (const std::exception& e) {
      self->callback_error = e.what();
      return -1;
    }
  }

  static int jacCb(realtype tt, N_Vector yy, N_Vector fy, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(user);
    try {
      Eigen::Map<Eigen::MatrixXd> Jm(SUNDenseMatrix_Data(J), self->n, self->n);  // column-major, as Eigen
      if (!self->f->jacobian(tt, view(yy), self->jac_tmp)) {
        // No analytic Jacobian: forward difference quotients, as OdeRhs promises. The
        // increment sqrt(eps) max(|y_j|, scale_j) balances truncation and cancellation.
        const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
        self->dq_y = view(yy);
        const Eigen::Map<Eigen::VectorXd> f0 = view(fy);
        for (int j = 0; j < self->n; ++j) {
          const double yj = self->dq_y(j);
          const double h = root_eps * std::max(std::abs(yj), std::abs(self->scale(j)));
          self->dq_y(j) = yj + h;
          ++self->dq_rhs_evals;
          if (!self->f->rhs(tt, self->dq_y, self->dq_f)) return 1;
          self->jac_tmp.col(j) = (self->dq_f - f0) / h;
          self->dq_y(j) = yj;
        }
      }
      Jm = self->jac_tmp;
      return Jm.allFinite() ? 0 : 1;
    } catch (const std::exception& e) {
      self->callback_error = e.what();
      return -1;
    }
  }
};

Integrator::Integrator(const Eigen::VectorXd& scale, const IntegratorOptions& options,
                       const Eigen::VectorXd& quadrature_scale)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.n = static_cast<int>(scale.size());
  I.opt = options;
  I.scale = scale;
  I.jac_tmp.resize(I.n, I.n);
  I.dq_y.resize(I.n);
  I.dq_f.resize(I.n);
  SUNContext c = nullptr;
  if (SUNContext_Create(nullptr, &c) != 0) throw IntegrationError("SUNContext_Create failed", 0.0, -1);
  I.ctx.reset(c);
  I.y.reset(N_VNew_Serial(I.n, I.ctx.get()));
  I.atol.reset(N_VNew_Serial(I.n, I.ctx.get()));
  I.tmp.reset(N_VNew_Serial(I.n, I.ctx.get()));
  I.A.reset(SUNDenseMatrix(I.n, I.n, I.ctx.get()));
  if (!I.y || !I.atol || !I.tmp || !I.A) throw IntegrationError("SUNDIALS could not allocate vectors", 0.0, -1);
  I.LS.reset(SUNLinSol_Dense(I.y.get(), I.A.get(), I.ctx.get()));
  I.mem.reset(CVodeCreate(options.method == IntegratorOptions::Method::BDF ? CV_BDF : CV_ADAMS, I.ctx.get()));
  if (!I.LS || !I.mem) throw IntegrationError("SUNDIALS could not create the CVODES solver", 0.0, -1);
  I.check(CVodeSetErrHandlerFn(I.mem.get(), &Impl::errorHandler, &I), "CVodeSetErrHandlerFn");
  view(I.atol.get()) = options.atol * scale.cwiseAbs();
  I.nq = static_cast<int>(quadrature_scale.size());
  if (I.nq > 0) {
    I.q.reset(N_VNew_Serial(I.nq, I.ctx.get()));
    I.atolq.reset(N_VNew_Serial(I.nq, I.ctx.get()));
    if (!I.q || !I.atolq) throw IntegrationError("SUNDIALS could not allocate vectors", 0.0, -1);
    view(I.atolq.get()) = options.atol * quadrature_scale.cwiseAbs();
  }
}

Integrator::~Integrator() {
  // CVODES memory refers to the context: free it before the context.
  if (impl_) {
    impl_->mem.reset();
    impl_->LS.reset();
    impl_->A.reset();
    impl_->y.reset();
    impl_->atol.reset();
    impl_->tmp.reset();
    impl_->q.reset();
    impl_->atolq.reset();
    impl_->ctx.reset();
  }
}
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

void Integrator::reset(OdeRhs& f, double t0, const Eigen::Ref<const Eigen::VectorXd>& x0) {
  Impl& I = *impl_;
  if (x0.size() != I.n) throw std::invalid_argument("Integrator::reset: wrong state dimension");
  I.f = &f;
  I.t = t0;
  I.callback_error.clear();
  I.cvodes_message.clear();
  I.dq_rhs_evals = 0;
  view(I.y.get()) = x0;
  void* mem = I.mem.get();
  if (!I.initialised) {
    I.check(CVodeInit(mem, &Impl::rhsCb, t0, I.y.get()), "CVodeInit");
    I.check(CVodeSetUserData(mem, &I), "CVodeSetUserData");
    I.check(CVodeSVtolerances(mem, I.opt.rtol, I.atol.get()), "CVodeSVtolerances");
    I.check(CVodeSetLinearSolver(mem, I.LS.get(), I.A.get()), "CVodeSetLinearSolver");
    I.check(CVodeSetJacFn(mem, &Impl::jacCb), "CVodeSetJacFn");
    I.check(CVodeSetMaxNumSteps(mem, I.opt.max_steps), "CVodeSetMaxNumSteps");
    if (I.opt.max_step > 0) I.check(CVodeSetMaxStep(mem, I.opt.max_step), "CVodeSetMaxStep");
    if (I.nq > 0) {
      view(I.q.get()).setZero();
      I.check(CVodeQuadInit(mem, &Impl::quadCb, I.q.get()), "CVodeQuadInit");
      I.check(CVodeQuadSVtolerances(mem, I.opt.rtol, I.atolq.get()), "CVodeQuadSVtolerances");
      I.check(CVodeSetQuadErrCon(mem, SUNTRUE), "CVodeSetQuadErrCon");
    }
    I.initialised = true;
  } else {
    I.check(CVodeReInit(mem, t0, I.y.get()), "CVodeReInit");
    if (I.nq > 0) {
      view(I.q.get()).setZero();
      I.check(CVodeQuadReInit(mem, I.q.get()), "CVodeQuadReInit");
    }
  }
}

void Integrator::advance(double tout, Eigen::Ref<Eigen::VectorXd> x) {
  Impl& I = *impl_;
  if (!I.initialised || I.f == nullptr) throw std::logic_error("Integrator::advance before reset");
  if (tout == I.t) {
    x = view(I.y.get());
    return;
  }
  void* mem = I.mem.get();
  I.check(CVodeSetStopTime(mem, tout), "CVodeSetStopTime");
  realtype tret = I.t;
  const int flag = CVode(mem, tout, I.y.get(), &tret, CV_NORMAL);
  I.t = tret;
  // On failure tret is not updated: report the time the integrator reached.
  if (flag < 0 && CVodeGetCurrentTime(mem, &tret) == CV_SUCCESS) I.t = tret;
  I.check(flag, "CVode");
  x = view(I.y.get());
}

double Integrator::step(double tout, Eigen::Ref<Eigen::VectorXd> x) {
  Impl& I = *impl_;
  if (!I.initialised || I.f == nullptr) throw std::logic_error("Integrator::step before reset");
  void* mem = I.mem.get();
  I.check(CVodeSetStopTime(mem, tout), "CVodeSetStopTime");
  realtype tret = I.t;
  const int flag = CVode(mem, tout, I.y.get(), &tret, CV_ONE_STEP);
  I.t = tret;
  if (flag < 0 && CVodeGetCurrentTime(mem, &tret) == CV_SUCCESS) I.t = tret;
  I.check(flag, "CVode");
  x = view(I.y.get());
  return tret;
}

void Integrator::quadratures(Eigen::Ref<Eigen::VectorXd> q) const {
  const Impl& I = *impl_;
  if (I.nq == 0) throw std::logic_error("Integrator::quadratures: built without quadratures");
  if (q.size() != I.nq) throw std::invalid_argument("Integrator::quadratures: wrong dimension");
  realtype tret = I.t;
  I.check(CVodeGetQuad(I.mem.get(), &tret, I.q.get()), "CVodeGetQuad");
  q = view(I.q.get());
}

void Integrator::dky(double t, int k, Eigen::Ref<Eigen::VectorXd> out) const {
  const Impl& I = *impl_;
  I.check(CVodeGetDky(I.mem.get(), t, k, I.tmp.get()), "CVodeGetDky");
  out = view(I.tmp.get());
}

IntegratorStats Integrator::stats() const {
  const Impl& I = *impl_;
  if (!I.initialised) return {};
  IntegratorStats s = detail::readStats(I.mem.get());
  s.jac_rhs_evals = I.dq_rhs_evals;
  return s;
}

int Integrator::dimension() const { return impl_->n; }

Eigen::MatrixXd integrateOnGrid(OdeRhs& f, const Eigen::Ref<const Eigen::VectorXd>& x0,
                                const std::vector<double>& times, const Eigen::VectorXd& scale,
                                const IntegratorOptions& options, IntegratorStats* stats) {
  if (times.empty()) return {};
  Integrator integ(scale, options);
  integ.reset(f, times.front(), x0);
  Eigen::MatrixXd out(x0.size(), static_cast<Eigen::Index>(times.size()));
  out.col(0) = x0;
  Eigen::VectorXd x(x0.size());
  for (std::size_t k = 1; k < times.size(); ++k) {
    integ.advance(times[k], x);
    out.col(static_cast<Eigen::Index>(k)) = x;
  }
  if (stats) *stats = integ.stats();
  return out;
}

}  // namespace shaketraj
