#include "shaketraj/signal/constrained_motion.hpp"

#include <Eigen/Dense>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "shaketraj/core/riccati.hpp"
#include "signal/matrix_exponential.hpp"

namespace shaketraj {

namespace {

// Per-interval quadratic of the discretised cost. On [t_k, t_k+1] with y = (x_k, v_k, w_k, w_k+1)
// (w = a_c, linear) and data d = (a_k, a_k+1), the state Z = (x, v, u, u', a, a') obeys an LTI
// system, and 1/2 int q_p x^2 + q_v v^2 + r u^2 = 1/2 Z(t_k)' G Z(t_k) with the Gramian G
// (Van Loan). Z(t_k) = S y + D d, so the interval cost is
// 1/2 y'(S'GS)y + y'(S'GD)d + 1/2 d'(D'GD)d.
struct IntervalQuadratic {
  Eigen::Matrix4d Hyy;
  Eigen::Matrix<double, 4, 2> Hyd;
  Eigen::Matrix2d Hdd;
};

IntervalQuadratic intervalQuadratic(const ConsistentMotionOptions& o, double h) {
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Zero();
  F(0, 1) = 1.0;
  F(1, 2) = 1.0;
  F(1, 4) = 1.0;
  F(2, 3) = 1.0;
  F(4, 5) = 1.0;
  Eigen::Matrix<double, 6, 6> W = Eigen::Matrix<double, 6, 6>::Zero();
  W(0, 0) = o.q_p;
  W(1, 1) = o.q_v;
  W(2, 2) = o.r;
  Eigen::Matrix<double, 12, 12> V = Eigen::Matrix<double, 12, 12>::Zero();
  V.topLeftCorner<6, 6>() = -F.transpose();
  V.topRightCorner<6, 6>() = W;
  V.bottomRightCorner<6, 6>() = F;
  const Eigen::Matrix<double, 12, 12> EV = detail::expm((V * h).eval());
  Eigen::Matrix<double, 6, 6> G = EV.bottomRightCorner<6, 6>().transpose() * EV.topRightCorner<6, 6>();
  G = (0.5 * (G + G.transpose())).eval();
  Eigen::Matrix<double, 6, 4> S = Eigen::Matrix<double, 6, 4>::Zero();
  S(0, 0) = 1.0;
  S(1, 1) = 1.0;
  S(2, 2) = 1.0;
  S(3, 2) = -1.0 / h;
  S(3, 3) = 1.0 / h;
  Eigen::Matrix<double, 6, 2> D = Eigen::Matrix<double, 6, 2>::Zero();
  D(2, 0) = -1.0;
  D(3, 0) = 1.0 / h;
  D(3, 1) = -1.0 / h;
  D(4, 0) = 1.0;
  D(5, 0) = -1.0 / h;
  D(5, 1) = 1.0 / h;
  return {S.transpose() * G * S, S.transpose() * G * D, D.transpose() * G * D};
}

Eigen::Matrix2d terminalWeight(const ConsistentMotionOptions& o) {
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << o.q_p, 0, 0, o.q_v;
  R << o.r;
  return solveContinuousAre(A, B, Q, R);
}

// Variables z = (x_0, v_0, w_0, x_1, v_1, w_1, ...); constraints: the exact FOH steps
//   x_k+1 - x_k - h v_k - h^2 (w_k/3 + w_k+1/6) = 0,   v_k+1 - v_k - h (w_k + w_k+1)/2 = 0.
class MotionQp : public Ipopt::TNLP {
 public:
  MotionQp(const Accelerogram& rec, const ConstrainedMotionOptions& o) : rec_(rec), o_(o), n_(rec.size()) {
    const IntervalQuadratic iq = intervalQuadratic(o.weights, rec.dt);
    const Eigen::Matrix2d P1 = terminalWeight(o.weights);
    grad0_.assign(3 * n_, 0.0);
    std::map<std::pair<int, int>, double> h;  // lower triangle (row >= col)
    for (std::size_t k = 0; k + 1 < n_; ++k) {
      const int idx[4] = {static_cast<int>(3 * k), static_cast<int>(3 * k + 1), static_cast<int>(3 * k + 2),
                          static_cast<int>(3 * k + 5)};
      const Eigen::Vector2d d(rec.a[k], rec.a[k + 1]);
      const Eigen::Vector4d g = iq.Hyd * d;
      for (int i = 0; i < 4; ++i) {
        grad0_[static_cast<std::size_t>(idx[i])] += g(i);
        for (int j = 0; j < 4; ++j)
          if (idx[i] >= idx[j]) h[{idx[i], idx[j]}] += iq.Hyy(i, j);
      }
      const0_ += 0.5 * d.dot(iq.Hdd * d);
    }
    const int xN = static_cast<int>(3 * (n_ - 1)), vN = xN + 1;
    h[{xN, xN}] += P1(0, 0);
    h[{vN, xN}] += P1(1, 0);
    h[{vN, vN}] += P1(1, 1);
    for (const auto& [ij, v] : h) {
      hr_.push_back(ij.first);
      hc_.push_back(ij.second);
      hv_.push_back(v);
    }
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(3 * n_);
    m = static_cast<Ipopt::Index>(2 * (n_ - 1));
    nnz_jac_g = static_cast<Ipopt::Index>(9 * (n_ - 1));
    nnz_h_lag = static_cast<Ipopt::Index>(hv_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    constexpr double kInf = 2e19;  // Ipopt's default nlp_upper_bound_inf is 1e19
    const MotionLimits& L = o_.limits;
    for (Ipopt::Index i = 0; i < n; ++i) {
      const int kind = i % 3;
      const std::optional<double>& lim = kind == 0 ? L.stroke : (kind == 1 ? L.velocity : L.acceleration);
      x_l[i] = lim ? -*lim : -kInf;
      x_u[i] = lim ? *lim : kInf;
    }
    x_l[0] = x_u[0] = 0.0;  // x(0) = v(0) = 0
    x_l[1] = x_u[1] = 0.0;
    for (Ipopt::Index j = 0; j < m; ++j) g_l[j] = g_u[j] = 0.0;
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    std::fill(x, x + n, 0.0);
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = objective(x, n);
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    gradient(x, n, g);
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index, Ipopt::Number* g) override {
    const double h = rec_.dt;
    for (std::size_t k = 0; k + 1 < n_; ++k) {
      const double* a = z + 3 * k;
      const double* b = z + 3 * k + 3;
      g[2 * k] = b[0] - a[0] - h * a[1] - h * h * (a[2] / 3.0 + b[2] / 6.0);
      g[2 * k + 1] = b[1] - a[1] - 0.5 * h * (a[2] + b[2]);
    }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    const double h = rec_.dt;
    std::size_t e = 0;
    for (std::size_t k = 0; k + 1 < n_; ++k) {
      const auto r0 = static_cast<Ipopt::Index>(2 * k), r1 = r0 + 1, c = static_cast<Ipopt::Index>(3 * k);
      const Ipopt::Index rows[9] = {r0, r0, r0, r0, r0, r1, r1, r1, r1};
      const Ipopt::Index cols[9] = {c, c + 1, c + 2, c + 3, c + 5, c + 1, c + 2, c + 4, c + 5};
      const double vals[9] = {-1.0, -h, -h * h / 3.0, 1.0, -h * h / 6.0, -1.0, -0.5 * h, 1.0, -0.5 * h};
      for (int i = 0; i < 9; ++i, ++e) {
        if (values == nullptr) {
          iRow[e] = rows[i];
          jCol[e] = cols[i];
        } else {
          values[e] = vals[i];
        }
      }
    }
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    for (std::size_t e = 0; e < hv_.size(); ++e) {
      if (values == nullptr) {
        iRow[e] = hr_[e];
        jCol[e] = hc_[e];
      } else {
        values[e] = obj_factor * hv_[e];
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    z_.assign(x, x + n);
    zl_.assign(z_L, z_L + n);
    zu_.assign(z_U, z_U + n);
    lambda_.assign(lambda, lambda + m);
  }

  double objective(const double* x, Ipopt::Index n) const {
    double f = const0_;
    for (Ipopt::Index i = 0; i < n; ++i) f += grad0_[static_cast<std::size_t>(i)] * x[i];
    for (std::size_t e = 0; e < hv_.size(); ++e) f += (hr_[e] == hc_[e] ? 0.5 : 1.0) * hv_[e] * x[hr_[e]] * x[hc_[e]];
    return f;
  }
  void gradient(const double* x, Ipopt::Index n, double* g) const {
    for (Ipopt::Index i = 0; i < n; ++i) g[i] = grad0_[static_cast<std::size_t>(i)];
    for (std::size_t e = 0; e < hv_.size(); ++e) {
      g[hr_[e]] += hv_[e] * x[hc_[e]];
      if (hr_[e] != hc_[e]) g[hc_[e]] += hv_[e] * x[hr_[e]];
    }
  }
  // max |grad f + J' lambda - z_L + z_U| over the free variables (the fixed x_0, v_0 excluded).
  double stationarity() const {
    const auto n = static_cast<Ipopt::Index>(z_.size());
    std::vector<double> r(z_.size());
    gradient(z_.data(), n, r.data());
    const double h = rec_.dt;
    for (std::size_t k = 0; k + 1 < n_; ++k) {
      const double l0 = lambda_[2 * k], l1 = lambda_[2 * k + 1];
      const std::size_t c = 3 * k;
      r[c] += -l0;
      r[c + 1] += -h * l0 - l1;
      r[c + 2] += -h * h / 3.0 * l0 - 0.5 * h * l1;
      r[c + 3] += l0;
      r[c + 5] += -h * h / 6.0 * l0 - 0.5 * h * l1;
      r[c + 4] += l1;
    }
    double worst = 0.0;
    for (std::size_t i = 2; i < r.size(); ++i) worst = std::max(worst, std::abs(r[i] - zl_[i] + zu_[i]));
    return worst;
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  std::vector<double> z_, zl_, zu_, lambda_;

 private:
  const Accelerogram& rec_;
  ConstrainedMotionOptions o_;
  std::size_t n_;
  std::vector<int> hr_, hc_;
  std::vector<double> hv_, grad0_;
  double const0_ = 0.0;
};

std::string statusText(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "optimal solution found";
    case Ipopt::Solved_To_Acceptable_Level:
      return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected:
      return "infeasible: the limits cannot all be met";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "maximum number of iterations exceeded";
    case Ipopt::Restoration_Failed:
      return "restoration phase failed";
    case Ipopt::Error_In_Step_Computation:
      return "error in step computation";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "not enough degrees of freedom";
    case Ipopt::Invalid_Option:
      return "invalid Ipopt option";
    default:
      return "Ipopt failure (status " + std::to_string(static_cast<int>(s)) + ")";
  }
}

}  // namespace

double discretisedMotionCost(const Accelerogram& record, const std::vector<double>& x, const std::vector<double>& v,
                             const std::vector<double>& a_c, const ConsistentMotionOptions& weights) {
  const std::size_t n = record.size();
  if (x.size() != n || v.size() != n || a_c.size() != n)
    throw std::invalid_argument("discretisedMotionCost: the trajectory must have the record's length");
  weights.validate();
  const IntervalQuadratic iq = intervalQuadratic(weights, record.dt);
  double f = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Eigen::Vector4d y(x[k], v[k], a_c[k], a_c[k + 1]);
    const Eigen::Vector2d d(record.a[k], record.a[k + 1]);
    f += 0.5 * y.dot(iq.Hyy * y) + y.dot(iq.Hyd * d) + 0.5 * d.dot(iq.Hdd * d);
  }
  const Eigen::Vector2d xT(x.back(), v.back());
  return f + 0.5 * xT.dot(terminalWeight(weights) * xT);
}

ConstrainedMotion solveConstrainedMotion(const Accelerogram& record, const ConstrainedMotionOptions& options) {
  options.weights.validate();
  if (record.size() < 2 || !(record.dt > 0.0))
    throw std::invalid_argument("solveConstrainedMotion: need two samples and dt > 0");
  for (const std::optional<double>& l : {options.limits.stroke, options.limits.velocity, options.limits.acceleration})
    if (l && !(*l > 0.0 && std::isfinite(*l)))
      throw std::invalid_argument("solveConstrainedMotion: limits must be positive and finite");

  Ipopt::SmartPtr<MotionQp> qp = new MotionQp(record, options);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", options.dynamics_tolerance);
  app->Options()->SetNumericValue("compl_inf_tol", options.tolerance);
  // Ipopt relaxes the bounds by 1e-8 and, at the end, projects the solution back inside the
  // original ones; that projection breaks the dynamics by ~1e-8 where a limit is active.
  // Without the relaxation the solution satisfies both exactly.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  // A convex QP: the Hessian and the constraint Jacobian are constant, evaluated once.
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  ConstrainedMotion out;
  out.t0_ = record.t0;
  out.dt_ = record.dt;
  out.a_ = record.a;
  ConstrainedMotionSummary& s = out.summary_;
  Ipopt::ApplicationReturnStatus st = app->Initialize();
  if (st == Ipopt::Solve_Succeeded) st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(qp)));
  s.message = statusText(st);
  s.status = st == Ipopt::Solve_Succeeded ? ConstrainedMotionStatus::Optimal : ConstrainedMotionStatus::Failed;
  if (Ipopt::IsValid(app->Statistics())) s.iterations = app->Statistics()->IterationCount();
  const std::size_t n = record.size();
  if (qp->z_.size() != 3 * n) return out;
  out.x_.resize(n);
  out.v_.resize(n);
  out.ac_.resize(n);
  out.z_stroke_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.x_[k] = qp->z_[3 * k];
    out.v_[k] = qp->z_[3 * k + 1];
    out.ac_[k] = qp->z_[3 * k + 2];
    out.z_stroke_[k] = qp->zu_[3 * k] - qp->zl_[3 * k];
  }
  s.cost = qp->objective(qp->z_.data(), static_cast<Ipopt::Index>(qp->z_.size()));
  s.max_kkt_stationarity = qp->stationarity();
  const struct {
    const char* name;
    const std::optional<double>& limit;
    const std::vector<double>& values;
  } kinds[] = {{"stroke", options.limits.stroke, out.x_},
               {"velocity", options.limits.velocity, out.v_},
               {"acceleration", options.limits.acceleration, out.ac_}};
  for (const auto& kind : kinds) {
    if (!kind.limit) continue;
    const double lim = *kind.limit, tol = options.active_tolerance * lim;
    for (std::size_t k = 0; k < n;) {
      const double sign = kind.values[k] >= 0.0 ? 1.0 : -1.0;
      if (std::abs(kind.values[k]) < lim - tol) {
        ++k;
        continue;
      }
      std::size_t e = k;
      while (e + 1 < n && std::abs(kind.values[e + 1]) >= lim - tol && kind.values[e + 1] * sign > 0.0) ++e;
      s.active.push_back({kind.name, out.time(k), out.time(e), sign * lim});
      k = e + 1;
    }
  }
  return out;
}

