// Identification of the table from a measured trial (problems/identification.hpp): the
// simulation's Jacobian against central differences, and the recovery of a perturbed
// "true" table from an emulated noisy trial (docs/identification.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "shaketraj/io/table_config.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/problems/identification.hpp"
#include "shaketraj/problems/trial.hpp"
#include "shaketraj/signal/random_signal.hpp"

using namespace shaketraj;

namespace {

// The validation's true table (docs/identification.md: table A with Mt +15 %, Kl x 3, Cd -8 %,
// kappa -20 % and a 5 ms spool lag), as shipped in data/identify/true_table.yaml.
TableParams trueTable() {
  return loadTableConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/identify/true_table.yaml").params;
}

// The validation drive: band-limited noise 0.5-40 Hz of RMS 0.15 u_max, under a displacement
// servo of 1 Hz bandwidth on table A (kp = 2 pi / (no-load velocity / u_max)).
struct Drive {
  std::vector<double> u_ff;
  TrialEmulationOptions emulation;
};
Drive validationDrive(double seconds, std::uint64_t seed) {
  const TableParams a = referenceTableA();
  Drive d;
  d.emulation.dt = 1e-3;
  const auto n = static_cast<std::size_t>(std::llround(seconds / d.emulation.dt)) + 1;
  BandLimitedNoiseOptions b;
  b.f_min = 0.5;
  b.f_max = 40.0;
  b.rms = 0.15 * a.u_max;
  b.seed = seed;
  d.u_ff = bandLimitedNoise(n, d.emulation.dt, b);
  const double vgain = tableStateScale(a)(1) / a.u_max;  // no-load velocity per metre of spool [1/s]
  d.emulation.kp = 2.0 * M_PI / vgain;
  d.emulation.seed = seed + 1;
  return d;
}

std::vector<FitUnknown> unknownsOf(std::initializer_list<const char*> names) {
  std::vector<FitUnknown> out;
  for (const char* n : names) out.push_back(*fitUnknownFromString(n));
  return out;
}

}  // namespace

TEST(TrialSimulation, JacobianMatchesCentralDifferences) {
  // 0.3 s of the validation drive on the true table, every unknown (the six table
  // parameters and the four initial states, away from rest), both command holds.
  const TableParams p = trueTable();
  Drive d = validationDrive(0.3, 7);
  d.emulation.noise_fraction = 0.0;
  const MeasuredTrial trial = emulateTrial(p, d.u_ff, {}, d.emulation);
  const std::vector<FitUnknown> unknowns =
      unknownsOf({"Mt", "Kl", "Cd", "kappa", "Rtr", "valve_tau", "x_init", "v_init", "dP_init", "sP_init"});
  const Eigen::Vector4d s0(1e-3, 0.02, 5e5, -2e5);
  const Eigen::Vector4d scale = tableStateScale(p);
  for (const CommandHold hold : {CommandHold::ZeroOrder, CommandHold::Linear}) {
    IdentificationOptions o;
    o.command_hold = hold;
    const TrialSimulation base = simulateTrial(p, trial, s0, unknowns, o);
    ASSERT_TRUE(base.finite);
    for (std::size_t j = 0; j < unknowns.size(); ++j) {
      const double h = 1e-6;
      TableParams pp = p, pm = p;
      Eigen::Vector4d sp = s0, sm = s0;
      const FitUnknown& q = unknowns[j];
      if (q.kind == FitUnknown::Kind::TableParameter) {
        const double v = tableParameter(p, q.parameter);
        setTableParameter(pp, q.parameter, v * std::exp(h));
        setTableParameter(pm, q.parameter, v * std::exp(-h));
      } else {
        sp(q.state) += h * scale(q.state);
        sm(q.state) -= h * scale(q.state);
      }
      const TrialSimulation a = simulateTrial(pp, trial, sp, {}, o), b = simulateTrial(pm, trial, sm, {}, o);
      for (int c = 0; c < kTrialChannelCount; ++c) {
        const Eigen::VectorXd fd = (a.y.row(c) - b.y.row(c)).transpose() / (2 * h);
        const Eigen::VectorXd an = base.jacobian[static_cast<std::size_t>(c)].col(static_cast<Eigen::Index>(j));
        const double ref = std::max(fd.cwiseAbs().maxCoeff(), an.cwiseAbs().maxCoeff());
        ASSERT_GT(ref, 0.0) << nameOf(q) << " does not move channel " << toString(static_cast<TrialChannel>(c));
        EXPECT_LT((fd - an).cwiseAbs().maxCoeff(), 1e-6 * ref)
            << nameOf(q) << " / " << toString(static_cast<TrialChannel>(c));
      }
    }
  }
}

