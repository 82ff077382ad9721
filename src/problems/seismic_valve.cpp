// GCC 12 reports -Warray-bounds inside Eigen's vectorised LDLT solve of a 1x1 matrix with a
// five-column right-hand side (the continuous back end's B R^-1 B' for the five states), in
// its inlined unaligned SSE loads of a row that is five doubles long: a false positive, off
// for this file (before any include, where the warning's location lies).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include "shaketraj/problems/seismic_valve.hpp"

#include <stdexcept>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
// The definition of solvePronto: this file compiles it for the valve model.
#include "shaketraj/solvers/pronto_solve.hpp"

namespace shaketraj {

using ValveModel = ShaketableValveModel<double>;
using TableModel = ShaketableModel<double>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;
using Vector5d = Eigen::Matrix<double, 5, 1>;

Matrix5d valveTerminalWeight(const TableParams& p, const Eigen::Matrix4d& Q, double R) {
  if (!(p.valve_tau > 0.0)) throw std::invalid_argument("valveTerminalWeight: the table has no spool lag");
  if (!(R > 0.0)) throw std::invalid_argument("valveTerminalWeight: R must be positive");
  const TableLinearization L = linearizeAtMidStroke(p);
  Matrix5d A = Matrix5d::Zero();
  A.topLeftCorner<4, 4>() = L.A;
  A.block<4, 1>(0, 4) = L.B;
  A(4, 4) = -1.0 / p.valve_tau;
  Vector5d B = Vector5d::Zero();
  B(4) = 1.0 / p.valve_tau;
  Matrix5d Q5 = Matrix5d::Zero();
  Q5.topLeftCorner<4, 4>() = Q;
  // On the scaled system (states over their scales, the command over u_max), as
  // areTerminalWeight does for the table: the SI Hamiltonian spans too many decades.
  Vector5d d;
  d << tableStateScale(p), p.u_max;
  const double su = p.u_max;
  const Eigen::MatrixXd As = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
  const Eigen::MatrixXd Bs = d.cwiseInverse().asDiagonal() * B * su;
  const Eigen::MatrixXd Qs = d.asDiagonal() * Q5 * d.asDiagonal();
  const Eigen::MatrixXd Rs = Eigen::MatrixXd::Constant(1, 1, R * su * su);
  const Eigen::MatrixXd Ps = solveContinuousAre(As, Bs, Qs, Rs);
  const Matrix5d P = d.cwiseInverse().asDiagonal() * Ps * d.cwiseInverse().asDiagonal();
  return 0.5 * (P + P.transpose());
}

TrackingProblem<ValveModel> liftToValveModel(const TrackingProblem<TableModel>& tp, const ValveModel& model,
                                             const Matrix5d& P1, double spool0) {
  TrackingProblem<ValveModel> pr;
  pr.model = &model;
  pr.T = tp.T;
  pr.Q.setZero();
  pr.Q.topLeftCorner<4, 4>() = tp.Q;
  pr.R = tp.R;
  pr.P1 = P1;
  pr.x0 << tp.x0, spool0;
  if (tp.terminal_target) {
    Vector5d target;
    target << *tp.terminal_target, 0.0;
    pr.terminal_target = target;
  }
  pr.reference = [ref = tp.reference](double t, Vector5d& xd, Eigen::Matrix<double, 1, 1>& ud) {
    Eigen::Vector4d x4;
    Eigen::Matrix<double, 1, 1> u4;
    ref(t, x4, u4);
    xd << x4, u4(0);
    ud = u4;
  };
  for (const LinearConstraint<4, 1>& c : tp.constraints) {
    // y = (x, v, dP, sP, u) of the table problem; the lifted one has (x, v, dP, sP, u, u_cmd):
    // a bound on the table's input bounds the command.
    LinearConstraint<5, 1> l;
    l.a.head<4>() = c.a.head<4>();
    l.a(4) = 0.0;
    l.a(5) = c.a(4);
    l.b = c.b;
    l.scale = c.scale;
    l.name = c.name;  // the spool bound keeps its name (kSeismicBoundSpool): it bounds the spool's drive
    pr.constraints.push_back(l);
  }
  return pr;
}

Matrix5d liftedTerminalWeight(const SeismicProblemSpec& spec) {
  if (spec.P1_valve) return *spec.P1_valve;
  Matrix5d P = Matrix5d::Zero();
  P.topLeftCorner<4, 4>() = spec.P1;
  return P;
}

Solution<ValveModel> solveValveProblem(const TrackingProblem<ValveModel>& problem, const ProntoSolverOptions& options,
                                       const Solution<ValveModel>* warm_start) {
  return solvePronto(problem, options, warm_start);
}

Solution<TableModel> tableView(const Solution<ValveModel>& s, std::vector<double>& command) {
  Solution<TableModel> out;
  out.t = s.t;
  out.summary = s.summary;
  const std::size_t n = s.t.size();
  out.x.resize(n);
  out.u.resize(n);
  out.x_desired.resize(n);
  out.u_desired.resize(n);
  command.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.x[i] = s.x[i].head<4>();
    out.u[i](0) = s.x[i](4);
    out.x_desired[i] = s.x_desired[i].head<4>();
    out.u_desired[i](0) = s.x_desired[i](4);
    command[i] = s.u[i](0);
  }
  return out;
}

Solution<ValveModel> valveView(const Solution<TableModel>& s, const std::vector<double>& command) {
  const std::size_t n = s.t.size();
  if (s.x.size() != n || s.u.size() != n || command.size() != n || s.x_desired.size() != n || s.u_desired.size() != n)
    throw std::invalid_argument("valveView: the trajectory and the command need the same grid");
  Solution<ValveModel> out;
  out.t = s.t;
  out.summary = s.summary;
  out.x.resize(n);
  out.u.resize(n);
  out.x_desired.resize(n);
  out.u_desired.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.x[i] << s.x[i], s.u[i](0);
    out.u[i](0) = command[i];
    out.x_desired[i] << s.x_desired[i], s.u_desired[i](0);
    out.u_desired[i] = s.u_desired[i];
  }
  return out;
}

}  // namespace shaketraj
