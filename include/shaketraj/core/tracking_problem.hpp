#pragma once
/// \file tracking_problem.hpp
/// The least-squares trajectory-tracking optimal control problem (paper eqs. 3, 6, 14, 17):
///
///   min 1/2 int_0^T ||x - x_d||_Q^2 + ||u - u_d||_R^2 dt + 1/2 ||x(T) - x_T||_P1^2
///   s.t. x' = f(x, u, t), x(0) = x0,  a_j' (x, u) <= b_j  (linear constraints, by barrier)
///
/// for any model satisfying the DynamicsModel concept. SI units throughout; the cost has
/// the units the weights give it (with the table weights: m^-2 for Q_x, ...; the
/// objective is reported as the number this formula gives). The terminal target x_T is
/// x_d(T) unless TrackingProblem::terminal_target says otherwise (the periodic optimum,
/// periodic_optimum.hpp, moves it).

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/models/model.hpp"

namespace shaketraj {

/// A linear inequality a' (x, u) <= b on states and inputs, enforced by a barrier.
template <int NX, int NU>
struct LinearConstraint {
  Eigen::Matrix<double, NX + NU, 1> a = Eigen::Matrix<double, NX + NU, 1>::Zero();
  double b = 0.0;
  double scale = 1.0;  ///< nominal magnitude of the slack b - a'y (the barrier sees (b - a'y)/scale)
  std::string name;    ///< e.g. "spool <= u_max"
};

template <class Model>
/// The problem above for a model of the DynamicsModel concept.
struct TrackingProblem {
  static constexpr int NX = Model::nx;
  static constexpr int NU = Model::nu;
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  /// Writes the desired state and input at any time t in [0, T].
  using Reference = std::function<void(double t, State& xd, Input& ud)>;

  const Model* model = nullptr;
  Reference reference;
  Eigen::Matrix<double, NX, NX> Q = Eigen::Matrix<double, NX, NX>::Identity();
  Eigen::Matrix<double, NU, NU> R = Eigen::Matrix<double, NU, NU>::Identity();
  Eigen::Matrix<double, NX, NX> P1 = Eigen::Matrix<double, NX, NX>::Zero();
  double T = 1.0;            ///< horizon [s]
  State x0 = State::Zero();  ///< initial state
  /// The reference is smooth between whole multiples of this period [s] (e.g. the record's
  /// sampling step: the desired pressure has a kink at every sample); 0: no such knots. A
  /// fixed-step discretisation aligns its steps with them.
  double reference_period = 0.0;
  /// x_T of the terminal term [SI]; none: the desired state x_d(T) (paper eq. 14). Only
  /// PRONTO and the transcription honour it (the shooting back end rejects it).
  std::optional<State> terminal_target;
  std::vector<LinearConstraint<NX, NU>> constraints;

  /// x_T: terminal_target, or x_d(T) from the reference.
  State terminalTarget() const {
    if (terminal_target) return *terminal_target;
    State xd;
    Input ud;
    reference(T, xd, ud);
    return xd;
  }

  /// Adds lo <= y_i <= hi for component i of y = (x, u) (either side may be +-inf).
  void addBounds(int i, double lo, double hi, const std::string& name) {
    const double scale =
        (std::isfinite(lo) && std::isfinite(hi)) ? 0.5 * (hi - lo) : std::max(std::abs(lo), std::abs(hi));
    LinearConstraint<NX, NU> c;
    c.scale = scale > 0 ? scale : 1.0;
    if (std::isfinite(hi)) {
      c.a.setZero();
      c.a(i) = 1.0;
      c.b = hi;
      c.name = name + " <= " + std::to_string(hi);
      constraints.push_back(c);
    }
    if (std::isfinite(lo)) {
      c.a.setZero();
      c.a(i) = -1.0;
      c.b = -lo;
      c.name = name + " >= " + std::to_string(lo);
      constraints.push_back(c);
    }
  }
};

}  // namespace shaketraj
