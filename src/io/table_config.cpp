#include "shaketraj/io/table_config.hpp"

#include <iomanip>
#include <sstream>

#include "io/config_blocks.hpp"

namespace shaketraj {

namespace detail {

TableConfig tableFromNode(const ConfigNode& n) {
  n.requireMapWithKeys({"name",  "Mt",    "Ap",    "x0",          "kappa",     "Kl",         "Ps",
                        "Pr",    "Cd",    "rho",   "nu",          "Rtr",       "w",          "A_leak",
                        "delta", "alpha", "u_max", "blend_order", "valve_tau", "valve_delay"});
  TableConfig t;
  if (n.has("name")) t.name = n.string("name");
  TableParams& p = t.params;
  p.Mt = n.number("Mt");
  p.Ap = n.number("Ap");
  p.x0 = n.number("x0");
  p.kappa = n.number("kappa");
  p.Kl = n.number("Kl");
  p.Ps = n.number("Ps");
  p.Pr = n.number("Pr");
  p.u_max = n.number("u_max");
  p.orifice.Cd = n.number("Cd");
  p.orifice.rho = n.number("rho");
  p.orifice.nu = n.number("nu");
  p.orifice.Rtr = n.number("Rtr");
  p.orifice.w = n.number("w");
  p.orifice.A_leak = n.number("A_leak");
  p.orifice.delta = n.number("delta");
  p.orifice.alpha = n.number("alpha");
  if (n.has("blend_order")) p.orifice.blend_order = n.child("blend_order").asInt();
  if (n.has("valve_tau")) p.valve_tau = n.number("valve_tau");
  if (n.has("valve_delay")) p.valve_delay = n.number("valve_delay");
  const std::vector<std::string> problems = p.validate();
  if (!problems.empty()) {
    // Name the first offending key with its line; list the others in the message.
    const std::string& first = problems.front();
    const std::string key = first.substr(0, first.find(':'));
    std::string msg = first.substr(first.find(':') + 2);
    for (std::size_t i = 1; i < problems.size(); ++i) msg += "; also " + problems[i];
    const detail::ConfigNode where = n.has(key) ? n.child(key) : n;
    throw InputError(n.file(), where.line(), where.path().empty() ? key : where.path(), msg);
  }
  return t;
}

}  // namespace detail

TableConfig loadTableConfig(const std::string& path) {
  return detail::tableFromNode(detail::ConfigNode::loadFile(path));
}

TableConfig parseTableConfig(const std::string& yaml_text, const std::string& origin) {
  return detail::tableFromNode(detail::ConfigNode::loadText(yaml_text, origin));
}

TableConfig loadTableOfFile(const std::string& path) {
  const detail::ConfigNode root = detail::ConfigNode::loadFile(path);
  if (!root.has("table")) return detail::tableFromNode(root);
  TableConfig t = detail::parseTableBlock(root.child("table"));
  detail::readJobSpecimen(root, t);
  return t;
}

SpecimenConfig loadSpecimenConfig(const std::string& path) {
  return detail::specimenFromNode(detail::ConfigNode::loadFile(path)).config;
}

SpecimenConfig parseSpecimenConfig(const std::string& yaml_text, const std::string& origin) {
  return detail::specimenFromNode(detail::ConfigNode::loadText(yaml_text, origin)).config;
}

std::string specimenConfigToYaml(const SpecimenConfig& c) {
  std::ostringstream s;
  s << std::setprecision(17);
  if (!c.name.empty()) s << "name: \"" << c.name << "\"\n";
  s << "modes:  # mass [kg], frequency [Hz] (fixed base), damping [fraction of critical]\n";
  for (const SpecimenMode& q : c.params.modes)
    s << "  - {mass: " << q.mass << ", frequency: " << q.frequency << ", damping: " << q.damping << "}\n";
  return s.str();
}

std::string tableConfigToYaml(const TableConfig& t) {
  const TableParams& p = t.params;
  const OrificeParams& o = p.orifice;
  std::ostringstream s;
  s << std::setprecision(17);
  if (!t.name.empty()) s << "name: \"" << t.name << "\"\n";
  s << "Mt: " << p.Mt << "        # moving mass [kg]\n"
    << "Ap: " << p.Ap << "        # piston area [m^2]\n"
    << "x0: " << p.x0 << "        # half stroke [m]\n"
    << "kappa: " << p.kappa << "  # effective bulk modulus [Pa]\n"
    << "Kl: " << p.Kl << "        # cross-piston leakage [m^3/(s Pa)]\n"
    << "Ps: " << p.Ps << "        # supply pressure [Pa]\n"
    << "Pr: " << p.Pr << "        # return pressure [Pa]\n"
    << "Cd: " << o.Cd << "        # discharge coefficient [-]\n"
    << "rho: " << o.rho << "      # oil density [kg/m^3]\n"
    << "nu: " << o.nu << "        # kinematic viscosity [m^2/s]\n"
    << "Rtr: " << o.Rtr << "      # laminar-turbulent transition Reynolds number [-]\n"
    << "w: " << o.w << "          # port width [m]\n"
    << "A_leak: " << o.A_leak << "  # clearance area [m^2]\n"
    << "delta: " << o.delta << "  # half width of the area transition [m]\n"
    << "alpha: " << o.alpha << "  # tanh sharpness [1/Pa]\n"
    << "u_max: " << p.u_max << "  # spool stroke [m]\n"
    << "blend_order: " << o.blend_order << "  # derivatives matched by the area blend\n"
    << "valve_tau: " << p.valve_tau << "  # spool lag time constant [s] (0: none)\n"
    << "valve_delay: " << p.valve_delay << "  # command-to-spool delay [s] (0: none)\n";
  return s.str();
}

}  // namespace shaketraj
