#include "shaketraj/problems/hybrid.hpp"

#include "shaketraj/core/riccati.hpp"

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

}  // namespace shaketraj