TEST(TrialSimulation, ReproducesTheEmulatedTrial) {
  // The fit's simulator and the emulator (FixedStepPlant) on the same recorded command: with
  // the emulator's 16 RK4 steps per sample the same numbers up to rounding; with the fit's
  // default 4 steps (0.25 ms) within RK4's error (1.3e-6 of each channel's peak measured).
  // Also for a command that starts away from zero (its first 50 ms at 0.3 u_max): the spool
  // starts at rest in both, as the table does, not at the first command.
  const TableParams p = trueTable();
  Drive d = validationDrive(2.0, 3);
  d.emulation.noise_fraction = 0.0;
  std::vector<double> stepped = d.u_ff;
  for (std::size_t k = 0; k < 50; ++k) stepped[k] += 0.3 * p.u_max;
  for (const std::vector<double>* u_ff : {&d.u_ff, &stepped}) {
    const MeasuredTrial trial = emulateTrial(p, *u_ff, {}, d.emulation);
    ASSERT_GT(std::abs(trial.u[0]), u_ff == &stepped ? 0.1 * p.u_max : -1.0);
    IdentificationOptions same;
    same.max_step = d.emulation.dt / d.emulation.substeps;
    for (const auto& [options, tolerance] : {std::pair{same, 1e-11}, std::pair{IdentificationOptions{}, 1e-5}}) {
      const TrialSimulation sim = simulateTrial(p, trial, Eigen::Vector4d::Zero(), {}, options);
      ASSERT_TRUE(sim.finite);
      for (int c = 0; c < kTrialChannelCount; ++c) {
        const std::vector<double>& m = trial.channel(static_cast<TrialChannel>(c));
        double peak = 0, err = 0;
        for (std::size_t k = 0; k < m.size(); ++k) {
          peak = std::max(peak, std::abs(m[k]));
          err = std::max(err, std::abs(sim.y(c, static_cast<Eigen::Index>(k)) - m[k]));
        }
        EXPECT_LT(err, tolerance * peak) << toString(static_cast<TrialChannel>(c)) << " at max_step "
                                         << options.max_step << (u_ff == &stepped ? ", stepped start" : "");
      }
    }
  }
}

TEST(Identification, RecoversThePerturbedTableFrom20Seconds) {
  const TableParams truth = trueTable();
  const Drive d = validationDrive(20.0, 11);
  const MeasuredTrial trial = emulateTrial(truth, d.u_ff, {}, d.emulation);
  const std::vector<FitUnknown> unknowns = unknownsOf({"Mt", "Kl", "Cd", "kappa", "Rtr", "valve_tau"});
  IdentificationOptions o;
  o.progress = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  const IdentificationResult r = identifyTable(referenceTableA(), trial, unknowns, o);
  std::fprintf(stderr, "%s", r.summary.fullReport().c_str());
  ASSERT_TRUE(r.summary.converged()) << r.summary.fullReport();
  int identified = 0;
  for (std::size_t j = 0; j < unknowns.size(); ++j) {
    const FitEstimate& e = r.summary.estimates[j];
    const double t = tableParameter(truth, unknowns[j].parameter);
    if (!e.identifiable) continue;
    ++identified;
    EXPECT_LT(std::abs(e.value - t), 0.02 * t) << e.name;
    EXPECT_LT(std::abs(e.value - t), 3.0 * e.std_error) << e.name << " std " << e.std_error;
  }
  EXPECT_GE(identified, 5);
  EXPECT_TRUE(r.summary.residualsWhite());
}

TEST(Identification, AMissingSpoolLagShowsInTheResiduals) {
  // The true table lags by 5 ms; a fit without valve_tau converges to biased parameters whose
  // residuals are far from white: the report says so instead of trusting its standard errors.
  const TableParams truth = trueTable();
  const Drive d = validationDrive(5.0, 11);
  const MeasuredTrial trial = emulateTrial(truth, d.u_ff, {}, d.emulation);
  const IdentificationResult r =
      identifyTable(referenceTableA(), trial, unknownsOf({"Mt", "Kl", "Cd", "kappa"}), IdentificationOptions{});
  ASSERT_TRUE(r.summary.converged()) << r.summary.fullReport();
  EXPECT_FALSE(r.summary.residualsWhite()) << r.summary.fullReport();
  for (const ChannelFit& c : r.summary.channels) {
    if (!c.fitted) continue;
    EXPECT_GT(c.residual_autocorrelation, 0.5) << toString(c.channel);
    EXPECT_GT(c.rms_residual, 0.1 * c.rms_measured) << toString(c.channel);  // 1 % noise: ~3.5 % of RMS
  }
}

