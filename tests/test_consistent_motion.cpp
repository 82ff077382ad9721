// Consistent position and velocity (paper eq. 13, docs/problems.md): the backward-forward filter
// against an independent brute-force least-squares solution, exactness of eval(t), the
// integrals, the end values and the high-pass character.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "shaketraj/io/record.hpp"
#include "shaketraj/signal/consistent_motion.hpp"

using namespace shaketraj;

namespace {

// A deterministic, broadband test signal with a nonzero mean (so that the drift matters).
Accelerogram testSignal(std::size_t n, double dt) {
  Accelerogram r;
  r.dt = dt;
  r.t0 = 0.0;
  r.a.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    r.a[k] =
        0.3 + 2.0 * std::sin(7.0 * t) + std::cos(23.0 * t + 0.4) * std::exp(-0.5 * t) + 0.5 * std::sin(61.0 * t * t);
  }
  return r;
}

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Brute force: the optimum of eq. 13 for piecewise-linear a solves, on each interval, the
// Euler-Lagrange equation r p'''' - q_v p'' + q_p p = r a'' = 0, with p, p' continuous. So
// restricting p to that 2N-parameter family (p'' and p''' free at each interval start) loses
// nothing; the exact quadratic cost of the family (Van Loan integrals) is minimised by one
// dense least-squares solve, with no Riccati equation and no co-state. Returns p, p', p'' at
// the grid points.
struct BruteForce {
  std::vector<double> x, v, ac;
};
BruteForce bruteForceLeastSquares(const Accelerogram& rec, const ConsistentMotionOptions& o,
                                  const Eigen::Matrix2d& P1) {
  const std::size_t N = rec.size() - 1;  // intervals
  const double h = rec.dt;
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Zero();  // (p, p', p'', p''', a, a')
  F(0, 1) = F(1, 2) = F(2, 3) = 1.0;
  F(3, 0) = -o.q_p / o.r;
  F(3, 2) = o.q_v / o.r;
  F(4, 5) = 1.0;
  Eigen::Matrix<double, 6, 6> W = Eigen::Matrix<double, 6, 6>::Zero();  // q_p p^2 + q_v p'^2 + r (p'' - a)^2
  W(0, 0) = o.q_p;
  W(1, 1) = o.q_v;
  W(2, 2) = o.r;
  W(4, 4) = o.r;
  W(2, 4) = W(4, 2) = -o.r;
  Eigen::Matrix<double, 12, 12> VL = Eigen::Matrix<double, 12, 12>::Zero();
  VL.topLeftCorner<6, 6>() = -F.transpose();
  VL.topRightCorner<6, 6>() = W;
  VL.bottomRightCorner<6, 6>() = F;
  const Eigen::Matrix<double, 12, 12> EVL = (VL * h).exp();
  const Eigen::Matrix<double, 6, 6> Phi = EVL.bottomRightCorner<6, 6>();
  Eigen::Matrix<double, 6, 6> G = Phi.transpose() * EVL.topRightCorner<6, 6>();
  G = 0.5 * (G + G.transpose()).eval();
  // G = L L' (G is positive semidefinite).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eg(G);
  const Eigen::Matrix<double, 6, 6> L = eg.eigenvectors() * eg.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  Eigen::LLT<Eigen::Matrix2d> lp(P1);
  const Eigen::Matrix2d LP = lp.matrixL();

  const Eigen::Index nu = static_cast<Eigen::Index>(2 * N);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(6 * N + 2), nu);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(A.rows());
  // State (p, p') at the start of interval k as Jx * theta + gx.
  Eigen::MatrixXd Jx = Eigen::MatrixXd::Zero(2, nu);
  Eigen::Vector2d gx = Eigen::Vector2d::Zero();
  std::vector<Eigen::MatrixXd> Js;
  std::vector<Eigen::Vector2d> gs;
  for (std::size_t k = 0; k < N; ++k) {
    Js.push_back(Jx);
    gs.push_back(gx);
    Eigen::MatrixXd JZ = Eigen::MatrixXd::Zero(6, nu);
    Eigen::Matrix<double, 6, 1> gZ = Eigen::Matrix<double, 6, 1>::Zero();
    JZ.topRows(2) = Jx;
    gZ.head<2>() = gx;
    JZ(2, static_cast<Eigen::Index>(2 * k)) = 1.0;
    JZ(3, static_cast<Eigen::Index>(2 * k + 1)) = 1.0;
    gZ(4) = rec.a[k];
    gZ(5) = (rec.a[k + 1] - rec.a[k]) / h;
    const auto row = static_cast<Eigen::Index>(6 * k);
    A.middleRows(row, 6) = L.transpose() * JZ;
    b.segment<6>(row) = -(L.transpose() * gZ);
    Jx = Phi.topRows<2>() * JZ;
    gx = Phi.topRows<2>() * gZ;
  }
  A.bottomRows(2) = LP.transpose() * Jx;
  b.tail<2>() = -(LP.transpose() * gx);
  // The cost is 1/2 sum ||.||^2 over both parts, so the same scaling everywhere.
  const Eigen::VectorXd theta = A.colPivHouseholderQr().solve(b);
  BruteForce out;
  for (std::size_t k = 0; k < N; ++k) {
    const Eigen::Vector2d xk = Js[k] * theta + gs[k];
    out.x.push_back(xk(0));
    out.v.push_back(xk(1));
    out.ac.push_back(theta(static_cast<Eigen::Index>(2 * k)));
  }
  const Eigen::Vector2d xN = Jx * theta + gx;
  out.x.push_back(xN(0));
  out.v.push_back(xN(1));
  return out;
}

}  // namespace

