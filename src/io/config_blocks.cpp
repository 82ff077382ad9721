#include "io/config_blocks.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "io/record_config.hpp"

namespace shaketraj::detail {

TableConfig parseTableBlock(const ConfigNode& n) {
  if (n.isMap()) return tableFromNode(n);
  if (!n.isScalar()) n.fail("expected a table file name or a mapping of the table keys");
  const std::string path = resolveAgainstConfig(n.asString(), n.file());
  return loadTableConfig(path);
}

SpecimenBlock specimenFromNode(const ConfigNode& n) {
  n.requireMapWithKeys({"name", "modes"});
  SpecimenBlock b;
  if (n.has("name")) b.config.name = n.string("name");
  const ConfigNode modes = n.child("modes");
  if (!modes.isSequence()) modes.fail("expected a list of modes, each {mass: kg, frequency: Hz, damping: fraction}");
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const ConfigNode m = modes.at(i);
    m.requireMapWithKeys({"mass", "frequency", "damping"});
    SpecimenMode q;
    q.mass = m.number("mass");
    if (!(q.mass > 0.0)) m.child("mass").fail("expected a positive modal mass [kg]");
    q.frequency = m.number("frequency");
    if (!(q.frequency > 0.0)) m.child("frequency").fail("expected a positive natural frequency [Hz]");
    q.damping = m.number("damping");
    if (!(q.damping >= 0.0 && q.damping < 1.0))
      m.child("damping").fail("expected a damping ratio in [0, 1) (a fraction of critical, e.g. 0.02)");
    b.config.params.modes.push_back(q);
    b.frequency_at.push_back(m.child("frequency").location());
  }
  return b;
}

SpecimenBlock parseSpecimenBlock(const ConfigNode& n) {
  if (n.isMap()) return specimenFromNode(n);
  if (!n.isScalar()) n.fail("expected a specimen file name or a mapping {modes: [{mass:, frequency:, damping:}, ...]}");
  return specimenFromNode(ConfigNode::loadFile(resolveAgainstConfig(n.asString(), n.file())));
}

std::optional<SpecimenBlock> readJobSpecimen(const ConfigNode& root, TableConfig& table) {
  if (!root.has("specimen")) return std::nullopt;
  SpecimenBlock b = parseSpecimenBlock(root.child("specimen"));
  table.params.specimen = b.config.params;
  table.specimen_name = b.config.name;
  return b;
}

void checkSpecimenResolved(const SpecimenBlock& b, double step, double steps_per_period, const std::string& step_key) {
  for (std::size_t i = 0; i < b.config.params.modes.size(); ++i) {
    const double f = b.config.params.modes[i].frequency;
    const double largest = 1.0 / (steps_per_period * f);
    if (step > largest * (1.0 + 1e-12)) {
      std::ostringstream m;
      m.precision(4);
      m << "the mode at " << f << " Hz needs a step of at most " << largest * 1e3 << " ms (" << steps_per_period
        << " steps per period) to be resolved; " << step_key << " is " << step * 1e3 << " ms";
      b.frequency_at[i].fail(m.str());
    }
  }
}

