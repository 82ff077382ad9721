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

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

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
  virtual void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> xdot) = 0;
  /// xdot = f, fx = df/dx, fu = df/du at (t, x, u).
  virtual void linearize(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> xdot,
                         Eigen::Ref<Eigen::MatrixXd> fx, Eigen::Ref<Eigen::MatrixXd> fu) = 0;
};

/// DynamicsFunction of a DynamicsModel (analytic Jacobians from its calcDiff).
/// Holds a reference to the model, which must outlive the adapter.
template <DynamicsModel M>
class ModelDynamics final : public DynamicsFunction {
 public:
  /// Wraps `model` (which must outlive this).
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
                 Eigen::Ref<Eigen::VectorXd> xdot, Eigen::Ref<Eigen::MatrixXd> fx,
                 Eigen::Ref<Eigen::MatrixXd> fu) override {
    x_ = x;
    u_ = u;
    m_.calcDiff(d_, x_, u_, t);
    xdot = d_.f;
    fx = d_.Fx;
    fu = d_.Fu;
  }
  /// The wrapped model.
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
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> u) override {
    u_(t, u);
  }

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

/// An input that is linear in node values u_k on a grid t_0 < ... < t_N:
/// u(t) = sum_k u_k psi_k(t), with basis functions psi_k that vanish outside
/// [t_{k-r}, t_{k+r}] (r = supportRadius()). The nodes are the parameters of the adjoint
/// gradient (adjoint.hpp); local support is what keeps that gradient's cost independent
/// of the number of nodes. Held constant outside [t_0, t_N].
class NodalInput : public InputLaw {
 public:
  /// Most basis functions nonzero at one time (2 r for the inputs of this library).
  static constexpr int max_active = 4;

  NodalInput(std::vector<double> grid, Eigen::MatrixXd nodes) : t_(std::move(grid)), U_(std::move(nodes)) {
    if (t_.size() < 2 || static_cast<Eigen::Index>(t_.size()) != U_.cols())
      throw std::invalid_argument("NodalInput: need >= 2 grid times and one node column per time");
    for (std::size_t k = 1; k < t_.size(); ++k)
      if (!(t_[k] > t_[k - 1])) throw std::invalid_argument("NodalInput: grid times must increase strictly");
  }
  int inputDimension() const override { return static_cast<int>(U_.rows()); }
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> u) override {
    std::size_t idx[max_active];
    double w[max_active];
    const int n = basis(t, idx, w);
    u.setZero();
    for (int i = 0; i < n; ++i) u += w[i] * U_.col(static_cast<Eigen::Index>(idx[i]));
  }
  /// psi_k vanishes outside [t_{k-r}, t_{k+r}].
  virtual int supportRadius() const = 0;
  /// The basis functions that may be nonzero at t: their node indices and values psi_k(t);
  /// returns how many (at most max_active).
  virtual int basis(double t, std::size_t* index, double* weight) = 0;

  /// The node times [s].
  const std::vector<double>& grid() const { return t_; }
  /// The node values, one column per node.
  const Eigen::MatrixXd& nodes() const { return U_; }
  /// The node values, writable.
  Eigen::MatrixXd& nodes() { return U_; }

 protected:
  /// The piece [t_k, t_k+1] holding t (clamped to the grid) and the local coordinate
  /// s = (t - t_k)/h in [0, 1]. Amortised O(1) for monotone t.
  std::size_t piece(double t, double& s) {
    const std::size_t last = t_.size() - 2;
    std::size_t k = hint_ <= last ? hint_ : 0;
    if (t < t_[k] || t > t_[k + 1]) {
      const auto it = std::upper_bound(t_.begin(), t_.end(), t);
      const std::size_t idx = static_cast<std::size_t>(it - t_.begin());
      k = idx == 0 ? 0 : std::min(idx - 1, last);
      hint_ = k;
    }
    s = std::clamp((t - t_[k]) / (t_[k + 1] - t_[k]), 0.0, 1.0);
    return k;
  }
  std::vector<double> t_;
  Eigen::MatrixXd U_;

 private:
  std::size_t hint_ = 0;
};

