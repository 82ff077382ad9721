#pragma once
/// \file transcription.hpp
/// Direct transcription of the tracking problem (tracking_problem.hpp) by Hermite–Simpson
/// collocation, solved with Ipopt: an independent back end for the problems PRONTO solves.
///
/// The horizon [0, T] is cut into N equal intervals of length h <= TranscriptionOptions::
/// grid_dt. The variables are the state and input at the 2N + 1 points t_j = j h/2 (nodes
/// and interval midpoints), scaled by the model's nominal magnitudes (x = D x_s, u = D_u u_s;
/// pressures ~1e7 Pa and positions ~0.1 m would otherwise differ by 1e8). On interval k with
/// points a = 2k, m = 2k + 1, b = 2k + 2 and f_j = D^-1 f(D x_j, D_u u_j, t_j), the
/// separated Hermite–Simpson defects are
///   x_m - (x_a + x_b)/2 - h/8 (f_a - f_b) = 0,     x_b - x_a - h/6 (f_a + 4 f_m + f_b) = 0,
/// (the state is the cubic through x_a, x_b with slopes f_a, f_b, collocated at the midpoint;
/// fourth order), and the cost of paper eq. 14 is integrated by Simpson's rule on the same
/// points, with the terminal term at t_N. The constraints a'(x, u) <= b of the problem are
/// hard: one on a single component becomes a variable bound, any other a linear inequality,
/// at every point. x(0) = x0 is fixed, or (TranscriptionOptions::periodic) free with the NX
/// equalities x(t_N) - x(0) = 0 appended after the linear rows: the periodic optimum of
/// periodic_optimum.hpp, start and end optimised jointly. The terminal term's target is
/// TrackingProblem::terminalTarget().
///
/// The Jacobian of the defects has 8 rows x 15 columns per interval; the Hessian of the
/// Lagrangian is block diagonal (one 5 x 5 block per point), exact from the models' calcHess
/// (or left to Ipopt's limited-memory quasi-Newton).

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "shaketraj/core/progress.hpp"
#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/models/model.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/specimen_modes.hpp"
#include "shaketraj/models/table_specimen.hpp"

