// The next drive from a trial (problems/drive_iteration.hpp), on 3 s of the synthetic
// record: a perfect model leaves the optimum where it is, a mismatched table's error drops
// after one step, the model's held response is the discrete back end's, and bad trials are
// rejected.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/problems/drive_iteration.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

constexpr double kDt = 1e-3, kT = 3.0;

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

SeismicProblemSpec specFor(const TableParams& p) {
  SeismicProblemSpec s;
  s.table = p;
  s.u_max = p.u_max;
  s.stroke = 0.98 * p.x0;
  s.t_begin = 0.0;
  s.t_end = kT;
  s.P1 = areTerminalWeight(p, s.Q, s.R);
  if (p.valve_tau > 0.0) s.P1_valve = valveTerminalWeight(p, s.Q, s.R);
  return s;
}

std::vector<double> plan(const ConsistentMotion& motion, const TableParams& p) {
  const SeismicResult r = solveSeismic(motion, specFor(p));
  EXPECT_TRUE(r.solution.summary.converged()) << r.solution.summary.fullReport();
  DriveScaling metres;
  metres.unit = CommandUnit::Metre;
  return seismicDrive(r, 1.0 / kDt, 0.0, metres).u;
}

MeasuredTrial play(const TableParams& truth, const std::vector<double>& u) {
  TrialEmulationOptions o;
  o.dt = kDt;
  o.noise_fraction = 0.0;
  return emulateTrial(truth, u, {}, o);
}

double rmsAccelError(const ConsistentMotion& motion, const MeasuredTrial& t) {
  double s = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double e = t.channel(TrialChannel::a)[k] - motion.eval(static_cast<double>(k) * kDt).a_c;
    s += e * e;
  }
  return std::sqrt(s / static_cast<double>(t.size()));
}

