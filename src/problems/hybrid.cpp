#include "shaketraj/problems/hybrid.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/orifice_flow.hpp"

namespace shaketraj {

Eigen::Matrix2d hybridAreTerminalWeight(const TableParams& table, const Eigen::Matrix2d& Q, double R) {
  if (!(R > 0)) throw std::invalid_argument("hybridAreTerminalWeight: R must be positive");
  const ShaketableModel<double> m(table);
  ShaketableModel<double>::Data d;
  m.calcDiff(d, Eigen::Vector4d::Zero(), Eigen::Matrix<double, 1, 1>::Zero(), 0.0);
  const Eigen::Vector2d D = m.stateScale().tail<2>();
  const double su = m.inputScale()(0);
  const Eigen::Matrix2d Dm = D.asDiagonal(), Dinv = D.cwiseInverse().asDiagonal();
  const Eigen::Matrix2d As = Dinv * d.Fx.bottomRightCorner<2, 2>() * Dm;
  const Eigen::Vector2d Bs = Dinv * d.Fu.tail<2>() * su;
  const Eigen::MatrixXd Ps = solveContinuousAre(As, Bs, Dm * Q * Dm, Eigen::MatrixXd::Constant(1, 1, R * su * su));
  const Eigen::Matrix2d P = Dinv * Ps * Dinv;
  return 0.5 * (P + P.transpose());
}

HybridPeriodicProblem::HybridPeriodicProblem(const HybridProblemSpec& spec)
    : spec_(spec),
      motion_(spec.table, spec.building, spec.excitation),
      model_(spec.table, motion_),
      P1_(spec.P1 ? *spec.P1 : hybridAreTerminalWeight(spec.table, spec.Q, spec.R)) {}

TrackingProblem<HybridPeriodicProblem::Model> HybridPeriodicProblem::problem(const Eigen::Vector2d& x0) const {
  TrackingProblem<Model> pr;
  pr.model = &model_;
  pr.T = period();
  pr.Q = spec_.Q;
  pr.R(0, 0) = spec_.R;
  pr.P1 = P1_;
  pr.x0 = x0;
  const HybridDesiredMotion motion = motion_;
  pr.reference = [motion](double t, Model::State& xd, Model::Input& ud) {
    xd << motion(t).dP, 0.0;
    ud.setZero();
  };
  pr.addBounds(2, -spec_.u_max, spec_.u_max, "spool u");
  if (spec_.pressure_bounds) {
    // P1 = (Ps + Pr + dP + sP)/2 and P2 = (Ps + Pr - dP + sP)/2 in [Pr, Ps]:
    // |dP + sP| <= Ps - Pr and |sP - dP| <= Ps - Pr.
    const double span = spec_.table.Ps - spec_.table.Pr;
    LinearConstraint<2, 1> c;
    c.scale = span;
    const double coef[4][2] = {{1, 1}, {-1, -1}, {-1, 1}, {1, -1}};
    const char* names[4] = {"P1 <= Ps", "P1 >= Pr", "P2 <= Ps", "P2 >= Pr"};
    for (int j = 0; j < 4; ++j) {
      c.a.setZero();
      c.a(0) = coef[j][0];
      c.a(1) = coef[j][1];
      c.b = span;
      c.name = names[j];
      pr.constraints.push_back(c);
    }
  }
  return pr;
}

const char* toString(PeriodicMethod m) {
  switch (m) {
    case PeriodicMethod::Picard:
      return "picard";
    case PeriodicMethod::Newton:
      return "newton";
    case PeriodicMethod::Optimum:
      return "optimum";
  }
  return "unknown";
}

std::optional<PeriodicMethod> periodicMethodFromString(const std::string& name) {
  if (name == "picard") return PeriodicMethod::Picard;
  if (name == "newton") return PeriodicMethod::Newton;
  if (name == "optimum") return PeriodicMethod::Optimum;
  return std::nullopt;
}

const char* toString(PeriodicStatus s) {
  switch (s) {
    case PeriodicStatus::Converged:
      return "converged";
    case PeriodicStatus::MaxIterations:
      return "max_iterations";
    case PeriodicStatus::SolverFailed:
      return "solver_failed";
    case PeriodicStatus::SensitivityFailed:
      return "sensitivity_failed";
    case PeriodicStatus::SingularJacobian:
      return "singular_jacobian";
    case PeriodicStatus::InvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

PeriodicStatus periodicStatus(FixedPointStatus s) {
  switch (s) {
    case FixedPointStatus::Converged:
      return PeriodicStatus::Converged;
    case FixedPointStatus::MaxIterations:
      return PeriodicStatus::MaxIterations;
    case FixedPointStatus::SolverFailed:
      return PeriodicStatus::SolverFailed;
    case FixedPointStatus::SensitivityFailed:
      return PeriodicStatus::SensitivityFailed;
    case FixedPointStatus::SingularJacobian:
      return PeriodicStatus::SingularJacobian;
  }
  return PeriodicStatus::InvalidProblem;
}

PeriodicStatus periodicStatus(PeriodicOptimumStatus s) {
  switch (s) {
    case PeriodicOptimumStatus::Converged:
      return PeriodicStatus::Converged;
    case PeriodicOptimumStatus::MaxIterations:
      return PeriodicStatus::MaxIterations;
    case PeriodicOptimumStatus::SolverFailed:
      return PeriodicStatus::SolverFailed;
    case PeriodicOptimumStatus::LinearisationFailed:
      return PeriodicStatus::SensitivityFailed;
    case PeriodicOptimumStatus::SingularJacobian:
      return PeriodicStatus::SingularJacobian;
    case PeriodicOptimumStatus::InvalidProblem:
      return PeriodicStatus::InvalidProblem;
  }
  return PeriodicStatus::InvalidProblem;
}

namespace {

using HybridSolution = Solution<HybridPeriodicProblem::Model>;

// The running cost of `sol`, a period of `pr`: its objective without the terminal term.
double runningCost(const TrackingProblem<HybridPeriodicProblem::Model>& pr, const HybridSolution& sol) {
  if (sol.x.empty()) return sol.summary.objective;
  return sol.summary.objective - terminalCost(pr, HybridPeriodicProblem::Model::State(sol.x.back()));
}

// The fixed point of pi from options.initial by `method`, as a PeriodicFixedPoint.
PeriodicFixedPoint fixedPoint(const HybridPeriodicProblem& hp, const PeriodicSolveOptions& c, FixedPointMethod method,
                              FixedPointResult<HybridPeriodicProblem::Model>& r) {
  const auto pr = hp.problem(c.initial);
  FixedPointOptions o;
  static_cast<FixedPointSettings&>(o) = c.fixed_point;
  o.method = method;
  o.pronto = c.pronto;
  o.progress = c.progress;
  r = solvePeriodicFixedPoint(pr, o);
  PeriodicFixedPoint f;
  f.summary = r.summary;
  f.x0 = r.x0;
  f.objective = r.solution.summary.objective;
  f.running_cost = runningCost(pr, r.solution);
  f.contraction = r.summary.contractionEstimate();
  return f;
}

// The periodic optimum from the Newton fixed point (or, when that failed, from the
// configured start), compared with that fixed point.
PeriodicRun solveOptimum(const HybridPeriodicProblem& hp, const PeriodicSolveOptions& c) {
  const auto t0 = std::chrono::steady_clock::now();
  PeriodicRun run;
  run.method = PeriodicMethod::Optimum;
  FixedPointResult<HybridPeriodicProblem::Model> fp;
  const PeriodicFixedPoint& f = run.fixed_point.emplace(fixedPoint(hp, c, FixedPointMethod::Newton, fp));
  PeriodicOptimumOptions oo;
  static_cast<PeriodicOptimumSettings&>(oo) = c.optimum;
  oo.pronto = c.pronto;
  oo.progress = c.progress;
  const auto pr = hp.problem(f.summary.converged() ? f.x0 : Eigen::Vector2d(c.initial));
  const auto opt = solvePeriodicOptimum(pr, oo);
  PeriodicOptimum& o = run.optimum.emplace();
  o.summary = opt.summary;
  o.target = opt.target;
  run.status = periodicStatus(opt.summary.status);
  run.message = opt.summary.message;
  run.x0 = opt.x0;
  run.first = fp.first;
  run.periodic = opt.solution;
  run.running_cost = opt.summary.objective;
  run.periodicity = opt.summary.periodicity;
  run.pronto_solves = static_cast<int>(f.summary.iterations.size() + opt.summary.iterations.size());
  run.pronto_iterations = f.summary.pronto_iterations + opt.summary.pronto_iterations;
  run.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

}  // namespace

PeriodicRun solvePeriodic(const HybridPeriodicProblem& hp, const PeriodicSolveOptions& c) {
  if (c.method == PeriodicMethod::Optimum) return solveOptimum(hp, c);
  const auto t0 = std::chrono::steady_clock::now();
  PeriodicRun run;
  run.method = c.method;
  FixedPointResult<HybridPeriodicProblem::Model> r;
  const PeriodicFixedPoint& f = run.fixed_point.emplace(
      fixedPoint(hp, c, c.method == PeriodicMethod::Picard ? FixedPointMethod::Picard : FixedPointMethod::Newton, r));
  run.status = periodicStatus(f.summary.status);
  run.message = f.summary.message;
  run.x0 = r.x0;
  run.first = r.first;
  run.periodic = r.solution;
  run.running_cost = f.running_cost;
  run.periodicity = f.summary.residual;
  run.pronto_solves = static_cast<int>(f.summary.iterations.size());
  run.pronto_iterations = f.summary.pronto_iterations;
  run.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

ValveFlowDemand hybridFlowDemand(const HybridProblemSpec& spec) {
  const TableParams& p = spec.table;
  const HybridDesiredMotion motion(p, spec.building, spec.excitation);
  const double X1 = std::abs(motion.floor1Amplitude()), Omega = spec.excitation.Omega;
  const double range = p.Ps - p.Pr;
  ValveFlowDemand d;
  d.peak_velocity = Omega * X1;
  const OrificeFlow q(p.orifice);
  d.valve_velocity = (q(range, spec.u_max) + p.Kl * range) / p.Ap;
  d.buffer = p.Ap * (p.x0 + X1) * range / p.kappa;
  if (d.peak_velocity > d.valve_velocity) {
    // Ap (V sin(theta) - v_valve) over the stretch of the half period where it is positive
    const double th = std::asin(d.valve_velocity / d.peak_velocity);
    d.shortfall =
        p.Ap / Omega * (2.0 * d.peak_velocity * std::cos(th) - d.valve_velocity * (std::numbers::pi - 2.0 * th));
  }
  return d;
}

std::string ValveFlowDemand::report() const {
  char b[320];
  std::snprintf(b, sizeof b,
                "the desired table velocity peaks at %.3g m/s, the valve's largest inflow moves the table at %.3g "
                "m/s: a shortfall of %.3g m^3 per half period against the %.3g m^3 the oil's compressibility "
                "buffers%s",
                peak_velocity, valve_velocity, shortfall, buffer,
                exceeded() ? " (no drive within u_max keeps the chamber pressures in range)" : "");
  return b;
}

PeriodicSweepPoint solvePeriodicAt(const HybridProblemSpec& spec, double frequency_hz,
                                   const PeriodicSolveOptions& options) {
  PeriodicSweepPoint pt;
  pt.frequency_hz = frequency_hz;
  HybridProblemSpec s = spec;
  s.excitation.Omega = 2.0 * std::numbers::pi * frequency_hz;
  const HybridDesiredMotion motion(s.table, s.building, s.excitation);
  pt.table_amplitude = std::abs(motion.floor1Amplitude());
  pt.within_stroke = pt.table_amplitude < s.table.x0;
  if (!pt.within_stroke) {
    pt.status = "stroke";
    return pt;
  }
  if (s.pressure_bounds && hybridFlowDemand(s).exceeded()) {
    pt.status = "flow";
    return pt;
  }
  const HybridPeriodicProblem hp(s);
  const PeriodicRun run = solvePeriodic(hp, options);
  pt.status = toString(run.status);
  pt.x0 = run.x0;
  for (std::size_t i = 0; i < run.periodic.x.size(); ++i) {
    pt.max_abs_u = std::max(pt.max_abs_u, std::abs(run.periodic.u[i](0)));
    pt.max_abs_dP = std::max(pt.max_abs_dP, std::abs(run.periodic.x[i](0)));
    pt.max_abs_dP_desired = std::max(pt.max_abs_dP_desired, std::abs(run.periodic.x_desired[i](0)));
  }
  pt.pronto_solves = run.pronto_solves;
  pt.time_s = run.time_s;
  return pt;
}

}  // namespace shaketraj