ConstrainedMotion::Point ConstrainedMotion::eval(double t) const {
  const double tau_total = t - t0_;
  const double eps = 1e-9 * dt_;
  const std::size_t n = a_.size();
  if (x_.size() != n || !(tau_total >= -eps && tau_total <= dt_ * static_cast<double>(n - 1) + eps))
    throw std::out_of_range("ConstrainedMotion::eval: t = " + std::to_string(t) + " s is outside the solution");
  const double kf = std::clamp(std::floor(tau_total / dt_), 0.0, static_cast<double>(n - 2));
  const auto k = static_cast<std::size_t>(kf);
  const double tau = std::clamp(tau_total - dt_ * kf, 0.0, dt_);
  const double slope = (ac_[k + 1] - ac_[k]) / dt_;
  return {x_[k] + tau * (v_[k] + tau * (ac_[k] / 2.0 + tau * slope / 6.0)), v_[k] + tau * (ac_[k] + tau * slope / 2.0),
          ac_[k] + tau * slope};
}

std::string ConstrainedMotionSummary::briefReport() const {
  std::ostringstream s;
  s << "constrained motion: " << message << ", " << iterations << " iterations, cost " << cost << ", " << active.size()
    << " active span" << (active.size() == 1 ? "" : "s");
  return s.str();
}

std::string ConstrainedMotionSummary::fullReport() const {
  std::ostringstream s;
  s << briefReport() << "\n  KKT stationarity (recomputed) " << max_kkt_stationarity << "\n";
  for (const ActiveLimit& a : active) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-12s at %+.4g  from %8.3f s to %8.3f s\n", a.limit.c_str(), a.bound, a.t_begin,
                  a.t_end);
    s << buf;
  }
  return s.str();
}

}  // namespace shaketraj
