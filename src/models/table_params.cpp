#include "shaketraj/models/table_params.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace shaketraj {

namespace {
void need(std::vector<std::string>& out, bool ok, const std::string& key, const std::string& what, double v) {
  if (ok) return;
  std::ostringstream s;
  s << key << ": expected " << what << ", got " << v;
  out.push_back(s.str());
}
}  // namespace

std::vector<std::string> TableParams::validate() const {
  std::vector<std::string> e;
  const OrificeParams& o = orifice;
  auto fin = [](double v) { return std::isfinite(v); };
  need(e, fin(Mt) && Mt > 0, "Mt", "a positive moving mass [kg]", Mt);
  need(e, fin(Ap) && Ap > 0, "Ap", "a positive piston area [m^2]", Ap);
  need(e, fin(x0) && x0 > 0, "x0", "a positive half stroke [m]", x0);
  need(e, fin(kappa) && kappa > 0, "kappa", "a positive bulk modulus [Pa]", kappa);
  need(e, fin(Kl) && Kl >= 0, "Kl", "a non-negative leakage coefficient [m^3/(s Pa)]", Kl);
  need(e, fin(Pr) && Pr >= 0, "Pr", "a non-negative return pressure [Pa]", Pr);
  need(e, fin(Ps) && Ps > Pr, "Ps", "a supply pressure above the return pressure Pr [Pa]", Ps);
  need(e, fin(o.Cd) && o.Cd > 0 && o.Cd <= 1, "Cd", "a discharge coefficient in (0, 1]", o.Cd);
  need(e, fin(o.rho) && o.rho > 0, "rho", "a positive oil density [kg/m^3]", o.rho);
  need(e, fin(o.nu) && o.nu > 0, "nu", "a positive kinematic viscosity [m^2/s]", o.nu);
  need(e, fin(o.Rtr) && o.Rtr > 0, "Rtr", "a positive transition Reynolds number", o.Rtr);
  need(e, fin(o.w) && o.w > 0, "w", "a positive port width [m]", o.w);
  need(e, fin(o.A_leak) && o.A_leak > 0, "A_leak", "a positive clearance area [m^2]", o.A_leak);
  need(e, fin(o.delta) && o.delta > 0, "delta", "a positive transition half width [m]", o.delta);
  need(e, fin(o.alpha) && o.alpha > 0, "alpha", "a positive tanh sharpness [1/Pa]", o.alpha);
  need(e, fin(u_max) && u_max > o.delta, "u_max", "a spool stroke larger than delta [m]", u_max);
  need(e, fin(valve_tau) && valve_tau >= 0, "valve_tau", "a non-negative spool time constant [s]", valve_tau);
  need(e, fin(valve_delay) && valve_delay >= 0, "valve_delay", "a non-negative valve delay [s]", valve_delay);
  need(e, o.blend_order >= 1 && o.blend_order <= 6, "blend_order", "an integer in [1, 6]", o.blend_order);
  for (std::string& m : specimen.validate()) e.push_back("specimen." + m);
  return e;
}

double SpecimenMode::omega() const { return 2.0 * std::numbers::pi * frequency; }
double SpecimenMode::stiffness() const { return mass * omega() * omega(); }
double SpecimenMode::dampingCoefficient() const { return 2.0 * damping * mass * omega(); }

double SpecimenParams::totalMass() const {
  double m = 0.0;
  for (const SpecimenMode& q : modes) m += q.mass;
  return m;
}

std::vector<std::string> SpecimenParams::validate() const {
  std::vector<std::string> e;
  auto fin = [](double v) { return std::isfinite(v); };
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const SpecimenMode& q = modes[i];
    const std::string at = "modes[" + std::to_string(i) + "].";
    need(e, fin(q.mass) && q.mass > 0, at + "mass", "a positive modal mass [kg]", q.mass);
    need(e, fin(q.frequency) && q.frequency > 0, at + "frequency", "a positive natural frequency [Hz]", q.frequency);
    need(e, fin(q.damping) && q.damping >= 0 && q.damping < 1, at + "damping", "a damping ratio in [0, 1)", q.damping);
  }
  return e;
}

const char* toString(SpecimenParameter q) {
  switch (q) {
    case SpecimenParameter::mass:
      return "mass";
    case SpecimenParameter::frequency:
      return "frequency";
    case SpecimenParameter::damping:
      return "damping";
  }
  return "?";
}

const char* unitOf(SpecimenParameter q) {
  switch (q) {
    case SpecimenParameter::mass:
      return "kg";
    case SpecimenParameter::frequency:
      return "Hz";
    case SpecimenParameter::damping:
      return "-";
  }
  return "?";
}

double specimenParameter(const TableParams& p, int mode, SpecimenParameter q) {
  const SpecimenMode& m = p.specimen.modes.at(static_cast<std::size_t>(mode));
  switch (q) {
    case SpecimenParameter::mass:
      return m.mass;
    case SpecimenParameter::frequency:
      return m.frequency;
    case SpecimenParameter::damping:
      return m.damping;
  }
  return 0.0;
}

void setSpecimenParameter(TableParams& p, int mode, SpecimenParameter q, double value) {
  SpecimenMode& m = p.specimen.modes.at(static_cast<std::size_t>(mode));
  switch (q) {
    case SpecimenParameter::mass:
      m.mass = value;
      break;
    case SpecimenParameter::frequency:
      m.frequency = value;
      break;
    case SpecimenParameter::damping:
      m.damping = value;
      break;
  }
}

const char* toString(TableParameter q) {
  switch (q) {
    case TableParameter::Mt:
      return "Mt";
    case TableParameter::Kl:
      return "Kl";
    case TableParameter::Cd:
      return "Cd";
    case TableParameter::kappa:
      return "kappa";
    case TableParameter::Rtr:
      return "Rtr";
    case TableParameter::valve_tau:
      return "valve_tau";
  }
  return "?";
}

const char* unitOf(TableParameter q) {
  switch (q) {
    case TableParameter::Mt:
      return "kg";
    case TableParameter::Kl:
      return "m^3/(s Pa)";
    case TableParameter::Cd:
      return "-";
    case TableParameter::kappa:
      return "Pa";
    case TableParameter::Rtr:
      return "-";
    case TableParameter::valve_tau:
      return "s";
  }
  return "?";
}

std::optional<TableParameter> tableParameterFromString(std::string_view key) {
  for (const TableParameter q : kTableParameters)
    if (key == toString(q)) return q;
  return std::nullopt;
}

double tableParameter(const TableParams& p, TableParameter q) {
  switch (q) {
    case TableParameter::Mt:
      return p.Mt;
    case TableParameter::Kl:
      return p.Kl;
    case TableParameter::Cd:
      return p.orifice.Cd;
    case TableParameter::kappa:
      return p.kappa;
    case TableParameter::Rtr:
      return p.orifice.Rtr;
    case TableParameter::valve_tau:
      return p.valve_tau;
  }
  return 0.0;
}

void setTableParameter(TableParams& p, TableParameter q, double value) {
  switch (q) {
    case TableParameter::Mt:
      p.Mt = value;
      break;
    case TableParameter::Kl:
      p.Kl = value;
      break;
    case TableParameter::Cd:
      p.orifice.Cd = value;
      break;
    case TableParameter::kappa:
      p.kappa = value;
      break;
    case TableParameter::Rtr:
      p.orifice.Rtr = value;
      break;
    case TableParameter::valve_tau:
      p.valve_tau = value;
      break;
  }
}

}  // namespace shaketraj