TEST(ConsistentMotion, AgreesWithBruteForceLeastSquares) {
  const Accelerogram rec = testSignal(101, 0.02);
  for (const ConsistentMotionOptions& o :
       {ConsistentMotionOptions{}, ConsistentMotionOptions::fromCorner(0.5, 0.9, 2.0)}) {
    const ConsistentMotion m(rec, o);
    // Closed-form ARE of the double integrator: P12 = sqrt(q_p r), P22 = sqrt(r (q_v + 2 P12)), P11 = P12 P22 / r.
    Eigen::Matrix2d P1;
    const double p12 = std::sqrt(o.q_p * o.r), p22 = std::sqrt(o.r * (o.q_v + 2.0 * p12));
    P1 << p12 * p22 / o.r, p12, p12, p22;
    EXPECT_LT((m.terminalWeight() - P1).norm(), 1e-12 * P1.norm());
    const BruteForce bf = bruteForceLeastSquares(rec, o, P1);
    const double sx = maxAbs(bf.x), sv = maxAbs(bf.v), sa = maxAbs(bf.ac);
    for (std::size_t k = 0; k < rec.size(); ++k) {
      EXPECT_NEAR(m.position()[k], bf.x[k], 1e-8 * sx) << k;
      EXPECT_NEAR(m.velocity()[k], bf.v[k], 1e-8 * sv) << k;
      if (k + 1 < rec.size()) {
        EXPECT_NEAR(m.correctedAcceleration()[k], bf.ac[k], 1e-8 * sa) << k;
      }
    }
  }
}

