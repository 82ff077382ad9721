#pragma once
/// \file dynamics.hpp
/// The boundary between the fixed-size models and the CVODES-based solvers.
///
/// The models (models/model.hpp) are templates with fixed sizes and static dispatch;
/// the integration code is compiled once, on dynamic-size Eigen vectors. A
/// DynamicsFunction is that compiled view of a model (one virtual call per right-hand
/// side evaluation, which CVODES makes through a C function pointer anyway), and an
/// InputLaw says how the input is formed: an open-loop signal u(t), a feedback law
/// u = mu(t) + K(t)(alpha(t) - x), or a piecewise-linear signal on nodes whose values are
/// the parameters of an adjoint gradient.
///
/// Thread safety: adapters and input laws hold workspaces (model data, interval cursors),
/// so one object serves one solve at a time. Models themselves are immutable: build one
/// adapter per thread from a shared model (the template overloads of the solvers do that).

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "shaketraj/models/model.hpp"
#include "shaketraj/solvers/trajectory.hpp"

namespace shaketraj {

/// x' = f(t, x, u) with its Jacobians, on dynamic-size vectors, SI units.
class DynamicsFunction {
 public:
  virtual ~DynamicsFunction() = default;
  virtual int stateDimension() const = 0;
  virtual int inputDimension() const = 0;
  /// Nominal magnitude of each state [SI]; the solvers integrate x / scale internally.
  virtual Eigen::VectorXd stateScale() const = 0;
  /// Nominal magnitude of each input [SI].
  virtual Eigen::VectorXd inputScale() const = 0;
  /// xdot = f(t, x, u).
  virtual void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                        Eigen::Ref<Eigen::VectorXd> xdot) = 0;
  /// xdot = f, fx = df/dx, fu = df/du at (t, x, u).
  virtual void linearize(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                         Eigen::Ref<Eigen::VectorXd> xdot, Eigen::Ref<Eigen::MatrixXd> fx,
                         Eigen::Ref<Eigen::MatrixXd> fu) = 0;
};

/// DynamicsFunction of a DynamicsModel (analytic Jacobians from its calcDiff).
/// Holds a reference to the model, which must outlive the adapter.
template <DynamicsModel M>
class ModelDynamics final : public DynamicsFunction {
 public:
  explicit ModelDynamics(const M& model) : m_(model) {}
  int stateDimension() const override { return M::nx; }
  int inputDimension() const override { return M::nu; }
  Eigen::VectorXd stateScale() const override { return m_.stateScale(); }
  Eigen::VectorXd inputScale() const override { return m_.inputScale(); }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                Eigen::Ref<Eigen::VectorXd> xdot) override {
    x_ = x;
    u_ = u;
    m_.calc(d_, x_, u_, t);
    xdot = d_.f;
  }
  void linearize(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                 Eigen::Ref<Eigen::VectorXd> xdot, Eigen::Ref<Eigen::MatrixXd> fx, Eigen::Ref<Eigen::MatrixXd> fu) override {
    x_ = x;
    u_ = u;
    m_.calcDiff(d_, x_, u_, t);
    xdot = d_.f;
    fx = d_.Fx;
    fu = d_.Fu;
  }
  const M& model() const { return m_; }

 private:
  const M& m_;
  typename M::Data d_;
  typename M::State x_;
  typename M::Input u_;
};

/// How the input is formed from time and state: u = u(t, x).
class InputLaw {
 public:
  virtual ~InputLaw() = default;
  virtual int inputDimension() const = 0;
  /// u(t, x).
  virtual void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) = 0;
  /// Writes du/dx (nu x nx) and returns true, or returns false when u does not depend on
  /// x (open loop), in which case `dudx` is left untouched and taken as zero.
  virtual bool stateJacobian(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& /*x*/,
                             Eigen::Ref<Eigen::MatrixXd> /*dudx*/) {
    return false;
  }
};

