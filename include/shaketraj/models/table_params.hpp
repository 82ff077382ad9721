#pragma once
/// \file table_params.hpp
/// Physical parameters of a uniaxial servo-hydraulic shaketable (docs/models.md#table-a), SI units.

#include <array>
#include <optional>
#include <string>
#include <string_view>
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
  /// Time constant of the first-order spool lag u' = (u_cmd - u)/valve_tau [s]; 0 (the
  /// default): the spool follows its command (docs/models.md, "Servovalve dynamics").
  double valve_tau = 0.0;
  /// Pure delay from the spool command to the spool [s], 0 by default: the spool sees
  /// the command valve_delay earlier, and is at rest before it (docs/models.md).
  double valve_delay = 0.0;
  OrificeParams orifice;  ///< valve port parameters

  /// Checks physical consistency. Returns one message per violated condition,
  /// each naming the parameter (by its symbol, docs/models.md#table-a) and what was expected;
  /// empty when the parameters are usable.
  std::vector<std::string> validate() const;
};

/// The reference table A (docs/models.md#table-a; a representative medium uniaxial table).
inline TableParams referenceTableA() { return TableParams{}; }

/// The table parameters whose derivatives the table models provide (`calcParamDiff`), the
/// ones a measured trial can calibrate (docs/identification.md). The order is the column
/// order of the models' parameter Jacobians.
enum class TableParameter : int { Mt, Kl, Cd, kappa, Rtr, valve_tau };
/// Number of TableParameter values (columns of a parameter Jacobian).
inline constexpr int kTableParameterCount = 6;
/// Every TableParameter, in column order.
inline constexpr std::array<TableParameter, kTableParameterCount> kTableParameters{
    TableParameter::Mt,    TableParameter::Kl,  TableParameter::Cd,
    TableParameter::kappa, TableParameter::Rtr, TableParameter::valve_tau};

/// The parameter's key (its symbol in docs/models.md#table-a, the table YAML key).
const char* toString(TableParameter q);
/// The SI unit of the parameter.
const char* unitOf(TableParameter q);
/// The parameter of a key; nullopt for anything else.
std::optional<TableParameter> tableParameterFromString(std::string_view key);
/// The value of `q` in `p` [SI].
double tableParameter(const TableParams& p, TableParameter q);
/// Sets `q` of `p` to `value` [SI] (no validation: TableParams::validate is the caller's).
void setTableParameter(TableParams& p, TableParameter q, double value);

}  // namespace shaketraj