namespace shaketraj {

/// Settings of the Ipopt back end. Defaults suit the table problems (paper eqs. 14, 17).
struct TranscriptionOptions {
  /// Largest collocation interval h [s]; h = T/N with N = ceil(T/grid_dt). The solution is
  /// reported at the nodes and midpoints, every h/2. With the default 2 ms the output grid
  /// is PRONTO's default 1 ms grid.
  double grid_dt = 2e-3;
  int max_iterations = 1000;           ///< Ipopt max_iter
  double tolerance = 1e-9;             ///< Ipopt tol: the scaled NLP error at which it stops
  double constraint_tolerance = 1e-9;  ///< Ipopt constr_viol_tol on the scaled defects and bounds
  bool exact_hessian = true;           ///< false: Ipopt's limited-memory quasi-Newton Hessian
  int print_level = 0;                 ///< Ipopt print_level (0 = silent, 5 = Ipopt's usual log)
  bool derivative_test = false;        ///< run Ipopt's second-order derivative test first (development)
  /// A constraint is reported active where its normalised slack (b - a'y)/scale is below this
  /// (as BarrierOptions::active_threshold of PRONTO).
  double active_threshold = 1e-2;
  /// A bound counts as crossed where the normalised slack is below -violation_tolerance
  /// (Ipopt relaxes its bounds by its bound_relax_factor, 1e-8 relative, by default).
  double violation_tolerance = 1e-7;
  /// Called after every Ipopt iteration with a one-line progress report.
  ProgressFn progress;
  /// x(0) free (problem.x0 only seeds it) and x(T) = x(0) as equality constraints: the
  /// periodic optimum (periodic_optimum.hpp). The problem's terminal term is kept as given
  /// (set P1 = 0 for the periodic optimum's cost, which has none).
  bool periodic = false;
};

/// The transcribed problem: variables, bounds, cost, defects and their derivatives, in the
/// scaled variables (no Ipopt type; the Ipopt adapter and the tests use it). Holds model
/// workspaces: one object serves one evaluation at a time.
template <DynamicsModel Model>
class HermiteSimpsonTranscription {
 public:
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  static constexpr int NY = NX + NU;
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using VecY = Eigen::Matrix<double, NY, 1>;
  using MatY = Eigen::Matrix<double, NY, NY>;
  using Jac = Eigen::Matrix<double, NX, NY>;
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  /// `intervals` = N >= 1; `periodic`: x(0) free and x(T) = x(0) (TranscriptionOptions::
  /// periodic). The problem (and its model) must outlive the transcription.
  HermiteSimpsonTranscription(const TrackingProblem<Model>& problem, int intervals, bool periodic = false)
      : p_(problem), N_(intervals), h_(problem.T / intervals), periodic_(periodic) {
    sx_ = problem.model->stateScale();
    su_ = problem.model->inputScale();
    sy_ << sx_, su_;
    Q_ = sx_.asDiagonal() * (0.5 * (problem.Q + problem.Q.transpose())) * sx_.asDiagonal();
    R_ = su_.asDiagonal() * (0.5 * (problem.R + problem.R.transpose())) * su_.asDiagonal();
    P1_ = sx_.asDiagonal() * (0.5 * (problem.P1 + problem.P1.transpose())) * sx_.asDiagonal();
    xT_ = problem.terminalTarget().cwiseQuotient(sx_);
    const int P = points();
    yd_.resize(static_cast<std::size_t>(P));
    for (int j = 0; j < P; ++j) {
      State xd;
      Input ud;
      problem.reference(time(j), xd, ud);
      yd_[static_cast<std::size_t>(j)] << xd.cwiseQuotient(sx_), ud.cwiseQuotient(su_);
    }
    lo_.setConstant(-kInf);
    hi_.setConstant(kInf);
    for (const auto& c : problem.constraints) {
      const VecY a = c.a.cwiseProduct(sy_) / c.scale;
      const double b = c.b / c.scale;
      int nonzero = 0, i = 0;
      for (int r = 0; r < NY; ++r)
        if (a(r) != 0.0) {
          ++nonzero;
          i = r;
        }
      if (nonzero == 1) {
        if (a(i) > 0)
          hi_(i) = std::min(hi_(i), b / a(i));
        else
          lo_(i) = std::max(lo_(i), b / a(i));
      } else if (nonzero > 1) {
        ca_.push_back(a);
        cb_.push_back(b);
      }
    }
    F_.resize(static_cast<std::size_t>(P));
    J_.resize(static_cast<std::size_t>(P));
    H_.resize(static_cast<std::size_t>(P));
  }

  /// Number of collocation intervals N.
  int intervals() const { return N_; }
  /// Number of grid points (nodes and midpoints), 2N + 1.
  int points() const { return 2 * N_ + 1; }
  /// The interval h [s].
  double step() const { return h_; }
  /// Time of grid point j [s].
  double time(int j) const { return j == points() - 1 ? p_.T : 0.5 * h_ * j; }
  /// Number of NLP variables.
  int variables() const { return NY * points(); }
  int linearRows() const { return static_cast<int>(cb_.size()); }  ///< linear inequalities per point
  /// Number of NLP constraint rows (defects and linear inequalities).
  int constraints() const { return 2 * NX * N_ + linearRows() * points() + periodicRows(); }
  /// NX periodicity rows x(t_N) - x(0) (scaled) when periodic, else none; they come last.
  int periodicRows() const { return periodic_ ? NX : 0; }
  bool periodic() const { return periodic_; }
  /// Simpson weight of point j in the cost quadrature.
  double weight(int j) const {
    if (j % 2 == 1) return 4.0 * h_ / 6.0;
    return (j == 0 || j == points() - 1) ? h_ / 6.0 : 2.0 * h_ / 6.0;
  }