namespace {

// solver.discretization: `continuous` / `none` (the continuous back end, CVODES) or a
// mapping {scheme: rk4, step: 2.0e-3, max_step_halvings: 2} (the discrete back end); absent keys keep `o`'s.
void parseDiscretization(const ConfigNode& n, ProntoSolverOptions& o) {
  if (n.isScalar()) {
    const std::string v = n.asString();
    if (v == "continuous" || v == "none") {
      o.backend = ProntoBackend::Continuous;
      return;
    }
    n.fail("expected continuous | none, or a mapping {scheme: rk4, step: 2.0e-3}; got '" + v + "'");
  }
  n.requireMapWithKeys({"scheme", "step", "max_step_halvings"});
  if (n.has("scheme")) {
    const ConfigNode c = n.child("scheme");
    const std::string v = c.asString();
    if (v != "rk4") c.fail("unknown scheme '" + v + "'; expected: rk4");
  }
  if (n.has("step")) o.discrete.step = positive(n, "step");
  if (n.has("max_step_halvings")) {
    const ConfigNode c = n.child("max_step_halvings");
    o.discrete.max_step_halvings = c.asInt();
    if (o.discrete.max_step_halvings < 0 || o.discrete.max_step_halvings > 10)
      c.fail("expected an integer from 0 to 10 (times the step may be halved)");
  }
  o.backend = ProntoBackend::Discrete;
}

// PRONTO's keys of a solver block, over `o` (the keys given replace its values).
void prontoSettings(const ConfigNode& n, ProntoSolverOptions& o) {
  ProntoOptions& d = o.driver;
  if (n.has("tolerance")) d.tolerance = positive(n, "tolerance");
  if (n.has("relative_tolerance")) d.relative_tolerance = positive(n, "relative_tolerance");
  if (n.has("max_iterations")) {
    const ConfigNode c = n.child("max_iterations");
    d.max_iterations = c.asInt();
    if (d.max_iterations < 1) c.fail("must be at least 1");
  }
  if (n.has("newton")) d.newton = n.child("newton").asBool();
  if (n.has("cold_start_first_order")) {
    const ConfigNode c = n.child("cold_start_first_order");
    d.cold_start_first_order = c.asInt();
    if (d.cold_start_first_order < 0) c.fail("must be >= 0 (first-order iterations on a cold start)");
  }
  if (n.has("discretization")) parseDiscretization(n.child("discretization"), o);
  if (o.backend == ProntoBackend::Discrete) {
    // the CVODES settings have no meaning on a fixed grid (its output grid is the step)
    for (const char* k : {"grid_dt", "rtol", "backward_rtol"})
      if (n.has(k))
        n.child(k).fail(
            "applies to the continuous back end (solver.discretization: continuous), not to the fixed-step "
            "discretization");
  }
  ContinuousBackendOptions& c = o.continuous;
  if (n.has("grid_dt")) c.grid_dt = positive(n, "grid_dt");
  if (n.has("rtol")) {
    c.integrator.rtol = c.integrator.atol = positive(n, "rtol");
    if (c.integrator.rtol >= 1e-3) n.child("rtol").fail("must be below 1e-3 (the projections set the cost's accuracy)");
  }
  if (n.has("backward_rtol")) {
    c.backward_integrator.rtol = c.backward_integrator.atol = positive(n, "backward_rtol");
    if (c.backward_integrator.rtol >= 1e-2) n.child("backward_rtol").fail("must be below 1e-2");
  }
}

// The keys of each method; a key of another method is named as such.
const std::vector<std::pair<const char*, std::vector<std::string>>> kMethodKeys = {
    {"pronto",
     {"tolerance", "relative_tolerance", "max_iterations", "newton", "cold_start_first_order", "grid_dt", "rtol",
      "backward_rtol", "discretization"}},
    {"ipopt", {"tolerance", "max_iterations", "grid_dt", "hessian"}},
    {"nlopt",
     {"tolerance", "max_iterations", "grid_dt", "node_dt", "end_node_dt", "lbfgs_memory", "rtol", "algorithm",
      "checkpoint_steps", "feedback"}},
};

std::string readMethod(const ConfigNode& n, const std::vector<std::string>& accepted) {
  if (!n.has("method")) return "pronto";
  const ConfigNode m = n.child("method");
  const std::string method = m.asString();
  std::string list;
  for (const std::string& a : accepted) list += (list.empty() ? "" : " | ") + a;
  if (std::find(accepted.begin(), accepted.end(), method) == accepted.end())
    m.fail("unknown method '" + method + "'; expected: " + list);
  return method;
}

void rejectForeignKeys(const ConfigNode& n, const std::string& method) {
  const std::vector<std::string>* own = nullptr;
  for (const auto& [name, keys] : kMethodKeys)
    if (method == name) own = &keys;
  for (const auto& [name, keys] : kMethodKeys) {
    if (method == name) continue;
    for (const std::string& k : keys)
      if (n.has(k) && std::find(own->begin(), own->end(), k) == own->end())
        n.child(k).fail("applies to solver.method " + std::string(name) + ", not " + method);
  }
}

}  // namespace

