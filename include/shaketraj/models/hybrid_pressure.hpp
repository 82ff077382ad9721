#pragma once
/// \file hybrid_pressure.hpp
/// Paper Example II (docs/problems.md): the desired periodic motion of the emulated two-story
/// building, and the reduced model of paper eq. 17 — the table's pressure states
/// (dP, sP) with the table's displacement and velocity fixed to the desired floor-1 motion.
///
/// Desired motion: the steady state of the building under w_d = w0 sin(Omega t),
///   x1d = |X1| sin(Omega t + arg X1), x2d = x1d', x5d = |X2| sin(Omega t + arg X2), x6d = x5d',
/// with X = [(K - Omega^2 M) + j Omega C]^-1 [0; w0] (buildingFrequencyResponse). The
/// desired dP is the one the table's force balance needs to move the platen along x1d
/// while it carries the physical top story (the corrected eq. 16 line, docs/models.md#the-hybrid-system):
///   Mt x1d'' = Ap dP_d - c2 (x2d - x6d) - k2 (x1d - x5d),
/// and the desired sP is 0 (its equilibrium).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>

#include "shaketraj/models/building.hpp"
#include "shaketraj/models/model.hpp"
#include "shaketraj/models/shaketable.hpp"

namespace shaketraj {

/// The periodic motion the hybrid test should reproduce (paper §VI.C), SI units.
class HybridDesiredMotion {
 public:
  HybridDesiredMotion(const TableParams& table, const BuildingParams& b, const SineForce& w)
      : Mt_(table.Mt), Ap_(table.Ap), b_(b), w_(w) {
    const auto X = buildingFrequencyResponse(b, w);
    X1_ = X[0];
    X2_ = X[1];
  }

  /// The state of the emulated building and the table's desired dP at t.
  struct Point {
    double x1 = 0, x2 = 0, a1 = 0;  ///< floor 1 (table) displacement [m], velocity [m/s], acceleration [m/s^2]
    double x5 = 0, x6 = 0;          ///< floor 2 displacement [m], velocity [m/s]
    double dP = 0;                  ///< differential pressure of the force balance [Pa]
    double w = 0;                   ///< shaker force [N]
  };

  /// The desired motion and its derivatives at time t.
  Point operator()(double t) const {
    const double W = w_.Omega;
    const std::complex<double> e = std::polar(1.0, W * t);
    // x = Im(X e^{j W t}) = |X| sin(W t + arg X)
    const std::complex<double> z1 = X1_ * e, z2 = X2_ * e;
    Point p;
    p.x1 = z1.imag();
    p.x2 = W * z1.real();
    p.a1 = -W * W * z1.imag();
    p.x5 = z2.imag();
    p.x6 = W * z2.real();
    p.dP = (Mt_ * p.a1 + b_.c2 * (p.x2 - p.x6) + b_.k2 * (p.x1 - p.x5)) / Ap_;
    p.w = w_(t);
    return p;
  }

  /// Period T = 2 pi / Omega [s].
  double period() const { return 2.0 * 3.14159265358979323846 / w_.Omega; }
  /// The shaker force on floor 2.
  const SineForce& force() const { return w_; }
  /// The building parameters.
  const BuildingParams& building() const { return b_; }
  std::complex<double> floor1Amplitude() const { return X1_; }  ///< X1 [m]
  std::complex<double> floor2Amplitude() const { return X2_; }  ///< X2 [m]

 private:
  double Mt_, Ap_;
  BuildingParams b_;
  SineForce w_;
  std::complex<double> X1_, X2_;
};

/// The pressure states of the table, x = (dP, sP) [Pa], input u = spool position [m], with
/// the table's displacement and velocity prescribed as x1d(t), x2d(t) (paper eq. 17):
///   dP' = f3(x1d(t), x2d(t), dP, sP, u),  sP' = f4(x1d(t), x2d(t), dP, sP, u).
/// Time-dependent through t; f3, f4 and their derivatives are those of ShaketableModel.
template <class S = double>
class HybridPressureModel {
 public:
  static constexpr int nx = 2;
  static constexpr int nu = 1;
  using Scalar = S;
  using State = Eigen::Matrix<S, 2, 1>;
  using Input = Eigen::Matrix<S, 1, 1>;
  using Data = ModelData<S, 2, 1>;
  static constexpr std::array<const char*, 2> state_names{"dP", "sP"};
  static constexpr std::array<const char*, 2> state_units{"Pa", "Pa"};

  HybridPressureModel(const TableParams& table, const HybridDesiredMotion& motion) : table_(table), motion_(motion) {}

  /// f(x, u, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double t) const { eval<0>(d, x, u, t); }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t) const { eval<1>(d, x, u, t); }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u).
  void calcHess(Data& d, const State& x, const Input& u, double t) const { eval<2>(d, x, u, t); }

  Eigen::Vector2d stateScale() const { return table_.stateScale().template tail<2>(); }
  Eigen::Matrix<double, 1, 1> inputScale() const { return table_.inputScale(); }
  /// The table model inside.
  const ShaketableModel<S>& table() const { return table_; }
  /// The desired periodic motion (floor 1 = table).
  const HybridDesiredMotion& motion() const { return motion_; }

 private:
  template <int Order>
  void eval(Data& d, const State& x, const Input& u, double t) const {
    const typename HybridDesiredMotion::Point m = motion_(t);
    typename ShaketableModel<S>::State xt;
    xt << S(m.x1), S(m.x2), x(0), x(1);
    typename ShaketableModel<S>::Data td;
    if constexpr (Order == 0) table_.calc(td, xt, u, t);
    if constexpr (Order == 1) table_.calcDiff(td, xt, u, t);
    if constexpr (Order == 2) table_.calcHess(td, xt, u, t);
    d.f = td.f.template tail<2>();
    if constexpr (Order >= 1) {
      d.Fx = td.Fx.template bottomRightCorner<2, 2>();
      d.Fu = td.Fu.template tail<2>();
    }
    if constexpr (Order >= 2) {
      // (dP, sP, u) are components 2, 3, 4 of the table's (x, v, dP, sP, u).
      for (std::size_t i = 0; i < 2; ++i) d.H[i] = td.H[i + 2].template bottomRightCorner<3, 3>();
    }
  }

  ShaketableModel<S> table_;
  HybridDesiredMotion motion_;
};

static_assert(DynamicsModel<HybridPressureModel<double>>);

}  // namespace shaketraj
