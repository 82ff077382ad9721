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

/// One mode of a flexible specimen on the table (docs/models.md, "The specimen"): a linear
/// oscillator on the platen, m y'' = -k y - c y' - m a_table in its displacement y relative to
/// the platen, with k = m (2 pi f)^2 and c = 2 zeta m (2 pi f).
struct SpecimenMode {
  double mass = 0.0;       ///< modal mass m [kg] (> 0)
  double frequency = 0.0;  ///< fixed-base natural frequency f [Hz] (> 0)
  double damping = 0.0;    ///< damping ratio zeta [-] (in [0, 1))

  /// 2 pi f [rad/s].
  double omega() const;
  /// k = m (2 pi f)^2 [N/m].
  double stiffness() const;
  /// c = 2 zeta m (2 pi f) [N s/m].
  double dampingCoefficient() const;
};

/// The specimen a table carries: its modes, any number (none: a rigid load, lumped into Mt).
struct SpecimenParams {
  std::vector<SpecimenMode> modes;

  /// Number of modes.
  int size() const { return static_cast<int>(modes.size()); }
  /// No modes.
  bool empty() const { return modes.empty(); }
  /// Sum of the modal masses [kg].
  double totalMass() const;
  /// One message per violated condition, naming the mode's key as the job writes it
  /// ("modes[1].mass", 0-based in brackets) and what was expected; empty when usable.
  std::vector<std::string> validate() const;
};

/// Parameters of the table, actuator and valve (paper eqs. 7-9; table A in docs/models.md#table-a).
struct TableParams {
  /// Moving mass [kg]: the platen and every rigid part on it (fixtures, a rigid specimen).
  /// A flexible specimen's modal masses are not in it but in `specimen`.
  double Mt = 1500.0;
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
  /// The flexible specimen on the platen (docs/models.md, "The specimen"); no modes: none.
  SpecimenParams specimen;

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

/// The parameters of a specimen mode that the specimen models differentiate
/// (`calcParamDiff`): its mass, frequency and damping, in that order per mode.
enum class SpecimenParameter : int { mass, frequency, damping };
/// Number of SpecimenParameter values.
inline constexpr int kSpecimenParameterCount = 3;
/// The key of a specimen parameter ("mass", "frequency", "damping").
const char* toString(SpecimenParameter q);
/// Its SI unit ("kg", "Hz", "-").
const char* unitOf(SpecimenParameter q);
/// Its value for mode `mode` (0-based) of p.specimen [SI].
double specimenParameter(const TableParams& p, int mode, SpecimenParameter q);
/// Sets it (no validation).
void setSpecimenParameter(TableParams& p, int mode, SpecimenParameter q, double value);
/// The column of mode `mode`'s parameter q in a parameter Jacobian of the specimen models:
/// after the kTableParameterCount table columns, kSpecimenParameterCount per mode.
constexpr int specimenParameterColumn(int mode, SpecimenParameter q) {
  return kTableParameterCount + kSpecimenParameterCount * mode + static_cast<int>(q);
}

}  // namespace shaketraj
