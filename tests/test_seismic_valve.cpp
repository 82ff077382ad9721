// Example I on the table with a spool lag (problems/seismic_valve.hpp): the lifted terminal
// weight, the solve through solveSeismic with the command as the drive, its bounds, and the
// trajectory and drive outputs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/seismic_output.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

namespace {

ConsistentMotion syntheticMotion() {
  RecordSpec rs;
  rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  ConsistentMotionOptions mo;
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  return ConsistentMotion(readRecord(rs), mo);
}

SeismicProblemSpec specFor(const TableParams& p, double t_end) {
  SeismicProblemSpec s;
  s.table = p;
  s.u_max = p.u_max;
  s.stroke = 0.98 * p.x0;
  s.t_begin = 0.0;
  s.t_end = t_end;
  s.P1 = areTerminalWeight(p, s.Q, s.R);
  if (p.valve_tau > 0.0) s.P1_valve = valveTerminalWeight(p, s.Q, s.R);
  return s;
}

TableParams lagged(double tau) {
  TableParams p = referenceTableA();
  p.valve_tau = tau;
  return p;
}

}  // namespace

TEST(ValveTerminalWeight, SolvesTheLiftedRiccatiEquation) {
  const TableParams p = lagged(5e-3);
  const SeismicProblemSpec s = specFor(p, 1.0);
  const Matrix5d P = valveTerminalWeight(p, s.Q, s.R);
  const TableLinearization L = linearizeAtMidStroke(p);
  Matrix5d A = Matrix5d::Zero();
  A.topLeftCorner<4, 4>() = L.A;
  A.block<4, 1>(0, 4) = L.B;
  A(4, 4) = -1.0 / p.valve_tau;
  Eigen::Matrix<double, 5, 1> B = Eigen::Matrix<double, 5, 1>::Zero();
  B(4) = 1.0 / p.valve_tau;
  Matrix5d Q = Matrix5d::Zero();
  Q.topLeftCorner<4, 4>() = s.Q;
  // the residual in the state scales (the SI entries span 20 decades)
  Eigen::Matrix<double, 5, 1> d;
  d << tableStateScale(p), p.u_max;
  const Matrix5d res = A.transpose() * P + P * A - P * B * B.transpose() * P / s.R + Q;
  const Matrix5d res_s = d.asDiagonal() * res * d.asDiagonal();
  const Matrix5d P_s = d.asDiagonal() * P * d.asDiagonal();
  EXPECT_LT(res_s.norm(), 1e-8 * P_s.norm() / p.valve_tau);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix5d>(P_s).eigenvalues().minCoeff(), 0.0);
  // the closed loop is stable
  const Matrix5d Acl = A - B * B.transpose() * P / s.R;
  EXPECT_LT(Eigen::EigenSolver<Matrix5d>(Acl).eigenvalues().real().maxCoeff(), 0.0);
}

TEST(ValveTerminalWeight, TendsToTheTablesAsTheLagVanishes) {
  // The spool at its command (valve_tau -> 0) is eq. 14: the table block of the lifted P1
  // tends to areTerminalWeight, the difference shrinking with the lag.
  const SeismicProblemSpec s = specFor(referenceTableA(), 1.0);
  const Eigen::Matrix4d P4 = s.P1;
  const Eigen::Vector4d d = tableStateScale(referenceTableA());
  auto gap = [&](double tau) {
    const Matrix5d P = valveTerminalWeight(lagged(tau), s.Q, s.R);
    const Eigen::Matrix4d diff = d.asDiagonal() * (P.topLeftCorner<4, 4>() - P4) * d.asDiagonal();
    return diff.norm() / (d.asDiagonal() * P4 * d.asDiagonal()).norm();
  };
  const double g1 = gap(1e-3), g2 = gap(1e-4), g3 = gap(1e-5);
  EXPECT_LT(g2, 0.2 * g1);
  EXPECT_LT(g3, 0.2 * g2);
  EXPECT_LT(g3, 1e-3);
  EXPECT_THROW(valveTerminalWeight(referenceTableA(), s.Q, s.R), std::invalid_argument);
}

