// PRONTO on its discrete back end (solvers/pronto_discrete.hpp): the RK4 step map's
// derivatives, the discrete adjoint gradient and the directional derivative of the projected
// cost against finite differences, quadratic convergence, grid convergence to the continuous
// back end's optimum, and the barrier continuation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <random>
#include <type_traits>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/core/riccati.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/problems/drive_iteration.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/solvers/pronto.hpp"
#include "shaketraj/solvers/pronto_discrete.hpp"

using namespace shaketraj;
using Model = ShaketableModel<double>;
using DP = DiscreteBackend<Model>;
using Problem = DiscreteProblem<Model>;
using StepMap = Rk4StepMap<Model>;

namespace {

// The driver's and the discrete back end's settings together.
struct DiscreteSettings {
  ProntoOptions pronto;
  DiscreteBackendOptions discrete;
};
Solution<Model> solveDiscrete(const TrackingProblem<Model>& pr, const DiscreteSettings& o,
                              const Solution<Model>* warm = nullptr) {
  return solveProntoDiscrete(pr, o.pronto, o.discrete, warm);
}

// The smooth desired motion of tests/test_pronto.cpp: a windowed 2 Hz + 7 Hz displacement
// with the differential pressure its inertia needs.
struct SmoothMotion {
  TableParams p;
  double T = 1.0;
  void operator()(double t, Model::State& xd, Model::Input& ud) const {
    const double w1 = 2 * M_PI * 2, w2 = 2 * M_PI * 7;
    const double wt = M_PI / T;
    const double a1 = 0.01, a2 = 0.002;
    const double s = std::sin(wt * t), c = std::cos(wt * t);
    const double e = s * s, de = 2 * s * c * wt, dde = 2 * wt * wt * (c * c - s * s);
    const double g = a1 * std::sin(w1 * t) + a2 * std::sin(w2 * t);
    const double dg = a1 * w1 * std::cos(w1 * t) + a2 * w2 * std::cos(w2 * t);
    const double ddg = -a1 * w1 * w1 * std::sin(w1 * t) - a2 * w2 * w2 * std::sin(w2 * t);
    xd << e * g, de * g + e * dg, p.Mt / p.Ap * (dde * g + 2 * de * dg + e * ddg), 0.0;
    ud.setZero();
  }
};

// Whether a test problem carries the table's spool and stroke bounds.
enum class Bounds { None, Table };

TrackingProblem<Model> makeProblem(const Model& m, double T, Bounds bounds) {
  TrackingProblem<Model> pr;
  pr.model = &m;
  pr.T = T;
  pr.reference = SmoothMotion{m.params(), T};
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  pr.R(0, 0) = 1e6;
  const TableLinearization L = linearizeAtMidStroke(m.params());
  pr.P1 = solveContinuousAre(L.A, L.B, pr.Q, pr.R);
  if (bounds == Bounds::Table) {
    pr.addBounds(4, -m.params().u_max, m.params().u_max, "spool u");
    pr.addBounds(0, -0.245, 0.245, "table x");
  }
  return pr;
}

// A scaled point away from equilibrium: moving table, loaded chambers, spool open.
void testPoint(Model::State& x, Model::Input& u) {
  x << 0.2, -0.3, 0.25, 0.05;
  u << 0.4;
}

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

}  // namespace

// The step's variables y = (x, u0, u1) as one vector, and back.
using VecY = Eigen::Matrix<double, StepMap::NY, 1>;
VecY stepVariables(const Model::State& x, const Model::Input& u0, const Model::Input& u1) {
  VecY y;
  y << x, u0, u1;
  return y;
}

// Phi_y and c_y (forward tangents of the stages) against central differences of the step.
TEST(DiscretePronto, StepMapJacobianMatchesCentralDifferences) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.01, Bounds::Table);
  Problem S(pr, 1e-3);
  S.epsilon = 1e-3;
  S.barrier.delta = 0.5;  // puts the spool slack (0.6) in the -log part, x's in the quadratic
  StepMap phi(S);
  Model::State x;
  Model::Input u0, u1;
  testPoint(x, u0);
  u1 << -0.3;  // the input changes sign over the step
  const int k = 3;
  StepMap::MatXY J;
  StepMap::RowY c;
  phi.linearize(k, x, u0, u1, false, J, c);
  StepMap::MatXY Jfd;
  StepMap::RowY cfd;
  const double eps = 1e-6;
  const VecY y = stepVariables(x, u0, u1);
  for (int j = 0; j < StepMap::NY; ++j) {
    VecY yp = y, ym = y;
    yp(j) += eps;
    ym(j) -= eps;
    Model::State np, nm;
    StepMap::StepCost cp, cm;
    double ms = 1e300;
    ASSERT_TRUE(phi.advance(k, yp.head<4>(), yp.segment<1>(4), yp.tail<1>(), np, cp, ms));
    ASSERT_TRUE(phi.advance(k, ym.head<4>(), ym.segment<1>(4), ym.tail<1>(), nm, cm, ms));
    Jfd.col(j) = (np - nm) / (2 * eps);
    cfd(j) = (cp.cost - cm.cost) / (2 * eps);
  }
  EXPECT_LT(relErr(J, Jfd), 1e-7) << J << "\n\n" << Jfd;
  EXPECT_LT(relErr(c, cfd), 1e-7) << c << "\n" << cfd;
  // jacobian(), the regulator's sweep, gives linearize()'s Phi_y exactly
  StepMap::MatXY J2;
  phi.jacobian(k, x, u0, u1, J2);
  EXPECT_EQ(J2, J);
  // both inputs matter: the step is not a held input
  EXPECT_GT(J.col(4).norm(), 0.1 * J.col(5).norm());
  EXPECT_GT(J.col(5).norm(), 0.1 * J.col(4).norm());
  Model::State xn;
  StepMap::StepCost sc;
  double ms = 1e300;
  phi.advance(k, x, u0, u1, xn, sc, ms);
  EXPECT_LT(ms, 1.0);
}

