#include "shaketraj/problems/seismic_specimen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/table_model.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/shooting.hpp"
#include "shaketraj/solvers/transcription.hpp"

namespace shaketraj {

Eigen::MatrixXd specimenWeightMap(const TableParams& p) {
  const int nb = p.valve_tau > 0.0 ? 5 : 4, N = p.specimen.size();
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(4, nb + 2 * N);
  T(0, 0) = T(1, 1) = T(2, 2) = T(3, 3) = 1.0;
  for (int i = 0; i < N; ++i) {
    const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(i)];
    T(2, nb + 2 * i) = q.stiffness() / p.Ap;
    T(2, nb + 2 * i + 1) = q.dampingCoefficient() / p.Ap;
  }
  return T;
}

Eigen::MatrixXd specimenStateWeight(const TableParams& p, const Eigen::Matrix4d& Q, double base_shear_weight) {
  const Eigen::MatrixXd T = specimenWeightMap(p);
  // g: the specimen's force in pressure units, F / Ap, the map T's third row less dP
  Eigen::RowVectorXd g = T.row(2);
  g(2) = 0.0;
  return T.transpose() * Q * T + (base_shear_weight * Q(2, 2)) * g.transpose() * g;
}

Eigen::MatrixXd specimenTerminalWeight(const TableParams& p, const Eigen::Matrix4d& Q, double R,
                                       double base_shear_weight) {
  if (!(R > 0.0)) throw std::invalid_argument("specimenTerminalWeight: R must be positive");
  const TestSystemLinearization L = linearizeTestSystem(p);
  const Eigen::MatrixXd Qf = specimenStateWeight(p, Q, base_shear_weight);
  // On the scaled system (states over the model's scales, the input over u_max), as
  // areTerminalWeight does for the table: the SI Hamiltonian spans too many decades.
  const Eigen::VectorXd d = visitTableModel(p, [](const auto& m) { return Eigen::VectorXd(m.stateScale()); });
  const double su = p.u_max;
  const Eigen::MatrixXd As = d.cwiseInverse().asDiagonal() * L.A * d.asDiagonal();
  const Eigen::MatrixXd Bs = d.cwiseInverse().asDiagonal() * L.B * su;
  const Eigen::MatrixXd Qs = d.asDiagonal() * Qf * d.asDiagonal();
  const Eigen::MatrixXd Rs = Eigen::MatrixXd::Constant(1, 1, R * su * su);
  const Eigen::MatrixXd Ps = solveContinuousAre(As, Bs, Qs, Rs);
  const Eigen::MatrixXd P = d.cwiseInverse().asDiagonal() * Ps * d.cwiseInverse().asDiagonal();
  return 0.5 * (P + P.transpose());
}

Eigen::MatrixXd specimenProblemTerminalWeight(const SeismicProblemSpec& spec) {
  if (spec.P1_specimen) return *spec.P1_specimen;
  const Eigen::MatrixXd T = specimenWeightMap(spec.table);
  return T.transpose() * spec.P1 * T;
}

namespace {

// The warm start on model M from a table view: the table's states and, with a lag, the spool
// from its u; the drive from its u; the modes at their desired motion.
template <class M>
Solution<M> warmStartOn(const TrackingProblem<M>& pr, const Solution<ShaketableModel<double>>& w) {
  constexpr int NB = M::nb;
  Solution<M> out;
  out.t = w.t;
  out.summary = w.summary;
  const std::size_t n = w.t.size();
  out.x.resize(n);
  out.u.resize(n);
  out.x_desired.resize(n);
  out.u_desired.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    typename M::State xd;
    typename M::Input ud;
    pr.reference(std::clamp(w.t[i], 0.0, pr.T), xd, ud);
    out.x[i] = xd;
    out.x[i].template head<4>() = w.x[i];
    if constexpr (NB == 5) out.x[i](4) = w.u[i](0);
    out.u[i] = w.u[i];
    out.x_desired[i] = xd;
    out.u_desired[i] = ud;
  }
  return out;
}

template <class M>
Solution<M> solveOn(const TrackingProblem<M>& pr, const SeismicProblemSpec& spec, const SeismicSolverOptions& options,
                    const Solution<M>* warm) {
  if constexpr (M::nb == 5) {
    if (options.method != SeismicSolverOptions::Method::Pronto)
      throw std::invalid_argument(std::string("solveSeismic: a table with a spool lag (valve_tau > 0) is solved by "
                                              "PRONTO only, not by ") +
                                  toString(options.method));
    ProntoSolverOptions po = options.pronto;
    po.discrete.step = std::min(po.discrete.step, spec.table.valve_tau / options.valve_lag_steps);
    return solvePronto(pr, po, warm);
  } else {
    switch (options.method) {
      case SeismicSolverOptions::Method::Ipopt:
        return solveByTranscription(pr, options.ipopt);
      case SeismicSolverOptions::Method::Nlopt:
        return solveByShooting(pr, options.nlopt);
      case SeismicSolverOptions::Method::Pronto:
        break;
    }
    return solvePronto(pr, options.pronto, warm);
  }
}

}  // namespace

SeismicResult solveSpecimenSeismic(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                   const SeismicSolverOptions& options,
                                   const Solution<ShaketableModel<double>>* warm_start) {
  if (spec.table.specimen.empty())
    throw std::invalid_argument("solveSpecimenSeismic: the table carries no specimen (use solveSeismic)");
  if (!specimenModesCompiled(spec.table.specimen.size()))
    throw std::invalid_argument("solveSeismic: " + specimenModesMessage(spec.table.specimen.size()));
  const ShaketableModel<double> bare(spec.table);
  const TrackingProblem<ShaketableModel<double>> tp = seismicProblem(motion, spec, bare);
  const SpecimenMotion sm(motion, spec.table.specimen);
  SeismicResult out;
  visitTableModel(spec.table, [&](const auto& model) {
    using M = std::decay_t<decltype(model)>;
    if constexpr (requires { M::modes; }) {
      const TrackingProblem<M> pr =
          liftToSpecimenModel(tp, model, sm, spec.t_begin, specimenProblemTerminalWeight(spec), spec.base_shear_weight);
      std::unique_ptr<Solution<M>> warm;
      if (warm_start) warm = std::make_unique<Solution<M>>(warmStartOn(pr, *warm_start));
      specimenView(solveOn(pr, spec, options, warm.get()), model, out);
    }
  });
  detail::finishSeismicResult(out, spec);
  return out;
}

}  // namespace shaketraj
