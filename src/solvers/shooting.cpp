#include "shaketraj/solvers/shooting.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "shaketraj/solvers/simulation.hpp"
#include "shaketraj/solvers/transcription.hpp"

namespace shaketraj {

namespace {

template <class Model>
struct ShootingProblem {
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  const TrackingProblem<Model>& problem;
  const ShootingOptions& o;
  ProntoSummary& sum;
  std::vector<double> grid;
  Eigen::VectorXd su;      // input scale
  Eigen::VectorXd lo, hi;  // scaled node bounds (per input component)
  std::unique_ptr<NodalInput> input;
  QuadraticTrackingCost tracking;
  PenalizedCost<NX, NU> cost;
  AdjointOptions adjoint;
  std::chrono::steady_clock::time_point last;
  std::string error;
  bool integrator_failed = false;
  int failed = 0;  // evaluations where CVODES failed
  double best = HUGE_VAL, best_pg = 0.0;
  Eigen::VectorXd best_z;
  nlopt_opt opt = nullptr;

  static QuadraticTrackingCost makeTracking(const TrackingProblem<Model>& p) {
    auto xd = [&p](double t, Eigen::Ref<Eigen::VectorXd> out) {
      typename TrackingProblem<Model>::State x;
      typename TrackingProblem<Model>::Input u;
      p.reference(t, x, u);
      out = x;
    };
    auto ud = [&p](double t, Eigen::Ref<Eigen::VectorXd> out) {
      typename TrackingProblem<Model>::State x;
      typename TrackingProblem<Model>::Input u;
      p.reference(t, x, u);
      out = u;
    };
    return QuadraticTrackingCost(p.Q, p.R, p.P1, xd, ud);
  }
  static std::vector<LinearConstraint<NX, NU>> stateConstraints(const TrackingProblem<Model>& p) {
    std::vector<LinearConstraint<NX, NU>> out;
    for (const auto& c : p.constraints)
      if (c.a.template head<NX>().cwiseAbs().maxCoeff() > 0.0) out.push_back(c);
    return out;
  }

  ShootingProblem(const TrackingProblem<Model>& p, const ShootingOptions& opt, ProntoSummary& s)
      : problem(p),
        o(opt),
        sum(s),
        su(p.model->inputScale()),
        tracking(makeTracking(p)),
        cost(tracking, stateConstraints(p), opt.penalty_weight),
        adjoint(opt.adjoint),
        last(std::chrono::steady_clock::now()) {
    const int N = std::max(2, static_cast<int>(std::ceil(p.T / o.node_dt - 1e-9)));
    grid.resize(static_cast<std::size_t>(N) + 1);
    for (int k = 0; k <= N; ++k) grid[static_cast<std::size_t>(k)] = k == N ? p.T : p.T * k / N;
    // Input-only constraints a_u' u <= b with one nonzero: bounds on the scaled nodes.
    lo = Eigen::VectorXd::Constant(NU, -HUGE_VAL);
    hi = Eigen::VectorXd::Constant(NU, HUGE_VAL);
    for (const auto& c : p.constraints) {
      if (c.a.template head<NX>().cwiseAbs().maxCoeff() > 0.0) continue;
      const auto au = c.a.template tail<NU>();
      int nonzero = 0, i = 0;
      for (int r = 0; r < NU; ++r)
        if (au(r) != 0.0) {
          ++nonzero;
          i = r;
        }
      if (nonzero != 1)
        throw std::invalid_argument("solveByShooting: a constraint on several inputs is not supported ('" + c.name +
                                    "')");
      const double bound = c.b / au(i) / su(i);
      if (au(i) > 0)
        hi(i) = std::min(hi(i), bound);
      else
        lo(i) = std::max(lo(i), bound);
    }
    const Eigen::MatrixXd nodes = Eigen::MatrixXd::Zero(NU, static_cast<Eigen::Index>(grid.size()));
    if (o.parametrisation == ShootingOptions::Parametrisation::CubicHermite)
      input = std::make_unique<CubicHermiteInput>(grid, nodes);
    else
      input = std::make_unique<PiecewiseLinearInput>(grid, nodes);
  }

  std::size_t variables() const { return grid.size() * NU; }
  void setNodes(const double* z) {
    input->nodes() = su.asDiagonal() * Eigen::Map<const Eigen::MatrixXd>(z, NU, static_cast<Eigen::Index>(grid.size()));
  }