// Hess(lambda' Phi + c) by the second-order adjoint of the stages against central
// differences of the gradient lambda' Phi_y + c_y, for the problem `pr` at the scaled step
// variables (x, u0, u1) and co-state `lambda` (step 5 of 1 ms steps, barrier weight 1e-3).
template <class M>
void checkContractedHessian(const TrackingProblem<M>& pr, const typename M::State& x, const typename M::Input& u0,
                            const typename M::Input& u1, const typename M::State& lambda) {
  using SM = Rk4StepMap<M>;
  using Y = Eigen::Matrix<double, SM::NY, 1>;
  DiscreteProblem<M> S(pr, 1e-3);
  S.epsilon = 1e-3;
  S.barrier.delta = 0.5;
  SM phi(S);
  const int k = 5;
  auto gradient = [&](const Y& y) {
    typename SM::MatXY J;
    typename SM::RowY c;
    phi.linearize(k, y.template head<M::nx>(), y.template segment<M::nu>(M::nx), y.template tail<M::nu>(), false, J, c);
    const Y g = J.transpose() * lambda + c.transpose();
    return g;
  };
  typename SM::MatY Hfd;
  const double eps = 1e-5;
  Y y;
  y << x, u0, u1;
  for (int j = 0; j < SM::NY; ++j) {
    Y yp = y, ym = y;
    yp(j) += eps;
    ym(j) -= eps;
    Hfd.col(j) = (gradient(yp) - gradient(ym)) / (2 * eps);
  }
  typename SM::MatXY J;
  typename SM::RowY c;
  phi.linearize(k, x, u0, u1, true, J, c);
  using MatU = Eigen::Matrix<double, M::nu, M::nu>;
  typename SM::MatY W, Wgn;
  const auto full = [](const MatU&, const MatU&) { return 1.0; };
  const auto none = [](const MatU&, const MatU&) { return 0.0; };
  EXPECT_EQ(phi.contract(lambda, full, W), 1.0);
  EXPECT_EQ(phi.contract(lambda, none, Wgn), 0.0);
  EXPECT_LT(relErr(W, Hfd), 1e-6) << W << "\n\n" << Hfd;
  EXPECT_LT((W - W.transpose()).norm(), 1e-12 * W.norm());
  // the dynamics' part is not negligible here (else the test would not test it)
  EXPECT_GT((W - Wgn).norm(), 1e-3 * Wgn.norm());
  // without the stage Hessians only the Gauss-Newton part is formed
  phi.linearize(k, x, u0, u1, false, J, c);
  typename SM::MatY W0;
  EXPECT_EQ(phi.contract(lambda, full, W0), 0.0);
  EXPECT_LT(relErr(W0, Wgn), 1e-15);
}

TEST(DiscretePronto, ContractedHessianMatchesCentralDifferences) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.01, Bounds::Table);
  Model::State x;
  Model::Input u0, u1;
  testPoint(x, u0);
  u1 << -0.3;
  checkContractedHessian(pr, x, u0, u1, Model::State(0.3, -1.2, 0.7, 0.25));
}

// The same for the table with a two-mode specimen: its weight couples the modes with the
// pressure (specimenStateWeight), its stage Hessians have only the table's rows and columns.
TEST(DiscretePronto, ContractedHessianWithASpecimenMatchesCentralDifferences) {
  using SM = SpecimenTableModel<Model, 2>;
  TableParams p = referenceTableA();
  p.specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}};
  const SM m(p);
  const Model table(p);
  const TrackingProblem<Model> bare = makeProblem(table, 0.01, Bounds::None);
  TrackingProblem<SM> pr;
  pr.model = &m;
  pr.T = bare.T;
  pr.reference = [ref = bare.reference](double t, SM::State& xd, SM::Input& ud) {
    Model::State x4;
    ref(t, x4, ud);
    xd.setZero();
    xd.head<4>() = x4;
  };
  pr.Q = specimenStateWeight(p, bare.Q);
  pr.R = bare.R;
  pr.P1 = specimenTerminalWeight(p, bare.Q, bare.R(0, 0));
  pr.addBounds(SM::nx, -p.u_max, p.u_max, "spool u");
  pr.addBounds(0, -0.245, 0.245, "table x");
  Model::State x4;
  SM::Input u0, u1;
  testPoint(x4, u0);
  u1 << -0.3;
  SM::State x, lambda;
  x << x4, 0.3, -0.2, 0.1, 0.4;
  lambda << 0.3, -1.2, 0.7, 0.25, -0.4, 0.9, 0.2, -0.6;
  checkContractedHessian(pr, x, u0, u1, lambda);
}