  /// Bounds of the scaled variables (+-inf where none); x(0) fixed at x0 unless periodic.
  void variableBounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const {
    lo.resize(variables());
    hi.resize(variables());
    for (int j = 0; j < points(); ++j) {
      lo.segment<NY>(NY * j) = lo_;
      hi.segment<NY>(NY * j) = hi_;
    }
    if (!periodic_) lo.head<NX>() = hi.head<NX>() = p_.x0.cwiseQuotient(sx_);
  }
  /// Bounds of the constraints: defects = 0, linear rows <= b, periodicity rows = 0.
  void constraintBounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const {
    lo = Eigen::VectorXd::Zero(constraints());
    hi = Eigen::VectorXd::Zero(constraints());
    const int d = 2 * NX * N_;
    for (int j = 0; j < points(); ++j)
      for (int q = 0; q < linearRows(); ++q) {
        lo(d + j * linearRows() + q) = -kInf;
        hi(d + j * linearRows() + q) = cb_[static_cast<std::size_t>(q)];
      }
  }
  /// The desired curve (scaled), with x(0) = x0, clamped into the variable bounds.
  Eigen::VectorXd initialGuess() const {
    Eigen::VectorXd z(variables()), lo, hi;
    variableBounds(lo, hi);
    for (int j = 0; j < points(); ++j) z.segment<NY>(NY * j) = yd_[static_cast<std::size_t>(j)];
    z.head<NX>() = p_.x0.cwiseQuotient(sx_);
    return z.cwiseMax(lo).cwiseMin(hi);
  }

  /// The cost of eq. 14 by Simpson's rule (in the problem's cost units).
  double objective(const Eigen::Ref<const Eigen::VectorXd>& z) const {
    double J = 0.0;
    for (int j = 0; j < points(); ++j) {
      const VecY e = z.segment<NY>(NY * j) - yd_[static_cast<std::size_t>(j)];
      J += weight(j) * 0.5 *
           (e.template head<NX>().dot(Q_ * e.template head<NX>()) +
            e.template tail<NU>().dot(R_ * e.template tail<NU>()));
    }
    const State eT = z.segment<NX>(NY * (points() - 1)) - xT_;
    return J + 0.5 * eT.dot(P1_ * eT);
  }
  void gradient(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> g) const {
    for (int j = 0; j < points(); ++j) {
      const VecY e = z.segment<NY>(NY * j) - yd_[static_cast<std::size_t>(j)];
      g.segment<NX>(NY * j) = weight(j) * (Q_ * e.template head<NX>());
      g.segment<NU>(NY * j + NX) = weight(j) * (R_ * e.template tail<NU>());
    }
    const int L = NY * (points() - 1);
    g.segment<NX>(L) += P1_ * (z.segment<NX>(L) - xT_);
  }

  /// Defects (2 NX per interval), the linear rows (linearRows() per point), the periodicity rows.
  void constraintValues(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> c) {
    evaluate<0>(z);
    for (int k = 0; k < N_; ++k) {
      const int a = 2 * k, m = a + 1, b = a + 2;
      const State xa = z.segment<NX>(NY * a), xm = z.segment<NX>(NY * m), xb = z.segment<NX>(NY * b);
      const State &fa = F_[static_cast<std::size_t>(a)], &fm = F_[static_cast<std::size_t>(m)],
                  &fb = F_[static_cast<std::size_t>(b)];
      c.segment<NX>(2 * NX * k) = xm - 0.5 * (xa + xb) - h_ / 8.0 * (fa - fb);
      c.segment<NX>(2 * NX * k + NX) = xb - xa - h_ / 6.0 * (fa + 4.0 * fm + fb);
    }
    const int d = 2 * NX * N_;
    for (int j = 0; j < points(); ++j)
      for (int q = 0; q < linearRows(); ++q)
        c(d + j * linearRows() + q) = ca_[static_cast<std::size_t>(q)].dot(z.segment<NY>(NY * j));
    if (periodic_) c.tail<NX>() = z.segment<NX>(NY * (points() - 1)) - z.head<NX>();
  }