TEST(ValveSeismic, TheCommandIsTheDriveWithinItsBound) {
  const ConsistentMotion motion = syntheticMotion();
  const TableParams p = lagged(5e-3);
  SeismicProblemSpec spec = specFor(p, 3.0);
  const SeismicResult r = solveSeismic(motion, spec);
  const auto& s = r.solution;
  ASSERT_TRUE(s.summary.converged()) << s.summary.fullReport();
  ASSERT_EQ(r.command.size(), s.t.size());
  double max_cmd = 0.0, max_spool = 0.0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    max_cmd = std::max(max_cmd, std::abs(r.command[i]));
    max_spool = std::max(max_spool, std::abs(s.u[i](0)));
  }
  EXPECT_LE(max_cmd, spec.u_max);
  EXPECT_LE(max_spool, spec.u_max);
  EXPECT_DOUBLE_EQ(r.max_abs_u, max_cmd);
  EXPECT_EQ(s.u[0](0), 0.0) << "the spool starts at rest";
  // The spool follows its command through the lag: u' = (u_cmd - u)/tau, by the central
  // difference of the spool on the grid against the lag at the grid point.
  double se = 0.0, ss = 0.0;
  for (std::size_t i = 1; i + 1 < s.t.size(); ++i) {
    const double du = (s.u[i + 1](0) - s.u[i - 1](0)) / (s.t[i + 1] - s.t[i - 1]);
    const double lag = (r.command[i] - s.u[i](0)) / p.valve_tau;
    se += (du - lag) * (du - lag);
    ss += lag * lag;
  }
  EXPECT_LT(std::sqrt(se / ss), 0.05);
  // the command leads the spool: it is not the spool itself
  double sd = 0.0;
  for (std::size_t i = 0; i < s.t.size(); ++i) sd += std::pow(r.command[i] - s.u[i](0), 2);
  EXPECT_GT(std::sqrt(sd / static_cast<double>(s.t.size())), 1e-3 * max_cmd);

  // A lag of 1 ms costs little tracking against none (on the grid the 1 ms lag is solved on:
  // the step resolves the lag, SeismicSolverOptions::valve_lag_steps); 5 ms more, and both
  // are small.
  SeismicSolverOptions same_grid;
  same_grid.pronto.discrete.step = 1e-3 / same_grid.valve_lag_steps;
  const SeismicResult none = solveSeismic(motion, specFor(referenceTableA(), 3.0), same_grid);
  const SeismicResult fast = solveSeismic(motion, specFor(lagged(1e-3), 3.0));
  ASSERT_TRUE(none.solution.summary.converged());
  ASSERT_TRUE(fast.solution.summary.converged());
  EXPECT_NEAR(fast.window.rms_accel_error / none.window.rms_accel_error, 1.0, 0.1);
  EXPECT_GT(r.window.rms_accel_error, fast.window.rms_accel_error);

  // trajectory.csv ends with the command; the drive file's u is the command
  const std::string csv = seismicTrajectoryCsv(r, 0.0);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x_d,v_d,dP_d,sP_d,x,v,dP,sP,u,a_desired,a_table,u_cmd");
  DriveScaling metres;
  metres.unit = CommandUnit::Metre;
  const DriveSignal d = seismicDrive(r, 1.0 / (s.t[1] - s.t[0]), 0.0, metres);
  ASSERT_EQ(d.size(), s.t.size());
  for (std::size_t i = 0; i < d.size(); i += 97) EXPECT_NEAR(d.u[i], r.command[i], 1e-12 * spec.u_max) << i;

  SeismicSolverOptions ipopt;
  ipopt.method = SeismicSolverOptions::Method::Ipopt;
  EXPECT_THROW(solveSeismic(motion, spec, ipopt), std::invalid_argument);
}

TEST(ValveSeismic, LiftMapsTheBoundsAndTheReference) {
  const ConsistentMotion motion = syntheticMotion();
  const TableParams p = lagged(5e-3);
  const SeismicProblemSpec spec = specFor(p, 1.0);
  const ShaketableModel<double> tm(p);
  const ShaketableValveModel<double> vm(p);
  const auto tp = seismicProblem(motion, spec, tm);
  const auto vp = liftToValveModel(tp, vm, liftedTerminalWeight(spec), 1e-4);
  ASSERT_EQ(vp.constraints.size(), tp.constraints.size());
  for (std::size_t j = 0; j < tp.constraints.size(); ++j) {
    EXPECT_EQ(vp.constraints[j].name, tp.constraints[j].name);
    EXPECT_TRUE((vp.constraints[j].a.head<4>() == tp.constraints[j].a.head<4>()));
    EXPECT_EQ(vp.constraints[j].a(4), 0.0) << "the spool state is not bounded itself";
    EXPECT_EQ(vp.constraints[j].a(5), tp.constraints[j].a(4)) << "the spool bound is on the command";
  }
  EXPECT_EQ(vp.x0(4), 1e-4);
  EXPECT_TRUE(vp.P1 == *spec.P1_valve);
  EXPECT_TRUE((vp.Q.topLeftCorner<4, 4>() == tp.Q));
  EXPECT_EQ(vp.Q.row(4).norm() + vp.Q.col(4).norm(), 0.0);
  Eigen::Vector4d x4;
  Eigen::Matrix<double, 1, 1> u4, u5;
  Eigen::Matrix<double, 5, 1> x5;
  tp.reference(0.6, x4, u4);
  vp.reference(0.6, x5, u5);
  EXPECT_TRUE(x5.head<4>() == x4);
  EXPECT_EQ(x5(4), 0.0);
  // without P1_valve, the table's P1 padded
  SeismicProblemSpec plain = spec;
  plain.P1_valve.reset();
  const Matrix5d P = liftedTerminalWeight(plain);
  EXPECT_TRUE((P.topLeftCorner<4, 4>() == spec.P1));
  EXPECT_EQ(P.row(4).norm(), 0.0);
}