// The components the table models declare affine (hessian_nonzero, model.hpp) are affine:
// their Jacobian rows do not change under central differences at random points, calcHess
// leaves their Hessians exactly zero, and the scaled contraction that skips them equals the
// full sum over every component.
template <class M>
void checkDeclaredAffineRows() {
  const M m(referenceTableA());
  const Eigen::Vector4d sx = m.stateScale();
  const double su = m.inputScale()(0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ud(-0.6, 0.6);
  for (int trial = 0; trial < 5; ++trial) {
    typename M::State x;
    typename M::Input u;
    for (int i = 0; i < 4; ++i) x(i) = ud(rng) * sx(i);
    if constexpr (std::is_same_v<M, ShaketableChamberModel<double>>)  // chamber pressures inside (Pr, Ps)
      for (int i = 2; i < 4; ++i) x(i) = m.params().Pr + (0.5 + 0.5 * ud(rng)) * (m.params().Ps - m.params().Pr);
    u(0) = ud(rng) * su;
    typename M::Data d, dp, dm;
    m.calcHess(d, x, u, 0.0);
    for (int i = 0; i < 4; ++i) {
      if (hessianMayBeNonzero<M>(i)) continue;
      EXPECT_TRUE(d.H[static_cast<std::size_t>(i)].isZero(0.0)) << "row " << i;
      for (int j = 0; j < 5; ++j) {
        typename M::State xp = x, xm = x;
        typename M::Input up = u, um = u;
        const double e = 1e-6 * (j < 4 ? sx(j) : su);
        if (j < 4) {
          xp(j) += e;
          xm(j) -= e;
        } else {
          up(0) += e;
          um(0) -= e;
        }
        m.calcDiff(dp, xp, up, 0.0);
        m.calcDiff(dm, xm, um, 0.0);
        EXPECT_EQ((dp.Fx.row(i) - dm.Fx.row(i)).norm(), 0.0) << "row " << i << ", direction " << j;
        EXPECT_EQ(dp.Fu(i, 0) - dm.Fu(i, 0), 0.0) << "row " << i << ", direction " << j;
      }
    }
  }
}

TEST(DiscretePronto, DeclaredAffineRowsHaveNoHessian) {
  static_assert(!hessianMayBeNonzero<Model>(0) && !hessianMayBeNonzero<Model>(1) && hessianMayBeNonzero<Model>(2));
  checkDeclaredAffineRows<Model>();
  checkDeclaredAffineRows<ShaketableChamberModel<double>>();
  // the contraction that skips them against the full sum
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.01, Bounds::Table);
  const Problem S(pr, 1e-3);
  Model::State x;
  Model::Input u;
  testPoint(x, u);
  Model::Data d;
  m.calcHess(d, x.cwiseProduct(S.sx), u.cwiseProduct(S.su), 0.0);
  const Model::State w(0.3, -1.2, 0.7, 0.25);
  Eigen::Matrix<double, 5, 5> full = Eigen::Matrix<double, 5, 5>::Zero();
  for (int i = 0; i < 4; ++i) full += (w(i) / S.sx(i)) * d.H[static_cast<std::size_t>(i)];
  full = (S.sy.asDiagonal() * full * S.sy.asDiagonal()).eval();
  const Eigen::Matrix<double, 5, 5> skipped = S.scaledContraction(d.H, w);
  EXPECT_GT(full.norm(), 0.0);
  EXPECT_LT(relErr(skipped, full), 1e-15);
}

// The running cost's barrier (the -log of the slacks above delta taken as one log of their
// product) against the sum of ApproximateBarrier::value over the constraints, with slacks
// on both sides of delta, and its minimum slack.
TEST(DiscretePronto, BarrierSumMatchesTheSumOfTheConstraintBarriers) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.01, Bounds::Table);
  Problem S(pr, 1e-3);
  S.epsilon = 1e-3;
  S.barrier.delta = 0.5;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ud(-0.95, 0.95);
  for (int trial = 0; trial < 20; ++trial) {
    Model::State x = Model::State::Zero(), xr = Model::State::Zero();
    Model::Input u, ur = Model::Input::Zero();
    x(0) = ud(rng) * 0.245 / S.sx(0);
    u(0) = ud(rng);
    double expected = 0.0, expected_min = 1e300;
    for (std::size_t j = 0; j < S.cb.size(); ++j) {
      const double s = S.slack(j, x, u);
      expected += S.barrier.value(s);
      expected_min = std::min(expected_min, s);
    }
    double tracking = 0.0, bar = 0.0, min_slack = 1e300;
    const double c = S.cost(x, u, xr, ur, &tracking, &bar, &min_slack);
    EXPECT_NEAR(bar, expected, 1e-14 * (1.0 + std::abs(expected)));
    EXPECT_EQ(min_slack, expected_min);
    EXPECT_NEAR(c, tracking + S.epsilon * expected, 1e-14 * (1.0 + std::abs(c)));
  }
}

