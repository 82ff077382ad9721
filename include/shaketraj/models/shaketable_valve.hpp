#pragma once
/// \file shaketable_valve.hpp
/// The table with servovalve dynamics: a first-order spool lag between the command and the
/// spool (docs/models.md, "Servovalve dynamics").
///
/// States x = (x, v, dP, sP, u) [m, m/s, Pa, Pa, m]: the four states of ShaketableModel
/// (paper eq. 12) and the spool position u; the input is the spool command u_cmd [m]:
///   (x, v, dP, sP)' = f_table(x, v, dP, sP; u)   (ShaketableModel with the spool as its input)
///   u'              = (u_cmd - u)/valve_tau.
/// A lag of valve_tau = 0 is ShaketableModel itself (the spool follows the command), so this
/// model needs valve_tau > 0.

#include <Eigen/Core>
#include <array>
#include <stdexcept>

#include "shaketraj/models/model.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// The table of ShaketableModel driven through a spool with a first-order lag.
template <class S = double>
class ShaketableValveModel {
 public:
  static constexpr int nx = 5;
  static constexpr int nu = 1;
  using Scalar = S;
  using State = Eigen::Matrix<S, 5, 1>;
  using Input = Eigen::Matrix<S, 1, 1>;
  using Data = ModelData<S, 5, 1>;
  static constexpr std::array<const char*, 5> state_names{"x", "v", "dP", "sP", "u"};
  static constexpr std::array<const char*, 5> state_units{"m", "m/s", "Pa", "Pa", "m"};
  /// x' = v, v' = (Ap/Mt) dP and the spool lag are affine: only the pressure rows have Hessians.
  static constexpr std::array<bool, 5> hessian_nonzero{false, false, true, true, false};
  /// Jacobian of f over the TableParameter values, column j for kTableParameters[j] [SI].
  using ParamJacobian = Eigen::Matrix<S, 5, kTableParameterCount>;

  /// The table of parameters `p` (SI units; TableParams::validate is the caller's); throws
  /// std::invalid_argument unless p.valve_tau > 0.
  explicit ShaketableValveModel(const TableParams& p) : table_(p), tau_(p.valve_tau) {
    if (!(p.valve_tau > 0.0))
      throw std::invalid_argument("ShaketableValveModel: valve_tau must be > 0 (0 is ShaketableModel)");
  }

  /// f(x, u_cmd, t) into d.f (the DynamicsModel concept of model.hpp).
  void calc(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<0>(d, x, u, t); }
  /// f and its Jacobians into d.f, d.Fx, d.Fu.
  void calcDiff(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<1>(d, x, u, t); }
  /// f, its Jacobians and the Hessians d.H of every component of f over (x, u_cmd).
  void calcHess(Data& d, const State& x, const Input& u, double t = 0.0) const { eval<2>(d, x, u, t); }

  /// df/dp at (x, u_cmd) into Fp: the table rows are ShaketableModel's at the spool x(4);
  /// the spool row has d/dvalve_tau of (u_cmd - u)/valve_tau = -(u_cmd - u)/valve_tau^2.
  void calcParamDiff(ParamJacobian& Fp, const State& x, const Input& ucmd, double t = 0.0) const {
    typename ShaketableModel<S>::ParamJacobian Ft;
    table_.calcParamDiff(Ft, x.template head<4>(), Input(x(4)), t);
    Fp.setZero();
    Fp.template topRows<4>() = Ft;
    Fp(4, static_cast<int>(TableParameter::valve_tau)) = -(ucmd(0) - x(4)) / (tau_ * tau_);
  }

  /// The table's state scale and the spool stroke for the spool.
  Eigen::Matrix<double, 5, 1> stateScale() const {
    Eigen::Matrix<double, 5, 1> s;
    s << table_.stateScale(), table_.params().u_max;
    return s;
  }
  Eigen::Matrix<double, 1, 1> inputScale() const { return table_.inputScale(); }
  /// The table parameters (SI units).
  const TableParams& params() const { return table_.params(); }
  /// The table without the spool lag (the first four states, the spool as input).
  const ShaketableModel<S>& table() const { return table_; }

 private:
  template <int Order>
  void eval(Data& d, const State& x, const Input& ucmd, double t) const {
    typename ShaketableModel<S>::Data dt;  // fixed size, on the stack
    const typename ShaketableModel<S>::State xt = x.template head<4>();
    const Input spool(x(4));
    if constexpr (Order == 0)
      table_.calc(dt, xt, spool, t);
    else if constexpr (Order == 1)
      table_.calcDiff(dt, xt, spool, t);
    else
      table_.calcHess(dt, xt, spool, t);
    const double rate = 1.0 / tau_;
    d.f.template head<4>() = dt.f;
    d.f(4) = rate * (ucmd(0) - x(4));
    if constexpr (Order >= 1) {
      d.Fx.setZero();
      d.Fx.template topLeftCorner<4, 4>() = dt.Fx;
      d.Fx.template block<4, 1>(0, 4) = dt.Fu;
      d.Fx(4, 4) = S(-rate);
      d.Fu.setZero();
      d.Fu(4, 0) = S(rate);
      if constexpr (Order >= 2) {
        // The table's Hessians are over (x, v, dP, sP, u): the first five of (x, u_cmd).
        for (std::size_t i = 0; i < 5; ++i) d.H[i].setZero();
        for (std::size_t i = 2; i < 4; ++i) d.H[i].template topLeftCorner<5, 5>() = dt.H[i];
      }
    }
  }

  ShaketableModel<S> table_;
  double tau_;
};

static_assert(DynamicsModel<ShaketableValveModel<double>>);

}  // namespace shaketraj