TEST(ConsistentMotion, VelocityAndPositionAreExactIntegralsOfCorrectedAcceleration) {
  const Accelerogram rec = testSignal(201, 0.01);
  const ConsistentMotion m(rec);
  // 8-point Gauss-Legendre is exact to rounding for the smooth a_c on one short interval.
  static const double gx[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                               0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double gw[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                               0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double sv = maxAbs(m.velocity()), sx = maxAbs(m.position());
  for (std::size_t k = 0; k + 1 < rec.size(); ++k) {
    double int_a = 0.0, int_v = 0.0;
    for (int i = 0; i < 8; ++i) {
      const ConsistentMotion::Point p = m.eval(m.time(k) + 0.5 * rec.dt * (1.0 + gx[i]));
      int_a += 0.5 * rec.dt * gw[i] * p.a_c;
      int_v += 0.5 * rec.dt * gw[i] * p.v;
    }
    EXPECT_NEAR(m.velocity()[k + 1] - m.velocity()[k], int_a, 1e-12 * sv) << k;
    EXPECT_NEAR(m.position()[k + 1] - m.position()[k], int_v, 1e-12 * sx) << k;
  }
}

TEST(ConsistentMotion, EvalIsExactNotInterpolated) {
  const Accelerogram rec = testSignal(301, 0.02);
  const ConsistentMotion m(rec);
  for (std::size_t k = 0; k < rec.size(); k += 7) {
    const ConsistentMotion::Point p = m.eval(m.time(k));
    EXPECT_EQ(p.x, m.position()[k]);
    EXPECT_EQ(p.v, m.velocity()[k]);
    EXPECT_EQ(p.a_c, m.correctedAcceleration()[k]);
  }
  // The same piecewise-linear a(t) sampled 4 times finer is the same continuous problem, so
  // the fine solution at the new samples must equal eval() of the coarse one there.
  Accelerogram fine = rec;
  fine.dt = rec.dt / 4.0;
  fine.a.clear();
  for (std::size_t k = 0; k + 1 < rec.size(); ++k)
    for (int j = 0; j < 4; ++j) fine.a.push_back(rec.a[k] + (rec.a[k + 1] - rec.a[k]) * j / 4.0);
  fine.a.push_back(rec.a.back());
  const ConsistentMotion mf(fine);
  const double sx = maxAbs(mf.position()), sv = maxAbs(mf.velocity()), sa = maxAbs(mf.correctedAcceleration());
  double max_lin_err = 0.0;
  for (std::size_t j = 0; j < fine.size(); ++j) {
    const ConsistentMotion::Point p = m.eval(mf.time(j));
    EXPECT_NEAR(p.x, mf.position()[j], 1e-11 * sx) << j;
    EXPECT_NEAR(p.v, mf.velocity()[j], 1e-11 * sv) << j;
    EXPECT_NEAR(p.a_c, mf.correctedAcceleration()[j], 1e-11 * sa) << j;
    const std::size_t k = std::min(j / 4, rec.size() - 2);
    const double f = static_cast<double>(j - 4 * k) / 4.0;
    const double lin = m.velocity()[k] + f * (m.velocity()[k + 1] - m.velocity()[k]);
    max_lin_err = std::max(max_lin_err, std::abs(lin - mf.velocity()[j]));
  }
  // Linear interpolation would be visibly worse (this is why eval exists).
  EXPECT_GT(max_lin_err, 1e-6 * sv);
  EXPECT_THROW(m.eval(m.endTime() + rec.dt), std::out_of_range);
}

// eval() sums the Taylor series of exp(M tau) when ||M tau|| <= 1 and falls back on the
// Pade exponential otherwise; both must reproduce the exact solution of the refined record.
TEST(ConsistentMotion, EvalIsExactOnTheTaylorAndThePadePaths) {
  struct Case {
    double dt;
    ConsistentMotionOptions options;
  };
  const Case cases[] = {{0.02, ConsistentMotionOptions{}}, {0.25, ConsistentMotionOptions::fromCorner(2.0)}};
  for (const Case& c : cases) {
    const Accelerogram rec = testSignal(41, c.dt);
    const ConsistentMotion m(rec, c.options);
    Accelerogram fine = rec;
    fine.dt = rec.dt / 8.0;
    fine.a.clear();
    for (std::size_t k = 0; k + 1 < rec.size(); ++k)
      for (int j = 0; j < 8; ++j) fine.a.push_back(rec.a[k] + (rec.a[k + 1] - rec.a[k]) * j / 8.0);
    fine.a.push_back(rec.a.back());
    const ConsistentMotion mf(fine, c.options);
    const double sx = maxAbs(mf.position()), sv = maxAbs(mf.velocity()), sa = maxAbs(mf.correctedAcceleration());
    for (std::size_t j = 0; j < fine.size(); ++j) {
      const ConsistentMotion::Point p = m.eval(mf.time(j));
      EXPECT_NEAR(p.x, mf.position()[j], 1e-11 * sx) << "dt " << c.dt << " sample " << j;
      EXPECT_NEAR(p.v, mf.velocity()[j], 1e-11 * sv) << "dt " << c.dt << " sample " << j;
      EXPECT_NEAR(p.a_c, mf.correctedAcceleration()[j], 1e-11 * sa) << "dt " << c.dt << " sample " << j;
    }
  }
}

TEST(ConsistentMotion, SteadyStateIsZeroPhaseHighPassWithTheCorner) {
  // |H(w_c)|^2 = w^4/(w^4 + q_p/r) = 1/2 at the corner when q_v = 0, in phase.
  const ConsistentMotionOptions o;  // 0.1 Hz corner
  const double wc = std::pow(o.q_p / o.r, 0.25);
  EXPECT_NEAR(wc, 2.0 * std::numbers::pi * ConsistentMotionOptions::kDefaultCornerHz, 1e-12);
  Accelerogram rec;
  rec.dt = 0.01;
  const std::size_t n = 40001;  // 400 s
  for (std::size_t k = 0; k < n; ++k) rec.a.push_back(std::sin(wc * rec.dt * static_cast<double>(k)));
  const ConsistentMotion m(rec, o);
  // Least-squares fit of sin/cos on the middle, far from both transients.
  Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
  Eigen::Vector2d ya = Eigen::Vector2d::Zero(), yc = Eigen::Vector2d::Zero();
  for (std::size_t k = n / 4; k < 3 * n / 4; ++k) {
    const double t = rec.dt * static_cast<double>(k);
    const Eigen::Vector2d phi(std::sin(wc * t), std::cos(wc * t));
    N += phi * phi.transpose();
    ya += phi * rec.a[k];
    yc += phi * m.correctedAcceleration()[k];
  }
  const Eigen::Vector2d ca = N.ldlt().solve(ya), cc = N.ldlt().solve(yc);
  EXPECT_NEAR(cc(0) / ca(0), 0.5, 1e-4);  // gain 1/2
  EXPECT_NEAR(cc(1) / ca(0), 0.0, 1e-4);  // no phase shift
}

TEST(ConsistentMotion, ElCentroFiguresAndEndValues) {
  const std::string path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv";
  RecordSpec s;
  s.path = path;
  const Accelerogram rec = readRecord(s);
  const ConsistentMotion m(rec);
  const double pgd = maxAbs(m.position()), pgv = maxAbs(m.velocity());
  const double xT = m.position().back(), vT = m.velocity().back();
  std::printf("El Centro: PGA %.4f m/s^2, PGD(x_d) %.4f m, peak v_d %.4f m/s, x_d(T) %.3e m, v_d(T) %.3e m/s\n",
              maxAbs(rec.a), pgd, pgv, xT, vT);
  // The record is in the stroke of table A (x0 = 0.25 m) and its velocity a table can reach.
  EXPECT_GT(pgd, 0.02);
  EXPECT_LT(pgd, 0.25);
  // The record ends in motion (a long-period oscillation of ~2 cm in its last seconds), so
  // x_d(T) is not zero by itself; with ground at rest appended (4 corner periods), the table
  // comes to rest: the closed loop decays like exp(-w_c t / sqrt(2)), about 1e-8 after 40 s.
  ConsistentMotionOptions o;
  o.rest_tail = 4.0 / ConsistentMotionOptions::kDefaultCornerHz;
  const ConsistentMotion mt(rec, o);
  EXPECT_EQ(mt.size(), rec.size() + 2000);
  std::printf("El Centro with a %.0f s rest tail: x_d(end) %.3e m, v_d(end) %.3e m/s\n", o.rest_tail,
              mt.position().back(), mt.velocity().back());
  EXPECT_LT(std::abs(mt.position().back()), 1e-6 * pgd);
  EXPECT_LT(std::abs(mt.velocity().back()), 1e-6 * pgv);
  EXPECT_NEAR(maxAbs(mt.position()), pgd, 1e-2 * pgd);
}