ProntoSolverOptions parseProntoSolverBlock(const ConfigNode& n, const ProntoSolverOptions& base) {
  n.requireMapWithKeys({"method", "tolerance", "relative_tolerance", "max_iterations", "newton",
                        "cold_start_first_order", "grid_dt", "rtol", "backward_rtol", "discretization"});
  readMethod(n, {"pronto"});
  ProntoSolverOptions o = base;
  prontoSettings(n, o);
  return o;
}

SeismicSolverOptions parseSeismicSolverBlock(const ConfigNode& n, std::string& method) {
  n.requireMapWithKeys({"method", "tolerance", "relative_tolerance", "max_iterations", "newton",
                        "cold_start_first_order", "grid_dt", "rtol", "backward_rtol", "hessian", "node_dt",
                        "end_node_dt", "lbfgs_memory", "algorithm", "discretization", "checkpoint_steps", "feedback"});
  method = readMethod(n, {"pronto", "ipopt", "nlopt"});
  rejectForeignKeys(n, method);
  SeismicSolverOptions o;
  if (method == "pronto") {
    o.method = SeismicSolverOptions::Method::Pronto;
    prontoSettings(n, o.pronto);
  } else if (method == "ipopt") {
    o.method = SeismicSolverOptions::Method::Ipopt;
    if (n.has("grid_dt")) o.ipopt.grid_dt = positive(n, "grid_dt");
    if (n.has("tolerance")) o.ipopt.tolerance = positive(n, "tolerance");
    if (n.has("max_iterations")) {
      const ConfigNode c = n.child("max_iterations");
      o.ipopt.max_iterations = c.asInt();
      if (o.ipopt.max_iterations < 1) c.fail("must be at least 1");
    }
    if (n.has("hessian")) {
      const ConfigNode c = n.child("hessian");
      const std::string h = c.asString();
      if (h != "exact" && h != "limited-memory") c.fail("expected exact | limited-memory, got '" + h + "'");
      o.ipopt.exact_hessian = h == "exact";
    }
  } else {
    o.method = SeismicSolverOptions::Method::Nlopt;
    if (n.has("grid_dt")) o.nlopt.output_dt = positive(n, "grid_dt");
    if (n.has("node_dt")) o.nlopt.node_dt = positive(n, "node_dt");
    if (n.has("end_node_dt")) o.nlopt.end_node_dt = positive(n, "end_node_dt");
    if (n.has("feedback")) {
      const ConfigNode c = n.child("feedback");
      const std::string f = c.asString();
      if (f != "lqr" && f != "none") c.fail("expected lqr | none, got '" + f + "'");
      o.nlopt.feedback = f == "lqr" ? ShootingOptions::Feedback::Lqr : ShootingOptions::Feedback::None;
    }
    if (n.has("lbfgs_memory")) {
      const ConfigNode c = n.child("lbfgs_memory");
      o.nlopt.lbfgs_memory = c.asInt();
      if (o.nlopt.lbfgs_memory < 1) c.fail("must be at least 1 (stored L-BFGS correction pairs)");
    }
    if (n.has("tolerance")) o.nlopt.relative_tolerance = positive(n, "tolerance");
    if (n.has("max_iterations")) {
      const ConfigNode c = n.child("max_iterations");
      o.nlopt.max_evaluations = c.asInt();
      if (o.nlopt.max_evaluations < 1) c.fail("must be at least 1");
    }
    if (n.has("rtol")) {
      o.nlopt.adjoint.rtol = positive(n, "rtol");
      if (o.nlopt.adjoint.rtol >= 1e-3) n.child("rtol").fail("must be below 1e-3 (it sets the cost's accuracy)");
    }
    if (n.has("checkpoint_steps")) {
      // CVodeAdjInit Nd: memory of the adjoint pass (one interval's steps) vs checkpoints
      const ConfigNode c = n.child("checkpoint_steps");
      o.nlopt.adjoint.checkpoint_steps = c.asInt();
      if (o.nlopt.adjoint.checkpoint_steps < 1) c.fail("must be at least 1 (forward steps between checkpoints)");
    }
    if (n.has("algorithm")) {
      const ConfigNode c = n.child("algorithm");
      const std::string a = c.asString();
      if (a != "lbfgs" && a != "mma") c.fail("expected lbfgs | mma, got '" + a + "'");
      o.nlopt.algorithm = a == "mma" ? ShootingOptions::Algorithm::MMA : ShootingOptions::Algorithm::LBFGS;
    }
  }
  return o;
}

