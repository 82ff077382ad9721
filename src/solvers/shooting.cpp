#include "shaketraj/solvers/shooting.hpp"

#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>

#include "shaketraj/core/riccati.hpp"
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
  SolverSummary& sum;
  NloptDetails& det;
  Eigen::VectorXd su;      // input scale
  Eigen::VectorXd lo, hi;  // bounds on the nodes over the input scale (per input component)
  // The feedback of ShootingOptions::Feedback::Lqr (use_feedback false: open loop).
  std::string feedback_note;  // how the gain was found, for the message
  StateFeedback fb;
  bool use_feedback;
  QuadraticTrackingCost tracking;
  PenalizedCost<NX, NU> cost;
  ModelDynamics<Model> open_loop;
  FeedbackDynamics closed_loop;
  FeedbackCost closed_cost, closed_tracking;
  // The level being solved: its nodes, input, per-node variable scale and integration settings.
  std::vector<double> grid;
  Eigen::VectorXd node_scale;  // c_k: variable = u_k / (su c_k)
  std::unique_ptr<NodalInput> input;
  AdjointOptions adjoint;
  int level = 0;
  std::chrono::steady_clock::time_point last;
  std::string error;
  bool integrator_failed = false;
  int failed = 0;    // evaluations where CVODES failed, all levels
  int restarts = 0;  // L-BFGS restarts with rescaled tolerances, all levels
  double best = HUGE_VAL, best_pg = 0.0;
  Eigen::VectorXd best_z;
  nlopt_opt opt = nullptr;

  // The problem's desired state x_d(t) as a curve.
  static QuadraticTrackingCost::Curve desiredState(const TrackingProblem<Model>& p) {
    return [&p](double t, Eigen::Ref<Eigen::VectorXd> out) {
      typename TrackingProblem<Model>::State x;
      typename TrackingProblem<Model>::Input u;
      p.reference(t, x, u);
      out = x;
    };
  }
  static QuadraticTrackingCost makeTracking(const TrackingProblem<Model>& p) {
    QuadraticTrackingCost::Curve xd = desiredState(p);
    auto ud = [&p](double t, Eigen::Ref<Eigen::VectorXd> out) {
      typename TrackingProblem<Model>::State x;
      typename TrackingProblem<Model>::Input u;
      p.reference(t, x, u);
      out = u;
    };
    return QuadraticTrackingCost(p.Q, p.R, p.P1, xd, ud);
  }
  // The constraints for the penalty: those involving the state, or all of them with the
  // feedback (u then depends on the state).
  static std::vector<LinearConstraint<NX, NU>> penalizedConstraints(const TrackingProblem<Model>& p, bool all) {
    std::vector<LinearConstraint<NX, NU>> out;
    for (const auto& c : p.constraints)
      if (all || c.a.template head<NX>().cwiseAbs().maxCoeff() > 0.0) out.push_back(c);
    return out;
  }
  // The LQR gain of the model linearised at (x0, u = 0, t = 0) for Q and R; empty (and
  // `note` says why) when the Riccati equation has no stabilising solution.
  static Eigen::MatrixXd lqrGain(const TrackingProblem<Model>& p, std::string& note) {
    ModelDynamics<Model> md(*p.model);
    Eigen::VectorXd xdot(NX), u = Eigen::VectorXd::Zero(NU);
    Eigen::MatrixXd A(NX, NX), B(NX, NU);
    md.linearize(0.0, p.x0, u, xdot, A, B);
    try {
      const Eigen::MatrixXd P = solveContinuousAre(A, B, p.Q, p.R);
      note = "LQR feedback of the model linearised at x0";
      return p.R.ldlt().solve(B.transpose() * P);
    } catch (const std::exception& e) {
      note = std::string("open loop (no LQR feedback: ") + e.what() + ")";
      return {};
    }
  }
  static StateFeedback makeFeedback(const TrackingProblem<Model>& p, const ShootingOptions& o, std::string& note) {
    StateFeedback f;
    if (o.feedback == ShootingOptions::Feedback::Lqr) {
      f.K = lqrGain(p, note);
    } else {
      note = "open loop";
    }
    f.desired_state = desiredState(p);
    return f;
  }
  DynamicsFunction& dynamics() { return use_feedback ? static_cast<DynamicsFunction&>(closed_loop) : open_loop; }
  CostFunction& penalized() { return use_feedback ? static_cast<CostFunction&>(closed_cost) : cost; }
  CostFunction& objective() { return use_feedback ? static_cast<CostFunction&>(closed_tracking) : tracking; }

  ShootingProblem(const TrackingProblem<Model>& p, const ShootingOptions& opt, SolverSummary& s)
      : problem(p),
        o(opt),
        sum(s),
        det(*s.nlopt),
        su(p.model->inputScale()),
        fb(makeFeedback(p, opt, feedback_note)),
        use_feedback(fb.K.size() > 0),
        tracking(makeTracking(p)),
        cost(tracking, penalizedConstraints(p, use_feedback), opt.penalty_weight),
        open_loop(*p.model),
        closed_loop(open_loop, fb),
        closed_cost(cost, fb),
        closed_tracking(tracking, fb),
        adjoint(opt.adjoint),
        last(std::chrono::steady_clock::now()) {
    // Input-only constraints a_u' u <= b with one nonzero: bounds on the nodes (open loop).
    lo = Eigen::VectorXd::Constant(NU, -HUGE_VAL);
    hi = Eigen::VectorXd::Constant(NU, HUGE_VAL);
    for (const auto& c : p.constraints) {
      if (use_feedback || c.a.template head<NX>().cwiseAbs().maxCoeff() > 0.0) continue;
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
  }

  /// Switches to the nodes `times` with input `nodes` (SI, one column per node); resets the
  /// best point.
  void setLevel(int l, std::vector<double> times, const Eigen::MatrixXd& nodes, const AdjointOptions& a) {
    level = l;
    grid = std::move(times);
    adjoint = a;
    const std::size_t N = grid.size() - 1;
    node_scale.resize(static_cast<Eigen::Index>(N + 1));
    for (std::size_t k = 0; k <= N; ++k) {
      const double w = 0.5 * ((k > 0 ? grid[k] - grid[k - 1] : 0.0) + (k < N ? grid[k + 1] - grid[k] : 0.0));
      node_scale(static_cast<Eigen::Index>(k)) =
          o.node_scaling == ShootingOptions::NodeScaling::Spacing ? std::sqrt(w / o.node_dt) : 1.0;
    }
    if (o.parametrisation == ShootingOptions::Parametrisation::CubicHermite)
      input = std::make_unique<CubicHermiteInput>(grid, nodes);
    else
      input = std::make_unique<PiecewiseLinearInput>(grid, nodes);
    best = HUGE_VAL;
    best_pg = 0.0;
    best_z.resize(0);
  }

  std::size_t variables() const { return grid.size() * NU; }
  double scaleOf(std::size_t i) const {
    return su(static_cast<Eigen::Index>(i % NU)) * node_scale(static_cast<Eigen::Index>(i / NU));
  }
  double lowerBound(std::size_t i) const {
    return lo(static_cast<Eigen::Index>(i % NU)) / node_scale(static_cast<Eigen::Index>(i / NU));
  }
  double upperBound(std::size_t i) const {
    return hi(static_cast<Eigen::Index>(i % NU)) / node_scale(static_cast<Eigen::Index>(i / NU));
  }
  void setNodes(const double* z) {
    for (std::size_t i = 0; i < variables(); ++i)
      input->nodes()(static_cast<Eigen::Index>(i % NU), static_cast<Eigen::Index>(i / NU)) = z[i] * scaleOf(i);
  }
  std::vector<double> variablesOf(const Eigen::MatrixXd& nodes) const {
    std::vector<double> z(variables());
    for (std::size_t i = 0; i < z.size(); ++i)
      z[i] = std::clamp(nodes(static_cast<Eigen::Index>(i % NU), static_cast<Eigen::Index>(i / NU)) / scaleOf(i),
                        lowerBound(i), upperBound(i));
    return z;
  }

  double evaluate(const double* z, double* grad) {
    setNodes(z);
    CostGradient g;
    try {
      g = grad ? computeCostGradient(dynamics(), penalized(), *input, problem.x0, adjoint)
               : evaluateCost(dynamics(), penalized(), *input, problem.x0, adjoint);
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
    det.forward_stats += g.stats.forward;
    double pg = 0.0;
    if (grad) {
      det.gradient_evaluations += 1;
      det.backward_stats += g.stats.backward;
      const std::size_t n = variables();
      for (std::size_t i = 0; i < n; ++i) {
        const auto r = static_cast<Eigen::Index>(i % NU), k = static_cast<Eigen::Index>(i / NU);
        grad[i] = g.input_gradient(r, k) * scaleOf(i);  // dJ/d(variable)
        // projected gradient: no component pushing against an active bound
        double gi = grad[i];
        if ((z[i] <= lowerBound(i) && gi > 0) || (z[i] >= upperBound(i) && gi < 0)) gi = 0.0;
        pg = std::max(pg, std::abs(gi));
      }
    }
    const auto now = std::chrono::steady_clock::now();
    const double time_s = std::chrono::duration<double>(now - last).count();
    last = now;
    det.costs.push_back(g.cost);
    const int index = static_cast<int>(det.costs.size());
    if (grad && g.cost < best) {
      best = g.cost;
      best_pg = pg;
      best_z = Eigen::Map<const Eigen::VectorXd>(z, static_cast<Eigen::Index>(variables()));
    }
    if (o.progress) {
      char b[200];
      std::snprintf(b, sizeof b, "nlopt: level %d eval %4d  cost %.12g  |proj. grad| %.3e  %.2fs", level, index, g.cost,
                    pg, time_s);
      o.progress(b);
    }
    return g.cost;
  }

  /// What an evaluation threw (a progress that stops the solve, core/progress.hpp): NLopt is
  /// stopped and solveByShooting rethrows it, so nothing unwinds through NLopt's C frames.
  std::exception_ptr stopped_by;
  static double callback(unsigned, const double* z, double* grad, void* data) {
    auto* sp = static_cast<ShootingProblem*>(data);
    if (sp->stopped_by) return HUGE_VAL;  // stopping: NLopt may ask once more, nothing is evaluated
    try {
      return sp->evaluate(z, grad);
    } catch (...) {
      sp->stopped_by = std::current_exception();
      nlopt_force_stop(sp->opt);
      return HUGE_VAL;
    }
  }
};

struct NloptHandle {
  nlopt_opt p;
  ~NloptHandle() { nlopt_destroy(p); }
};

SolverStatus statusOf(nlopt_result r, std::string& message) {
  switch (r) {
    case NLOPT_SUCCESS:
      message = "NLopt: success";
      return SolverStatus::Converged;
    case NLOPT_STOPVAL_REACHED:
      message = "NLopt: stopval reached";
      return SolverStatus::Converged;
    case NLOPT_FTOL_REACHED:
      message = "NLopt: relative change of the cost below ftol_rel";
      return SolverStatus::Converged;
    case NLOPT_XTOL_REACHED:
      message = "NLopt: relative change of the nodes below xtol_rel";
      return SolverStatus::Converged;
    case NLOPT_MAXEVAL_REACHED:
      message = "NLopt: evaluation limit reached";
      return SolverStatus::MaxIterations;
    case NLOPT_MAXTIME_REACHED:
      message = "NLopt: time limit reached";
      return SolverStatus::MaxIterations;
    case NLOPT_ROUNDOFF_LIMITED:
      message = "NLopt: roundoff limited (the cost noise of the integrations was reached)";
      return SolverStatus::Converged;
    case NLOPT_FAILURE:
      message = "NLopt: generic failure (the line search found no decrease; the cost noise of the integrations?)";
      return SolverStatus::LineSearchFailed;
    default:
      message = std::string("NLopt failure: ") + nlopt_result_to_string(r);
      return SolverStatus::InvalidProblem;
  }
}

/// NLopt's stops that say the iterate no longer moves, rather than that it is optimal.
bool stalled(nlopt_result r) {
  return r == NLOPT_FTOL_REACHED || r == NLOPT_XTOL_REACHED || r == NLOPT_ROUNDOFF_LIMITED || r == NLOPT_FAILURE ||
         r == NLOPT_SUCCESS;
}

}  // namespace

