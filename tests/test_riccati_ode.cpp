// The time-varying Riccati differential equation (backward CVODES, scaled, stored).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/riccati_ode.hpp"

using namespace shaketraj;

namespace {

// Time after which the finite-horizon solution is within `rel` of the ARE: the error decays
// like exp(2 Re(lambda_slowest) (T - t)) with lambda the closed-loop eigenvalues.
double settlingTime(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& P,
                    const Eigen::MatrixXd& R, double rel) {
  const Eigen::MatrixXd K = R.llt().solve(B.transpose() * P);
  const Eigen::VectorXcd ev = (A - B * K).eigenvalues();
  double slowest = -1e300;
  for (Eigen::Index i = 0; i < ev.size(); ++i) slowest = std::max(slowest, ev(i).real());
  return std::log(1.0 / rel) / (2.0 * -slowest);
}

void expectConvergesToAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R, const Eigen::VectorXd& D, const Eigen::VectorXd& Du) {
  const Eigen::MatrixXd Pare = solveContinuousAre(A, B, Q, R);
  // Horizon: converged to 1e-11 over the first tenth of it.
  const double Ts = settlingTime(A, B, Pare, R, 1e-11);
  const double T = 1.25 * Ts;
  auto coeffs = constantWeights(
      [&](double, Eigen::Ref<Eigen::MatrixXd> a, Eigen::Ref<Eigen::MatrixXd> b) {
        a = A;
        b = B;
      },
      Q, R);
  const RiccatiSolution sol = solveRiccati(coeffs, Eigen::MatrixXd::Zero(A.rows(), A.rows()), 0.0, T, D, Du);
  EXPECT_DOUBLE_EQ(sol.initialTime(), 0.0);
  EXPECT_DOUBLE_EQ(sol.finalTime(), T);
  const Eigen::MatrixXd Kare = R.llt().solve(B.transpose() * Pare);
  RiccatiSolution::Workspace w = sol.workspace();
  Eigen::MatrixXd P(A.rows(), A.rows()), K(B.cols(), A.rows());
  for (int i = 0; i <= 20; ++i) {
    const double t = (T - Ts) * i / 20.0;
    sol.cost(t, P, w);
    sol.gain(t, K, w);
    // Compare in the scaled coordinates (entrywise SI magnitudes differ by ~1e30 on the table).
    const Eigen::MatrixXd Ps = D.asDiagonal() * P * D.asDiagonal(), Pas = D.asDiagonal() * Pare * D.asDiagonal();
    EXPECT_LT((Ps - Pas).norm() / Pas.norm(), 1e-8) << "t = " << t;
    const Eigen::MatrixXd Ks = Du.cwiseInverse().asDiagonal() * K * D.asDiagonal();
    const Eigen::MatrixXd Kas = Du.cwiseInverse().asDiagonal() * Kare * D.asDiagonal();
    EXPECT_LT((Ks - Kas).norm() / Kas.norm(), 1e-8) << "t = " << t;
    EXPECT_EQ((P - P.transpose()).norm(), 0.0);
  }
  // Near T the solution is still far from the ARE (P(T) = 0): the horizon matters.
  EXPECT_GT((sol.cost(T) - Pare).norm(), 0.5 * Pare.norm());
}

}  // namespace

TEST(RiccatiOde, DoubleIntegratorConvergesToAre) {
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << 0.156, 0, 0, 0.395;
  R << 1.0;
  expectConvergesToAre(A, B, Q, R, Eigen::Vector2d::Ones(), Eigen::VectorXd::Ones(1));
}

TEST(RiccatiOde, TableLinearisationConvergesToAreInScaledCoordinates) {
  // The eq. 11 linearisation with the eq. 14 weights: the entries of P span ~3e-16 (dP, dP)
  // to ~1e3 (x, x) in SI, nineteen decades.
  const TableParams p = referenceTableA();
  const TableLinearization L = linearizeAtMidStroke(p);
  const Eigen::MatrixXd Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1e6);
  const ShaketableModel<double> model(p);
  expectConvergesToAre(L.A, L.B, Q, R, model.stateScale(), model.inputScale());
}

TEST(RiccatiOde, TimeVaryingOptimalCostIdentity) {
  // For x' = A(t)x + B u, u = -K(t)x, the closed-loop cost
  // int_t0^T x'Qx + u'Ru dt + x(T)'P_T x(T) equals x0'P(t0)x0 (the value function).
  Eigen::MatrixXd B(2, 1), Q(2, 2), R(1, 1), PT(2, 2);
  B << 0, 1;
  Q << 2.0, 0.3, 0.3, 0.5;
  R << 0.7;
  PT << 1.0, 0.2, 0.2, 3.0;
  auto A = [](double t) { return (Eigen::Matrix2d() << 0, 1, -(1 + 0.5 * std::sin(3 * t)), -0.1 * t).finished(); };
  auto coeffs = constantWeights(
      [&](double t, Eigen::Ref<Eigen::MatrixXd> a, Eigen::Ref<Eigen::MatrixXd> b) {
        a = A(t);
        b = B;
      },
      Q, R);
  const double T = 4.0;
  const RiccatiSolution sol = solveRiccati(coeffs, PT, 0.0, T, Eigen::Vector2d::Ones(), Eigen::VectorXd::Ones(1));

  // Closed loop with the running cost as a third state.
  class ClosedLoop final : public OdeRhs {
   public:
    ClosedLoop(const RiccatiSolution& s, decltype(A)& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
               const Eigen::MatrixXd& r)
        : s_(s), A_(a), B_(b), Q_(q), R_(r), w_(s.workspace()), K_(1, 2) {}
    bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> zd) override {
      s_.gain(t, K_, w_);
      const Eigen::Vector2d x = z.head<2>();
      const Eigen::VectorXd u = -K_ * x;
      zd.head<2>() = A_(t) * x + B_ * u;
      zd(2) = x.dot(Q_ * x) + u.dot(R_ * u);
      return true;
    }

   private:
    const RiccatiSolution& s_;
    decltype(A)& A_;
    const Eigen::MatrixXd &B_, &Q_, &R_;
    RiccatiSolution::Workspace w_;
    Eigen::MatrixXd K_;
  } loop(sol, A, B, Q, R);
  const Eigen::Vector3d z0(0.8, -0.5, 0.0);
  IntegratorOptions opt;
  opt.rtol = 1e-11;
  opt.atol = 1e-12;
  const Eigen::MatrixXd z = integrateOnGrid(loop, z0, {0.0, T}, Eigen::Vector3d::Ones(), opt);
  const Eigen::Vector2d xT = z.col(1).head<2>();
  const double closed_loop_cost = z(2, 1) + xT.dot(PT * xT);
  const double value = z0.head<2>().dot(sol.cost(0.0) * z0.head<2>());
  EXPECT_NEAR(closed_loop_cost, value, 1e-7 * value);
  EXPECT_GT(sol.stats().steps, 10);
}
