#pragma once
/// \file linearization.hpp
/// Linearisation of the table about mid-stroke (paper eq. 11, docs/models.md#linearisation-about-mid-stroke).
///
/// About x = 0, v = 0, u = 0, P1 = P2 = (Ps + Pr)/2 in chamber coordinates:
///   A = [0 1 0 0; 0 0 a -a; 0 -b -(c+d) d; 0 b d -(c+d)],  B = [0 0 e -e]'
/// with a = Ap/Mt (the paper misprints Mp), b = kappa/x0, d = kappa Kl/(Ap x0),
/// c = kappa/(Ap x0) 2 D1 Q((Ps-Pr)/2, 0), e = kappa/(Ap x0) 2 D2 Q((Ps-Pr)/2, 0).
///
/// Eigenvalues: 0, -c and the oil-column pair (-(c+2d) +- i sqrt(8ab - (c+2d)^2))/2.
/// Erratum: the paper prints sqrt(8ab - c^2) under the root; the characteristic
/// polynomial gives (c+2d)^2 (consistent with the paper's own alpha_2).
/// Oil-column frequency omega = sqrt(2 kappa Ap/(x0 Mt)), damping xi = (c+2d)/(2 omega).

#include <Eigen/Core>
#include <array>
#include <complex>

#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// The eq. 11 linearisation and its closed-form modal data.
struct TableLinearization {
  double a = 0, b = 0, c = 0, d = 0, e = 0;  ///< coefficients of eq. 11
  Eigen::Matrix4d A_chamber;                 ///< eq. 11 A, states (x, v, P1, P2)
  Eigen::Vector4d B_chamber;                 ///< eq. 11 B
  Eigen::Matrix4d A;                         ///< the same in transformed states (x, v, dP, sP)
  Eigen::Vector4d B;                         ///< the same in transformed states
  Eigen::Matrix4d T;                         ///< x = T chi (paper §IV.C)
  double omega = 0;                          ///< oil-column natural frequency [rad/s]
  double xi = 0;                             ///< oil-column damping ratio [-]
  /// Closed-form eigenvalues: 0, oil-column pair (+ then -), -c.
  std::array<std::complex<double>, 4> eigenvalues{};
};

/// Linearises the table of `p` about mid-stroke.
TableLinearization linearizeAtMidStroke(const TableParams& p);

/// The mid-stroke linearisation of the whole test system of `p`: eq. 11 in transformed
/// states (x, v, dP, sP), then the spool u when p.valve_tau > 0 (u' = (u_cmd - u)/valve_tau),
/// then each specimen mode's (y_i, z_i) (docs/models.md, "The specimen"); the states in the
/// order of the table models (models/table_model.hpp), the input the spool or its command.
struct TestSystemLinearization {
  Eigen::MatrixXd A;         ///< x' = A x + B u
  Eigen::VectorXd B;         ///< [SI]
  Eigen::RowVectorXd accel;  ///< the table's acceleration a = accel x [m/s^2]
  int table_states = 4;      ///< 4, or 5 with the spool lag; the modes follow
};

/// The linearisation above (the parameters must be valid).
TestSystemLinearization linearizeTestSystem(const TableParams& p);

}  // namespace shaketraj