std::vector<double> shootingNodeGrid(double T, double node_dt, double end_node_dt, double grading_ratio) {
  if (!(T > 0) || !(node_dt > 0) || !(end_node_dt > 0))
    throw std::invalid_argument("shootingNodeGrid: T, node_dt and end_node_dt must be positive");
  std::vector<double> graded;  // spacings from an end inwards, below node_dt
  double graded_length = 0.0;
  if (end_node_dt < node_dt) {
    if (!(grading_ratio > 1.0))
      throw std::invalid_argument("shootingNodeGrid: grading_ratio must be > 1 where end_node_dt < node_dt");
    // each refined end stops while the middle keeps at least one spacing of its size
    for (double h = end_node_dt; h < node_dt && 2.0 * (graded_length + h) + h <= T; h *= grading_ratio) {
      graded.push_back(h);
      graded_length += h;
    }
  }
  const double middle = T - 2.0 * graded_length;
  const int n = std::max(graded.empty() ? 2 : 1, static_cast<int>(std::ceil(middle / node_dt - 1e-9)));
  std::vector<double> t{0.0};
  for (double h : graded) t.push_back(t.back() + h);
  const double t_middle = t.back();
  for (int k = 1; k <= n; ++k) t.push_back(t_middle + middle * k / n);
  for (auto it = graded.rbegin(); it != graded.rend(); ++it) t.push_back(t.back() + *it);
  t.back() = T;
  return t;
}