// The discrete adjoint gradient of the open-loop cost of `pr` on steps h at the scaled input
// `u` (at the grid points), and Dh(xi) zeta of the projected cost for the Newton and the
// first-order direction, against central differences in random directions; the barrier at
// weight 1e-3 when `pr` has bounds.
template <class M>
void checkAdjointAndDecrement(const TrackingProblem<M>& pr, double h, const std::vector<typename M::Input>& u,
                              const std::string& what) {
  using DP = DiscreteBackend<M>;
  using Problem = DiscreteProblem<M>;
  using StepMap = Rk4StepMap<M>;
  using Input = typename M::Input;
  using State = typename M::State;
  Problem S(pr, h);
  S.epsilon = 1e-3;
  S.barrier.delta = 0.1;
  const int N = S.steps;
  ASSERT_EQ(u.size(), static_cast<std::size_t>(N) + 1) << what;
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  // the open-loop trajectory of an input
  auto openLoop = [&](const std::vector<Input>& v, typename DP::Iterate& it) {
    StepMap phi(S);
    it.x.assign(static_cast<std::size_t>(N) + 1, State::Zero());
    it.x[0] = S.p->x0.cwiseQuotient(S.sx);
    it.u = v;
    it.c.cost = 0;
    double ms = 1e300;
    for (int k = 0; k < N; ++k) {
      typename StepMap::StepCost c;
      const std::size_t kk = static_cast<std::size_t>(k);
      phi.advance(k, it.x[kk], v[kk], v[kk + 1], it.x[kk + 1], c, ms);
      it.c.cost += c.cost;
    }
    it.c.cost += S.terminal(it.x.back());
  };
  typename DP::Iterate xi;
  openLoop(u, xi);
  const ProntoOptions po;
  const DiscreteBackendOptions dbo;
  DP solver(po, dbo);
  std::vector<Input> g;
  solver.openLoopGradient(S, xi, g);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<Input> du(u.size()), up = u, um = u;
    double dj = 0;
    const double eps = 1e-5;
    for (std::size_t k = 0; k < u.size(); ++k) {
      du[k] << nd(rng);
      up[k] += eps * du[k];
      um[k] -= eps * du[k];
      dj += g[k].dot(du[k]);
    }
    typename DP::Iterate ip, im;
    openLoop(up, ip);
    openLoop(um, im);
    const double fd = (ip.c.cost - im.c.cost) / (2 * eps);
    EXPECT_LT(std::abs(dj - fd), 1e-6 * std::abs(fd))
        << what << ", trial " << trial << ": adjoint " << dj << ", FD " << fd;
  }
  // Dh(xi) zeta of the Newton and of the first-order direction against the projected cost
  for (bool newton : {true, false}) {
    std::string why;
    ASSERT_TRUE(solver.backward(S, xi, false, newton, &why)) << what << ": " << why;
    const double dh = solver.direction(S);
    typename DP::Iterate p0, pp, pm;
    ASSERT_TRUE(solver.rollout(S, xi, 0.0, true, p0));
    EXPECT_NEAR(p0.c.cost, xi.c.cost, 1e-14 * xi.c.cost) << what;  // a trajectory is its own projection
    const double gam = 1e-5;
    ASSERT_TRUE(solver.rollout(S, xi, gam, true, pp));
    ASSERT_TRUE(solver.rollout(S, xi, -gam, true, pm));
    const double fd = (pp.c.cost - pm.c.cost) / (2 * gam);
    EXPECT_LT(dh, 0.0) << what;
    EXPECT_LT(std::abs(dh - fd), 1e-6 * std::abs(fd))
        << what << ", newton " << newton << ": Dh " << dh << ", FD " << fd;
  }
}

TEST(DiscretePronto, AdjointGradientAndDecrementMatchFiniteDifferences) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.05, Bounds::Table);
  const double h = 1e-3;
  std::vector<Model::Input> u(51);  // a made-up smooth input at the grid points (scaled)
  for (std::size_t k = 0; k < u.size(); ++k) u[k] << 0.3 * std::sin(60.0 * h * static_cast<double>(k)) + 0.05;
  checkAdjointAndDecrement(pr, h, u, "smooth motion");
}

// The drive iteration's corrected problem (problems/drive_iteration.hpp): Example I of 0.1 s
// of the synthetic record, its reference shifted by the disturbance of a trial on a table
// 15 % heavier with a 20 % softer oil (1 % noise); the derivatives at the played drive, the
// plan on table A (a step of the iteration starts there).
TEST(DiscretePronto, TheDriveIterationsCorrectedProblemHasExactDerivatives) {
  RecordSpec rs;
  rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  const ConsistentMotion motion(readRecord(rs), ConsistentMotionOptions{});
  const TableParams p = referenceTableA();
  SeismicProblemSpec spec;
  spec.table = p;
  spec.t_begin = 2.0;
  spec.t_end = 2.1;
  spec.P1 = areTerminalWeight(p, spec.Q, spec.R);
  const double h = 1e-3;
  const SeismicResult plan = solveSeismic(motion, spec);
  ASSERT_TRUE(plan.solution.summary.converged()) << plan.solution.summary.fullReport();
  DriveScaling metres;
  metres.unit = CommandUnit::Metre;
  const std::vector<double> drive = seismicDrive(plan, 1.0 / h, 0.0, metres).u;
  ASSERT_EQ(drive.size(), 101u);
  TableParams truth = p;
  truth.Mt *= 1.15;
  truth.kappa *= 0.8;
  TrialEmulationOptions eo;
  eo.dt = h;
  eo.t0 = spec.t_begin;
  eo.noise_fraction = 0.01;
  const MeasuredTrial trial = emulateTrial(truth, drive, {}, eo);
  const TrialDisturbance d = trialDisturbance(motion, spec, trial);
  const Model m(p);
  const TrackingProblem<Model> pr = correctedProblem(motion, spec, m, d, h);
  // its reference is the desired motion less d, and the model's response plus d is the
  // table's noise-free response, to the noise left in d: the corrected problem's residuals at
  // the played drive are the table's
  const TrackingProblem<Model> plain = seismicProblem(motion, spec, m);
  const Eigen::MatrixXd X = simulateHeldDrive(p, spec.x0, drive, h);
  eo.noise_fraction = 0.0;
  const std::vector<double> xm = emulateTrial(truth, drive, {}, eo).channel(TrialChannel::x);
  double worst = 0, peak = 0;
  for (std::size_t k = 0; k < drive.size(); ++k) {
    const double t = h * static_cast<double>(k);
    Model::State xd, xs;
    Model::Input ud, us;
    plain.reference(t, xd, ud);
    pr.reference(t, xs, us);
    EXPECT_NEAR(xs(0), xd(0) - d.x[k], 1e-12 * (std::abs(xd(0)) + std::abs(d.x[k]) + 1e-9)) << k;
    EXPECT_NEAR(xs(2), xd(2) - p.Mt / p.Ap * d.a[k], 1e-9 * (std::abs(xd(2)) + 1.0)) << k;
    worst = std::max(worst, std::abs(X(0, static_cast<Eigen::Index>(k)) + d.x[k] - xm[k]));
    peak = std::max(peak, std::abs(xm[k]));
  }
  std::printf("model + d against the table's response: %.3g of its peak\n", worst / peak);
  EXPECT_LT(worst, 0.01 * peak);
  const double su = m.inputScale()(0);
  std::vector<Model::Input> u(drive.size());
  for (std::size_t k = 0; k < u.size(); ++k) u[k] << drive[k] / su;
  checkAdjointAndDecrement(pr, h, u, "corrected problem");
}