TEST(Identification, UndeterminedInitialPressureSumIsFlagged) {
  // The pressure-sum mode barely shows in x, a and dP (paper §IV.C): estimating the initial
  // sP, the fit flags it instead of reporting a value.
  const TableParams truth = trueTable();
  const Drive d = validationDrive(5.0, 11);
  const MeasuredTrial trial = emulateTrial(truth, d.u_ff, {}, d.emulation);
  IdentificationOptions o;
  const IdentificationResult r =
      identifyTable(referenceTableA(), trial, unknownsOf({"Mt", "Cd", "kappa", "valve_tau", "sP_init", "x_init"}), o);
  ASSERT_TRUE(r.summary.converged()) << r.summary.fullReport();
  const FitEstimate& sP = r.summary.estimates[4];
  EXPECT_EQ(sP.name, "sP_init");
  EXPECT_FALSE(sP.identifiable) << r.summary.fullReport();
  EXPECT_FALSE(sP.note.empty());
  EXPECT_TRUE(r.summary.estimates[5].identifiable) << r.summary.fullReport();  // x_init is seen
}

TEST(Identification, AnUnstableStartIsAnIntegratorFailure) {
  // A spool lag of 10 us under 0.25 ms RK4 steps (|lambda h| = 25): the first simulation blows
  // up; the fit reports it, with the sample, instead of iterating on NaN.
  const TableParams truth = trueTable();
  Drive d = validationDrive(1.0, 11);
  const MeasuredTrial trial = emulateTrial(truth, d.u_ff, {}, d.emulation);
  std::vector<FitUnknown> q = unknownsOf({"Mt", "valve_tau"});
  q[1].initial = 1e-5;
  const IdentificationResult r = identifyTable(referenceTableA(), trial, q);
  EXPECT_EQ(r.summary.status, IdentificationSummary::Status::IntegratorFailure);
  EXPECT_FALSE(r.summary.converged());
  EXPECT_NE(r.summary.message.find("not finite from sample"), std::string::npos) << r.summary.message;
  EXPECT_NE(r.summary.briefReport().find("integrator_failure"), std::string::npos);
}

TEST(Identification, RejectsWhatItCannotFit) {
  const TableParams truth = trueTable();
  Drive d = validationDrive(0.5, 11);
  MeasuredTrial trial = emulateTrial(truth, d.u_ff, {}, d.emulation);
  const TableParams a = referenceTableA();
  EXPECT_THROW(identifyTable(a, trial, {}), std::invalid_argument);                        // nothing to fit
  EXPECT_THROW(identifyTable(a, trial, unknownsOf({"Mt", "Mt"})), std::invalid_argument);  // twice
  std::vector<FitUnknown> q = unknownsOf({"Mt"});
  q[0].lower = 1600.0;  // the start, 1500, below its bounds
  EXPECT_THROW(identifyTable(a, trial, q), std::invalid_argument);
  MeasuredTrial bad = trial;
  bad.channel(TrialChannel::a)[10] = std::nan("");
  EXPECT_THROW(identifyTable(a, bad, unknownsOf({"Mt"})), std::invalid_argument);
  bad = trial;
  bad.channel(TrialChannel::x).pop_back();
  EXPECT_THROW(identifyTable(a, bad, unknownsOf({"Mt"})), std::invalid_argument);
}

TEST(Identification, HonoursTheTablesValveDelay) {
  // The true table's spool also sees its command 3 ms late. Told the delay (valve_delay of the
  // nominal table), the fit shifts the command and recovers the parameters; not told, it
  // cannot fit the trial to the noise (the lag takes up what it can of the delay).
  TableParams truth = trueTable();
  truth.valve_delay = 3e-3;
  const Drive d = validationDrive(5.0, 11);
  const MeasuredTrial trial = emulateTrial(truth, d.u_ff, {}, d.emulation);
  const std::vector<FitUnknown> q = unknownsOf({"Mt", "Kl", "Cd", "kappa", "valve_tau"});
  TableParams told = referenceTableA();
  told.valve_delay = 3e-3;
  const IdentificationResult r = identifyTable(told, trial, q);
  ASSERT_TRUE(r.summary.converged()) << r.summary.fullReport();
  EXPECT_TRUE(r.summary.residualsWhite()) << r.summary.fullReport();
  for (std::size_t j = 0; j < q.size(); ++j) {
    const double t = tableParameter(truth, q[j].parameter);
    EXPECT_LT(std::abs(r.summary.estimates[j].value - t), 0.02 * t) << r.summary.estimates[j].name;
  }
  EXPECT_EQ(r.table.valve_delay, 3e-3);
  const IdentificationResult blind = identifyTable(referenceTableA(), trial, q);
  EXPECT_FALSE(blind.summary.converged() && blind.summary.residualsWhite()) << blind.summary.fullReport();
}