  /// Nonzeros of the constraint Jacobian: dense 2 NX x 3 NY per interval, then the nonzero
  /// coefficients of the linear rows, then +1 (x(t_N)) and -1 (x(0)) per periodicity row.
  int jacobianNonzeros() const {
    int lin = 0;
    for (const VecY& a : ca_) lin += static_cast<int>((a.array() != 0.0).count());
    return 2 * NX * 3 * NY * N_ + lin * points() + 2 * periodicRows();
  }
  void jacobianStructure(int* rows, int* cols) const {
    int e = 0;
    for (int k = 0; k < N_; ++k)
      for (int r = 0; r < 2 * NX; ++r)
        for (int blk = 0; blk < 3; ++blk)
          for (int c = 0; c < NY; ++c) {
            rows[e] = 2 * NX * k + r;
            cols[e] = NY * (2 * k + blk) + c;
            ++e;
          }
    const int d = 2 * NX * N_;
    for (int j = 0; j < points(); ++j)
      for (int q = 0; q < linearRows(); ++q)
        for (int c = 0; c < NY; ++c)
          if (ca_[static_cast<std::size_t>(q)](c) != 0.0) {
            rows[e] = d + j * linearRows() + q;
            cols[e] = NY * j + c;
            ++e;
          }
    const int p0 = d + linearRows() * points();
    for (int i = 0; i < periodicRows(); ++i) {
      rows[e] = rows[e + 1] = p0 + i;
      cols[e++] = NY * (points() - 1) + i;
      cols[e++] = i;
    }
  }
  void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& z, double* values) {
    evaluate<1>(z);
    Jac I = Jac::Zero();
    I.template leftCols<NX>().setIdentity();
    int e = 0;
    for (int k = 0; k < N_; ++k) {
      const Jac &Ja = J_[static_cast<std::size_t>(2 * k)], &Jm = J_[static_cast<std::size_t>(2 * k + 1)],
                &Jb = J_[static_cast<std::size_t>(2 * k + 2)];
      // d(defect)/d(y_a, y_m, y_b), rows of the midpoint defect then of the Simpson defect
      const Jac blocks[2][3] = {{-0.5 * I - h_ / 8.0 * Ja, I, -0.5 * I + h_ / 8.0 * Jb},
                                {-I - h_ / 6.0 * Ja, -4.0 * h_ / 6.0 * Jm, I - h_ / 6.0 * Jb}};
      for (int half = 0; half < 2; ++half)
        for (int r = 0; r < NX; ++r)
          for (int blk = 0; blk < 3; ++blk)
            for (int c = 0; c < NY; ++c) values[e++] = blocks[half][blk](r, c);
    }
    for (int j = 0; j < points(); ++j)
      for (int q = 0; q < linearRows(); ++q)
        for (int c = 0; c < NY; ++c)
          if (ca_[static_cast<std::size_t>(q)](c) != 0.0) values[e++] = ca_[static_cast<std::size_t>(q)](c);
    for (int i = 0; i < periodicRows(); ++i) {
      values[e++] = 1.0;
      values[e++] = -1.0;
    }
  }

