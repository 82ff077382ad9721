#include "io/weights_config.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "number_text.hpp"
#include "shaketraj/models/table_model.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/seismic_valve.hpp"

namespace shaketraj::detail {

namespace {

constexpr int kStates = 4;
constexpr const char* kStateNames = "x, v, dP, sP";

// A 4x4 matrix given as 4 rows of 4 numbers.
Eigen::Matrix4d readMatrix(const ConfigNode& n) {
  if (!n.isSequence() || n.size() != kStates)
    n.fail("expected a 4x4 matrix: 4 rows of 4 numbers (states " + std::string(kStateNames) + ")");
  Eigen::Matrix4d M;
  for (std::size_t i = 0; i < kStates; ++i) {
    const ConfigNode row = n.at(i);
    if (!row.isSequence() || row.size() != kStates)
      row.fail("expected a row of 4 numbers, got " +
               (row.isSequence() ? std::to_string(row.size()) + " values" : std::string("a single value")));
    for (std::size_t j = 0; j < kStates; ++j)
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = row.at(j).asNumber();
  }
  return M;
}

// Symmetric positive semidefinite, checked independently of the units of each state:
// on D^-1 M D^-1 with D = sqrt(diag M) (the table's weights span 1e-12..1e4).
void requireSymmetricPsd(const Eigen::Matrix4d& M, const ConfigNode& n) {
  const double scale = M.cwiseAbs().maxCoeff();
  for (int i = 0; i < kStates; ++i)
    for (int j = i + 1; j < kStates; ++j)
      if (std::abs(M(i, j) - M(j, i)) > 1e-12 * std::max(std::abs(M(i, j)), std::abs(M(j, i))))
        n.fail("must be symmetric: [" + std::to_string(i) + "][" + std::to_string(j) +
               "] = " + detail::numberText(M(i, j)) + " but [" + std::to_string(j) + "][" + std::to_string(i) +
               "] = " + detail::numberText(M(j, i)));
  for (int i = 0; i < kStates; ++i)
    if (M(i, i) < 0)
      n.fail("must be positive semidefinite: diagonal entry [" + std::to_string(i) + "][" + std::to_string(i) +
             "] = " + detail::numberText(M(i, i)) + " is negative");
  Eigen::Vector4d d;
  for (int i = 0; i < kStates; ++i) {
    if (M(i, i) == 0) {
      for (int j = 0; j < kStates; ++j)
        if (M(i, j) != 0 && std::abs(M(i, j)) > 1e-15 * scale)
          n.fail("must be positive semidefinite: diagonal entry [" + std::to_string(i) + "][" + std::to_string(i) +
                 "] is 0 but its row is not");
      d(i) = 1.0;
    } else {
      d(i) = std::sqrt(M(i, i));
    }
  }
  const Eigen::Matrix4d C = d.cwiseInverse().asDiagonal() * (0.5 * (M + M.transpose())) * d.cwiseInverse().asDiagonal();
  const double lmin =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(C, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (lmin < -1e-12)
    n.fail("must be positive semidefinite (a negative eigenvalue: " + detail::numberText(lmin) +
           " after scaling the diagonal to 1)");
}

Eigen::Matrix4d readQ(const ConfigNode& n) {
  const std::string expected =
      "expected 4 values (the diagonal of Q for " + std::string(kStateNames) + ") or a 4x4 matrix";
  if (!n.isSequence()) n.fail(expected + ", got a single value");
  if (n.size() != kStates) n.fail(expected + ", got " + std::to_string(n.size()) + " values");
  bool rows = true, scalars = true;
  for (std::size_t i = 0; i < kStates; ++i) {
    rows = rows && n.at(i).isSequence();
    scalars = scalars && n.at(i).isScalar();
  }
  if (scalars) {
    Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
    for (std::size_t i = 0; i < kStates; ++i) {
      const ConfigNode e = n.at(i);
      const double v = e.asNumber();
      if (v < 0) e.fail("must be >= 0 (Q is positive semidefinite), got " + detail::numberText(v));
      Q(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) = v;
    }
    return Q;
  }
  if (!rows) n.fail(expected + " (mixed numbers and rows)");
  const Eigen::Matrix4d Q = readMatrix(n);
  requireSymmetricPsd(Q, n);
  return Q;
}

std::vector<std::complex<double>> readPoles(const ConfigNode& n) {
  if (!n.isSequence()) n.fail("expected a list of poles: numbers (real poles) and [re, im] pairs [1/s]");
  std::vector<std::complex<double>> poles;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const ConfigNode e = n.at(i);
    if (e.isScalar()) {
      const double re = e.asNumber();
      if (!(re < 0))
        e.fail("a pole must be in the open left half plane (negative real part), got " + detail::numberText(re));
      poles.emplace_back(re, 0.0);
    } else if (e.isSequence()) {
      if (e.size() != 2)
        e.fail("expected [re, im] for a conjugate pair re +- i im, got " + std::to_string(e.size()) + " values");
      const double re = e.at(0).asNumber(), im = e.at(1).asNumber();
      if (!(re < 0))
        e.fail("a pole must be in the open left half plane (negative real part), got " + detail::numberText(re));
      if (im == 0) e.fail("[re, im] is a complex pair; write a real pole as a number");
      poles.emplace_back(re, std::abs(im));
      poles.emplace_back(re, -std::abs(im));
    } else {
      e.fail("expected a number (real pole) or [re, im] (conjugate pair)");
    }
  }
  // The table's linearisation has 3 controllable modes (x, v, dP); sP is uncontrollable.
  if (poles.size() != 3)
    n.fail(
        "expected 3 poles (the controllable modes x, v, dP: e.g. a real position pole and the "
        "oil-column pair [re, im]; the pressure-sum mode sP is uncontrollable), got " +
        std::to_string(poles.size()));
  return poles;
}

}  // namespace

WeightSpec parseWeights(const ConfigNode& w) {
  w.requireMapWithKeys({"Q", "R", "P1", "design", "base_shear"});
  WeightSpec spec;
  spec.at = w.location();
  if (w.has("base_shear")) {
    const ConfigNode b = w.child("base_shear");
    spec.base_shear = b.asNumber();
    if (!(spec.base_shear >= 0))
      b.fail("must be >= 0 (the weight of a specimen's base shear relative to Q's dP entry)");
  }
  if (w.has("design")) {
    if (w.has("Q") || w.has("R")) w.fail("give either Q and R, or design (which computes them), not both");
    spec.designed = true;
    const ConfigNode d = w.child("design");
    d.requireMapWithKeys({"poles", "position_bandwidth_hz", "oil_column_damping", "oil_column_frequency_ratio"});
    spec.design_at = d.location();
    if (d.has("poles")) {
      if (d.has("position_bandwidth_hz") || d.has("oil_column_damping") || d.has("oil_column_frequency_ratio"))
        d.fail(
            "give either poles, or the default-pole options (position_bandwidth_hz, oil_column_damping, "
            "oil_column_frequency_ratio), not both");
      spec.poles = readPoles(d.child("poles"));
      spec.design_at = d.child("poles").location();
    }
    if (d.has("position_bandwidth_hz")) {
      spec.pole_options.position_bandwidth_hz = d.number("position_bandwidth_hz");
      if (!(spec.pole_options.position_bandwidth_hz > 0)) d.child("position_bandwidth_hz").fail("must be > 0 [Hz]");
    }
    if (d.has("oil_column_damping")) {
      spec.pole_options.oil_column_damping = d.number("oil_column_damping");
      const double z = spec.pole_options.oil_column_damping;
      if (!(z > 0 && z < 1)) d.child("oil_column_damping").fail("must be in (0, 1), got " + detail::numberText(z));
    }
    if (d.has("oil_column_frequency_ratio")) {
      spec.pole_options.oil_column_frequency_ratio = d.number("oil_column_frequency_ratio");
      if (!(spec.pole_options.oil_column_frequency_ratio > 0))
        d.child("oil_column_frequency_ratio").fail("must be > 0");
    }
  } else {
    if (!w.has("Q") && !w.has("R")) w.fail("expected Q and R, or design: {poles: [...]}");
    const ConfigNode q = w.child("Q");
    spec.Q = readQ(q);
    spec.at = q.location();
    const ConfigNode r = w.child("R");
    spec.R = r.asNumber();
    if (!(spec.R > 0)) r.fail("must be > 0 (the input weight), got " + detail::numberText(spec.R));
  }
  if (w.has("P1")) {
    const ConfigNode p1 = w.child("P1");
    if (p1.isScalar()) {
      if (p1.asString() != "are") p1.fail("expected 'are' or a 4x4 matrix, got '" + p1.asString() + "'");
    } else {
      spec.P1_are = false;
      spec.P1 = readMatrix(p1);
      requireSymmetricPsd(spec.P1, p1);
    }
  }
  return spec;
}

ResolvedWeights resolveWeights(const WeightSpec& spec, const TableParams& p, const TableWeightDesignOptions& options) {
  ResolvedWeights out;
  out.base_shear = spec.base_shear;
  if (spec.designed) {
    TableWeightDesignOptions o = options;
    o.poles = spec.pole_options;
    TableWeightDesign d;
    try {
      d = designTableWeights(p, spec.poles, o);
    } catch (const std::invalid_argument& e) {
      spec.design_at.fail(std::string("pole placement failed: ") + e.what());
    }
    if (!d.inverse.converged())
      spec.design_at.fail("these poles give a gain that is not LQR-optimal for any weights (" +
                          std::string(toString(d.inverse.status)) + "): " + d.inverse.message);
    out.Q = d.Q;
    out.R = d.R;
    out.design = d;
  } else {
    out.Q = spec.Q;
    out.R = spec.R;
  }
  if (spec.P1_are) {
    try {
      out.P1 = areTerminalWeight(p, out.Q, out.R);
      if (p.valve_tau > 0.0) out.P1_valve = valveTerminalWeight(p, out.Q, out.R);
      if (!p.specimen.empty() && specimenModesCompiled(p.specimen.size()))
        out.P1_specimen = specimenTerminalWeight(p, out.Q, out.R, spec.base_shear);
    } catch (const std::exception& e) {
      (spec.designed ? spec.design_at : spec.at)
          .fail(std::string("P1: are needs the Riccati equation of the eq. 11 linearisation with these Q, R (a "
                            "zero weight on the position leaves its integrator mode undetectable): ") +
                e.what());
    }
  } else {
    out.P1 = spec.P1;
  }
  return out;
}

}  // namespace shaketraj::detail
