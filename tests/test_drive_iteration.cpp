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
#include "shaketraj/problems/identification.hpp"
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

// Table A 15 % heavier, with a 20 % softer oil, 8 % less Cd and the spool lag `valve_tau`.
TableParams mismatchedTable(double valve_tau = 0.0) {
  TableParams p = referenceTableA();
  p.Mt *= 1.15;
  p.kappa *= 0.8;
  p.orifice.Cd *= 0.92;
  p.valve_tau = valve_tau;
  return p;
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
  const TableParams truth = mismatchedTable();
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

TEST(DriveIteration, IdentifyingFirstStepsOnTheFittedTable) {
  // The nominal plan played on a table 15 % heavier with a 20 % softer oil, 8 % less Cd and
  // a 5 ms spool lag, with 1 % noise: with `identify`, the step is taken on the table fitted
  // to this trial (the lag included), and removes more of the error than the same step on
  // the nominal table.
  const ConsistentMotion motion = syntheticMotion();
  const TableParams truth = mismatchedTable(5e-3);
  const std::vector<double> u0 = plan(motion, referenceTableA());
  TrialEmulationOptions eo;
  eo.dt = kDt;
  eo.noise_fraction = 0.01;
  eo.seed = 5;
  const MeasuredTrial t0 = emulateTrial(truth, u0, {}, eo);
  DriveIterationOptions o;
  for (const char* n : {"Mt", "Cd", "kappa", "valve_tau"}) o.identify.push_back(*fitUnknownFromString(n));
  const DriveIterationResult r = iterateDrive(motion, specFor(referenceTableA()), t0, o);
  ASSERT_TRUE(r.converged()) << r.fullReport();
  ASSERT_TRUE(r.identification.has_value());
  const TableParams& fitted = r.identification->table;
  EXPECT_NEAR(fitted.Mt / truth.Mt, 1.0, 0.01);
  EXPECT_NEAR(fitted.kappa / truth.kappa, 1.0, 0.01);
  EXPECT_NEAR(fitted.orifice.Cd / truth.orifice.Cd, 1.0, 0.01);
  EXPECT_NEAR(fitted.valve_tau / truth.valve_tau, 1.0, 0.02);
  EXPECT_FALSE(r.next.command.empty()) << "the fitted table's spool lag is in the step";
  const DriveIterationResult nominal = iterateDrive(motion, specFor(referenceTableA()), t0);
  ASSERT_TRUE(nominal.converged()) << nominal.fullReport();
  const double e0 = rmsAccelError(motion, play(truth, u0)), e_fit = rmsAccelError(motion, play(truth, r.drive)),
               e_nominal = rmsAccelError(motion, play(truth, nominal.drive));
  std::printf("e0 %.4g, after the step on the fitted table %.4g, on the nominal one %.4g m/s^2\n", e0, e_fit,
              e_nominal);
  EXPECT_LT(e_fit, 0.3 * e0) << r.fullReport();
  EXPECT_LT(e_fit, e_nominal);
  // the objective of the drive on the true table falls likewise
  const SeismicProblemSpec on_truth = specFor(truth);
  EXPECT_LT(heldDriveObjective(motion, on_truth, r.drive, kDt), heldDriveObjective(motion, on_truth, u0, kDt));
}

TEST(DriveIteration, AFailedIdentificationTakesNoStep) {
  const ConsistentMotion motion = syntheticMotion();
  TableParams truth = referenceTableA();
  truth.Mt *= 1.15;
  const std::vector<double> u0 = plan(motion, referenceTableA());
  const MeasuredTrial t0 = play(truth, u0);
  DriveIterationOptions o;
  o.identify.push_back(*fitUnknownFromString("Mt"));
  o.identification.max_iterations = 1;
  const DriveIterationResult r = iterateDrive(motion, specFor(referenceTableA()), t0, o);
  ASSERT_TRUE(r.identification.has_value());
  EXPECT_FALSE(r.identification->summary.converged());
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.drive, u0) << "no step on a model the trial did not determine";
  EXPECT_NE(r.briefReport().find("identification did not converge"), std::string::npos) << r.briefReport();
}

TEST(DriveIteration, HeldDriveObjectiveIsTheSolversObjective) {
  // The objective of Example I along the held drive, by the trapezoidal rule over 1 kHz
  // samples: the same held drive evaluated on 0.25 ms samples (each value four times) gives
  // the same number to the quadrature's and RK4's error; and it is PRONTO's own objective of
  // the drive the model step optimised on a perfect model (its 1 ms steps, the drive linear
  // over each and played as each step's mean) to the difference of those two drives.
  const ConsistentMotion motion = syntheticMotion();
  for (const double tau : {0.0, 5e-3}) {
    TableParams p = referenceTableA();
    p.valve_tau = tau;
    const DriveIterationResult r = iterateDrive(motion, specFor(p), play(p, plan(motion, p)));
    ASSERT_TRUE(r.converged()) << r.fullReport();
    const std::vector<double>& u = r.drive;
    const double j = heldDriveObjective(motion, specFor(p), u, kDt);
    std::printf("valve_tau %g: held-drive objective %.8g, PRONTO's %.8g\n", tau, j, r.solver.objective);
    EXPECT_NEAR(j / r.solver.objective, 1.0, 5e-3) << tau;
    // the same held drive on m samples per step: the quadrature's and RK4's error falls as h^2
    auto onFinerSamples = [&](int m) {
      std::vector<double> fine;
      for (const double v : u) fine.insert(fine.end(), static_cast<std::size_t>(m), v);
      fine.resize(static_cast<std::size_t>(m) * (u.size() - 1) + 1);
      return heldDriveObjective(motion, specFor(p), fine, kDt / m);
    };
    const double j2 = onFinerSamples(2), j4 = onFinerSamples(4), j8 = onFinerSamples(8);
    std::printf("   on 0.5, 0.25, 0.125 ms samples %.8g %.8g %.8g\n", j2, j4, j8);
    const double ratio = (j - j2) / (j2 - j4), ratio2 = (j2 - j4) / (j4 - j8);
    EXPECT_GT(ratio, 3.0) << tau;  // 3.5-3.6 measured; a first-order error would give 2
    EXPECT_NEAR(ratio2, 4.0, 0.5) << tau;
    EXPECT_LT(std::abs(j - j8), 1e-3 * j8) << tau;
    // and it measures: a drive 10 % off the optimum costs more
    std::vector<double> off = u;
    for (double& v : off) v *= 1.1;
    EXPECT_GT(heldDriveObjective(motion, specFor(p), off, kDt), j * (1.0 + 1e-3)) << tau;
  }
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
  DriveIterationOptions frf_fit;
  frf_fit.method = DriveIterationOptions::Method::Frf;
  frf_fit.identify.push_back(*fitUnknownFromString("Mt"));
  EXPECT_THROW(iterateDrive(motion, spec, good, frf_fit), std::invalid_argument);
  SeismicProblemSpec delayed = spec;
  delayed.table.valve_delay = 2e-3;
  EXPECT_THROW(iterateDrive(motion, delayed, good, {}), std::invalid_argument);
  t = good;
  t.u[5] = 2.0 * p.u_max;
  EXPECT_THROW(iterateDrive(motion, spec, t, {}), std::invalid_argument);
}