  double evaluate(const double* z, double* grad) {
    setNodes(z);
    CostGradient g;
    try {
      g = grad ? computeCostGradient(*problem.model, cost, *input, problem.x0, adjoint)
               : evaluateCost(*problem.model, cost, *input, problem.x0, adjoint);
    } catch (const IntegrationError& e) {
      error = e.what();
      if (++failed > o.max_failed_evaluations) {
        integrator_failed = true;
        nlopt_force_stop(opt);
        return HUGE_VAL;
      }
      if (grad) std::fill(grad, grad + variables(), 0.0);
      if (o.progress) o.progress("nlopt: CVODES failed at this trial point; reported as a high cost: " + error);
      return o.failure_cost_factor * adjoint.cost_scale;
    }
    sum.simulations += 1;
    double pg = 0.0;
    if (grad) {
      sum.backward_sweeps += 1;
      const std::size_t n = variables();
      for (std::size_t i = 0; i < n; ++i) {
        const auto r = static_cast<Eigen::Index>(i % NU), k = static_cast<Eigen::Index>(i / NU);
        grad[i] = g.input_gradient(r, k) * su(r);  // dJ/d(scaled node)
        // projected gradient: no component pushing against an active bound
        double gi = grad[i];
        if ((z[i] <= lo(r) && gi > 0) || (z[i] >= hi(r) && gi < 0)) gi = 0.0;
        pg = std::max(pg, std::abs(gi));
      }
    }
    const auto now = std::chrono::steady_clock::now();
    ProntoIteration it;
    it.index = static_cast<int>(sum.iterations.size()) + 1;
    it.cost = g.cost;
    it.decrement = pg;
    it.projections = 1;
    it.time_s = std::chrono::duration<double>(now - last).count();
    last = now;
    sum.iterations.push_back(it);
    if (g.cost < best) {
      best = g.cost;
      best_pg = pg;
      best_z = Eigen::Map<const Eigen::VectorXd>(z, static_cast<Eigen::Index>(variables()));
    }
    if (o.progress) {
      char b[200];
      std::snprintf(b, sizeof b, "nlopt: eval %4d  cost %.12g  |proj. grad| %.3e  %.2fs", it.index, g.cost, pg,
                    it.time_s);
      o.progress(b);
    }
    return g.cost;
  }