// Example I on a table carrying a two-mode specimen (problems/seismic_specimen.hpp), with and
// without a spool lag: 0.1 s of the synthetic record, the derivatives at a made-up drive.
TEST(DiscretePronto, TheSpecimenProblemHasExactDerivatives) {
  RecordSpec rs;
  rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  const ConsistentMotion motion(readRecord(rs), ConsistentMotionOptions{});
  for (const double tau : {0.0, 4e-3}) {
    SeismicProblemSpec spec;
    spec.table = referenceTableA();
    spec.table.valve_tau = tau;
    spec.table.specimen.modes = {{1600.0, 3.0, 0.02}, {400.0, 11.0, 0.03}};
    spec.t_begin = 2.0;
    spec.t_end = 2.1;
    spec.P1_specimen = specimenTerminalWeight(spec.table, spec.Q, spec.R);
    const SpecimenMotion sm(motion, spec.table.specimen);
    const Model bare(spec.table);
    const TrackingProblem<Model> tp = seismicProblem(motion, spec, bare);
    auto check = [&](const auto& m) {
      using M = std::decay_t<decltype(m)>;
      const TrackingProblem<M> pr = liftToSpecimenModel(tp, m, sm, spec.t_begin, *spec.P1_specimen);
      const double h = 1e-3;
      std::vector<typename M::Input> u(101);
      for (std::size_t k = 0; k < u.size(); ++k) u[k] << 0.05 * std::sin(45.0 * h * static_cast<double>(k)) - 0.01;
      checkAdjointAndDecrement(pr, h, u, tau > 0 ? "specimen with a lag" : "specimen");
    };
    if (tau > 0)
      check(SpecimenTableModel<ShaketableValveModel<double>, 2>(spec.table));
    else
      check(SpecimenTableModel<Model, 2>(spec.table));
  }
}

TEST(DiscretePronto, ConvergesQuadraticallyOnASmoothMotion) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 1.0, Bounds::None);
  DiscreteSettings o;
  o.pronto.tolerance = 1e-14;
  o.pronto.relative_tolerance = 1e-14;
  const auto sol = solveDiscrete(pr, o);
  const SolverSummary& s = sol.summary;
  RecordProperty("report", s.fullReport());
  ASSERT_EQ(s.status, SolverStatus::Converged) << s.fullReport();
  const auto& it = s.pronto->log;
  for (std::size_t i = 1; i < it.size(); ++i) EXPECT_LE(it[i].cost, it[i - 1].cost);
  ASSERT_GE(it.size(), 3u) << s.fullReport();
  const std::size_t n = it.size();
  // every Newton step near the optimum takes at least two orders off the decrement, and
  // the last one lands far below the CVODES PRONTO's accuracy floor (1e-9 of the cost)
  for (std::size_t i = n - 2; i < n; ++i) {
    EXPECT_TRUE(it[i].newton) << s.fullReport();
    EXPECT_LT(it[i].decrement, 1e-2 * it[i - 1].decrement) << s.fullReport();
  }
  EXPECT_LT(s.pronto->decrement, 1e-12 * s.pronto->cost) << s.fullReport();
  ASSERT_EQ(sol.t.size(), 1001u);
  EXPECT_DOUBLE_EQ(sol.t.back(), 1.0);
}

// As h -> 0 the discrete optimum tends to the continuous one (CVODES PRONTO). Measured on
// this 0.3 s window: relative errors 7.2e-4, 2.2e-5, 1.2e-6, 9.4e-8 at h = 4, 2, 1, 0.5 ms,
// i.e. order 5.0, 4.2, 3.6 per halving (RK4 with the input linear over each step is
// O(h^4); the last halving approaches the accuracy of the CVODES reference itself). A
// zero-order hold of the input costs O(h^2): 6.5e-2 ... 3.3e-5 on the same grids.
TEST(DiscretePronto, GridConvergesToTheCvodesOptimum) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.3, Bounds::Table);
  ProntoSolverOptions po;
  po.backend = ProntoBackend::Continuous;
  po.continuous = ContinuousBackendOptions::reference();
  po.driver.tolerance = 1e-12;
  const auto ref = solvePronto(pr, po);
  ASSERT_TRUE(ref.summary.converged()) << ref.summary.fullReport();
  const double J = ref.summary.objective;
  std::vector<double> err;
  std::string table;
  for (double h : {4e-3, 2e-3, 1e-3, 5e-4}) {
    DiscreteSettings o;
    o.discrete.step = h;
    o.pronto.tolerance = 1e-13;
    const auto sol = solveDiscrete(pr, o);
    ASSERT_TRUE(sol.summary.converged()) << sol.summary.fullReport();
    err.push_back(std::abs(sol.summary.objective - J) / J);
    char line[128];
    std::snprintf(line, sizeof line, "h %.2g ms  J %.12g  rel.err %.3e\n", 1e3 * h, sol.summary.objective, err.back());
    table += line;
  }
  RecordProperty("grid", table);
  std::printf("continuous J %.12g\n%s", J, table.c_str());
  for (std::size_t i = 1; i < err.size(); ++i) {
    const double order = std::log2(err[i - 1] / err[i]);
    EXPECT_GT(order, 3.3) << table;
  }
  EXPECT_LT(err[2], 5e-6) << table;  // h = 1 ms
  EXPECT_LT(err[3], 5e-7) << table;  // h = 0.5 ms
}

