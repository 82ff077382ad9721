#pragma once
/// \file seismic_specimen.hpp
/// Example I (paper eq. 14; docs/problems.md, "Example I with a specimen") on a table that
/// carries a flexible specimen (SpecimenTableModel, models/table_specimen.hpp), with or
/// without the spool lag. The states are the table's (x, v, dP, sP[, u]) and each mode's
/// (y_i, z_i); the desired ones are consistent with the record:
///
///   x_d, v_d, a_c        the consistent motion (eq. 13), as for the bare table;
///   y_i,d, z_i,d         each mode driven by a_c, exactly (SpecimenMotion);
///   dP_d                 from the platen's force balance, (Mt a_c - F_d) / Ap, with
///                        F_d = sum_i k_i y_i,d + c_i z_i,d the specimen's force;
///   sP_d = 0, u_d = 0.
///
/// The weights are the table's, with one meaning: Q weighs (x, v, p_a, sP) with
/// p_a = Mt a / Ap = dP + F / Ap, the force that accelerates the platen in pressure units, so
/// its dP entry weighs the table acceleration's error exactly as it weighs dP on the bare
/// table; the same entry, times base_shear_weight (1), weighs the error of the specimen's force
/// on the platen, p_F = F / Ap: the two forces the actuator's dP = p_a - p_F is made of.
/// On the model's states Q_full = T' Q T + w Q_dP g' g (T the map to (x, v, p_a, sP), g the
/// map to p_F: specimenStateWeight); the modes are not weighted otherwise. R weighs the drive.
/// P1: the given 4x4 one mapped by T, or the stabilising ARE solution of the whole mid-stroke
/// linearisation with Q_full and R (specimenTerminalWeight). Bounds as eq. 14: the drive, the
/// stroke and both chamber pressures.

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/table_params.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/signal/specimen_motion.hpp"