  /// Nonzeros of the lower triangle of the Hessian of the Lagrangian: one NY x NY block per point.
  int hessianNonzeros() const { return points() * NY * (NY + 1) / 2; }
  void hessianStructure(int* rows, int* cols) const {
    int e = 0;
    for (int j = 0; j < points(); ++j)
      for (int r = 0; r < NY; ++r)
        for (int c = 0; c <= r; ++c) {
          rows[e] = NY * j + r;
          cols[e] = NY * j + c;
          ++e;
        }
  }
  /// Lower triangle of sigma * Hessian(cost) + sum lambda_i Hessian(constraint_i).
  void hessianValues(const Eigen::Ref<const Eigen::VectorXd>& z, double sigma,
                     const Eigen::Ref<const Eigen::VectorXd>& lambda, double* values) {
    evaluate<2>(z);
    std::vector<State> mu(static_cast<std::size_t>(points()), State::Zero());  // weights of the f_j Hessians
    for (int k = 0; k < N_; ++k) {
      const State l1 = lambda.segment<NX>(2 * NX * k), l2 = lambda.segment<NX>(2 * NX * k + NX);
      mu[static_cast<std::size_t>(2 * k)] += -h_ / 8.0 * l1 - h_ / 6.0 * l2;
      mu[static_cast<std::size_t>(2 * k + 1)] += -4.0 * h_ / 6.0 * l2;
      mu[static_cast<std::size_t>(2 * k + 2)] += h_ / 8.0 * l1 - h_ / 6.0 * l2;
    }
    int e = 0;
    for (int j = 0; j < points(); ++j) {
      MatY B = MatY::Zero();
      B.template topLeftCorner<NX, NX>() = sigma * weight(j) * Q_;
      B.template bottomRightCorner<NU, NU>() = sigma * weight(j) * R_;
      if (j == points() - 1) B.template topLeftCorner<NX, NX>() += sigma * P1_;
      const auto& Hj = H_[static_cast<std::size_t>(j)];
      for (int i = 0; i < NX; ++i) B += mu[static_cast<std::size_t>(j)](i) * Hj[static_cast<std::size_t>(i)];
      for (int r = 0; r < NY; ++r)
        for (int c = 0; c <= r; ++c) values[e++] = B(r, c);
    }
  }

  /// State and input at point j, SI.
  State state(const Eigen::Ref<const Eigen::VectorXd>& z, int j) const {
    return z.segment<NX>(NY * j).cwiseProduct(sx_);
  }
  Input input(const Eigen::Ref<const Eigen::VectorXd>& z, int j) const {
    return z.segment<NU>(NY * j + NX).cwiseProduct(su_);
  }
  /// The desired state and input at point j, SI.
  State desiredState(int j) const { return yd_[static_cast<std::size_t>(j)].template head<NX>().cwiseProduct(sx_); }
  Input desiredInput(int j) const { return yd_[static_cast<std::size_t>(j)].template tail<NU>().cwiseProduct(su_); }

 private:
  // f, its Jacobian and (Order 2) the Hessians of its components at every point, scaled:
  // f_s = D^-1 f(D x_s, D_u u_s), J_s = D^-1 [f_x f_u] diag(D, D_u), H_s,i = diag(D, D_u) H_i diag(D, D_u) / D_i.
  template <int Order>
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) {
    for (int j = 0; j < points(); ++j) {
      const auto js = static_cast<std::size_t>(j);
      const State x = z.segment<NX>(NY * j).cwiseProduct(sx_);
      const Input u = z.segment<NU>(NY * j + NX).cwiseProduct(su_);
      const double t = time(j);
      if constexpr (Order == 0) p_.model->calc(d_, x, u, t);
      if constexpr (Order == 1) p_.model->calcDiff(d_, x, u, t);
      if constexpr (Order == 2) p_.model->calcHess(d_, x, u, t);
      F_[js] = d_.f.cwiseQuotient(sx_);
      if constexpr (Order == 1) {
        J_[js].template leftCols<NX>() = sx_.cwiseInverse().asDiagonal() * d_.Fx * sx_.asDiagonal();
        J_[js].template rightCols<NU>() = sx_.cwiseInverse().asDiagonal() * d_.Fu * su_.asDiagonal();
      }
      if constexpr (Order == 2)
        for (int i = 0; i < NX; ++i)
          H_[js][static_cast<std::size_t>(i)] =
              (sy_.asDiagonal() * d_.H[static_cast<std::size_t>(i)] * sy_.asDiagonal()) / sx_(i);
    }
  }

  const TrackingProblem<Model>& p_;
  int N_;
  double h_;
  bool periodic_ = false;
  State sx_, xT_;
  Input su_;
  VecY sy_, lo_, hi_;
  Eigen::Matrix<double, NX, NX> Q_, P1_;
  Eigen::Matrix<double, NU, NU> R_;
  std::vector<VecY> yd_;  // desired (x, u) at the points, scaled
  std::vector<VecY> ca_;  // linear rows a_s' y <= b_s (scaled, normalised)
  std::vector<double> cb_;
  typename Model::Data d_;
  std::vector<State> F_;
  std::vector<Jac> J_;
  std::vector<std::array<MatY, NX>> H_;
};