double rms(const std::vector<double>& x) {
  double s = 0;
  for (const double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

}  // namespace

TEST(DriveIteration, APerfectModelKeepsItsOptimum) {
  // On a table that is its model, the first step turns the plan (a solution's grid values)
  // into the held drive the model optimises; the second step, from that drive, leaves it
  // where it is.
  const ConsistentMotion motion = syntheticMotion();
  for (const double tau : {0.0, 5e-3}) {
    TableParams p = referenceTableA();
    p.valve_tau = tau;
    const std::vector<double> u0 = plan(motion, p);
    const DriveIterationResult r1 = iterateDrive(motion, specFor(p), play(p, u0));
    ASSERT_TRUE(r1.converged()) << r1.fullReport();
    const MeasuredTrial t1 = play(p, r1.drive);
    const DriveIterationResult r2 = iterateDrive(motion, specFor(p), t1);
    ASSERT_TRUE(r2.converged()) << r2.fullReport();
    ASSERT_EQ(r2.drive.size(), u0.size());
    std::vector<double> c1(u0.size()), c2(u0.size());
    for (std::size_t k = 0; k < u0.size(); ++k) {
      c1[k] = r1.drive[k] - u0[k];
      c2[k] = r2.drive[k] - r1.drive[k];
    }
    std::printf("valve_tau %g: first step %.3g, second %.3g of the drive's rms %.3g m\n", tau, rms(c1), rms(c2),
                rms(u0));
    EXPECT_LT(rms(c2), 0.2 * rms(c1)) << tau;
    EXPECT_NEAR(r2.model_played.rms_accel / r2.measured.rms_accel, 1.0, 0.02) << tau;
    EXPECT_NEAR(r2.predicted.rms_accel / r2.measured.rms_accel, 1.0, 0.05) << tau;
    EXPECT_EQ(r2.next.command.empty(), tau == 0.0);
  }
}

TEST(DriveIteration, OneStepOnTheIdentifiedModelCorrectsTheTable) {
  // The nominal plan played on a table 15 % heavier with a 20 % softer oil and 8 % less Cd;
  // the step on a model 2 % off the truth in each (what identify reaches) removes most of
  // the error.
  const ConsistentMotion motion = syntheticMotion();
  TableParams truth = referenceTableA();
  truth.Mt *= 1.15;
  truth.kappa *= 0.8;
  truth.orifice.Cd *= 0.92;
  TableParams model = truth;
  model.Mt *= 1.02;
  model.kappa *= 0.98;
  model.orifice.Cd *= 1.02;
  const std::vector<double> u0 = plan(motion, referenceTableA());
  const MeasuredTrial t0 = play(truth, u0);
  const double e0 = rmsAccelError(motion, t0);
  const DriveIterationResult r = iterateDrive(motion, specFor(model), t0);
  ASSERT_TRUE(r.converged()) << r.fullReport();
  EXPECT_NEAR(r.measured.rms_accel, e0, 1e-12);
  const double e1 = rmsAccelError(motion, play(truth, r.drive));
  std::printf("e0 %.4g, e1 %.4g, predicted %.4g m/s^2\n", e0, e1, r.predicted.rms_accel);
  EXPECT_LT(e1, 0.5 * e0) << r.fullReport();
  // a relaxed step moves the drive by the gain's share of the full step
  DriveIterationOptions half;
  half.gain = 0.5;
  const DriveIterationResult h = iterateDrive(motion, specFor(model), t0, half);
  for (std::size_t k = 0; k < u0.size(); k += 101)
    EXPECT_NEAR(h.drive[k] - u0[k], 0.5 * (r.drive[k] - u0[k]), 1e-12 + 1e-9 * truth.u_max) << k;
}

TEST(DriveIteration, TheFrfStepLowersTheErrorToo) {
  const ConsistentMotion motion = syntheticMotion();
  TableParams truth = referenceTableA();
  truth.Mt *= 1.15;
  truth.kappa *= 0.8;
  const std::vector<double> u0 = plan(motion, referenceTableA());
  const MeasuredTrial t0 = play(truth, u0);
  DriveIterationOptions o;
  o.method = DriveIterationOptions::Method::Frf;
  o.frf_estimate.segment_length = 512;
  const DriveIterationResult r = iterateDrive(motion, specFor(referenceTableA()), t0, o);
  ASSERT_TRUE(r.converged());
  EXPECT_GT(r.frf_bins_corrected, 0u);
  EXPECT_LT(rmsAccelError(motion, play(truth, r.drive)), rmsAccelError(motion, t0));
}

TEST(DriveIteration, SimulateHeldDriveIsOneRk4StepPerSample) {
  // a constant spool from rest: x' = v, the first step's velocity grows as (Ap/Mt) dP
  TableParams p = referenceTableA();
  const std::vector<double> u(200, 2e-4);
  const Eigen::MatrixXd X = simulateHeldDrive(p, Eigen::Vector4d::Zero(), u, kDt);
  ASSERT_EQ(X.rows(), 4);
  ASSERT_EQ(X.cols(), 200);
  EXPECT_EQ(X.col(0).norm(), 0.0);
  EXPECT_GT(X(1, 199), 0.0);
  p.valve_tau = 5e-3;
  const Eigen::MatrixXd Y = simulateHeldDrive(p, Eigen::Vector4d::Zero(), u, kDt);
  ASSERT_EQ(Y.rows(), 5);
  // the spool's lag, RK4 on the linear row: (1 - e^-h/tau) per step to O((h/tau)^5)
  const double r = 1e-3 / 5e-3;
  const double step = 1 - (1 - r + r * r / 2 - r * r * r / 6 + r * r * r * r / 24);
  EXPECT_NEAR(Y(4, 1), 2e-4 * step, 1e-15);
  EXPECT_LT(Y(1, 199), X(1, 199)) << "the lagging spool opens later";
}

TEST(DriveIteration, RejectsATrialThatDoesNotFit) {
  const ConsistentMotion motion = syntheticMotion();
  const TableParams p = referenceTableA();
  const std::vector<double> u(static_cast<std::size_t>(kT / kDt) + 1, 0.0);
  const MeasuredTrial good = play(p, u);
  const SeismicProblemSpec spec = specFor(p);
  DriveIterationOptions o;
  o.gain = 0.0;
  EXPECT_THROW(iterateDrive(motion, spec, good, o), std::invalid_argument);
  o.gain = 1.5;
  EXPECT_THROW(iterateDrive(motion, spec, good, o), std::invalid_argument);
  MeasuredTrial t = good;
  t.channel(TrialChannel::x).clear();
  EXPECT_THROW(iterateDrive(motion, spec, t, {}), std::invalid_argument);
  t = good;
  t.channel(TrialChannel::a)[17] = NAN;
  EXPECT_THROW(iterateDrive(motion, spec, t, {}), std::invalid_argument);
  t = good;
  t.u.pop_back();
  EXPECT_THROW(iterateDrive(motion, spec, t, {}), std::invalid_argument);
  SeismicProblemSpec other = spec;
  other.t_end = 2.0;  // not the trial's span
  EXPECT_THROW(iterateDrive(motion, other, good, {}), std::invalid_argument);
  SeismicProblemSpec delayed = spec;
  delayed.table.valve_delay = 2e-3;
  EXPECT_THROW(iterateDrive(motion, delayed, good, {}), std::invalid_argument);
  t = good;
  t.u[5] = 2.0 * p.u_max;
  EXPECT_THROW(iterateDrive(motion, spec, t, {}), std::invalid_argument);
}
