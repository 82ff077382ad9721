#pragma once
// Small models shared by the integration tests.

#include <Eigen/Core>
#include <array>

#include "shaketraj/models/model.hpp"

namespace shaketraj::test_models {

/// x'' = u: states (position, velocity), one input. Linear, time-invariant.
class DoubleIntegrator {
 public:
  static constexpr int nx = 2;
  static constexpr int nu = 1;
  using Scalar = double;
  using State = Eigen::Vector2d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Data = ModelData<double, 2, 1>;

  void calc(Data& d, const State& x, const Input& u, double = 0.0) const { d.f << x(1), u(0); }
  void calcDiff(Data& d, const State& x, const Input& u, double t = 0.0) const {
    calc(d, x, u, t);
    d.Fx << 0, 1, 0, 0;
    d.Fu << 0, 1;
  }
  void calcHess(Data& d, const State& x, const Input& u, double t = 0.0) const {
    calcDiff(d, x, u, t);
    for (auto& h : d.H) h.setZero();
  }
  Eigen::Vector2d stateScale() const { return {1.0, 1.0}; }
  Eigen::Matrix<double, 1, 1> inputScale() const { return Eigen::Matrix<double, 1, 1>(1.0); }
  static Eigen::Matrix2d A() { return (Eigen::Matrix2d() << 0, 1, 0, 0).finished(); }
  static Eigen::Vector2d B() { return {0, 1}; }
};
static_assert(DynamicsModel<DoubleIntegrator>);

}  // namespace shaketraj::test_models
