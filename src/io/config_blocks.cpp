#include "io/config_blocks.hpp"

#include <cmath>

#include "io/record_config.hpp"

namespace shaketraj::detail {

namespace {

double positive(const ConfigNode& n, const std::string& key) {
  const ConfigNode c = n.child(key);
  const double v = c.asNumber();
  if (!(v > 0.0)) c.fail("must be positive, got " + c.asString());
  return v;
}

}  // namespace

TableConfig parseTableBlock(const ConfigNode& n) {
  if (n.isMap()) return tableFromNode(n);
  if (!n.isScalar()) n.fail("expected a table file name or a mapping of the SPEC §4 keys");
  const std::string path = resolveAgainstConfig(n.asString(), n.file());
  return loadTableConfig(path);
}

ProntoOptions parseSolverBlock(const ConfigNode& n, std::string& method) {
  n.requireMapWithKeys(
      {"method", "tolerance", "relative_tolerance", "max_iterations", "newton", "grid_dt", "rtol", "backward_rtol"});
  ProntoOptions o;
  method = "pronto";
  if (n.has("method")) {
    const ConfigNode m = n.child("method");
    method = m.asString();
    if (method != "pronto") m.fail("unknown method '" + method + "'; expected: pronto");
  }
  if (n.has("tolerance")) o.tolerance = positive(n, "tolerance");
  if (n.has("relative_tolerance")) o.relative_tolerance = positive(n, "relative_tolerance");
  if (n.has("max_iterations")) {
    const ConfigNode c = n.child("max_iterations");
    o.max_iterations = c.asInt();
    if (o.max_iterations < 1) c.fail("must be at least 1");
  }
  if (n.has("newton")) o.newton = n.child("newton").asBool();
  if (n.has("grid_dt")) o.grid_dt = positive(n, "grid_dt");
  if (n.has("rtol")) {
    o.integrator.rtol = positive(n, "rtol");
    if (o.integrator.rtol >= 1e-3) n.child("rtol").fail("must be below 1e-3 (the projections set the cost's accuracy)");
  }
  if (n.has("backward_rtol")) {
    o.backward_integrator.rtol = positive(n, "backward_rtol");
    if (o.backward_integrator.rtol >= 1e-2) n.child("backward_rtol").fail("must be below 1e-2");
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

}  // namespace shaketraj::detail
