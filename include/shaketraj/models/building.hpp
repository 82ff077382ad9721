#pragma once
/// \file building.hpp
/// The two-story building that hybrid simulation emulates (paper eq. 15, docs/models.md),
/// and the hybrid system in which a shaketable carries the physical top story and
/// plays floor 1 (paper eq. 16, with its force balance corrected).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>

#include "shaketraj/models/model.hpp"
#include "shaketraj/models/shaketable.hpp"

namespace shaketraj {

/// Floors 1 and 2 of a shear building [kg, N s/m, N/m].
struct BuildingParams {
  double m1 = 1000.0, m2 = 500.0;
  double c1 = 600.0, c2 = 300.0;
  double k1 = 1.0e6, k2 = 5.0e5;

  Eigen::Matrix2d mass() const { return Eigen::Vector2d(m1, m2).asDiagonal(); }
  Eigen::Matrix2d damping() const { return (Eigen::Matrix2d() << c1 + c2, -c2, -c2, c2).finished(); }
  Eigen::Matrix2d stiffness() const { return (Eigen::Matrix2d() << k1 + k2, -k2, -k2, k2).finished(); }
};

/// The shaker force w(t) = w0 sin(Omega t) on floor 2 [N, rad/s].
struct SineForce {
  double w0 = 2000.0;
  double Omega = 2.0 * 3.14159265358979323846 * 2.0;
  /// w(t) [N].
  double operator()(double t) const { return w0 * std::sin(Omega * t); }
};

/// Complex amplitudes X = [(K - Omega^2 M) + j Omega C]^{-1} [0; w0] of the floors'
/// steady state under the shaker force (docs/models.md#the-two-story-building; the paper writes omega for Omega).
std::array<std::complex<double>, 2> buildingFrequencyResponse(const BuildingParams& b, const SineForce& w);

/// The emulated building, states (x1, x2, x5, x6) = floor 1 displacement/velocity,
/// floor 2 displacement/velocity; the shaker force w is the input (paper eq. 15).
template <class S = double>
class BuildingModel {
 public:
  static constexpr int nx = 4;
  static constexpr int nu = 1;
  using Scalar = S;
  using State = Eigen::Matrix<S, 4, 1>;
  using Input = Eigen::Matrix<S, 1, 1>;
  using Data = ModelData<S, 4, 1>;
  static constexpr std::array<const char*, 4> state_names{"x1", "v1", "x2", "v2"};

  /// The building of parameters `b` (SI units).
  explicit BuildingModel(const BuildingParams& b) : b_(b) {
    A_.setZero();
    A_(0, 1) = 1.0;
    A_(2, 3) = 1.0;
    A_(1, 0) = -(b.k1 + b.k2) / b.m1;
    A_(1, 1) = -(b.c1 + b.c2) / b.m1;
    A_(1, 2) = b.k2 / b.m1;
    A_(1, 3) = b.c2 / b.m1;
    A_(3, 0) = b.k2 / b.m2;
    A_(3, 1) = b.c2 / b.m2;
    A_(3, 2) = -b.k2 / b.m2;
    A_(3, 3) = -b.c2 / b.m2;
    B_ << 0.0, 0.0, 0.0, 1.0 / b.m2;
  }

  /// f(x, u, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double = 0.0) const {
    d.f = A_.template cast<S>() * x + B_.template cast<S>() * u(0);
  }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t = 0.0) const {
    calc(d, x, u, t);
    d.Fx = A_.template cast<S>();
    d.Fu = B_.template cast<S>();
  }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u).
  void calcHess(Data& d, const State& x, const Input& u, double t = 0.0) const {
    calcDiff(d, x, u, t);
    for (auto& h : d.H) h.setZero();
  }
  Eigen::Vector4d stateScale() const { return Eigen::Vector4d::Ones(); }
  Eigen::Matrix<double, 1, 1> inputScale() const { return Eigen::Matrix<double, 1, 1>(1.0); }
  const Eigen::Matrix4d& A() const { return A_; }
  const Eigen::Vector4d& B() const { return B_; }

 private:
  BuildingParams b_;
  Eigen::Matrix4d A_;
  Eigen::Vector4d B_;
};

