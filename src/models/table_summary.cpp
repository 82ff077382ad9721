#include "shaketraj/models/table_summary.hpp"

#include <cstdio>
#include <sstream>

#include "shaketraj/models/orifice_flow.hpp"

namespace shaketraj {

TableSummary summarizeTable(const TableParams& p) {
  TableSummary s;
  const TableLinearization L = linearizeAtMidStroke(p);
  s.oil_column_hz = L.omega / (2.0 * 3.14159265358979323846);
  s.oil_column_damping = L.xi;
  s.eigenvalues = L.eigenvalues;
  s.valve_gain = L.e;
  s.laminar_slope = L.c;
  // No load, steady speed: dP = 0, so by symmetry P1 = P2 = (Ps + Pr)/2 and each open
  // port sees half the supply-return drop; the closed ports pass their leakage back.
  const OrificeFlow q(p.orifice);
  const double half = 0.5 * (p.Ps - p.Pr);
  s.no_load_flow = q(half, p.u_max) - q(half, -p.u_max);
  s.no_load_velocity = s.no_load_flow / p.Ap;
  s.force_capacity = p.Ap * (p.Ps - p.Pr);
  s.max_bare_acceleration = s.force_capacity / p.Mt;
  s.stroke = 2.0 * p.x0;
  return s;
}

std::string formatTableSummary(const TableParams& p, const TableSummary& s, const std::string& name) {
  std::ostringstream o;
  char b[256];
  auto line = [&](const char* label, double v, const char* unit, const char* note = "") {
    std::snprintf(b, sizeof b, "  %-34s %14.6g %-10s %s\n", label, v, unit, note);
    o << b;
  };
  o << "Table" << (name.empty() ? "" : ": " + name) << "\n";
  o << "Parameters\n";
  line("moving mass Mt", p.Mt, "kg");
  line("piston area Ap", p.Ap, "m^2");
  line("half stroke x0", p.x0, "m");
  line("bulk modulus kappa", p.kappa, "Pa");
  line("leakage Kl", p.Kl, "m^3/(s Pa)");
  line("supply / return Ps", p.Ps, "Pa");
  line("                Pr", p.Pr, "Pa");
  line("spool stroke u_max", p.u_max, "m");
  line("port width w", p.orifice.w, "m");
  line("discharge coefficient Cd", p.orifice.Cd, "-");
  line("oil density rho", p.orifice.rho, "kg/m^3");
  line("viscosity nu", p.orifice.nu, "m^2/s");
  line("transition Reynolds Rtr", p.orifice.Rtr, "-");
  line("clearance area A_leak", p.orifice.A_leak, "m^2");
  line("area blend half width delta", p.orifice.delta, "m");
  line("tanh sharpness alpha", p.orifice.alpha, "1/Pa");
  line("spool lag valve_tau", p.valve_tau, "s", p.valve_tau > 0 ? "" : "(none: the spool follows its command)");
  line("valve delay valve_delay", p.valve_delay, "s", p.valve_delay > 0 ? "" : "(none)");
  o << "Derived\n";
  line("oil-column frequency", s.oil_column_hz, "Hz", "(mid-stroke, paper eq. 11)");
  line("oil-column damping ratio", s.oil_column_damping, "-");
  line("no-load flow at full opening", s.no_load_flow * 60000.0, "L/min");
  line("no-load velocity limit", s.no_load_velocity, "m/s");
  line("force capacity Ap (Ps - Pr)", s.force_capacity, "N");
  line("bare-table acceleration limit", s.max_bare_acceleration / 9.80665, "g");
  line("stroke (total)", s.stroke, "m");
  line("valve flow gain (eq. 11 e)", s.valve_gain, "Pa/(m s)");
  if (p.valve_tau > 0)
    line("spool corner frequency", 1.0 / (2.0 * 3.14159265358979323846 * p.valve_tau), "Hz", "(1/(2 pi valve_tau))");
  o << "Eigenvalues of the mid-stroke linearisation [1/s]\n";
  for (const auto& ev : s.eigenvalues) {
    std::snprintf(b, sizeof b, "  %14.6g %+14.6gi\n", ev.real(), ev.imag());
    o << b;
  }
  return o.str();
}

}  // namespace shaketraj
