#include "shaketraj/problems/hybrid.hpp"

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

namespace {

// The periodic optimum from the Newton fixed point (or, when that failed, from the
// configured start), compared with that fixed point.
PeriodicRun solveOptimum(const HybridPeriodicProblem& hp, const PeriodicSolveOptions& c,
                         const std::function<void(const std::string&)>& progress) {
  PeriodicRun run;
  run.method = PeriodicMethod::Optimum;
  const auto pr = hp.problem(c.initial);
  FixedPointOptions fo = c.fixed_point;
  fo.method = FixedPointMethod::Newton;
  fo.progress = progress;
  const auto fp = solvePeriodicFixedPoint(pr, fo);
  PeriodicFixedPointComparison& cmp = run.fixed_point;
  cmp.available = true;
  cmp.status = toString(fp.summary.status);
  cmp.x0 = fp.x0;
  cmp.objective = fp.solution.summary.objective;
  if (!fp.solution.x.empty())
    cmp.running_objective = cmp.objective - terminalCost(pr, HybridPeriodicProblem::Model::State(fp.solution.x.back()));
  cmp.iterations = static_cast<int>(fp.summary.iterations.size());
  cmp.residual = fp.summary.residual;
  cmp.time_s = fp.summary.time_s;
  PeriodicOptimumOptions oo = c.optimum;
  oo.pronto = c.fixed_point.pronto;
  oo.progress = progress;
  const auto opt = solvePeriodicOptimum(hp.problem(cmp.converged() ? fp.x0 : c.initial), oo);
  run.status = toString(opt.summary.status);
  run.message = opt.summary.message;
  run.x0 = opt.x0;
  run.first = fp.first;
  run.periodic = opt.solution;
  run.objective = opt.summary.objective;
  run.iterations = static_cast<int>(opt.summary.iterations.size());
  for (const auto& it : opt.summary.iterations) {
    run.residuals.push_back(it.periodicity);
    run.stationarity.push_back(it.stationarity);
    run.starts.push_back(it.x0);
  }
  run.contraction = std::numeric_limits<double>::quiet_NaN();
  run.time_s = opt.summary.time_s;
  return run;
}

}  // namespace

PeriodicRun solvePeriodic(const HybridPeriodicProblem& hp, const PeriodicSolveOptions& c,
                          const std::function<void(const std::string&)>& progress) {
  if (c.method == PeriodicMethod::Optimum) return solveOptimum(hp, c, progress);
  PeriodicRun run;
  run.method = c.method;
  const auto pr = hp.problem(c.initial);
  FixedPointOptions o = c.fixed_point;
  o.method = c.method == PeriodicMethod::Picard ? FixedPointMethod::Picard : FixedPointMethod::Newton;
  o.progress = progress;
  const auto r = solvePeriodicFixedPoint(pr, o);
  run.status = toString(r.summary.status);
  run.message = r.summary.message;
  run.x0 = r.x0;
  run.first = r.first;
  run.periodic = r.solution;
  run.objective = r.solution.summary.objective;
  run.iterations = static_cast<int>(r.summary.iterations.size());
  for (const auto& it : r.summary.iterations) {
    run.residuals.push_back(it.residual);
    run.starts.push_back(it.x0);
  }
  run.contraction = r.summary.contractionEstimate();
  run.time_s = r.summary.time_s;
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
  pt.status = run.status;
  pt.x0 = run.x0;
  for (std::size_t i = 0; i < run.periodic.x.size(); ++i) {
    pt.max_abs_u = std::max(pt.max_abs_u, std::abs(run.periodic.u[i](0)));
    pt.max_abs_dP = std::max(pt.max_abs_dP, std::abs(run.periodic.x[i](0)));
    pt.max_abs_dP_desired = std::max(pt.max_abs_dP_desired, std::abs(run.periodic.x_desired[i](0)));
  }
  pt.iterations = run.iterations;
  pt.time_s = run.time_s;
  return pt;
}

}  // namespace shaketraj
