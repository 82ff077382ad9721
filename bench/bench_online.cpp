// The online trial (docs/online.md) measured: El Centro 1940 NS over [0, T] planned on the
// nominal table A and played on the "true" table of the drive-iteration validation (Mt +15 %,
// Kl x 3, Cd -8 %, kappa -20 %, a 5 ms spool lag; docs/iteration.md), 1 % measurement noise.
// A timing app: it prints every figure, min / median / max where there are many.
//
//   bench_online [--pace realtime|fast] [--window T] [--lead-in S] [--level L] [--kp KP]
//                [--noise F] [--horizon H] [--replan R] [--latency L]
//
// Prints: the floor (Example I solved on the true table, its command played on it in the
// same loop: servo, rate; noise-free), the nominal plan played on the true table, and the
// online trial: its RMS table-acceleration error over the record window (the true table's,
// noise-free) against the floor, the re-plans taken and missed, the re-plan times (fit,
// solve, whole: min / median / max) and the loop's tick (mean, worst).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "shaketraj/io/record.hpp"
#include "shaketraj/io/table_config.hpp"
#include "shaketraj/problems/online_trial.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

struct Args {
  OnlinePace pace = OnlinePace::Realtime;
  double window = 20.0, lead_in = 0.0, level = 0.05, kp = 0.0, noise = 0.01;
  double horizon = 2.0, replan = 0.25, latency = 0.0, settle = 2.0, lag_steps = 5.0, tolerance = 1e-6;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_online: missing the value of %s\n", k.c_str());
        std::exit(2);
      }
      return std::string(argv[++i]);
    };
    if (k == "--pace")
      a.pace = value() == "fast" ? OnlinePace::Fast : OnlinePace::Realtime;
    else if (k == "--window")
      a.window = std::atof(value().c_str());
    else if (k == "--lead-in")
      a.lead_in = std::atof(value().c_str());
    else if (k == "--level")
      a.level = std::atof(value().c_str());
    else if (k == "--kp")
      a.kp = std::atof(value().c_str());
    else if (k == "--noise")
      a.noise = std::atof(value().c_str());
    else if (k == "--horizon")
      a.horizon = std::atof(value().c_str());
    else if (k == "--replan")
      a.replan = std::atof(value().c_str());
    else if (k == "--latency")
      a.latency = std::atof(value().c_str());
    else if (k == "--lag-steps")
      a.lag_steps = std::atof(value().c_str());
    else if (k == "--tolerance")
      a.tolerance = std::atof(value().c_str());
    else if (k == "--settle")
      a.settle = std::atof(value().c_str());
    else {
      std::fprintf(stderr, "bench_online: unknown option %s\n", k.c_str());
      std::exit(2);
    }
  }
  return a;
}

// The validation's true table (docs/identification.md: table A with Mt +15 %, Kl x 3, Cd -8 %,
// kappa -20 % and a 5 ms spool lag), as shipped in data/identify/true_table.yaml.
TableParams trueTable() {
  return loadTableConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/identify/true_table.yaml").params;
}

