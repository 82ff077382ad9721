// Forward sensitivities: the state-transition matrix d x(T)/d x0.
#include <cvodes/cvodes.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "shaketraj/models/building.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/sensitivity.hpp"
#include "shaketraj/solvers/simulation.hpp"

using namespace shaketraj;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Spool drive: a smooth sine of a third of the spool stroke.
OpenLoopInput sineDrive(double amplitude, double hz) {
  return OpenLoopInput(1,
                       [=](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = amplitude * std::sin(2 * kPi * hz * t); });
}

// Central differences of x(T) along SI direction d (step eps in units of the state scale).
template <class M>
Eigen::VectorXd centralDifference(const M& model, InputLaw& u, const Eigen::VectorXd& x0, const Eigen::VectorXd& d,
                                  double T, double eps, const SimulationOptions& opt) {
  const Eigen::VectorXd xp = simulate(model, u, x0 + eps * d, 0.0, T, opt).trajectory.state.knotValues().rightCols(1);
  const Eigen::VectorXd xm = simulate(model, u, x0 - eps * d, 0.0, T, opt).trajectory.state.knotValues().rightCols(1);
  return (xp - xm) / (2 * eps);
}

// Relative error of Phi d against central differences in 20 random directions (scaled
// coordinates: the error is measured in units of the state scale).
template <class M>
void checkAgainstFiniteDifferences(const M& model, InputLaw& u, const Eigen::VectorXd& x0, double T) {
  SensitivityOptions sopt;
  sopt.integrator.rtol = 1e-10;
  sopt.integrator.atol = 1e-12;
  const StateTransition st = computeStateTransition(model, u, x0, 0.0, T, sopt);
  SimulationOptions opt;
  opt.integrator = sopt.integrator;
  const Eigen::VectorXd D = model.stateScale();
  const Eigen::VectorXd xT = simulate(model, u, x0, 0.0, T, opt).trajectory.state.knotValues().rightCols(1);
  EXPECT_LT((st.final_state - xT).cwiseQuotient(D).lpNorm<Eigen::Infinity>(), 1e-8);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd r(x0.size());
    for (Eigen::Index j = 0; j < r.size(); ++j) r(j) = uni(rng);
    const Eigen::VectorXd d = D.cwiseProduct(r);
    // eps = 1e-3 of the state scale: the truncation error (~eps^2) stays below 1e-6 while
    // the integration noise (~rtol/eps) is 1e-7; smaller steps are noise-dominated.
    const Eigen::VectorXd fd = centralDifference(model, u, x0, d, T, 1e-3, opt);
    const Eigen::VectorXd an = st.sensitivity * d;
    const double err = (fd - an).cwiseQuotient(D).norm() / an.cwiseQuotient(D).norm();
    EXPECT_LT(err, 1e-5) << "direction " << i;
  }
}

}  // namespace

TEST(StateTransition, TableMatchesCentralDifferences) {
  const TableParams p = referenceTableA();
  const ShaketableModel<double> table(p);
  OpenLoopInput u = sineDrive(p.u_max / 3, 5.0);
  checkAgainstFiniteDifferences(table, u, Eigen::Vector4d::Zero(), 0.3);
}

TEST(StateTransition, TimeVaryingHybridMatchesCentralDifferences) {
  // The hybrid model depends on t through the shaker force on floor 2.
  const TableParams p = referenceTableA();
  const HybridModel<double> hybrid(p, BuildingParams{}, SineForce{});
  OpenLoopInput u = sineDrive(p.u_max / 3, 2.0);
  checkAgainstFiniteDifferences(hybrid, u, Eigen::Matrix<double, 6, 1>::Zero(), 0.3);
}

TEST(StateTransition, LtiEqualsMatrixExponential) {
  const BuildingModel<double> building(BuildingParams{});
  OpenLoopInput w = sineDrive(2000.0, 2.0);
  const double T = 1.3;
  SensitivityOptions opt;
  opt.integrator.rtol = 1e-11;
  opt.integrator.atol = 1e-13;
  for (bool staggered : {true, false}) {
    opt.staggered_corrector = staggered;
    const Eigen::Vector4d x0(0.01, -0.02, 0.005, 0.03);
    const StateTransition st = computeStateTransition(building, w, x0, 0.0, T, opt);
    const Eigen::Matrix4d Phi = (building.A() * T).exp();
    EXPECT_LT((st.sensitivity - Phi).norm() / Phi.norm(), 1e-8) << "staggered = " << staggered;
  }
}

TEST(StateTransition, ClosedLoopFeedbackEqualsMatrixExponential) {
  // u = mu + K (alpha - x): the sensitivity RHS must carry f_u du/dx = -B K.
  const BuildingModel<double> building(BuildingParams{});
  Trajectory ref;
  ref.state = HermiteTrajectory(4);
  ref.input = HermiteTrajectory(1);
  for (double t : {0.0, 2.0}) {
    ref.state.append(t, Eigen::Vector4d(0.01, 0, 0.02, 0), Eigen::Vector4d::Zero());
    ref.input.append(t, Eigen::VectorXd::Constant(1, 100.0), Eigen::VectorXd::Zero(1));
  }
  const Eigen::RowVector4d K(2e4, 3e3, -1e4, 5e2);
  FeedbackInput law(ref, [&](double, Eigen::Ref<Eigen::MatrixXd> k) { k = K; });
  SensitivityOptions opt;
  opt.integrator.rtol = 1e-11;
  opt.integrator.atol = 1e-13;
  const double T = 1.1;
  const StateTransition st = computeStateTransition(building, law, Eigen::Vector4d::Zero(), 0.0, T, opt);
  const Eigen::Matrix4d Phi = ((building.A() - building.B() * K) * T).exp();
  EXPECT_LT((st.sensitivity - Phi).norm() / Phi.norm(), 1e-8);
}

TEST(StateTransition, DirectionalSeedsEqualPhiTimesSeed) {
  const BuildingModel<double> building(BuildingParams{});
  OpenLoopInput w = sineDrive(2000.0, 2.0);
  Eigen::MatrixXd seed(4, 2);
  seed << 1, 0.5, -2, 0, 0.3, 1e-3, 0, 4;
  const StateTransition full = computeStateTransition(building, w, Eigen::Vector4d::Zero(), 0.0, 0.7);
  ModelDynamics<BuildingModel<double>> f(building);
  const StateTransition dir = computeStateTransition(f, w, Eigen::Vector4d::Zero(), 0.0, 0.7, seed);
  EXPECT_EQ(dir.sensitivity.cols(), 2);
  EXPECT_LT((dir.sensitivity - full.sensitivity * seed).norm() / (full.sensitivity * seed).norm(), 1e-6);
}

TEST(StateTransition, FailureIsDiagnosed) {
  // Too few steps allowed for the horizon: CVODES gives up, and the error says when, in
  // which call and with which flag.
  const TableParams p = referenceTableA();
  const ShaketableModel<double> table(p);
  OpenLoopInput u = sineDrive(p.u_max, 0.5);
  SensitivityOptions opt;
  opt.integrator.max_steps = 50;
  try {
    computeStateTransition(table, u, Eigen::Vector4d::Zero(), 0.0, 5.0, opt);
    FAIL() << "expected an IntegrationError";
  } catch (const IntegrationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("CVode"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CV_TOO_MUCH_WORK"), std::string::npos) << msg;
    EXPECT_GT(e.time(), 0.0);
    EXPECT_EQ(e.flag(), CV_TOO_MUCH_WORK);
  }
}
