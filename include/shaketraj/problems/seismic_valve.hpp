#pragma once
/// \file seismic_valve.hpp
/// Example I (paper eq. 14; docs/problems.md) on the table with a spool lag
/// (ShaketableValveModel; docs/models.md, "Servovalve dynamics"). The spool is a fifth state
/// and the drive is its command u_cmd:
///
///   min 1/2 int ||y - y_d||_Q5^2 + R u_cmd^2 dt + 1/2 ||y(T) - y_d(T)||_P1^2,
///   y = (x, v, dP, sP, u),  y_d = (x_d, v_d, Mt/Ap a_c, 0, 0),  Q5 = diag(Q, 0),
///
/// with the table's weights Q and R of eq. 14: the spool itself is not weighted and R weighs
/// the command, so that as valve_tau -> 0 (the spool at its command) the problem becomes
/// eq. 14 with R on the spool. Bounds: |u_cmd| <= u_max (the spool, a first-order lag of the
/// command from rest, then stays within the same bound), the stroke and both chamber
/// pressures as in eq. 14. P1: the stabilising solution of the algebraic Riccati equation of
/// the mid-stroke linearisation (eq. 11) extended by the lag, A5 = [A B; 0 -1/tau],
/// B5 = (0, 1/tau), with Q5 and R.
///
/// The problem is built from the four-state one of seismicProblem (problems/seismic.hpp), so
/// the reference, the window and the bounds are the same functions. It is solved by PRONTO on
/// either back end (this file's .cpp holds the valve model's instantiation of solvePronto).

#include <Eigen/Core>
#include <vector>

#include "shaketraj/core/solution.hpp"
#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/shaketable_valve.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

/// P1 of the lifted problem: the stabilising ARE solution of the eq. 11 linearisation with
/// the spool lag of p.valve_tau (> 0), for the table weights Q (4x4, SI) and R [1/m^2] and no
/// weight on the spool. Throws std::invalid_argument unless p.valve_tau > 0 and R > 0.
Eigen::Matrix<double, 5, 5> valveTerminalWeight(const TableParams& p, const Eigen::Matrix4d& Q, double R);

/// The problem of the file comment from the four-state `table_problem` (seismicProblem's):
/// its reference with the desired spool 0, Q padded with the unweighted spool, its R on the
/// command, `P1` as given, x0 with the spool at `spool0` [m], and each bound: the ones on
/// the spool (input index 4 of the table problem) on the command, the others on the same
/// states. `model` and everything `table_problem.reference` refers to must outlive it.
TrackingProblem<ShaketableValveModel<double>> liftToValveModel(
    const TrackingProblem<ShaketableModel<double>>& table_problem, const ShaketableValveModel<double>& model,
    const Eigen::Matrix<double, 5, 5>& P1, double spool0 = 0.0);

/// The terminal weight of the lifted problem for `spec`: spec.P1_valve, or spec.P1 with a
/// zero row and column for the spool.
Eigen::Matrix<double, 5, 5> liftedTerminalWeight(const SeismicProblemSpec& spec);

/// solvePronto (solvers/pronto.hpp) for the valve model.
Solution<ShaketableValveModel<double>> solveValveProblem(
    const TrackingProblem<ShaketableValveModel<double>>& problem, const ProntoSolverOptions& options = {},
    const Solution<ShaketableValveModel<double>>* warm_start = nullptr);

/// The table's view of a valve-model solution: the first four states, the spool state as the
/// table's input (u), the summary; the command on the same grid goes to `command`.
Solution<ShaketableModel<double>> tableView(const Solution<ShaketableValveModel<double>>& solution,
                                            std::vector<double>& command);

/// The inverse of tableView: a valve-model trajectory from the table's view (the spool from
/// its u) and the command on the same grid (e.g. a warm start). Throws std::invalid_argument
/// for mismatched sizes.
Solution<ShaketableValveModel<double>> valveView(const Solution<ShaketableModel<double>>& table_view,
                                                 const std::vector<double>& command);

}  // namespace shaketraj