/// Piecewise-linear input: psi_k the hat functions of the grid (support radius 1).
/// Its kinks at every node cost the integrators steps (on the table, about twice those
/// of a C1 cubic through the same nodes); prefer
/// CubicHermiteInput when the input need not be piecewise linear.
class PiecewiseLinearInput final : public NodalInput {
 public:
  using NodalInput::NodalInput;
  int supportRadius() const override { return 1; }
  int basis(double t, std::size_t* index, double* weight) override {
    double s = 0;
    const std::size_t k = piece(t, s);
    index[0] = k;
    index[1] = k + 1;
    weight[0] = 1.0 - s;
    weight[1] = s;
    return 2;
  }
};

/// C1 piecewise-cubic input through the nodes: cubic Hermite pieces with the Bessel
/// slopes of HermiteTrajectory::fromSamples (the derivative at t_k of the parabola through
/// nodes k-1, k, k+1; one-sided parabolas at the ends), so u is C1 and its kinks are only
/// in u''. Slopes are linear in the nodes, so u is too, with support radius 2. Needs at
/// least three nodes.
class CubicHermiteInput final : public NodalInput {
 public:
  CubicHermiteInput(std::vector<double> grid, Eigen::MatrixXd nodes) : NodalInput(std::move(grid), std::move(nodes)) {
    if (t_.size() < 3) throw std::invalid_argument("CubicHermiteInput: needs at least three nodes");
    const std::size_t N = t_.size() - 1;
    slope_.resize(N + 1);
    auto h = [&](std::size_t k) { return t_[k + 1] - t_[k]; };
    for (std::size_t j = 1; j < N; ++j) {  // interior: (hr delta_{j-1} + hl delta_j)/(hl + hr)
      const double hl = h(j - 1), hr = h(j), sum = hl + hr;
      slope_[j] = {j - 1, {-hr / (hl * sum), (hr / hl - hl / hr) / sum, hl / (hr * sum)}};
    }
    {  // start: delta_0 + (delta_0 - delta_1) h0/(h0 + h1)
      const double h0 = h(0), h1 = h(1), a = 1.0 + h0 / (h0 + h1), b = h0 / (h0 + h1);
      slope_[0] = {0, {-a / h0, a / h0 + b / h1, -b / h1}};
    }
    {  // end: delta_{N-1} + (delta_{N-1} - delta_{N-2}) hr/(hl + hr)
      const double hl = h(N - 2), hr = h(N - 1), a = 1.0 + hr / (hl + hr), b = hr / (hl + hr);
      slope_[N] = {N - 2, {b / hl, -b / hl - a / hr, a / hr}};
    }
  }
  int supportRadius() const override { return 2; }
  int basis(double t, std::size_t* index, double* weight) override {
    double s = 0;
    const std::size_t k = piece(t, s);
    const double h = t_[k + 1] - t_[k];
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    // Nodes that can enter: those of the two slopes, a contiguous range of at most four.
    const std::size_t lo = std::min(slope_[k].first, slope_[k + 1].first);
    const std::size_t hi = std::max(slope_[k].first, slope_[k + 1].first) + 2;
    const int n = static_cast<int>(hi - lo + 1);
    for (int i = 0; i < n; ++i) {
      index[i] = lo + static_cast<std::size_t>(i);
      weight[i] = 0.0;
    }
    weight[k - lo] += h00;
    weight[k + 1 - lo] += h01;
    for (int i = 0; i < 3; ++i) {
      weight[slope_[k].first + static_cast<std::size_t>(i) - lo] += h * h10 * slope_[k].c[static_cast<std::size_t>(i)];
      weight[slope_[k + 1].first + static_cast<std::size_t>(i) - lo] +=
          h * h11 * slope_[k + 1].c[static_cast<std::size_t>(i)];
    }
    return n;
  }

 private:
  /// Weights of the slope of the C1 cubic at a node from its neighbours.
  struct SlopeStencil {
    std::size_t first;        // index of the first of three nodes
    std::array<double, 3> c;  // slope = sum_i c_i u_{first + i}
  };
  std::vector<SlopeStencil> slope_;
};

}  // namespace shaketraj