// Stability of explicit RK4 at the default 1 ms step on table A: inside its region at
// mid-stroke with mid-range pressures (the El Centro solutions), outside it in admissible
// corners (a chamber pressure within 1 % of a supply/return limit, away from mid-stroke),
// which is why the solver checks its result (rk4Amplification).
TEST(DiscretePronto, Rk4StabilityAcrossTheAdmissibleStates) {
  const TableParams p = referenceTableA();
  const Model m(p);
  Model::Data d;
  const double h = DiscreteBackendOptions{}.step;
  const double span = p.Ps - p.Pr;
  const Eigen::Vector4d sx = m.stateScale();
  // worst amplification and h|lambda| over a scan of states at stroke position x and
  // chamber pressures at `frac` of the span from the limits (and mid-range)
  auto scan = [&](double x, double frac, double& hl_max) {
    double worst = 0.0;
    hl_max = 0.0;
    for (double v : {-0.7, 0.0, 0.7})
      for (double P1 : {p.Pr + frac * span, p.Pr + 0.5 * span, p.Ps - frac * span})
        for (double P2 : {p.Pr + frac * span, p.Pr + 0.5 * span, p.Ps - frac * span})
          for (double u : {-p.u_max, -p.orifice.delta, 0.0, p.orifice.delta, p.u_max}) {
            m.calcDiff(d, Model::State(x, v, P1 - P2, P1 + P2 - (p.Ps + p.Pr)), Model::Input(u));
            const Eigen::Matrix4d hA = h * (sx.cwiseInverse().asDiagonal() * d.Fx * sx.asDiagonal());
            double hl = 0.0;
            worst = std::max(worst, rk4Amplification<4>(hA, &hl));
            hl_max = std::max(hl_max, hl);
          }
    return worst;
  };
  double hl = 0.0;
  // the oil column at rest, mid-stroke: no eigenvalue computation needed (||h A|| <= kRk4SafeRadius)
  m.calcDiff(d, Model::State::Zero(), Model::Input::Zero());
  EXPECT_EQ(rk4Amplification<4>(Eigen::Matrix4d(h * (sx.cwiseInverse().asDiagonal() * d.Fx * sx.asDiagonal()))), 0.0);
  EXPECT_LE(scan(0.0, 0.25, hl), 1.0) << "mid-stroke, pressures in the middle half: h|lambda| " << hl;
  EXPECT_LE(scan(0.1, 0.25, hl), 1.0) << "x = 0.1 m, pressures in the middle half: h|lambda| " << hl;
  const double corner = scan(0.2, 0.01, hl);
  RecordProperty("x_0.2_pressures_1pc_h_lambda", std::to_string(hl));
  EXPECT_GT(corner, 1.0) << "x = 0.2 m, pressures within 1 %: h|lambda| " << hl;
  EXPECT_GT(hl, 2.8);
  EXPECT_GT(scan(0.245, 0.01, hl), 1.0);
  EXPECT_GT(hl, 40.0) << "at the stroke bound the chamber is 50x stiffer";
}

// A step far outside RK4's region on the oil column (h |lambda| = 4.6 at 20 ms) never gives a
// converged trajectory, and the message says why.
// The half disk |z| <= kRk4SafeRadius, Re z <= 0 lies inside RK4's stability region, and a
// little beyond it (at 2.62) the region ends.
TEST(DiscretePronto, Rk4SafeRadiusIsInsideTheStabilityRegion) {
  auto amp = [](std::complex<double> z) { return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6 + z / 24.0)))); };
  double worst = 0.0;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 2000; ++j) {
      const double r = kRk4SafeRadius * i / 400.0, th = M_PI / 2 + M_PI * j / 2000.0;
      worst = std::max(worst, amp(std::polar(r, th)));
    }
  EXPECT_LE(worst, 1.0 + 1e-12);
  bool outside = false;
  for (int j = 0; j <= 2000 && !outside; ++j) outside = amp(std::polar(2.62, M_PI / 2 + M_PI * j / 2000.0)) > 1.0;
  EXPECT_TRUE(outside);
}

TEST(DiscretePronto, UnstableStepIsAnErrorNotASolution) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> pr = makeProblem(m, 0.4, Bounds::Table);
  DiscreteSettings o;
  o.discrete.step = 0.02;
  const auto sol = solveDiscrete(pr, o);
  EXPECT_FALSE(sol.summary.converged()) << sol.summary.fullReport();
  EXPECT_TRUE(sol.summary.message.find("stability region") != std::string::npos ||
              sol.summary.message.find("not finite") != std::string::npos)
      << sol.summary.message;
}