std::string parseOutputBlock(const ConfigNode& n) {
  n.requireMapWithKeys({"directory"});
  const std::string dir = n.string("directory");
  if (dir.empty()) n.child("directory").fail("must not be empty");
  return dir;
}

BoundsSpec parseBoundsBlock(const ConfigNode& n) {
  n.requireMapWithKeys({"u_max", "stroke", "pressures"});
  BoundsSpec b;
  b.at = n.location();
  if (n.has("u_max")) b.u_max = positive(n, "u_max");
  if (n.has("stroke")) b.stroke = positive(n, "stroke");
  if (n.has("pressures")) b.pressures = n.child("pressures").asBool();
  return b;
}

void parseEndsBlock(const ConfigNode& n, RestEnds& ends, double& end_layer) {
  n.requireMapWithKeys({"lead_in", "settle", "taper", "end_layer"});
  auto length = [&n](const char* key, double& into) {
    if (!n.has(key)) return;
    const ConfigNode v = n.child(key);
    into = v.asNumber();
    if (!(into >= 0.0) || !std::isfinite(into)) v.fail("must be a length of time >= 0 [s]");
  };
  length("lead_in", ends.lead_in);
  length("settle", ends.settle);
  length("taper", ends.taper);
  length("end_layer", end_layer);
}

ConsistentMotionOptions parseMotionWeights(const ConfigNode& m) {
  m.requireMapWithKeys({"Q", "R", "q_p", "q_v", "r", "corner_frequency", "damping", "rest_tail"});
  const bool corner = m.has("corner_frequency") || m.has("damping");
  const bool explicit_q = m.has("q_p") || m.has("q_v");
  if (m.has("Q") && explicit_q) m.fail("give either Q: [q_p, q_v] or q_p/q_v, not both");
  if (m.has("R") && m.has("r")) m.fail("give either R or r, not both");
  if (corner && (explicit_q || m.has("Q")))
    m.fail("give either corner_frequency/damping or the weights (Q or q_p/q_v), not both");
  const double r = m.has("R") ? positive(m, "R") : m.has("r") ? positive(m, "r") : ConsistentMotionOptions{}.r;
  ConsistentMotionOptions o;
  if (corner) {
    const double fc =
        m.has("corner_frequency") ? positive(m, "corner_frequency") : ConsistentMotionOptions::kDefaultCornerHz;
    const double zeta = m.has("damping") ? m.number("damping") : 1.0 / std::sqrt(2.0);
    if (zeta < 1.0 / std::sqrt(2.0) - 1e-12) m.child("damping").fail("must be at least 1/sqrt(2) = 0.7071");
    o = ConsistentMotionOptions::fromCorner(fc, zeta, r);
  } else {
    o.r = r;
    if (m.has("Q")) {
      const ConfigNode q = m.child("Q");
      if (!q.isSequence() || q.size() != 2) q.fail("expected [q_p, q_v]: the weights of position and velocity");
      o.q_p = q.at(0).asNumber();
      o.q_v = q.at(1).asNumber();
      if (!(o.q_p > 0.0)) q.at(0).fail("q_p must be positive (it keeps the drift of the position observable)");
      if (o.q_v < 0.0) q.at(1).fail("q_v must be >= 0");
    }
    if (m.has("q_p")) o.q_p = positive(m, "q_p");
    if (m.has("q_v")) {
      o.q_v = m.number("q_v");
      if (o.q_v < 0.0) m.child("q_v").fail("must be >= 0");
    }
  }
  if (m.has("rest_tail")) {
    o.rest_tail = m.number("rest_tail");
    if (o.rest_tail < 0.0) m.child("rest_tail").fail("must be >= 0 [s]");
  }
  return o;
}

std::uint64_t parseSeed(const ConfigNode& n) {
  const ConfigNode c = n.child("seed");
  const int v = c.asInt();
  if (v < 0) c.fail("must be a non-negative whole number");
  return static_cast<std::uint64_t>(v);
}

}  // namespace shaketraj::detail