  static double callback(unsigned, const double* z, double* grad, void* data) {
    return static_cast<ShootingProblem*>(data)->evaluate(z, grad);
  }
};

struct NloptHandle {
  nlopt_opt p;
  ~NloptHandle() { nlopt_destroy(p); }
};

ProntoStatus statusOf(nlopt_result r, std::string& message) {
  switch (r) {
    case NLOPT_SUCCESS:
      message = "NLopt: success";
      return ProntoStatus::Converged;
    case NLOPT_STOPVAL_REACHED:
      message = "NLopt: stopval reached";
      return ProntoStatus::Converged;
    case NLOPT_FTOL_REACHED:
      message = "NLopt: relative change of the cost below ftol_rel";
      return ProntoStatus::Converged;
    case NLOPT_XTOL_REACHED:
      message = "NLopt: relative change of the nodes below xtol_rel";
      return ProntoStatus::Converged;
    case NLOPT_MAXEVAL_REACHED:
      message = "NLopt: evaluation limit reached";
      return ProntoStatus::MaxIterations;
    case NLOPT_MAXTIME_REACHED:
      message = "NLopt: time limit reached";
      return ProntoStatus::MaxIterations;
    case NLOPT_ROUNDOFF_LIMITED:
      message = "NLopt: roundoff limited (the cost noise of the integrations was reached)";
      return ProntoStatus::Converged;
    case NLOPT_FAILURE:
      message = "NLopt: generic failure (the line search found no decrease; the cost noise of the integrations?)";
      return ProntoStatus::LineSearchFailed;
    default:
      message = std::string("NLopt failure: ") + nlopt_result_to_string(r);
      return ProntoStatus::InvalidProblem;
  }
}

}  // namespace

template <DynamicsModel Model>
typename Pronto<Model>::Solution solveByShooting(const TrackingProblem<Model>& problem, const ShootingOptions& o) {
  constexpr int NU = Model::nu;
  const auto t_start = std::chrono::steady_clock::now();
  typename Pronto<Model>::Solution sol;
  ProntoSummary& sum = sol.summary;
  sum.solver = o.algorithm == ShootingOptions::Algorithm::MMA ? "NLopt (MMA, shooting)" : "NLopt (L-BFGS, shooting)";
  if (!problem.model || !problem.reference || !(problem.T > 0) || !(o.node_dt > 0) || !(o.output_dt > 0)) {
    sum.status = ProntoStatus::InvalidProblem;
    sum.message = "the problem needs a model, a reference, T > 0, node_dt > 0 and output_dt > 0";
    return sol;
  }
  if (problem.terminal_target) {
    sum.status = ProntoStatus::InvalidProblem;
    sum.message = "the shooting back end has no terminal target other than x_d(T) (TrackingProblem::terminal_target)";
    return sol;
  }
  ShootingProblem<Model> sp(problem, o, sum);
  const std::size_t n = sp.variables();
  NloptHandle h{nlopt_create(o.algorithm == ShootingOptions::Algorithm::MMA ? NLOPT_LD_MMA : NLOPT_LD_LBFGS,
                             static_cast<unsigned>(n))};
  sp.opt = h.p;
  std::vector<double> lo(n), hi(n), z(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    lo[i] = sp.lo(static_cast<Eigen::Index>(i % NU));
    hi[i] = sp.hi(static_cast<Eigen::Index>(i % NU));
    z[i] = std::clamp(0.0, lo[i], hi[i]);  // the desired input u_d = 0 of the SPEC problems
  }
  {  // the cost's nominal magnitude for the quadrature tolerance: the cost of the first guess
    sp.setNodes(z.data());
    try {
      const CostGradient g0 = evaluateCost(*problem.model, sp.cost, *sp.input, problem.x0, o.adjoint);
      if (std::abs(g0.cost) > 0) sp.adjoint.cost_scale = std::abs(g0.cost);
    } catch (const IntegrationError& e) {
      sum.status = ProntoStatus::IntegratorFailed;
      sum.message = e.what();
      return sol;
    }
  }
  nlopt_set_lower_bounds(h.p, lo.data());
  nlopt_set_upper_bounds(h.p, hi.data());
  nlopt_set_min_objective(h.p, &ShootingProblem<Model>::callback, &sp);
  nlopt_set_ftol_rel(h.p, o.relative_tolerance);
  nlopt_set_maxeval(h.p, o.max_evaluations);
  nlopt_set_vector_storage(h.p, static_cast<unsigned>(o.lbfgs_memory));
  double fmin = 0.0;
  const nlopt_result r = nlopt_optimize(h.p, z.data(), &fmin);
  sum.status = statusOf(r, sum.message);
  if (sp.integrator_failed) {
    sum.status = ProntoStatus::IntegratorFailed;
    sum.message = sp.error;
  }
  if (!sum.iterations.empty()) sum.initial_cost = sum.iterations.front().cost;
  if (sp.best_z.size() == static_cast<Eigen::Index>(n)) {
    sp.setNodes(sp.best_z.data());
    sum.cost = sp.best;
    sum.decrement = sp.best_pg;
    if (r == NLOPT_FAILURE && !sp.integrator_failed && sp.best_pg <= o.accuracy_floor * std::abs(sp.best)) {
      sum.status = ProntoStatus::Converged;
      sum.message = "NLopt: the line search found no decrease with the projected gradient at the integration accuracy";
    }
    char b[120];
    std::snprintf(b, sizeof b, "; %zu nodes every %.4g ms; %d trial points where CVODES failed", sp.grid.size(),
                  1e3 * (sp.grid[1] - sp.grid[0]), sp.failed);
    sum.message += b;
    try {
      sum.objective = evaluateCost(*problem.model, sp.tracking, *sp.input, problem.x0, sp.adjoint).cost;
      SimulationOptions so;
      so.integrator.rtol = o.adjoint.rtol;
      so.integrator.atol = o.adjoint.atol;
      const SimulationResult sim = simulate(*problem.model, *sp.input, problem.x0, 0.0, problem.T, so);
      const std::size_t M = static_cast<std::size_t>(std::ceil(problem.T / o.output_dt - 1e-9)) + 1;
      const double dt = problem.T / static_cast<double>(M - 1);
      HermiteTrajectory::Cursor cx;
      Eigen::VectorXd xv(Model::nx), uv(NU);
      for (std::size_t k = 0; k < M; ++k) {
        const double t = k + 1 == M ? problem.T : dt * static_cast<double>(k);
        typename TrackingProblem<Model>::State xd;
        typename TrackingProblem<Model>::Input ud;
        problem.reference(t, xd, ud);
        sim.trajectory.state.evaluate(t, xv, &cx);
        sp.input->evaluate(t, xv, uv);
        sol.t.push_back(t);
        sol.x.push_back(xv);
        sol.u.push_back(uv);
        sol.x_desired.push_back(xd);
        sol.u_desired.push_back(ud);
      }
      sol.active = activeConstraintsOf(problem, sol.t, sol.x, sol.u, o.active_threshold);
    } catch (const IntegrationError& e) {
      sum.status = ProntoStatus::IntegratorFailed;
      sum.message = e.what();
    }
  }
  sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sol;
}

template Pronto<ShaketableModel<double>>::Solution solveByShooting<ShaketableModel<double>>(
    const TrackingProblem<ShaketableModel<double>>&, const ShootingOptions&);
template Pronto<HybridPressureModel<double>>::Solution solveByShooting<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const ShootingOptions&);

}  // namespace shaketraj