// The barrier continuation (core/barrier.hpp): it starts at its last weight only when the
// first curve keeps every slack above inactive_slack; a stage that ends strictly inside
// moves epsilon on with the exact barrier (delta 0), to the last weight at once when it
// ends far inside; a stage that ends outside a bound is solved again with a steeper
// extension, until delta is too small (infeasible); without constraints there is one
// stage with no barrier.
TEST(DiscretePronto, BarrierContinuationStagesFollowTheSlacks) {
  BarrierOptions o;  // epsilon 1e-3 -> 1e-6 by 0.1, delta 1e-3, inactive 0.25
  double delta_old = 0.0;
  using Next = BarrierContinuation::Next;
  {
    BarrierContinuation bc(o, true);
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon0);
    EXPECT_FALSE(bc.lastWeight());
    EXPECT_FALSE(bc.start(0.2));  // near a bound: every stage
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon0);
    EXPECT_EQ(bc.next(0.2, delta_old), Next::Stage);
    EXPECT_DOUBLE_EQ(delta_old, o.delta0);
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon0 * o.epsilon_factor);
    EXPECT_TRUE(bc.exact());  // strictly inside: the exact barrier from here on
    EXPECT_EQ(bc.stage(), 1);
    EXPECT_FALSE(bc.barrierUnchanged(0.5 * o.delta0, o.delta0));  // below the old delta: barrier changed
    EXPECT_TRUE(bc.barrierUnchanged(0.2, o.delta0));
    EXPECT_EQ(bc.next(0.3, delta_old), Next::Stage);  // converged far from the bounds: the last weight
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon_min);
    EXPECT_TRUE(bc.lastWeight());
    EXPECT_EQ(bc.next(0.3, delta_old), Next::Done);
  }
  {
    BarrierContinuation bc(o, true);
    EXPECT_TRUE(bc.start(0.3));
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon_min);
    EXPECT_DOUBLE_EQ(bc.delta(), o.delta_min);
    EXPECT_EQ(bc.stage(), 0);
    EXPECT_TRUE(bc.lastWeight());
    EXPECT_EQ(bc.next(0.01, delta_old), Next::Done);  // inside, in the extension: feasible, done
  }
  {
    // ended outside a bound: the same weight again, a steeper extension, until infeasible
    BarrierContinuation bc(o, true);
    int resolves = 0;
    Next n;
    EXPECT_TRUE(bc.canSteepen());
    while ((n = bc.next(-0.01, delta_old)) == Next::Stage) {
      EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon0);
      EXPECT_DOUBLE_EQ(bc.delta(), delta_old * o.infeasible_delta_factor);
      EXPECT_FALSE(bc.exact());
      ++resolves;
    }
    EXPECT_EQ(n, Next::Infeasible);
    EXPECT_FALSE(bc.canSteepen());
    EXPECT_EQ(resolves, 6);  // delta 1e-4 ... 1e-9; 1e-10 would be below infeasible_delta
  }
  {
    BarrierOptions keep = o;
    keep.inactive_slack = 0.0;
    BarrierContinuation bc(keep, true);
    EXPECT_FALSE(bc.start(0.9));
    int stages = 1;
    while (bc.next(0.9, delta_old) == Next::Stage) ++stages;
    EXPECT_EQ(stages, 4);  // 1e-3, 1e-4, 1e-5, 1e-6
  }
  {
    // a warm start near a bound: warm_start_epsilon with the short extension delta_min, then
    // the stages as usual, the last exact; far from the bounds start() takes it to the last
    // weight first; with the option off, the cold stages
    BarrierContinuation bc(o, true);
    EXPECT_FALSE(bc.start(-0.01));
    EXPECT_TRUE(bc.startWarm(-0.01));  // a scaled optimum crosses the bounds it lies on
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.warm_start_epsilon);
    EXPECT_DOUBLE_EQ(bc.delta(), o.delta_min);
    EXPECT_EQ(bc.stage(), 0);
    EXPECT_EQ(bc.next(1e-5, delta_old), Next::Stage);
    EXPECT_DOUBLE_EQ(bc.epsilon(), o.epsilon_min);
    EXPECT_TRUE(bc.exact());
    EXPECT_EQ(bc.next(1e-6, delta_old), Next::Done);
    BarrierContinuation far(o, true);
    EXPECT_TRUE(far.start(0.3));
    EXPECT_FALSE(far.startWarm(0.3));  // already at the last weight
    BarrierOptions off = o;
    off.warm_start_epsilon = 0.0;
    BarrierContinuation cold(off, true);
    EXPECT_FALSE(cold.startWarm(0.01));
    EXPECT_DOUBLE_EQ(cold.epsilon(), o.epsilon0);
  }
  BarrierContinuation none(o, false);
  EXPECT_DOUBLE_EQ(none.epsilon(), 0.0);
  EXPECT_TRUE(none.lastWeight());
  EXPECT_FALSE(none.start(1.0));
  EXPECT_FALSE(none.startWarm(0.01));
  EXPECT_EQ(none.next(1.0, delta_old), Next::Done);
}

