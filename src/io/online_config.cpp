#include "shaketraj/io/online_config.hpp"

#include <cmath>
#include <cstdint>
#include <optional>

#include "io/config_blocks.hpp"
#include "io/measured_block.hpp"
#include "io/solve_config_node.hpp"
#include "io/yaml_node.hpp"
#include "shaketraj/models/table_model.hpp"

namespace shaketraj {

namespace {

using detail::ConfigNode;
using detail::nonNegative;
using detail::positive;

// The plant; its specimen, when it has one, is returned for the step check (which needs the
// loop's rate).
std::optional<detail::SpecimenBlock> parsePlant(const ConfigNode& n, OnlineConfig& c) {
  n.requireMapWithKeys({"table", "specimen", "noise", "substeps"});
  c.plant_table = detail::parseTableBlock(n.child("table"));
  const std::optional<detail::SpecimenBlock> specimen = detail::readJobSpecimen(n, c.plant_table);
  c.plant.table = c.plant_table.params;
  if (specimen && !specimenModesCompiled(c.plant.table.specimen.size()))
    n.child("specimen").fail(specimenModesMessage(c.plant.table.specimen.size()));
  if (c.plant.table.valve_delay > 0.0)
    n.child("table").fail("the emulated table has a valve_delay, which the online trial does not support");
  if (n.has("noise")) {
    const ConfigNode s = n.child("noise");
    s.requireMapWithKeys({"fraction", "seed"});
    if (s.has("fraction")) c.plant.noise_fraction = nonNegative(s, "fraction");
    if (s.has("seed")) c.plant.seed = detail::parseSeed(s);
  }
  if (n.has("substeps")) {
    const ConfigNode s = n.child("substeps");
    c.plant.substeps = s.asInt();
    if (c.plant.substeps < 1) s.fail("must be at least 1");
  }
  return specimen;
}

void parseOnline(const ConfigNode& n, OnlineConfig& c) {
  n.requireMapWithKeys({"rate_hz", "kp", "kv", "horizon", "replan_every", "latency", "blend", "estimate", "initial",
                        "bounds", "weights", "fit", "estimation_window", "min_estimation_window", "lead_in",
                        "ramp_down", "pace"});
  OnlineOptions& o = c.online;
  if (n.has("rate_hz")) o.rate_hz = positive(n, "rate_hz");
  if (n.has("kp")) o.kp = nonNegative(n, "kp");
  if (n.has("kv")) o.kv = nonNegative(n, "kv");
  if (n.has("horizon")) o.horizon = positive(n, "horizon");
  if (n.has("replan_every")) o.replan_every = positive(n, "replan_every");
  if (n.has("latency")) o.latency = positive(n, "latency");
  if (n.has("blend")) o.blend = nonNegative(n, "blend");
  if (n.has("estimation_window")) o.estimation_window = positive(n, "estimation_window");
  if (n.has("min_estimation_window")) o.min_estimation_window = positive(n, "min_estimation_window");
  if (n.has("ramp_down")) o.ramp_down = positive(n, "ramp_down");
  if (n.has("pace")) {
    const ConfigNode p = n.child("pace");
    const std::string v = p.asString();
    const std::optional<OnlinePace> pace = onlinePaceFromString(v);
    if (!pace) p.fail("unknown pace '" + v + "'; expected: realtime | fast");
    c.pace = *pace;
  }
  if (n.has("lead_in")) {
    const ConfigNode l = n.child("lead_in");
    l.requireMapWithKeys({"seconds", "level", "f_min", "f_max", "fade", "seed", "fit_iterations"});
    OnlineLeadIn& li = o.lead_in;
    li.seconds = nonNegative(l, "seconds");
    if (l.has("level")) {
      li.level = positive(l, "level");
      if (li.level > 1.0) l.child("level").fail("must be at most 1 (the RMS spool command as a fraction of u_max)");
    }
    if (l.has("f_min")) li.noise.f_min = positive(l, "f_min");
    if (l.has("f_max")) li.noise.f_max = positive(l, "f_max");
    if (!(li.noise.f_max > li.noise.f_min)) l.fail("f_max must be above f_min");
    if (!(li.noise.f_max < 0.5 * o.rate_hz)) l.fail("f_max must be below half the loop rate (Nyquist)");
    if (l.has("fade")) li.noise.fade = nonNegative(l, "fade");
    if (l.has("seed")) li.noise.seed = detail::parseSeed(l);
    if (l.has("fit_iterations")) {
      const ConfigNode f = l.child("fit_iterations");
      o.lead_in_fit_iterations = f.asInt();
      if (o.lead_in_fit_iterations < 1) f.fail("must be at least 1");
    }
  }
  // the fit: the keys of an identify job (estimate, initial, bounds, weights, fit)
  detail::parseEstimation(n, c.table.params, o.estimate, o.identification);
  for (const FitUnknown& q : o.estimate)
    if (q.kind != FitUnknown::Kind::TableParameter)
      n.child("estimate")
          .fail("'" + nameOf(q) + "' is not a table parameter: the state at the window's start is always estimated");
  if (const std::string why = o.validate(); !why.empty()) {
    const std::string key = why.substr(0, why.find(':'));
    const std::string text = why.substr(why.find(':') + 2);
    const std::size_t dot = key.find('.');
    if (dot != std::string::npos && n.has(key.substr(0, dot)) && n.child(key.substr(0, dot)).has(key.substr(dot + 1)))
      n.child(key.substr(0, dot)).child(key.substr(dot + 1)).fail(text);
    if (dot == std::string::npos && n.has(key)) n.child(key).fail(text);
    // a default that the other settings make invalid: the block, with the key named
    throw InputError(n.file(), n.line(), n.path() + "." + key, text);
  }
}

OnlineConfig onlineFromRoot(const ConfigNode& root) {
  OnlineConfig c;
  static_cast<SolveConfig&>(c) = detail::solveConfigFromNode(root, {"plant", "online"});
  if (!root.has("output")) c.output_directory = "out/online";
  if (root.has("drive")) root.child("drive").fail("an online trial writes no drive files (docs/online.md)");
  if (root.has("specimen"))
    root.child("specimen")
        .fail(
            "the online planner plans the bare table (the emulated plant may carry a specimen: plant.specimen); a "
            "specimen's drive is planned by solve and refined between trials by iterate (docs/online.md)");
  if (root.has("solver")) {
    const ConfigNode s = root.child("solver");
    if (c.solver.method != SeismicSolverOptions::Method::Pronto)
      s.child("method").fail("the online plans are solved by PRONTO (method: pronto)");
    if (c.solver.pronto.backend != ProntoBackend::Discrete)
      s.fail("the online plans are solved on PRONTO's discrete back end (discretization: {scheme: rk4})");
  }
  // the solver keys given replace the online plans' defaults (onlineProntoDefaults)
  if (root.has("solver")) c.online.pronto = detail::parseProntoSolverBlock(root.child("solver"), c.online.pronto);
  const std::optional<detail::SpecimenBlock> plant_specimen = parsePlant(root.child("plant"), c);
  parseOnline(root.child("online"), c);
  // the emulated table's RK4 steps (substeps per tick) must resolve its specimen's modes
  if (plant_specimen)
    detail::checkSpecimenResolved(*plant_specimen, 1.0 / (c.online.rate_hz * c.plant.substeps),
                                  kDefaultStepsPerModePeriod,
                                  "the plant's RK4 step (1 / (online.rate_hz x plant.substeps))");
  return c;
}

}  // namespace

OnlineConfig loadOnlineConfig(const std::string& path) { return onlineFromRoot(ConfigNode::loadFile(path)); }

OnlineConfig parseOnlineConfig(const std::string& yaml_text, const std::string& origin) {
  return onlineFromRoot(ConfigNode::loadText(yaml_text, origin));
}

}  // namespace shaketraj
