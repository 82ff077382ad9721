#pragma once
/// \file table_params.hpp
/// Physical parameters of a uniaxial servo-hydraulic shaketable (docs/models.md#table-a), SI units.

#include <string>
#include <vector>

namespace shaketraj {

/// Parameters of the servovalve orifices (paper Fig. 2 and eq. 10).
struct OrificeParams {
  double Cd = 0.61;        ///< turbulent discharge coefficient [-]
  double rho = 870.0;      ///< oil density [kg/m^3]
  double nu = 4.0e-5;      ///< kinematic viscosity [m^2/s]
  double Rtr = 12.0;       ///< laminar-turbulent transition Reynolds number [-]
  double w = 0.05;         ///< port width, i.e. area gradient dA/dxv [m]
  double A_leak = 1.0e-7;  ///< clearance area with the port closed [m^2]
  double delta = 1.0e-5;   ///< half width of the smooth area transition [m]
  double alpha = 1.0e-4;   ///< tanh sharpness of the sign approximation [1/Pa]
  int blend_order = 2;     ///< derivatives matched at +-delta (2 = C2, the default)
};

/// Parameters of the table, actuator and valve (paper eqs. 7-9; table A in docs/models.md#table-a).
struct TableParams {
  double Mt = 1500.0;     ///< moving mass, platen + specimen [kg]
  double Ap = 0.01;       ///< piston area [m^2]
  double x0 = 0.25;       ///< half stroke [m]
  double kappa = 1.0e9;   ///< effective bulk modulus [Pa]
  double Kl = 1.5e-11;    ///< cross-piston leakage coefficient [m^3/(s Pa)]
  double Ps = 21.0e6;     ///< supply pressure [Pa]
  double Pr = 0.0;        ///< return pressure [Pa]
  double u_max = 1.5e-3;  ///< spool stroke [m]
  OrificeParams orifice;  ///< valve port parameters

  /// Checks physical consistency. Returns one message per violated condition,
  /// each naming the parameter (by its symbol, docs/models.md#table-a) and what was expected;
  /// empty when the parameters are usable.
  std::vector<std::string> validate() const;
};

/// The reference table A (docs/models.md#table-a; a representative medium uniaxial table).
inline TableParams referenceTableA() { return TableParams{}; }

}  // namespace shaketraj