// Starting at the last barrier stage solves the same problem: on the smooth motion, whose
// first curve stays far inside the bounds, the solve starts at epsilon_min and ends on the
// optimum of the solve that runs every stage. It does so too when the optimum comes near a
// stroke bound that the first curve (the regulated desired one, which lags and undershoots)
// keeps clear of; a first curve near the bound (a warm start from that optimum) runs every stage.
TEST(DiscretePronto, StartingAtTheLastBarrierStageSolvesTheSameProblem) {
  const Model m(referenceTableA());
  DiscreteSettings o;
  o.pronto.tolerance = 1e-13;
  o.pronto.relative_tolerance = 1e-14;
  DiscreteSettings all = o;
  all.pronto.barrier.inactive_slack = 0.0;
  auto expectSame = [](const Solution<Model>& x, const Solution<Model>& y) {
    ASSERT_TRUE(x.summary.converged()) << x.summary.fullReport();
    ASSERT_TRUE(y.summary.converged()) << y.summary.fullReport();
    EXPECT_NEAR(x.summary.pronto->cost, y.summary.pronto->cost, 1e-10 * y.summary.pronto->cost);
    double du = 0.0, u2 = 0.0;
    for (std::size_t k = 0; k < x.u.size(); ++k) {
      du = std::max(du, std::abs(x.u[k](0) - y.u[k](0)));
      u2 = std::max(u2, std::abs(y.u[k](0)));
    }
    EXPECT_LT(du, 1e-6 * u2);
  };
  const TrackingProblem<Model> pr = makeProblem(m, 0.5, Bounds::Table);
  const auto a = solveDiscrete(pr, o);
  const auto b = solveDiscrete(pr, all);
  expectSame(a, b);
  EXPECT_DOUBLE_EQ(a.summary.pronto->log.front().epsilon, o.pronto.barrier.epsilon_min) << a.summary.fullReport();
  EXPECT_DOUBLE_EQ(b.summary.pronto->log.front().epsilon, o.pronto.barrier.epsilon0) << b.summary.fullReport();
  EXPECT_LT(a.summary.pronto->iterations, b.summary.pronto->iterations);
  // a stroke bound 5 % above the optimum's peak (normalised slack about 0.05 there)
  double peak = 0.0;
  for (const auto& x : b.x) peak = std::max(peak, std::abs(x(0)));
  ASSERT_GT(peak, 1e-3);
  TrackingProblem<Model> near = makeProblem(m, 0.5, Bounds::None);
  near.addBounds(0, -1.05 * peak, 1.05 * peak, "table x");
  const auto c = solveDiscrete(near, o);
  const auto d = solveDiscrete(near, all);
  expectSame(c, d);
  double min_slack = 1.0;
  for (const auto& x : c.x) min_slack = std::min(min_slack, 1.0 - std::abs(x(0)) / (1.05 * peak));
  EXPECT_LT(min_slack, o.pronto.barrier.inactive_slack);
  // a warm start from that optimum starts one stage before the last (warm_start_epsilon),
  // or, with the option off, at epsilon0
  const auto e = solveDiscrete(near, o, &d);
  expectSame(e, d);
  EXPECT_DOUBLE_EQ(e.summary.pronto->log.front().epsilon, o.pronto.barrier.warm_start_epsilon)
      << e.summary.fullReport();
  DiscreteSettings cold_stages = o;
  cold_stages.pronto.barrier.warm_start_epsilon = 0.0;
  const auto f = solveDiscrete(near, cold_stages, &d);
  expectSame(f, d);
  EXPECT_DOUBLE_EQ(f.summary.pronto->log.front().epsilon, o.pronto.barrier.epsilon0) << f.summary.fullReport();
}

// The first curve's regulator from the second-order Taylor step (the default) or from the
// RK4 step's own Jacobians: two different projections of the same first curve, the same
// optimum (the projection's gain does not change the problem), with and without a stroke
// bound that the optimum comes near.
TEST(DiscretePronto, TaylorFirstRegulatorReachesTheSameOptimum) {
  const Model m(referenceTableA());
  DiscreteSettings taylor;
  taylor.pronto.tolerance = 1e-13;
  taylor.pronto.relative_tolerance = 1e-14;
  ASSERT_TRUE(taylor.discrete.taylor_first_regulator);  // the default
  DiscreteSettings exact = taylor;
  exact.discrete.taylor_first_regulator = false;
  double peak = 0.0;  // of the optimum's stroke, from the first (bounded, inactive) case
  for (const bool near_bound : {false, true}) {
    TrackingProblem<Model> pr = makeProblem(m, 0.5, near_bound ? Bounds::None : Bounds::Table);
    if (near_bound) pr.addBounds(0, -1.05 * peak, 1.05 * peak, "table x");
    const auto a = solveDiscrete(pr, taylor);
    const auto b = solveDiscrete(pr, exact);
    ASSERT_TRUE(a.summary.converged()) << a.summary.fullReport();
    ASSERT_TRUE(b.summary.converged()) << b.summary.fullReport();
    // different first projections ...
    EXPECT_NE(a.summary.pronto->initial_cost, b.summary.pronto->initial_cost);
    // ... the same optimum
    EXPECT_NEAR(a.summary.pronto->cost, b.summary.pronto->cost, 1e-10 * b.summary.pronto->cost)
        << "near bound " << near_bound;
    double du = 0.0, u2 = 0.0;
    for (std::size_t k = 0; k < a.u.size(); ++k) {
      du = std::max(du, std::abs(a.u[k](0) - b.u[k](0)));
      u2 = std::max(u2, std::abs(b.u[k](0)));
    }
    EXPECT_LT(du, 1e-6 * u2) << "near bound " << near_bound;
    EXPECT_LE(a.summary.pronto->iterations, b.summary.pronto->iterations + 1) << a.summary.fullReport();
    for (const auto& x : b.x) peak = std::max(peak, std::abs(x(0)));
    ASSERT_GT(peak, 1e-3);
  }
}