/// An open-loop signal u(t) given by a function u(t, out).
class OpenLoopInput final : public InputLaw {
 public:
  using Signal = std::function<void(double, Eigen::Ref<Eigen::VectorXd>)>;
  OpenLoopInput(int input_dimension, Signal signal) : nu_(input_dimension), u_(std::move(signal)) {}
  int inputDimension() const override { return nu_; }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> u) override { u_(t, u); }

 private:
  int nu_;
  Signal u_;
};

/// The projection feedback of PRONTO: u = mu(t) + K(t) (alpha(t) - x), with the reference
/// (alpha, mu) a stored trajectory and K(t) from a callback (e.g. RiccatiSolution::gain).
/// The reference is referenced, not copied: it must outlive the law.
class FeedbackInput final : public InputLaw {
 public:
  using Gain = std::function<void(double, Eigen::Ref<Eigen::MatrixXd>)>;
  FeedbackInput(const Trajectory& reference, Gain gain)
      : ref_(reference),
        K_(std::move(gain)),
        alpha_(reference.state.dimension()),
        Kt_(reference.input.dimension(), reference.state.dimension()) {}
  int inputDimension() const override { return ref_.input.dimension(); }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override {
    ref_.state.evaluate(t, alpha_, &cx_);
    ref_.input.evaluate(t, u, &cu_);
    K_(t, Kt_);
    u.noalias() += Kt_ * (alpha_ - x);
  }
  bool stateJacobian(double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> dudx) override {
    K_(t, Kt_);
    dudx = -Kt_;
    return true;
  }

 private:
  const Trajectory& ref_;
  Gain K_;
  HermiteTrajectory::Cursor cx_, cu_;
  Eigen::VectorXd alpha_;
  Eigen::MatrixXd Kt_;
};

/// A piecewise-linear input on a grid t_0 < ... < t_N with node values u_k (one column per
/// node): u(t) = sum_k u_k phi_k(t), phi_k the hat functions of the grid. The nodes are the
/// parameters of the adjoint gradient (adjoint.hpp). Held constant outside [t_0, t_N].
class PiecewiseLinearInput final : public InputLaw {
 public:
  PiecewiseLinearInput(std::vector<double> grid, Eigen::MatrixXd nodes) : t_(std::move(grid)), U_(std::move(nodes)) {
    if (t_.size() < 2 || static_cast<Eigen::Index>(t_.size()) != U_.cols())
      throw std::invalid_argument("PiecewiseLinearInput: need >= 2 grid times and one node column per time");
    for (std::size_t k = 1; k < t_.size(); ++k)
      if (!(t_[k] > t_[k - 1])) throw std::invalid_argument("PiecewiseLinearInput: grid times must increase strictly");
  }
  int inputDimension() const override { return static_cast<int>(U_.rows()); }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> u) override {
    double w0 = 0, w1 = 0;
    const std::size_t k = interval(t, w0, w1);
    u = w0 * U_.col(static_cast<Eigen::Index>(k)) + w1 * U_.col(static_cast<Eigen::Index>(k + 1));
  }
  /// The piece [t_k, t_k+1] that holds t, and the weights of u_k and u_k+1 there
  /// (phi_k(t), phi_k+1(t); clamped to the ends outside the grid). Amortised O(1) for
  /// monotone t.
  std::size_t interval(double t, double& w_left, double& w_right) {
    const std::size_t last = t_.size() - 2;
    std::size_t k = hint_ <= last ? hint_ : 0;
    if (t < t_[k] || t > t_[k + 1]) {
      const auto it = std::upper_bound(t_.begin(), t_.end(), t);
      const std::size_t idx = static_cast<std::size_t>(it - t_.begin());
      k = idx == 0 ? 0 : std::min(idx - 1, last);
      hint_ = k;
    }
    const double s = std::clamp((t - t_[k]) / (t_[k + 1] - t_[k]), 0.0, 1.0);
    w_left = 1.0 - s;
    w_right = s;
    return k;
  }
  const std::vector<double>& grid() const { return t_; }
  const Eigen::MatrixXd& nodes() const { return U_; }
  Eigen::MatrixXd& nodes() { return U_; }

 private:
  std::vector<double> t_;
  Eigen::MatrixXd U_;
  std::size_t hint_ = 0;
};

}  // namespace shaketraj