namespace {

using StartCurve = std::function<void(double, Eigen::Ref<Eigen::VectorXd>)>;

/// One shooting solve (continuation levels included) from u = 0, or from `start` (the node
/// values at their times) if given; `used_feedback` says whether the LQR feedback was on.
template <DynamicsModel Model>
Solution<Model> shoot(const TrackingProblem<Model>& problem, const ShootingOptions& o, const StartCurve* start_curve,
                      bool& used_feedback) {
  constexpr int NU = Model::nu;
  used_feedback = false;
  const auto t_start = std::chrono::steady_clock::now();
  Solution<Model> sol;
  SolverSummary& sum = sol.summary;
  NloptDetails& det = sum.nlopt.emplace();
  sum.solver = o.algorithm == ShootingOptions::Algorithm::MMA ? "NLopt (MMA, shooting)" : "NLopt (L-BFGS, shooting)";
  if (!problem.model || !problem.reference || !(problem.T > 0) || !(o.node_dt > 0) || !(o.output_dt > 0) ||
      !(o.end_node_dt > 0) || o.continuation_levels < 0 || o.continuation_levels > 30 ||
      !(o.end_node_dt >= o.node_dt * std::ldexp(1.0, o.continuation_levels) || o.grading_ratio > 1.0) ||
      !(o.continuation_rtol > 0)) {
    sum.status = SolverStatus::InvalidProblem;
    sum.message =
        "the problem needs a model, a reference, T > 0, node_dt > 0, end_node_dt > 0, grading_ratio > 1 (where "
        "end_node_dt < node_dt 2^continuation_levels), continuation_levels in [0, 30], continuation_rtol > 0 and "
        "output_dt > 0";
    return sol;
  }
  if (problem.terminal_target) {
    sum.status = SolverStatus::InvalidProblem;
    sum.message = "the shooting back end has no terminal target other than x_d(T) (TrackingProblem::terminal_target)";
    return sol;
  }
  ShootingProblem<Model> sp(problem, o, sum);
  used_feedback = sp.use_feedback;
  // the first guess: the desired input u_d = 0 of the paper's problems, eqs. 14 and 17 (clamped to the bounds)
  Eigen::MatrixXd nodes;
  nlopt_result r = NLOPT_FAILURE;
  std::string levels;  // "level: evaluations" of each solve, for the message
  for (int l = o.continuation_levels; l >= 0; --l) {
    const double dt = o.node_dt * std::ldexp(1.0, l);
    std::vector<double> times = shootingNodeGrid(problem.T, dt, o.end_node_dt, o.grading_ratio);
    if (l > 0 && times.size() < 4) continue;  // too coarse to be a level of its own
    const int remaining = o.max_evaluations - static_cast<int>(det.costs.size());
    if (remaining < 1) break;
    Eigen::MatrixXd start = Eigen::MatrixXd::Zero(NU, static_cast<Eigen::Index>(times.size()));
    if (nodes.size() == 0 && start_curve) {
      Eigen::VectorXd u(NU);
      for (std::size_t k = 0; k < times.size(); ++k) {
        (*start_curve)(times[k], u);
        start.col(static_cast<Eigen::Index>(k)) = u;
      }
    } else if (nodes.size() > 0) {  // the previous level's input at the new nodes
      Eigen::VectorXd x(Model::nx), u(NU);
      x.setZero();
      for (std::size_t k = 0; k < times.size(); ++k) {
        sp.input->evaluate(times[k], x, u);
        start.col(static_cast<Eigen::Index>(k)) = u;
      }
    }
    AdjointOptions a = o.adjoint;
    if (l > 0 && o.continuation_rtol > a.rtol) {
      a.atol *= o.continuation_rtol / a.rtol;
      a.rtol = o.continuation_rtol;
    }
    sp.setLevel(l, std::move(times), start, a);
    const std::size_t n = sp.variables();
    std::vector<double> lo(n), hi(n);
    for (std::size_t i = 0; i < n; ++i) {
      lo[i] = sp.lowerBound(i);
      hi[i] = sp.upperBound(i);
    }
    std::vector<double> z = sp.variablesOf(start);
    const std::size_t before = det.costs.size();
    // L-BFGS runs until the cost falls below rescale_factor x the cost its integration
    // tolerances were set for, then restarts there with the tolerances of the new cost
    for (;;) {
      sp.setNodes(z.data());
      try {  // the cost's nominal magnitude for the quadrature tolerance: the cost of the start
        const CostGradient g0 = evaluateCost(sp.dynamics(), sp.penalized(), *sp.input, problem.x0, sp.adjoint);
        if (std::abs(g0.cost) > 0) sp.adjoint.cost_scale = std::abs(g0.cost);
      } catch (const IntegrationError& e) {
        sum.status = SolverStatus::IntegratorFailed;
        sum.message = e.what();
        return sol;
      }
      const int remaining = o.max_evaluations - static_cast<int>(det.costs.size());
      if (remaining < 1 || (sp.use_feedback && static_cast<int>(det.costs.size()) >= o.feedback_max_evaluations)) {
        r = NLOPT_MAXEVAL_REACHED;
        break;
      }
      NloptHandle h{nlopt_create(o.algorithm == ShootingOptions::Algorithm::MMA ? NLOPT_LD_MMA : NLOPT_LD_LBFGS,
                                 static_cast<unsigned>(n))};
      sp.opt = h.p;
      nlopt_set_lower_bounds(h.p, lo.data());
      nlopt_set_upper_bounds(h.p, hi.data());
      nlopt_set_min_objective(h.p, &ShootingProblem<Model>::callback, &sp);
      nlopt_set_ftol_rel(h.p, l > 0 ? o.continuation_relative_tolerance : o.relative_tolerance);
      int cap = remaining;  // the closed-loop phase stops after feedback_max_evaluations
      if (sp.use_feedback) cap = std::min(cap, o.feedback_max_evaluations - static_cast<int>(det.costs.size()));
      nlopt_set_maxeval(h.p, cap);
      nlopt_set_vector_storage(h.p, static_cast<unsigned>(o.lbfgs_memory));
      if (o.rescale_factor > 0) nlopt_set_stopval(h.p, o.rescale_factor * sp.adjoint.cost_scale);
      double fmin = 0.0;
      r = nlopt_optimize(h.p, z.data(), &fmin);
      if (sp.stopped_by) std::rethrow_exception(sp.stopped_by);
      if (r != NLOPT_STOPVAL_REACHED || sp.integrator_failed || sp.best_z.size() != static_cast<Eigen::Index>(n)) break;
      z.assign(sp.best_z.data(), sp.best_z.data() + n);
      ++sp.restarts;
    }
    char b[80];
    std::snprintf(b, sizeof b, "%s%zu nodes (%.4g ms): %zu", levels.empty() ? "" : ", ", sp.grid.size(), 1e3 * dt,
                  det.costs.size() - before);
    levels += b;
    if (sp.integrator_failed || sp.best_z.size() != static_cast<Eigen::Index>(n)) break;
    sp.setNodes(sp.best_z.data());  // the level's best point: the next level's start
    nodes = sp.input->nodes();
    if (l > 0 && r == NLOPT_MAXEVAL_REACHED) break;  // no budget left for the finer levels
  }
  sum.status = statusOf(r, sum.message);
  if (sp.integrator_failed) {
    sum.status = SolverStatus::IntegratorFailed;
    sum.message = sp.error;
  }
  if (!det.costs.empty()) det.initial_cost = det.costs.front();
  sum.evaluations = static_cast<int>(det.costs.size()) + sp.failed;
  if (sp.best_z.size() == static_cast<Eigen::Index>(sp.variables())) {
    sp.setNodes(sp.best_z.data());
    det.projected_gradient = sp.best_pg;
    if (sp.level == 0 && stalled(r) && !sp.integrator_failed) {
      if (sp.best_pg <= o.accuracy_floor * std::abs(sp.best)) {
        sum.status = SolverStatus::Converged;
        sum.message += "; projected gradient below accuracy_floor |J|";
      } else {
        sum.status = SolverStatus::LineSearchFailed;
        sum.message += "; projected gradient above accuracy_floor |J|";
      }
    } else if (sp.level > 0 && !sp.integrator_failed) {
      sum.status = SolverStatus::MaxIterations;
      sum.message += "; stopped on a coarse continuation level";
    }
    const std::vector<double>& g = sp.grid;
    double hmin = HUGE_VAL, hmax = 0.0;
    for (std::size_t k = 1; k < g.size(); ++k) {
      hmin = std::min(hmin, g[k] - g[k - 1]);
      hmax = std::max(hmax, g[k] - g[k - 1]);
    }
    char b[160];
    std::snprintf(b, sizeof b, "; %zu nodes, spacing %.4g-%.4g ms; evaluations per level: ", g.size(), 1e3 * hmin,
                  1e3 * hmax);
    sum.message += b + levels;
    std::snprintf(b, sizeof b, "; %d restarts with rescaled tolerances; %d trial points where CVODES failed",
                  sp.restarts, sp.failed);
    sum.message += b;
    sum.message += "; " + sp.feedback_note;
    try {
      sum.objective = evaluateCost(sp.dynamics(), sp.objective(), *sp.input, problem.x0, sp.adjoint).cost;
      SimulationOptions so;
      so.integrator.rtol = sp.adjoint.rtol;
      so.integrator.atol = sp.adjoint.atol;
      FeedbackLaw closed_law(*sp.input, sp.fb);
      InputLaw& law = sp.use_feedback ? static_cast<InputLaw&>(closed_law) : *sp.input;
      const SimulationResult sim = simulate(*problem.model, law, problem.x0, 0.0, problem.T, so);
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
        law.evaluate(t, xv, uv);
        sol.t.push_back(t);
        sol.x.push_back(xv);
        sol.u.push_back(uv);
        sol.x_desired.push_back(xd);
        sol.u_desired.push_back(ud);
      }
      checkBoundsOf(problem, sol, o.active_threshold, o.violation_tolerance);
    } catch (const IntegrationError& e) {
      sum.status = SolverStatus::IntegratorFailed;
      sum.message = e.what();
    }
  }
  sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sol;
}

