#include "shaketraj/io/prepare_config.hpp"

#include <cmath>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "io/config_blocks.hpp"
#include "io/record_config.hpp"
#include "io/yaml_node.hpp"

namespace shaketraj {

namespace {

using detail::nonNegative;
using detail::positive;

/// The blocks of a solve or check job that prepare does not use (docs/config.md, docs/check.md).
constexpr const char* kSolveOnlyKeys[] = {"table",  "weights", "bounds", "initial_state", "solver",
                                          "output", "drive",   "check",  "ends"};

PrepareConfig prepareFromNode(const detail::ConfigNode& root) {
  if (root.has("motion"))
    root.child("motion").fail("the eq. 13 weights are the 'prepare:' block, in every job (docs/config.md)");
  std::vector<const char*> keys = {"record", "prepare", "limits", "spectrum", "baseline", "intensity"};
  keys.insert(keys.end(), std::begin(kSolveOnlyKeys), std::end(kSolveOnlyKeys));
  root.requireMapWithKeys(keys);
  PrepareConfig c;
  c.solve_job = root.has("table");
  if (root.has("record")) {
    c.record = detail::parseRecordSpec(root.child("record"));
    // A solve plays its window with the ground at rest around it: the caller does the same.
    if (c.solve_job && c.record->window) {
      c.solve_window = c.record->window;
      c.record->window.reset();
    }
  }
  if (c.solve_job) {
    RestEnds ends;
    double end_layer = 0.0;  // the solve's, not prepare's
    if (root.has("ends")) detail::parseEndsBlock(root.child("ends"), ends, end_layer);
    c.solve_ends = ends;
  }
  if (root.has("prepare")) c.motion = detail::parseMotionWeights(root.child("prepare"));
  if (root.has("limits")) {
    const detail::ConfigNode l = root.child("limits");
    l.requireMapWithKeys({"stroke", "velocity", "acceleration"});
    if (l.has("stroke")) c.limits.stroke = positive(l, "stroke");
    if (l.has("velocity")) c.limits.velocity = positive(l, "velocity");
    if (l.has("acceleration")) c.limits.acceleration = positive(l, "acceleration");
  }
  if (root.has("spectrum")) {
    const detail::ConfigNode s = root.child("spectrum");
    s.requireMapWithKeys({"damping", "period_min", "period_max", "count"});
    if (s.has("damping")) {
      c.spectrum.damping = s.number("damping");
      if (!(c.spectrum.damping >= 0.0 && c.spectrum.damping < 1.0)) s.child("damping").fail("must be in [0, 1)");
    }
    if (s.has("period_min")) c.spectrum.period_min = positive(s, "period_min");
    if (s.has("period_max")) c.spectrum.period_max = positive(s, "period_max");
    if (c.spectrum.period_max < c.spectrum.period_min) s.fail("period_max must be >= period_min");
    if (s.has("count")) {
      c.spectrum.count = s.child("count").asInt();
      if (c.spectrum.count < 1) s.child("count").fail("must be at least 1");
    }
  }
  if (root.has("baseline")) {
    const detail::ConfigNode b = root.child("baseline");
    b.requireMapWithKeys({"corner_frequency", "order"});
    if (b.has("corner_frequency")) c.baseline.corner_hz = positive(b, "corner_frequency");
    if (b.has("order")) {
      c.baseline.order = b.child("order").asInt();
      if (c.baseline.order < 1 || c.baseline.order > 16) b.child("order").fail("must be between 1 and 16");
    }
  }
  if (root.has("intensity")) {
    const detail::ConfigNode m = root.child("intensity");
    m.requireMapWithKeys({"arias"});
    if (m.has("arias")) {
      const detail::ConfigNode a = m.child("arias");
      const std::string rule = a.asString();
      if (rule == toString(AriasIntegral::Trapezoidal))
        c.measures.arias = AriasIntegral::Trapezoidal;
      else if (rule == toString(AriasIntegral::PiecewiseLinear))
        c.measures.arias = AriasIntegral::PiecewiseLinear;
      else
        a.fail("unknown rule '" + rule + "'; expected trapezoidal or piecewise_linear");
    }
  }
  return c;
}

}  // namespace

PrepareConfig loadPrepareConfig(const std::string& path) { return prepareFromNode(detail::ConfigNode::loadFile(path)); }

PrepareConfig parsePrepareConfig(const std::string& yaml_text, const std::string& origin) {
  return prepareFromNode(detail::ConfigNode::loadText(yaml_text, origin));
}

}  // namespace shaketraj
