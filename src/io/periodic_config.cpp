#include "shaketraj/io/periodic_config.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <sstream>

#include "io/config_blocks.hpp"
#include "io/yaml_node.hpp"
#include "number_text.hpp"

namespace shaketraj {

namespace {

using detail::nonNegative;
using detail::positive;

using detail::ConfigNode;

BuildingParams parseBuilding(const ConfigNode& n) {
  n.requireMapWithKeys({"m1", "m2", "k1", "k2", "c1", "c2"});
  BuildingParams b;
  if (n.has("m1")) b.m1 = positive(n, "m1");
  if (n.has("m2")) b.m2 = positive(n, "m2");
  if (n.has("k1")) b.k1 = positive(n, "k1");
  if (n.has("k2")) b.k2 = positive(n, "k2");
  for (const char* k : {"c1", "c2"}) {
    if (!n.has(k)) continue;
    const double v = n.number(k);
    if (v < 0) n.child(k).fail("must be >= 0 [N s/m], got " + detail::numberText(v));
    (std::string(k) == "c1" ? b.c1 : b.c2) = v;
  }
  return b;
}

SineForce parseExcitation(const ConfigNode& n) {
  n.requireMapWithKeys({"w0", "Omega", "frequency_hz"});
  SineForce w;
  if (n.has("w0")) w.w0 = positive(n, "w0");
  if (n.has("Omega") && n.has("frequency_hz")) n.fail("give either Omega [rad/s] or frequency_hz, not both");
  if (n.has("Omega")) w.Omega = positive(n, "Omega");
  if (n.has("frequency_hz")) w.Omega = 2.0 * std::numbers::pi * positive(n, "frequency_hz");
  return w;
}

// A 2x2 symmetric positive semidefinite matrix given as 2 rows of 2 numbers.
Eigen::Matrix2d readMatrix2(const ConfigNode& n) {
  if (!n.isSequence() || n.size() != 2) n.fail("expected a 2x2 matrix: 2 rows of 2 numbers (states dP, sP)");
  Eigen::Matrix2d M;
  for (std::size_t i = 0; i < 2; ++i) {
    const ConfigNode row = n.at(i);
    if (!row.isSequence() || row.size() != 2) row.fail("expected a row of 2 numbers");
    for (std::size_t j = 0; j < 2; ++j)
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = row.at(j).asNumber();
  }
  if (std::abs(M(0, 1) - M(1, 0)) > 1e-12 * std::max(std::abs(M(0, 1)), std::abs(M(1, 0))))
    n.fail("must be symmetric: [0][1] = " + detail::numberText(M(0, 1)) +
           " but [1][0] = " + detail::numberText(M(1, 0)));
  const Eigen::Vector2d d(M(0, 0) > 0 ? std::sqrt(M(0, 0)) : 1.0, M(1, 1) > 0 ? std::sqrt(M(1, 1)) : 1.0);
  const Eigen::Matrix2d C = d.cwiseInverse().asDiagonal() * M * d.cwiseInverse().asDiagonal();
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(C).eigenvalues().minCoeff();
  if (M(0, 0) < 0 || M(1, 1) < 0 || lmin < -1e-12) n.fail("must be positive semidefinite");
  return M;
}

void parseWeights(const ConfigNode& w, PeriodicConfig& c) {
  w.requireMapWithKeys({"Q", "R", "P1"});
  HybridProblemSpec& p = c.problem;
  if (w.has("Q")) {
    const ConfigNode q = w.child("Q");
    if (!q.isSequence() || q.size() != 2)
      q.fail("expected 2 values (the diagonal of Q for dP, sP) or a 2x2 matrix [1/Pa^2]");
    if (q.at(0).isScalar() && q.at(1).isScalar()) {
      for (std::size_t i = 0; i < 2; ++i) {
        const double v = q.at(i).asNumber();
        if (v < 0) q.at(i).fail("must be >= 0 (Q is positive semidefinite), got " + detail::numberText(v));
      }
      p.Q = Eigen::Vector2d(q.at(0).asNumber(), q.at(1).asNumber()).asDiagonal();
    } else {
      p.Q = readMatrix2(q);
    }
  }
  if (w.has("R")) p.R = positive(w, "R");
  if (w.has("P1")) {
    const ConfigNode p1 = w.child("P1");
    if (p1.isScalar()) {
      if (p1.asString() != "are") p1.fail("expected 'are' or a 2x2 matrix, got '" + p1.asString() + "'");
    } else {
      c.P1_are = false;
      p.P1 = readMatrix2(p1);
    }
  }
  if (c.P1_are) {
    try {
      p.P1 = hybridAreTerminalWeight(p.table, p.Q, p.R);
    } catch (const std::exception& e) {
      w.fail(std::string("P1: are needs the Riccati equation of the pressure states with these Q, R: ") + e.what());
    }
  }
}

void parsePeriodic(const ConfigNode& n, PeriodicConfig& c) {
  n.requireMapWithKeys({"method", "tolerance", "initial", "max_iterations", "stationarity_tolerance"});
  if (n.has("method")) {
    const ConfigNode m = n.child("method");
    const auto method = periodicMethodFromString(m.asString());
    if (!method) m.fail("unknown method '" + m.asString() + "'; expected: newton, picard or optimum");
    c.method = *method;
  }
  if (n.has("tolerance")) {
    const double tol = positive(n, "tolerance");
    c.fixed_point.tolerance = tol;
    c.optimum.tolerance = tol;
  }
  if (n.has("stationarity_tolerance")) {
    if (c.method != PeriodicMethod::Optimum) n.child("stationarity_tolerance").fail("applies to method: optimum only");
    c.optimum.stationarity_tolerance = positive(n, "stationarity_tolerance");
  }
  if (n.has("max_iterations")) {
    const ConfigNode m = n.child("max_iterations");
    const int k = m.asInt();
    if (k < 1) m.fail("must be at least 1");
    c.fixed_point.max_iterations = k;
    c.optimum.max_iterations = k;
  }
  if (n.has("initial")) {
    const ConfigNode x0 = n.child("initial");
    if (!x0.isSequence() || x0.size() != 2) x0.fail("expected [dP0, sP0] in Pa");
    c.initial = Eigen::Vector2d(x0.at(0).asNumber(), x0.at(1).asNumber());
    const TableParams& t = c.problem.table;
    const double span = t.Ps - t.Pr;
    if (std::abs(c.initial(0) + c.initial(1)) > span || std::abs(c.initial(1) - c.initial(0)) > span)
      x0.fail("the initial chamber pressures (Ps + Pr +- dP + sP)/2 are outside [Pr, Ps]");
  }
}

PeriodicSweepSpec parseSweep(const ConfigNode& n) {
  n.requireMapWithKeys({"from_hz", "to_hz", "count", "frequencies_hz"});
  PeriodicSweepSpec s;
  if (n.has("frequencies_hz")) {
    if (n.has("from_hz") || n.has("to_hz") || n.has("count"))
      n.fail("give either frequencies_hz or from_hz/to_hz/count, not both");
    const ConfigNode f = n.child("frequencies_hz");
    s.frequencies_hz = f.asNumbers();
    for (std::size_t i = 0; i < s.frequencies_hz.size(); ++i) {
      if (!(s.frequencies_hz[i] > 0)) f.fail("frequencies must be positive [Hz]");
      if (i && !(s.frequencies_hz[i] > s.frequencies_hz[i - 1])) f.fail("frequencies must increase");
    }
    if (s.frequencies_hz.empty()) f.fail("expected at least one frequency");
    if (s.frequencies_hz.size() > static_cast<std::size_t>(kMaxSweepFrequencies))
      f.fail("at most " + std::to_string(kMaxSweepFrequencies) + " frequencies");
    return s;
  }
  const double from = positive(n, "from_hz"), to = positive(n, "to_hz");
  if (!(to > from)) n.child("to_hz").fail("must exceed from_hz");
  const ConfigNode cn = n.child("count");
  const int count = cn.asInt();
  if (count < 2) cn.fail("must be at least 2");
  if (count > kMaxSweepFrequencies) cn.fail("must be at most " + std::to_string(kMaxSweepFrequencies));
  // log-spaced: a lab reads such curves on a log frequency axis
  for (int k = 0; k < count; ++k)
    s.frequencies_hz.push_back(from * std::pow(to / from, static_cast<double>(k) / (count - 1)));
  return s;
}

PeriodicConfig periodicFromNode(const ConfigNode& root) {
  root.requireMapWithKeys(
      {"table", "building", "excitation", "weights", "bounds", "periodic", "solver", "sweep", "output"});
  PeriodicConfig c;
  c.origin = root.file();
  c.table = detail::parseTableBlock(root.child("table"));
  HybridProblemSpec& p = c.problem;
  p.table = c.table.params;
  p.u_max = p.table.u_max;
  if (root.has("building")) p.building = parseBuilding(root.child("building"));
  if (root.has("excitation")) p.excitation = parseExcitation(root.child("excitation"));
  if (root.has("bounds")) {
    const ConfigNode bn = root.child("bounds");
    const detail::BoundsSpec b = detail::parseBoundsBlock(bn);
    if (b.u_max) {
      if (*b.u_max > p.table.u_max)
        bn.child("u_max").fail("exceeds the table's spool limit u_max = " + detail::numberText(p.table.u_max) + " m");
      p.u_max = *b.u_max;
    }
    if (b.stroke) bn.child("stroke").fail("not used here: the table follows the desired floor motion exactly");
    p.pressure_bounds = b.pressures;
  }
  if (root.has("weights")) {
    parseWeights(root.child("weights"), c);
  } else {
    try {
      p.P1 = hybridAreTerminalWeight(p.table, p.Q, p.R);
    } catch (const std::exception& e) {
      root.child("table").fail(std::string("the default terminal weight P1 (the ARE of the pressure states) has no "
                                           "solution for this table: ") +
                               e.what() + "; give weights.P1 (docs/hybrid.md)");
    }
  }
  if (root.has("solver")) {
    // The keys given override the period map's defaults (FixedPointOptions::defaultPronto,
    // tighter than a single solve's), not PRONTO's.
    c.pronto = detail::parseProntoSolverBlock(root.child("solver"), c.pronto);
  }
  if (root.has("periodic")) parsePeriodic(root.child("periodic"), c);
  if (c.method == PeriodicMethod::Optimum) {
    // The optimum uses P1 as the auxiliary weight of its ends (periodic_optimum.hpp).
    const Eigen::Vector2d s(p.table.Ps - p.table.Pr, p.table.Ps - p.table.Pr);
    const Eigen::Matrix2d Ps = s.asDiagonal() * *p.P1 * s.asDiagonal();
    if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Ps).eigenvalues().minCoeff() > 1e-12 * Ps.norm()))
      (root.has("weights") && root.child("weights").has("P1") ? root.child("weights").child("P1")
                                                              : root.child("periodic").child("method"))
          .fail("method optimum needs a positive definite P1 (the auxiliary weight of the period's ends)");
  }
  if (root.has("sweep")) c.sweep = parseSweep(root.child("sweep"));
  if (root.has("output")) c.output_directory = detail::parseOutputBlock(root.child("output"));
  // The desired table motion must fit the stroke (the chambers close at |x| = x0).
  const HybridDesiredMotion m(p.table, p.building, p.excitation);
  if (!(std::abs(m.floor1Amplitude()) < p.table.x0))
    root.child(root.has("excitation") ? "excitation" : "table")
        .fail("the desired floor-1 (table) amplitude " + detail::numberText(std::abs(m.floor1Amplitude())) +
              " m exceeds the table's half stroke x0 = " + detail::numberText(p.table.x0) + " m");
  return c;
}

}  // namespace

PeriodicConfig loadPeriodicConfig(const std::string& path) { return periodicFromNode(ConfigNode::loadFile(path)); }

PeriodicConfig parsePeriodicConfig(const std::string& yaml_text, const std::string& origin) {
  return periodicFromNode(ConfigNode::loadText(yaml_text, origin));
}

}  // namespace shaketraj
