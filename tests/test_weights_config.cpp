// The `weights:` config block (weights_config): explicit and designed weights, and errors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <numbers>
#include <string>

#include "io/weights_config.hpp"
#include "io/yaml_node.hpp"
#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;
using detail::ConfigNode;

namespace {

detail::WeightSpec parse(const std::string& yaml) {
  return detail::parseWeights(ConfigNode::loadText(yaml, "solve.yaml").child("weights"));
}

// The InputError that parsing (and, when `resolve`, resolving for table A) raises.
InputError errorOf(const std::string& yaml, bool resolve = false) {
  try {
    const detail::WeightSpec s = parse(yaml);
    if (resolve) detail::resolveWeights(s, referenceTableA());
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return InputError("", 0, "", "none");
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(WeightsConfig, ExplicitDiagonalWithAreTerminalWeight) {
  const detail::WeightSpec s = parse(
      "weights:\n"
      "  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]\n"
      "  R: 1.0e6\n"
      "  P1: are\n");
  EXPECT_FALSE(s.designed);
  const TableParams p = referenceTableA();
  const detail::ResolvedWeights w = detail::resolveWeights(s, p);
  EXPECT_EQ(w.Q, Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal().toDenseMatrix());
  EXPECT_EQ(w.R, 1e6);
  EXPECT_FALSE(w.design.has_value());
  // P1 is the stabilising ARE solution of the eq. 11 linearisation.
  const TableLinearization L = linearizeAtMidStroke(p);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, w.R);
  EXPECT_LT(areResidual(L.A, L.B, w.Q, R, w.P1), 1e-8);
  const Eigen::Vector4d d = tableScaling(p).state;
  const Eigen::MatrixXd Acl = L.A - L.B * (L.B.transpose() * w.P1) / w.R;
  const Eigen::VectorXcd ev = (d.cwiseInverse().asDiagonal() * Acl * d.asDiagonal()).eval().eigenvalues();
  EXPECT_LT(ev.real().maxCoeff(), 0.0);
  // P1 defaults to are.
  const detail::ResolvedWeights w2 =
      detail::resolveWeights(parse("weights: {Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12], R: 1.0e6}"), p);
  EXPECT_EQ(w2.P1, w.P1);
}

TEST(WeightsConfig, ExplicitMatrices) {
  const detail::WeightSpec s = parse(
      "weights:\n"
      "  Q: [[4, 1, 0, 0], [1, 2, 0, 0], [0, 0, 1.0e-12, 0], [0, 0, 0, 0]]\n"
      "  R: 2.5\n"
      "  P1: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1.0e-14, 0], [0, 0, 0, 1.0e-14]]\n");
  const detail::ResolvedWeights w = detail::resolveWeights(s, referenceTableA());
  EXPECT_EQ(w.Q(0, 1), 1.0);
  EXPECT_EQ(w.Q(1, 0), 1.0);
  EXPECT_EQ(w.Q(3, 3), 0.0);
  EXPECT_EQ(w.R, 2.5);
  EXPECT_EQ(w.P1(2, 2), 1e-14);
  EXPECT_EQ(w.P1(0, 0), 1.0);
}

TEST(WeightsConfig, DesignedFromPoles) {
  const TableParams p = referenceTableA();
  const detail::WeightSpec s = parse(
      "weights:\n"
      "  design:\n"
      "    poles: [-20, [-160, 165]]\n"
      "  P1: are\n");
  ASSERT_TRUE(s.designed);
  ASSERT_EQ(s.poles.size(), 3u);
  EXPECT_EQ(s.poles[1], std::complex<double>(-160, 165));
  EXPECT_EQ(s.poles[2], std::complex<double>(-160, -165));
  const detail::ResolvedWeights w = detail::resolveWeights(s, p);
  ASSERT_TRUE(w.design.has_value());
  EXPECT_EQ(w.design->inverse.status, InverseOptimalStatus::kOptimal);
  // The designed weights give back the placed gain through the ARE (P1).
  const TableLinearization L = linearizeAtMidStroke(p);
  const Eigen::RowVectorXd K = (L.B.transpose() * w.P1) / w.R;
  EXPECT_LT((K - w.design->placement.K).norm() / K.norm(), 1e-6);
}

TEST(WeightsConfig, DesignedWithDefaultPoles) {
  const TableParams p = referenceTableA();
  const detail::ResolvedWeights w = detail::resolveWeights(parse("weights: {design: {}}"), p);
  const TableWeightDesign d = designTableWeights(p);
  ASSERT_TRUE(w.design.has_value());
  EXPECT_EQ(w.Q, d.Q);
  EXPECT_EQ(w.R, d.R);
  // The default-pole options are read.
  const detail::WeightSpec s = parse("weights: {design: {position_bandwidth_hz: 2.0, oil_column_damping: 0.8}}");
  EXPECT_EQ(s.pole_options.position_bandwidth_hz, 2.0);
  EXPECT_EQ(s.pole_options.oil_column_damping, 0.8);
  const detail::ResolvedWeights w2 = detail::resolveWeights(s, p);
  EXPECT_NEAR(w2.design->placement.closed_loop_poles.real().maxCoeff(), -2 * std::numbers::pi * 2.0, 1e-6);
}

TEST(WeightsConfig, ErrorsNameTheKey) {
  const char* Q4 = "[1.0e4, 1.0e2, 1.0e-12, 1.0e-12]";
  {
    const InputError e = errorOf(std::string("weights: {Q: ") + Q4 + ", R: 1.0, S: 2}");
    EXPECT_EQ(e.key(), "weights.S");
    EXPECT_TRUE(contains(e.what(), "unknown key")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {Q: [1, 2, 3], R: 1.0}");
    EXPECT_EQ(e.key(), "weights.Q");
    EXPECT_TRUE(contains(e.what(), "expected 4 values") && contains(e.what(), "got 3")) << e.what();
  }
  {
    const InputError e = errorOf(
        "weights:\n"
        "  Q: [1.0e4,\n"
        "      1.0e2,\n"
        "      -1.0,\n"
        "      0]\n"
        "  R: 1.0\n");
    EXPECT_EQ(e.key(), "weights.Q[2]");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.file(), "solve.yaml");
    EXPECT_TRUE(contains(e.what(), "must be >= 0")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {Q: [[1, 2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], R: 1}");
    EXPECT_EQ(e.key(), "weights.Q");
    EXPECT_TRUE(contains(e.what(), "symmetric")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {Q: [[1, 2, 0, 0], [2, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], R: 1}");
    EXPECT_EQ(e.key(), "weights.Q");
    EXPECT_TRUE(contains(e.what(), "positive semidefinite")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {Q: [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]], R: 1}");
    EXPECT_EQ(e.key(), "weights.Q[1]");
    EXPECT_TRUE(contains(e.what(), "row of 4 numbers")) << e.what();
  }
  {
    const InputError e = errorOf(std::string("weights: {Q: ") + Q4 + ", R: -1.0e6}");
    EXPECT_EQ(e.key(), "weights.R");
    EXPECT_TRUE(contains(e.what(), "must be > 0")) << e.what();
  }
  {
    const InputError e = errorOf(std::string("weights: {Q: ") + Q4 + "}");
    EXPECT_EQ(e.key(), "weights.R");
    EXPECT_TRUE(contains(e.what(), "missing required key")) << e.what();
  }
  {
    const InputError e = errorOf(std::string("weights: {Q: ") + Q4 + ", R: 1.0, P1: lqr}");
    EXPECT_EQ(e.key(), "weights.P1");
    EXPECT_TRUE(contains(e.what(), "'are'")) << e.what();
  }
  {
    const InputError e = errorOf(std::string("weights: {Q: ") + Q4 + ", R: 1.0, design: {}}");
    EXPECT_EQ(e.key(), "weights");
    EXPECT_TRUE(contains(e.what(), "not both")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {design: {poles: [-20, [-160, 165]], zeta: 0.7}}");
    EXPECT_EQ(e.key(), "weights.design.zeta");
    EXPECT_TRUE(contains(e.what(), "unknown key")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {design: {poles: [20, [-160, 165]]}}");
    EXPECT_EQ(e.key(), "weights.design.poles[0]");
    EXPECT_TRUE(contains(e.what(), "open left half plane")) << e.what();
  }
  {
    const InputError e = errorOf("weights: {design: {poles: [-20, -30, [-160, 165]]}}");
    EXPECT_EQ(e.key(), "weights.design.poles");
    EXPECT_TRUE(contains(e.what(), "expected 3 poles") && contains(e.what(), "got 4")) << e.what();
  }
}

TEST(WeightsConfig, InfeasibleDesignIsAnInputErrorAtThePoles) {
  // A lightly damped low-frequency pair: no Q >= 0 explains the gain (see test_weights_design).
  const InputError e = errorOf("weights: {design: {poles: [-300, [-5, 30]]}}", /*resolve=*/true);
  EXPECT_EQ(e.key(), "weights.design.poles");
  EXPECT_TRUE(contains(e.what(), "not LQR-optimal") && contains(e.what(), "infeasible")) << e.what();
}