/// The hybrid system (paper eq. 16): the table carries the physical top story and plays
/// floor 1. States (x1..x6) = table (floor 1) displacement and velocity, dP, sP, floor 2
/// displacement and velocity; input: spool position; the shaker force w(t) acts on
/// floor 2. The table line is the force balance of the platen with the story's reaction,
///   x2' = (Ap x3 - c2 (x2 - x6) - k2 (x1 - x5)) / Mt,
/// where the paper's printed eq. 16 mixes Mt and m1 (docs/models.md#the-hybrid-system).
template <class S = double>
class HybridModel {
 public:
  static constexpr int nx = 6;
  static constexpr int nu = 1;
  using Scalar = S;
  using State = Eigen::Matrix<S, 6, 1>;
  using Input = Eigen::Matrix<S, 1, 1>;
  using Data = ModelData<S, 6, 1>;
  static constexpr std::array<const char*, 6> state_names{"x", "v", "dP", "sP", "x2", "v2"};

  /// The table carrying the building's top story, driven by the shaker force `w`.
  HybridModel(const TableParams& table, const BuildingParams& b, const SineForce& w) : table_(table), b_(b), w_(w) {}

  /// f(x, u, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double t) const { eval<0>(d, x, u, t); }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t) const { eval<1>(d, x, u, t); }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u).
  void calcHess(Data& d, const State& x, const Input& u, double t) const { eval<2>(d, x, u, t); }

  Eigen::Matrix<double, 6, 1> stateScale() const {
    const Eigen::Vector4d s = table_.stateScale();
    Eigen::Matrix<double, 6, 1> out;
    out << s, s(0), s(1);
    return out;
  }
  Eigen::Matrix<double, 1, 1> inputScale() const { return table_.inputScale(); }
  /// The table model inside.
  const ShaketableModel<S>& table() const { return table_; }
  /// The building parameters.
  const BuildingParams& building() const { return b_; }
  /// The shaker force on floor 2.
  const SineForce& force() const { return w_; }

 private:
  template <int Order>
  void eval(Data& d, const State& x, const Input& u, double t) const {
    typename ShaketableModel<S>::Data td;
    const typename ShaketableModel<S>::State xt = x.template head<4>();
    if constexpr (Order == 0) table_.calc(td, xt, u, t);
    if constexpr (Order == 1) table_.calcDiff(td, xt, u, t);
    if constexpr (Order == 2) table_.calcHess(td, xt, u, t);
    const double Mt = table_.params().Mt, Ap = table_.params().Ap;
    const S rel_x = x(0) - x(4), rel_v = x(1) - x(5);
    d.f.template head<4>() = td.f;
    d.f(1) = (Ap * x(2) - b_.c2 * rel_v - b_.k2 * rel_x) / Mt;
    d.f(4) = x(5);
    d.f(5) = (b_.k2 * rel_x + b_.c2 * rel_v + w_(t)) / b_.m2;
    if constexpr (Order >= 1) {
      d.Fx.setZero();
      d.Fx.template topLeftCorner<4, 4>() = td.Fx;
      d.Fx(1, 0) = S(-b_.k2 / Mt);
      d.Fx(1, 1) = S(-b_.c2 / Mt);
      d.Fx(1, 2) = S(Ap / Mt);
      d.Fx(1, 4) = S(b_.k2 / Mt);
      d.Fx(1, 5) = S(b_.c2 / Mt);
      d.Fx(4, 5) = S(1.0);
      d.Fx(5, 0) = S(b_.k2 / b_.m2);
      d.Fx(5, 1) = S(b_.c2 / b_.m2);
      d.Fx(5, 4) = S(-b_.k2 / b_.m2);
      d.Fx(5, 5) = S(-b_.c2 / b_.m2);
      d.Fu.setZero();
      d.Fu.template head<4>() = td.Fu;
      if constexpr (Order >= 2) {
        // Only the pressure rows are nonlinear; embed their (x1..x4, u) Hessians.
        for (auto& h : d.H) h.setZero();
        for (int i = 2; i < 4; ++i) {
          const auto& ht = td.H[static_cast<std::size_t>(i)];
          auto& h = d.H[static_cast<std::size_t>(i)];
          h.template topLeftCorner<4, 4>() = ht.template topLeftCorner<4, 4>();
          h.template block<4, 1>(0, 6) = ht.template block<4, 1>(0, 4);
          h.template block<1, 4>(6, 0) = ht.template block<1, 4>(4, 0);
          h(6, 6) = ht(4, 4);
        }
      }
    }
  }

  ShaketableModel<S> table_;
  BuildingParams b_;
  SineForce w_;
};

static_assert(DynamicsModel<BuildingModel<double>>);
static_assert(DynamicsModel<HybridModel<double>>);

}  // namespace shaketraj
