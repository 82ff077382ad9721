#pragma once
/// \file integrator.hpp
/// SUNDIALS CVODES behind a small C++ interface. Nothing above this header sees a
/// SUNDIALS type; each Integrator owns its own SUNContext (no globals, so two solves can
/// run on two threads) and every SUNDIALS object through RAII. Every CVODES return value
/// is checked and turned into an IntegrationError that says at which time, in which
/// call, and what CVODES reported.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/core/step_counters.hpp"

namespace shaketraj {

/// Integrator settings.
struct IntegratorOptions {
  /// CVODES linear multistep method: BDF (stiff, the default) or Adams.
  enum class Method { BDF, Adams };
  Method method = Method::BDF;  ///< BDF for the stiff oil column (default), Adams otherwise
  double rtol = 1e-8;           ///< relative tolerance
  double atol = 1e-9;           ///< absolute tolerance relative to each state's nominal scale
  long max_steps = 1000000;     ///< steps allowed per advance() call
  double max_step = 0.0;        ///< largest step [s]; 0 = no limit
};

/// A CVODES failure, with where and why.
class IntegrationError : public std::runtime_error {
 public:
  IntegrationError(const std::string& what, double t, int flag) : std::runtime_error(what), t_(t), flag_(flag) {}
  double time() const { return t_; }  ///< time reached when it failed [s]
  int flag() const { return flag_; }  ///< the CVODES return flag
 private:
  double t_;
  int flag_;
};

/// The right-hand side of x' = f(t, x) as the integrator sees it (dense, dynamic size).
class OdeRhs {
 public:
  virtual ~OdeRhs() = default;
  /// Writes f(t, x) into xdot. Return false to signal a recoverable failure (e.g. the
  /// state left the model's domain): CVODES then retries with a smaller step.
  virtual bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) = 0;
  /// Writes df/dx into J. Return false to let CVODES use difference quotients.
  virtual bool jacobian(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& /*x*/,
                        Eigen::Ref<Eigen::MatrixXd> /*J*/) {
    return false;
  }
  /// Integrands g(t, x) of the quadratures q' = g (for an Integrator built with a
  /// quadrature scale). Quadratures are outside the Newton system of the implicit method
  /// but inside its local error test; CVODES evaluates them once per step.
  virtual bool quadrature(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& /*x*/,
                          Eigen::Ref<Eigen::VectorXd> /*qdot*/) {
    return false;
  }
};

/// A CVODES integrator of a fixed state dimension.
class Integrator {
 public:
  /// `scale`: nominal magnitude of each state (absolute tolerance = atol * scale).
  /// `quadrature_scale`: the same for quadratures q' = OdeRhs::quadrature(t, x), q(t0) = 0,
  /// integrated alongside (none if empty).
  Integrator(const Eigen::VectorXd& scale, const IntegratorOptions& options = {},
             const Eigen::VectorXd& quadrature_scale = Eigen::VectorXd());
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  Integrator(Integrator&&) noexcept;
  Integrator& operator=(Integrator&&) noexcept;

  /// Starts (or restarts) an integration of `f` from x(t0) = x0. `f` must outlive it.
  void reset(OdeRhs& f, double t0, const Eigen::Ref<const Eigen::VectorXd>& x0);
  /// Integrates to `tout` (forward or backward, as set by the first call after reset)
  /// and writes x(tout); never steps past `tout`. Throws IntegrationError.
  void advance(double tout, Eigen::Ref<Eigen::VectorXd> x);
  /// Takes one internal step towards `tout`; returns the time reached.
  double step(double tout, Eigen::Ref<Eigen::VectorXd> x);
  /// The quadratures at the time last reached by advance() or step().
  void quadratures(Eigen::Ref<Eigen::VectorXd> q) const;
  /// Derivative of order k (0..order used) of the interpolating polynomial at t.
  void dky(double t, int k, Eigen::Ref<Eigen::VectorXd> out) const;

  IntegratorStats stats() const;
  int dimension() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Integrates `f` from x(times[0]) = x0 and returns the states at `times` (one column per
/// time, monotone times, forward or backward).
Eigen::MatrixXd integrateOnGrid(OdeRhs& f, const Eigen::Ref<const Eigen::VectorXd>& x0,
                                const std::vector<double>& times, const Eigen::VectorXd& scale,
                                const IntegratorOptions& options = {}, IntegratorStats* stats = nullptr);

/// Adapts a DynamicsModel with an input signal u(t) to an OdeRhs (open loop).
template <class Model>
class OpenLoopRhs final : public OdeRhs {
 public:
  using InputFn = std::function<typename Model::Input(double)>;
  OpenLoopRhs(const Model& m, InputFn u) : m_(m), u_(std::move(u)) {}
  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) override {
    m_.calc(d_, x, u_(t), t);
    xdot = d_.f;
    return d_.f.allFinite();
  }
  bool jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) override {
    m_.calcDiff(d_, x, u_(t), t);
    J = d_.Fx;
    return true;
  }

 private:
  const Model& m_;
  InputFn u_;
  typename Model::Data d_;
};

}  // namespace shaketraj