/// Whether a bound on the input alone is within `threshold` (normalised slack) of active
/// anywhere on the solution's grid.
template <DynamicsModel Model>
bool inputBoundActive(const TrackingProblem<Model>& problem, const Solution<Model>& sol, double threshold) {
  constexpr int NX = Model::nx, NU = Model::nu;
  for (const auto& c : problem.constraints) {
    if (c.a.template head<NX>().cwiseAbs().maxCoeff() > 0.0) continue;
    for (const auto& u : sol.u)
      if ((c.b - c.a.template tail<NU>().dot(u)) / c.scale < threshold) return true;
  }
  return false;
}

}  // namespace

template <DynamicsModel Model>
Solution<Model> solveByShooting(const TrackingProblem<Model>& problem, const ShootingOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  bool feedback = false;
  Solution<Model> closed = shoot(problem, o, nullptr, feedback);
  const int used = static_cast<int>(closed.summary.nlopt->costs.size());
  const bool bound = !closed.u.empty() && inputBoundActive(problem, closed, o.active_threshold);
  if (!feedback || closed.u.empty() || closed.summary.status == SolverStatus::IntegratorFailed ||
      (closed.summary.converged() && !bound) || used >= o.max_evaluations)
    return closed;
  // An input bound is active (the penalty on u only approximates it, and slows L-BFGS down
  // where it acts), or the closed loop did not converge within feedback_max_evaluations:
  // the solve goes on open loop, the bounds on the nodes, from the closed-loop input.
  ShootingOptions open = o;
  open.feedback = ShootingOptions::Feedback::None;
  open.continuation_levels = 0;
  open.max_evaluations = o.max_evaluations - used;
  const std::vector<double>& ts = closed.t;
  const StartCurve start = [&closed, &ts](double t, Eigen::Ref<Eigen::VectorXd> u) {
    const auto it = std::upper_bound(ts.begin(), ts.end(), t);
    const std::size_t j =
        std::min<std::size_t>(it == ts.begin() ? 0 : static_cast<std::size_t>(it - ts.begin()) - 1, ts.size() - 2);
    const double s = std::clamp((t - ts[j]) / (ts[j + 1] - ts[j]), 0.0, 1.0);
    u = (1 - s) * closed.u[j] + s * closed.u[j + 1];
  };
  Solution<Model> sol = shoot(problem, open, &start, feedback);
  SolverSummary& sum = sol.summary;
  const SolverSummary& first = closed.summary;
  NloptDetails& det = *sum.nlopt;
  const NloptDetails& det1 = *first.nlopt;
  std::vector<double> costs = det1.costs;
  costs.insert(costs.end(), det.costs.begin(), det.costs.end());
  det.costs = std::move(costs);
  det.initial_cost = det1.initial_cost;
  det.gradient_evaluations += det1.gradient_evaluations;
  det.forward_stats += det1.forward_stats;
  det.backward_stats += det1.backward_stats;
  sum.evaluations += first.evaluations;
  sum.message = "LQR-prestabilised: " + std::to_string(used) + " evaluations (" + std::string(toString(first.status)) +
                (bound ? "; an input bound active" : "") +
                "), then open loop with the bounds on the nodes: " + sum.message;
  sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sol;
}

template Solution<ShaketableModel<double>> solveByShooting<ShaketableModel<double>>(
    const TrackingProblem<ShaketableModel<double>>&, const ShootingOptions&);
template Solution<HybridPressureModel<double>> solveByShooting<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const ShootingOptions&);
#define SHAKETRAJ_INSTANTIATE_SHOOTING_SPECIMEN(N)                                   \
  template Solution<SpecimenTableModel<ShaketableModel<double>, N>> solveByShooting( \
      const TrackingProblem<SpecimenTableModel<ShaketableModel<double>, N>>&, const ShootingOptions&);
SHAKETRAJ_FOR_EACH_SPECIMEN_MODES(SHAKETRAJ_INSTANTIATE_SHOOTING_SPECIMEN)
#undef SHAKETRAJ_INSTANTIATE_SHOOTING_SPECIMEN

}  // namespace shaketraj
