#pragma once
/// \file scaled_problem.hpp
/// A TrackingProblem in the model's scaled variables, as every PRONTO back end sees it:
/// x = sx .* x_s, u = su .* u_s with the model's nominal magnitudes (pressures ~1e7 Pa,
/// positions ~0.1 m become numbers near 1); the weights and the constraint normals scaled
/// alike, each constraint normalised by its own scale; the running cost with the barrier
/// (core/barrier.hpp) and its derivatives; the scaled model and its derivatives.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "shaketraj/core/barrier.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/model.hpp"

namespace shaketraj {

template <class Model>
struct ScaledProblem {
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

  const TrackingProblem<Model>* p = nullptr;  ///< the problem in SI (must outlive this)
  State sx;                                   ///< state scale
  Input su;                                   ///< input scale
  VecY sy;                                    ///< (sx, su)
  MatX Q, P1;                                 ///< scaled weights
  MatU R;
  std::vector<VecY> ca;  ///< constraint normals (scaled, normalised by the constraint's scale)
  std::vector<double> cb;
  /// Nonzero components of each normal (bounds have one, the pressure limits two): the
  /// barrier's gradient and Hessian touch only these.
  std::vector<std::vector<int>> nz;
  double epsilon = 0.0;  ///< barrier weight
  ApproximateBarrier barrier;
  static constexpr double kProductMin = 1e-150;  ///< the barrier's product of slacks is logged before leaving
  static constexpr double kProductMax = 1e150;   ///< ... [kProductMin, kProductMax]

  ScaledProblem() = default;
  /// Scales `problem` (which must outlive this).
  explicit ScaledProblem(const TrackingProblem<Model>& problem) : p(&problem) {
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
  }

  /// The scaled reference at t.
  void reference(double t, State& xd, Input& ud) const {
    p->reference(t, xd, ud);
    xd = xd.cwiseQuotient(sx);
    ud = ud.cwiseQuotient(su);
  }
  /// The scaled target of the terminal term.
  State terminalTarget() const { return p->terminalTarget().cwiseQuotient(sx); }
  /// The number of constraints.
  std::size_t constraints() const { return cb.size(); }

  /// Scaled model f_s = f / sx and, for Order >= 1, its Jacobians A, B and for Order 2 the
  /// Hessians H[i] of f_s,i over y_s = (x_s, u_s) (left in d.H unscaled, SI, when H is
  /// null: a contraction sum_i w_i H[i] is then scaled once, see scaledContraction).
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
  /// Running cost (tracking + epsilon x barrier) at (x, u) with reference (xr, ur);
  /// optionally its tracking part, the unweighted barrier sum, the smallest slack (lowered,
  /// not reset) and every constraint's slack. +infinity when the barrier is exact and a slack
  /// is not positive.
  double cost(const State& x, const Input& u, const State& xr, const Input& ur, double* tracking = nullptr,
              double* barrier_sum = nullptr, double* min_slack = nullptr, double* slacks = nullptr) const {
    const State e = x - xr;
    const Input w = u - ur;
    const double track = 0.5 * e.dot(Q.lazyProduct(e)) + 0.5 * w.dot(R.lazyProduct(w));
    // sum_j beta(s_j): the -log s_j of the slacks in the log region as one -log of their
    // product (a roll-out evaluates this at every stage of every step)
    double bar = 0.0, prod = 1.0;
    for (std::size_t j = 0; j < cb.size(); ++j) {
      const double s = slack(j, x, u);
      if (slacks) slacks[j] = s;
      if (s >= barrier.delta && s > 0.0) {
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
  /// Gradient (lx, lu) and, if asked, the Hessian over y = (x, u) of the running cost. With
  /// `multipliers` (one estimate z_j per constraint at this point, core/barrier.hpp's
  /// BarrierMultipliers), a constraint whose slack is in the log region contributes z_j / s_j to
  /// the Hessian instead of epsilon / s_j^2 (the primal-dual barrier Hessian; a NaN z_j: no
  /// estimate, the primal one); the gradient is the barrier's own either way.
  void costDiff(const State& x, const Input& u, const State& xr, const Input& ur, State& lx, Input& lu, MatY* lyy,
                const double* multipliers = nullptr) const {
    lx.noalias() = Q.lazyProduct(x - xr);
    lu.noalias() = R.lazyProduct(u - ur);
    if (lyy) {
      lyy->setZero();
      lyy->template topLeftCorner<NX, NX>() = Q;
      lyy->template bottomRightCorner<NU, NU>() = R;
    }
    for (std::size_t j = 0; j < cb.size(); ++j) {
      const double s = slack(j, x, u);
      const double g1 = epsilon * barrier.d1(s);
      const double g2 = multipliers && s > 0.0 && s >= barrier.delta && !std::isnan(multipliers[j])
                            ? multipliers[j] / s
                            : epsilon * barrier.d2(s);
      for (const int i : nz[j]) {
        const double ai = ca[j](i);
        if (i < NX)
          lx(i) -= g1 * ai;
        else
          lu(i - NX) -= g1 * ai;
        if (lyy)
          for (const int k : nz[j]) (*lyy)(i, k) += g2 * ai * ca[j](k);
      }
    }
  }
  /// Terminal cost 1/2 e' P1 e, e = x - target (scaled).
  double terminal(const State& x, const State& target) const {
    const State e = x - target;
    return 0.5 * e.dot(P1 * e);
  }
};

}  // namespace shaketraj