void minMedMax(const char* what, std::vector<double> v, double scale, const char* unit) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  std::printf("%-22s %zu: min %.2f / median %.2f / max %.2f %s\n", what, v.size(), scale * v.front(),
              scale * v[v.size() / 2], scale * v.back(), unit);
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  RecordSpec rs;
  rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv";
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  SeismicJob job;
  job.motion.q_p = 0.156;
  job.motion.q_v = 0.395;
  job.motion.r = 1.0;
  job.window = std::array<double, 2>{0.0, a.window};
  job.ends.settle = a.settle;
  const Accelerogram ground = windowSeismic(job, readRecord(rs));
  const ConsistentMotion motion(ground, job.motion);
  SeismicProblemSpec& spec = job.problem;
  const TableParams nominal = referenceTableA(), truth = trueTable();
  spec.table = nominal;
  spec.P1 = areTerminalWeight(nominal, spec.Q, spec.R);
  OnlineOptions o;
  o.kp = a.kp;
  o.horizon = a.horizon;
  o.replan_every = a.replan;
  o.latency = a.latency;
  o.lead_in.seconds = a.lead_in;
  o.lead_in.level = a.level;
  o.valve_lag_steps = a.lag_steps;
  o.pronto.driver.tolerance = a.tolerance;
  if (std::getenv("BENCH_ONLINE_PROGRESS"))
    o.pronto.driver.progress = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
  for (const char* n : {"Mt", "Kl", "Cd", "kappa", "valve_tau"}) o.estimate.push_back(*fitUnknownFromString(n));
  std::printf(
      "El Centro [0, %g] s (span [%g, %g] s), rate %g Hz, horizon %g s, re-plan every %g s, latency %g s, "
      "kp %g, lead-in %g s at %g u_max, noise %g\n",
      a.window, spec.t_begin, spec.t_end, o.rate_hz, o.horizon, o.replan_every, o.effectiveLatency(), o.kp, a.lead_in,
      a.level, a.noise);

  OnlinePlant plant;
  plant.table = truth;
  plant.noise_fraction = a.noise;
  plant.seed = 7;
  // the floor and the nominal plan, played on the true table
  SeismicProblemSpec truth_spec = spec;
  truth_spec.table = truth;
  const PlayedPlan floor_plan = playPlannedTrial(motion, truth_spec, o, plant);
  const PlayedPlan nominal_plan = playPlannedTrial(motion, spec, o, plant);
  const double floor = floor_plan.rms_accel_error, nominal_rms = nominal_plan.rms_accel_error;
  std::printf("floor                  %.5f m/s^2 (true-table optimum played on it; %s, %.2f s)\n", floor,
              toString(floor_plan.plan.status), floor_plan.plan.time_s);
  std::printf("nominal plan           %.5f m/s^2 (%.2f x the floor)\n", nominal_rms, nominal_rms / floor);

  const OnlineTrialResult r = runOnlineTrial(motion, spec, o, plant, a.pace);
  std::printf("%s", r.fullReport().c_str());
  std::vector<double> fit, solve, whole, fit_it, solve_it;
  for (const OnlinePlanRecord& p : r.plans)
    if (p.outcome != OnlinePlanRecord::Outcome::Published && p.outcome != OnlinePlanRecord::Outcome::FitOnly)
      std::printf("re-plan %zu at t = %.4f s (switch %.4f, end %.4f): %s, solve %s after %d iterations %s\n", p.index,
                  p.t_replan, p.t_switch, p.t_end, toString(p.outcome), toString(p.solve_status), p.solve_iterations,
                  p.solve_message.c_str());
  for (const OnlinePlanRecord& p : r.plans) {
    if (!p.fitted) continue;
    fit.push_back(p.fit_time_s);
    fit_it.push_back(p.fit_iterations);
    if (p.outcome == OnlinePlanRecord::Outcome::FitOnly) continue;
    solve.push_back(p.solve_time_s);
    solve_it.push_back(p.solve_iterations);
    whole.push_back(p.time_s);
  }
  minMedMax("fit [ms]", fit, 1e3, "ms");
  minMedMax("solve (re-plan) [ms]", solve, 1e3, "ms");
  minMedMax("fit + solve [ms]", whole, 1e3, "ms");
  minMedMax("fit iterations", fit_it, 1.0, "");
  minMedMax("solve iterations", solve_it, 1.0, "");
  std::printf("online                 %.5f m/s^2 (%.3f x the floor), %zu re-plans, %zu missed deadlines, %s\n",
              r.rms_accel_error_true, r.rms_accel_error_true / floor, r.replans, r.missed_deadlines,
              r.completed() ? "completed" : r.message.c_str());
  for (const char* n : {"Mt", "Kl", "Cd", "kappa", "valve_tau"}) {
    const TableParameter q = *tableParameterFromString(n);
    std::printf("  %-10s %.6g (truth %.6g, %+.2f %%)\n", n, tableParameter(r.estimate, q), tableParameter(truth, q),
                100.0 * (tableParameter(r.estimate, q) / tableParameter(truth, q) - 1.0));
  }
  return r.completed() ? 0 : 3;
}
