#pragma once
/// \file hybrid.hpp
/// Paper Example II (SPEC §2.3, eq. 17): periodic compatible trajectories of the table's
/// pressure states for hybrid simulation of the two-story building.
///
///   min 1/2 int_0^T ||x - x_d||_Q^2 + ||u||_R^2 dt + 1/2 ||x(T) - x_d(T)||_P1^2
///   s.t. (dP, sP)' = (f3, f4)(x1d(t), x2d(t), dP, sP, u),  |u| <= u_max,  Pr <= P1, P2 <= Ps,
///   x = (dP, sP), x_d = (dP_d(t), 0), T = 2 pi / Omega,
/// with the periodicity x(T) = x(0) met as the fixed point of pi: x0 -> x(T), by Picard or
/// Newton (periodic_fixed_point.hpp), or as the periodic optimum, start and end optimised
/// jointly, without the terminal term (periodic_optimum.hpp).

#include <Eigen/Core>
#include <optional>
#include <string>

#include "shaketraj/core/tracking_problem.hpp"
#include "shaketraj/models/hybrid_pressure.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/periodic_optimum.hpp"

namespace shaketraj {

/// Everything Example II needs (SI units).
struct HybridProblemSpec {
  TableParams table;
  BuildingParams building;
  SineForce excitation;
  Eigen::Matrix2d Q = Eigen::Vector2d(1.0e-12, 1.0e-12).asDiagonal();  ///< weights on (dP, sP) [1/Pa^2]
  double R = 1.0e6;                                                    ///< spool weight [1/m^2]
  std::optional<Eigen::Matrix2d> P1;  ///< terminal weight [1/Pa^2]; none: hybridAreTerminalWeight
  double u_max = 1.5e-3;              ///< spool bound [m]
  bool pressure_bounds = true;        ///< keep both chamber pressures within [Pr, Ps]
};

/// P1 from the algebraic Riccati equation of the pressure states linearised about
/// mid-stroke at rest (x = v = 0, dP = sP = 0, u = 0), with the weights Q, R; solved on the
/// scaled system (states by Ps - Pr, input by u_max). The sP mode is uncontrollable there
/// but stable, so the stabilising solution exists.
Eigen::Matrix2d hybridAreTerminalWeight(const TableParams& table, const Eigen::Matrix2d& Q, double R);

/// The desired motion, the model and the tracking problem of Example II. Holds the model
/// the problem points to: not copyable or movable.
class HybridPeriodicProblem {
 public:
  using Model = HybridPressureModel<double>;
  explicit HybridPeriodicProblem(const HybridProblemSpec& spec);
  HybridPeriodicProblem(const HybridPeriodicProblem&) = delete;
  HybridPeriodicProblem& operator=(const HybridPeriodicProblem&) = delete;

  /// The problem over one period from x(0) = x0 = (dP0, sP0) [Pa].
  TrackingProblem<Model> problem(const Eigen::Vector2d& x0) const;

  /// The settings it was made with.
  const HybridProblemSpec& spec() const { return spec_; }
  /// The desired periodic motion.
  const HybridDesiredMotion& motion() const { return motion_; }
  /// The pressure-state model the problems use.
  const Model& model() const { return model_; }
  const Eigen::Matrix2d& P1() const { return P1_; }
  /// Period T = 2 pi / Omega [s].
  double period() const { return motion_.period(); }

 private:
  HybridProblemSpec spec_;
  HybridDesiredMotion motion_;
  Model model_;
  Eigen::Matrix2d P1_;
};

/// The ways of making the period periodic.
enum class PeriodicMethod {
  Picard,   ///< fixed point of pi by x0 <- pi(x0)
  Newton,   ///< fixed point of pi by Newton on pi(x0) - x0
  Optimum,  ///< the periodic optimum (a different problem: SPEC §2.3 note)
};
const char* toString(PeriodicMethod m);
/// "picard", "newton", "optimum"; nullopt otherwise.
std::optional<PeriodicMethod> periodicMethodFromString(const std::string& name);

}  // namespace shaketraj
