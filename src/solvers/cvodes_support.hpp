#pragma once
// Private support for the CVODES wrappers (not installed): one RAII owner per SUNDIALS
// object kind, the flag-to-diagnosis check, and an error handler that keeps CVODES's
// own message for the diagnosis instead of printing it to stderr. Every wrapper
// object owns its SUNContext, so nothing here is global.

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

#include "shaketraj/solvers/integrator.hpp"

namespace shaketraj::detail {

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
/// An array of N_Vectors made by N_VCloneVectorArray.
struct VectorArrayDeleter {
  int count = 0;
  void operator()(N_Vector* v) const { N_VDestroyVectorArray(v, count); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;
using VectorArrayPtr = std::unique_ptr<N_Vector[], VectorArrayDeleter>;

inline Eigen::Map<Eigen::VectorXd> view(N_Vector v) { return {N_VGetArrayPointer(v), N_VGetLength(v)}; }
/// Column-major dense SUNDIALS matrix as an Eigen map (both are column-major).
inline Eigen::Map<Eigen::MatrixXd> view(SUNMatrix m) {
  return {SUNDenseMatrix_Data(m), SUNDenseMatrix_Rows(m), SUNDenseMatrix_Columns(m)};
}

/// CVODES flag name. CVodeGetReturnFlagName returns malloc'ed memory, hence the copy.
inline std::string flagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string out = name ? name : "unknown flag";
  std::free(name);
  return out;
}

/// Diagnostics shared by one wrapper object's CVODES memories: the last message CVODES
/// reported through its error handler and the text of an exception caught in a callback
/// (callbacks must not let exceptions cross the C code).
struct Diagnostics {
  std::string what;  // who is integrating, e.g. "adjoint gradient (backward)"
  std::string cvodes_message;
  std::string callback_error;

  static void handler(int code, const char* module, const char* function, char* msg, void* data) {
    if (code >= 0) return;  // warnings: the failure that follows, if any, carries the story
    auto* self = static_cast<Diagnostics*>(data);
    self->cvodes_message =
        std::string(module ? module : "") + "/" + (function ? function : "") + ": " + (msg ? msg : "");
  }

  /// Throws IntegrationError if `flag` is a CVODES failure.
  void check(int flag, const char* call, double t) const {
    if (flag >= 0) return;
    std::ostringstream s;
    s.precision(12);
    s << what << ": CVODES " << call << " failed at t = " << t << " s with " << flagName(flag);
    if (!cvodes_message.empty()) s << " [" << cvodes_message << "]";
    if (!callback_error.empty()) s << " (callback: " << callback_error << ")";
    throw IntegrationError(s.str(), t, flag);
  }
  /// The same for a solve call (CVode, CVodeF, CVodeB): on failure the time is the one the
  /// integrator reached (CVodeGetCurrentTime), not the time it was asked for.
  void checkSolve(int flag, const char* call, void* mem, double t) const {
    if (flag >= 0) return;
    realtype reached = t;
    if (mem != nullptr && CVodeGetCurrentTime(mem, &reached) != CV_SUCCESS) reached = t;
    check(flag, call, reached);
  }
  /// Throws IntegrationError if a constructor returned null.
  template <class P>
  void require(const P& p, const char* call) const {
    if (p) return;
    throw IntegrationError(what + ": SUNDIALS " + call + " could not allocate", 0.0, CV_MEM_FAIL);
  }
};

/// Context, checked.
inline ContextPtr makeContext(const Diagnostics& d) {
  SUNContext c = nullptr;
  if (SUNContext_Create(nullptr, &c) != 0 || c == nullptr)
    throw IntegrationError(d.what + ": SUNContext_Create failed", 0.0, CV_MEM_FAIL);
  return ContextPtr(c);
}

inline VectorPtr makeVector(const Diagnostics& d, Eigen::Index n, SUNContext ctx) {
  VectorPtr v(N_VNew_Serial(static_cast<sunindextype>(n), ctx));
  d.require(v, "N_VNew_Serial");
  view(v.get()).setZero();
  return v;
}

inline VectorArrayPtr makeVectorArray(const Diagnostics& d, int count, N_Vector tmpl) {
  VectorArrayPtr a(N_VCloneVectorArray(count, tmpl), VectorArrayDeleter{count});
  d.require(a, "N_VCloneVectorArray");
  return a;
}

/// Runs a callback body, turning exceptions into CVODES's unrecoverable flag.
template <class F>
int guarded(Diagnostics& d, F&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    d.callback_error = e.what();
    return -1;
  }
}

/// Solver statistics of one CVODES memory (unavailable counters stay 0).
inline IntegratorStats readStats(void* mem) {
  IntegratorStats s;
  long v = 0;
  if (CVodeGetNumSteps(mem, &v) == CV_SUCCESS) s.steps = v;
  if (CVodeGetNumRhsEvals(mem, &v) == CV_SUCCESS) s.rhs_evals = v;
  if (CVodeGetNumJacEvals(mem, &v) == CV_SUCCESS) s.jac_evals = v;
  if (CVodeGetNumErrTestFails(mem, &v) == CV_SUCCESS) s.error_test_failures = v;
  if (CVodeGetNumNonlinSolvConvFails(mem, &v) == CV_SUCCESS) s.nonlinear_failures = v;
  return s;
}

}  // namespace shaketraj::detail