/// Solves `problem` by Hermite–Simpson transcription and Ipopt (MUMPS). The solution is on
/// the 2N + 1 collocation points (every h/2), SI; its summary has PRONTO's shape:
/// `iterations[i]` are Ipopt's iterations with `cost` the objective, `epsilon` the barrier
/// parameter mu, `decrement` max(primal, dual infeasibility), `step` the primal step alpha_pr
/// and `projections` the line-search trials; `decrement` of the summary is Ipopt's final
/// unscaled KKT error, `simulations` the constraint evaluations, `backward_sweeps` the
/// Hessian evaluations, `initial_cost` the objective of the starting guess (the desired
/// curve, which does not satisfy the dynamics). `objective` = `cost` (no barrier here).
/// Status: Ipopt's success or "acceptable" level -> Converged; iteration or time limit ->
/// MaxIterations; restoration failure or error in the step -> LineSearchFailed; a local
/// infeasibility -> NoDescent (message says so); a failed evaluation -> IntegratorFailed.
template <DynamicsModel Model>
Solution<Model> solveByTranscription(const TrackingProblem<Model>& problem, const TranscriptionOptions& options = {});

extern template Solution<ShaketableModel<double>> solveByTranscription<ShaketableModel<double>>(
    const TrackingProblem<ShaketableModel<double>>&, const TranscriptionOptions&);
extern template Solution<HybridPressureModel<double>> solveByTranscription<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const TranscriptionOptions&);
// The table carrying a specimen of 1 to kMaxSpecimenModes modes (models/table_model.hpp).
#define SHAKETRAJ_EXTERN_TRANSCRIPTION_SPECIMEN(N)                                               \
  extern template Solution<SpecimenTableModel<ShaketableModel<double>, N>> solveByTranscription( \
      const TrackingProblem<SpecimenTableModel<ShaketableModel<double>, N>>&, const TranscriptionOptions&);
SHAKETRAJ_FOR_EACH_SPECIMEN_MODES(SHAKETRAJ_EXTERN_TRANSCRIPTION_SPECIMEN)
#undef SHAKETRAJ_EXTERN_TRANSCRIPTION_SPECIMEN

/// The stretches where the constraints of `problem` are (nearly) active on the solution's
/// grid (normalised slack (b - a'y)/scale below `threshold`), and the worst crossing of a
/// bound by more than `tolerance` (normalised), into sol.summary (active, violation). A
/// converged solution that crosses a bound is Infeasible.
template <class Model>
void checkBoundsOf(const TrackingProblem<Model>& problem, Solution<Model>& sol, double threshold, double tolerance) {
  constexpr int NX = Model::nx;
  SolverSummary& sum = sol.summary;
  for (const auto& c : problem.constraints) {
    auto slack = [&](std::size_t k) {
      return (c.b - c.a.template head<NX>().dot(sol.x[k]) - c.a.template tail<Model::nu>().dot(sol.u[k])) / c.scale;
    };
    appendActiveStretches(
        c.name, sol.t.size(), slack, [&](std::size_t k) { return sol.t[k]; }, threshold, sum.active);
    for (std::size_t k = 0; k < sol.t.size(); ++k) {
      const double s = slack(k);
      if (s < -tolerance && (!sum.violation || s < sum.violation->slack))
        sum.violation = BoundViolation{c.name, sol.t[k], s, -s * c.scale};
    }
  }
  if (sum.violation && sum.converged()) {
    sum.status = SolverStatus::Infeasible;
    sum.message += "; the solution crosses " + sum.violation->name;
  }
}

}  // namespace shaketraj