namespace shaketraj {

/// T of the file comment for the table `p` with its specimen: the 4 x n map from the model's
/// states (the spool, with a lag, and the modes included) to (x, v, Mt a / Ap, sP).
Eigen::MatrixXd specimenWeightMap(const TableParams& p);

/// Q_full of the file comment for the table `p` with its specimen: T' Q T plus
/// base_shear_weight Q(2, 2) g' g, g the map from the model's states to F / Ap.
Eigen::MatrixXd specimenStateWeight(const TableParams& p, const Eigen::Matrix4d& Q, double base_shear_weight = 1.0);

/// P1 of the specimen problem: the stabilising solution of the ARE of the whole mid-stroke
/// linearisation (linearizeTestSystem) with specimenStateWeight's Q_full and R, on the model's
/// states. Throws std::invalid_argument unless R > 0 and the ARE has a stabilising solution.
Eigen::MatrixXd specimenTerminalWeight(const TableParams& p, const Eigen::Matrix4d& Q, double R,
                                       double base_shear_weight = 1.0);

/// The terminal weight of the specimen problem for `spec`: spec.P1_specimen, or spec.P1 mapped
/// by specimenWeightMap (T' P1 T).
Eigen::MatrixXd specimenProblemTerminalWeight(const SeismicProblemSpec& spec);

/// The problem of the file comment on `model` (a SpecimenTableModel of spec's table) from the
/// bare table's problem `tp` (seismicProblem's, or one with its reference shifted, as the
/// drive iteration's correctedProblem): the table's desired (x, v, sP) and its desired dP less
/// the desired modes' force, dP_tp - F_d / Ap (for seismicProblem's dP_tp = Mt a_c / Ap, the
/// force balance); each mode's desired (y, z) from `motion` at problem time t (record time
/// t_begin + t); the spool, with a lag, desired 0 and starting at `spool0`; Q as the file
/// comment says (specimenStateWeight), P1 given over the model's states; the bounds of tp on
/// the same states,
/// its input bound on the drive. `model`, `motion` and what tp.reference refers to must
/// outlive it.
template <class M>
TrackingProblem<M> liftToSpecimenModel(const TrackingProblem<ShaketableModel<double>>& tp, const M& model,
                                       const SpecimenMotion& motion, double t_begin, const Eigen::MatrixXd& P1,
                                       double base_shear_weight = 1.0, double spool0 = 0.0) {
  constexpr int NX = M::nx, NB = M::nb, N = M::modes;
  using State = typename M::State;
  using Input = typename M::Input;
  const TableParams& p = model.params();
  if (motion.modes() != N) throw std::invalid_argument("liftToSpecimenModel: the motion has another number of modes");
  if (P1.rows() != NX || P1.cols() != NX)
    throw std::invalid_argument("liftToSpecimenModel: P1 must be " + std::to_string(NX) + " x " + std::to_string(NX));
  TrackingProblem<M> pr;
  pr.model = &model;
  pr.T = tp.T;
  pr.reference_period = tp.reference_period;
  pr.Q = specimenStateWeight(p, tp.Q, base_shear_weight);
  pr.R = tp.R;
  pr.P1 = P1;
  pr.x0.setZero();
  pr.x0.template head<4>() = tp.x0;  // the modes at rest
  if constexpr (NB == 5) pr.x0(4) = spool0;
  const double Ap = p.Ap;
  pr.reference = [ref = tp.reference, &motion, t_begin, Ap](double t, State& xd, Input& ud) {
    Eigen::Vector4d x4;
    Eigen::Matrix<double, 1, 1> u4;
    ref(t, x4, u4);
    std::array<double, N> y{}, z{};
    motion.eval(t_begin + t, y.data(), z.data());
    xd.setZero();
    xd.template head<4>() = x4;
    xd(2) -= motion.force(y.data(), z.data()) / Ap;
    for (int i = 0; i < N; ++i) {
      xd(NB + 2 * i) = y[static_cast<std::size_t>(i)];
      xd(NB + 2 * i + 1) = z[static_cast<std::size_t>(i)];
    }
    ud = u4;
  };
  if (tp.terminal_target) throw std::invalid_argument("liftToSpecimenModel: a terminal target is not lifted");
  // the bare problem's bounds on (x, v, dP, sP, u): the same states, its input bound on the drive
  for (const LinearConstraint<4, 1>& c : tp.constraints) {
    LinearConstraint<NX, 1> l;
    l.a.setZero();
    l.a.template head<4>() = c.a.template head<4>();
    l.a(NX) = c.a(4);
    l.b = c.b;
    l.scale = c.scale;
    l.name = c.name;
    pr.constraints.push_back(l);
  }
  return pr;
}

/// The table's view of a specimen-model trajectory (x, v, dP, sP and, as u, the spool) into
/// result.solution, the drive into result.command when the model has the lag, the modes into
/// result.specimen, the table's desired and achieved accelerations into result.accel_*.
template <class M>
void specimenView(const Solution<M>& s, const M& model, SeismicResult& out) {
  constexpr int NB = M::nb, N = M::modes;
  const TableParams& p = model.params();
  const std::size_t n = s.t.size();
  Solution<ShaketableModel<double>>& v = out.solution;
  v.t = s.t;
  v.summary = s.summary;
  v.x.resize(n);
  v.u.resize(n);
  v.x_desired.resize(n);
  v.u_desired.resize(n);
  if constexpr (NB == 5) out.command.resize(n);
  SpecimenResponse& r = out.specimen;
  for (auto* series : {&r.y, &r.z, &r.y_desired, &r.z_desired, &r.accel})
    series->assign(N, std::vector<double>(n, 0.0));
  r.base_shear.assign(n, 0.0);
  out.accel_desired.resize(n);
  out.accel_achieved.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    v.x[k] = s.x[k].template head<4>();
    v.x_desired[k] = s.x_desired[k].template head<4>();
    if constexpr (NB == 5) {
      v.u[k](0) = s.x[k](4);
      v.u_desired[k](0) = s.x_desired[k](4);
      out.command[k] = s.u[k](0);
    } else {
      v.u[k] = s.u[k];
      v.u_desired[k] = s.u_desired[k];
    }
    out.accel_achieved[k] = model.tableAcceleration(s.x[k]);
    out.accel_desired[k] = model.tableAcceleration(s.x_desired[k]);
    r.base_shear[k] = model.specimenForce(s.x[k]);
    for (int i = 0; i < N; ++i) {
      const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(i)];
      const auto ii = static_cast<std::size_t>(i);
      const double y = s.x[k](NB + 2 * i), z = s.x[k](NB + 2 * i + 1);
      r.y[ii][k] = y;
      r.z[ii][k] = z;
      r.y_desired[ii][k] = s.x_desired[k](NB + 2 * i);
      r.z_desired[ii][k] = s.x_desired[k](NB + 2 * i + 1);
      r.accel[ii][k] = -(q.stiffness() * y + q.dampingCoefficient() * z) / q.mass;
    }
  }
}

/// Example I with a specimen (spec.table.specimen has modes): the problem of the file comment
/// for `motion`, solved as solveSeismic says (PRONTO on either back end, with or without the
/// lag; Ipopt or NLopt without one). The result is the table's view (solution: (x, v, dP, sP)
/// and the spool) with the specimen's response in SeismicResult::specimen. `warm_start` (a
/// table view) seeds the first projection, the modes at their desired motion. Throws
/// std::invalid_argument for a specimen of more modes than the compiled models
/// (kMaxSpecimenModes) or a method that cannot take the lag.
SeismicResult solveSpecimenSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                   const SeismicSolverOptions& options = {},
                                   const Solution<ShaketableModel<double>>* warm_start = nullptr);

}  // namespace shaketraj
