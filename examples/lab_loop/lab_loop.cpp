// How lab control code embeds shaketraj (no CLI):
//   1. load a table, compute a compatible trajectory of a record through the C++ API and
//      export its drive at the controller rate (or load an existing drive file);
//   2. read the drive file back (sidecar + raw float64, CRC checked);
//   3. run a fixed-rate loop: the drive's feed-forward spool command plus a displacement
//      servo, the table emulated by the same model (RK4 at the controller's period),
//      timing every tick against the period;
//   4. recompute the compatible trajectory for a new intensity of the record, warm-started
//      from the first one scaled, as an operator would between two runs of a test;
//   5. (with --record) play the record once more with the OnlinePlanner on its own thread
//      (docs/online.md): the loop takes its feed-forward and reference from command(),
//      sends servo(), hands each tick to observe(); the planner fits the table's mass to
//      the last seconds and re-plans every 0.25 s. The emulated table is 15 % heavier than
//      the one planned on.
//
//   lab_loop <table.yaml> (--drive <drive.json> | --record <record.csv>) [--out DIR]
//            [--rate HZ] [--window T0 T1] [--scale S]
//
// Exit code 0 when both solves converge, the loop tracks the reference within 1 mm and the
// online trial runs to its end with plans in force.
// Built and run by the tests (ctest -R example_lab_loop); also builds against an installed
// shaketraj with find_package (examples/lab_loop/CMakeLists.txt).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <shaketraj/control/fixed_rate.hpp>
#include <shaketraj/io/atomic_file.hpp>
#include <shaketraj/io/drive_file.hpp>
#include <shaketraj/io/errors.hpp>
#include <shaketraj/io/record.hpp>
#include <shaketraj/io/table_config.hpp>
#include <shaketraj/problems/online.hpp>
#include <shaketraj/problems/seismic.hpp>
#include <shaketraj/problems/weights_design.hpp>
#include <string>
#include <thread>
#include <vector>

using namespace shaketraj;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::string table, drive, record, out = "lab_loop_out";
  double rate = 1024.0, t0 = 0.0, t1 = 3.0, scale = 1.2;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "lab_loop: %s\nusage: lab_loop <table.yaml> (--drive <drive.json> | --record <record.csv>) "
               "[--out DIR] [--rate HZ] [--window T0 T1] [--scale S]\n",
               why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) usage("missing the table file");
  a.table = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing the value of " + k).c_str());
      return argv[++i];
    };
    if (k == "--drive")
      a.drive = value();
    else if (k == "--record")
      a.record = value();
    else if (k == "--out")
      a.out = value();
    else if (k == "--rate")
      a.rate = std::atof(value().c_str());
    else if (k == "--scale")
      a.scale = std::atof(value().c_str());
    else if (k == "--window") {
      a.t0 = std::atof(value().c_str());
      a.t1 = std::atof(value().c_str());
    } else
      usage(("unknown option " + k).c_str());
  }
  if (a.drive.empty() == a.record.empty()) usage("give either --drive or --record");
  if (!(a.rate > 0) || !(a.t1 > a.t0) || !(a.scale > 0)) usage("rate, window and scale must be positive");
  return a;
}

/// Example I on [t0, t1] of `record` (starting at rest: choose t0 where the record is
/// quiet), with the paper's weights; `warm` is a previous solution to start from.
SeismicResult compatibleTrajectory(const Accelerogram& record, const TableParams& table, const Args& a,
                                   const Solution<SeismicResult::Model>* warm) {
  ConsistentMotionOptions mo;  // eq. 13 weights of the paper's example
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  const ConsistentMotion motion(record, mo);
  SeismicProblemSpec spec;
  spec.table = table;
  spec.P1 = areTerminalWeight(table, spec.Q, spec.R);  // P1 from the ARE of eq. 11
  spec.u_max = table.u_max;
  spec.stroke = 0.98 * table.x0;
  spec.t_begin = a.t0;
  spec.t_end = std::min(a.t1, motion.endTime());
  return solveSeismic(motion, spec, SeismicSolverOptions{}, warm);
}

/// The drive as `shaketraj solve` writes it: the command in volts (+-10 V = +-the valve's
/// u_max) and the spool, with the desired x_d, v_d, a_c as the reference channels.
DriveSignal exportDrive(const SeismicResult& r, const TableParams& table, double rate, double t_offset,
                        const fs::path& dir) {
  DriveScaling volts;
  volts.unit = CommandUnit::Volt;
  volts.full_scale = 10.0;
  volts.u_max = table.u_max;
  const DriveSignal d = seismicDrive(r, rate, t_offset, volts);
  const std::string bin = driveBinary(d);
  fs::create_directories(dir);
  writeFileAtomically((dir / "drive.f64").string(), bin);
  writeFileAtomically((dir / "drive.json").string(), driveSidecar(d, bin, "drive.f64").dump());
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  try {
    // 1. The table, and the drive: computed here, or a file from `shaketraj solve`.
    const TableConfig table = loadTableConfig(a.table);
    std::printf("table       %s\n", table.name.c_str());
    const fs::path out(a.out);
    Accelerogram record;
    SeismicResult first;
    std::string drive_path = a.drive;
    if (!a.record.empty()) {
      RecordSpec rs;
      rs.path = a.record;
      rs.units = AccelUnits::G;
      record = readRecord(rs);
      first = compatibleTrajectory(record, table.params, a, nullptr);
      const SolverSummary& s = first.solution.summary;
      std::printf("solve       [%g, %g] s: %s, %d iterations, %.2f s; max |u| %.3f mm, rms accel error %.4f m/s^2\n",
                  a.t0, a.t1, toString(s.status), s.pronto->iterations, s.time_s, 1e3 * first.max_abs_u,
                  first.window.rms_accel_error);
      if (s.status != SolverStatus::Converged) return 3;
      exportDrive(first, table.params, a.rate, a.t0, out);
      drive_path = (out / "drive.json").string();
    }

    // 2. The drive as the controller reads it.
    const DriveSignal drive = readDriveFile(drive_path);
    std::printf("drive       %s: %zu samples at %g Hz from t = %g s, command in %s\n", drive_path.c_str(), drive.size(),
                drive.rate_hz, drive.t0, unitSymbol(drive.scaling.unit));

    // 3. The fixed-rate loop: feed-forward drive + displacement servo on the emulated table.
    const ShaketableModel<double> model(table.params);
    DisplacementServo servo;
    servo.kp = 0.02;  // 2 cm of table error -> 0.4 mm of spool: about 1.5 Hz of outer-loop bandwidth on table A
    servo.kv = 0.0;
    servo.u_max = table.params.u_max;
    FixedRateLoop<ShaketableModel<double>> loop(model, drive, servo, ShaketableModel<double>::State::Zero());
    const double period_us = 1e6 / drive.rate_hz;
    double worst_us = 0.0, total_us = 0.0;
    bool more = true;
    while (more) {
      const auto t_start = std::chrono::steady_clock::now();
      more = loop.tick();
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t_start).count();
      worst_us = std::max(worst_us, us);
      total_us += us;
    }
    const double mean_us = total_us / static_cast<double>(loop.ticks());
    std::printf("loop        %zu ticks at %g Hz: tick mean %.2f us, worst %.2f us (period %.1f us, %.3f%% used)\n",
                loop.ticks(), drive.rate_hz, mean_us, worst_us, period_us, 100.0 * mean_us / period_us);
    std::printf("tracking    max |x_ref - x| %.4f mm\n", 1e3 * loop.maxAbsError());
    bool ok = loop.maxAbsError() < 1e-3;

    // 4. The operator asks for another intensity: recompute through the API, warm-started.
    if (!a.record.empty()) {
      Accelerogram scaled = record;
      for (double& v : scaled.a) v *= a.scale;
      // The previous optimum scaled by the same factor is a close first curve (the table is
      // nearly linear at these amplitudes).
      Solution<SeismicResult::Model> warm = first.solution;
      for (auto& x : warm.x) x *= a.scale;
      for (auto& u : warm.u) u *= a.scale;
      const SeismicResult again = compatibleTrajectory(scaled, table.params, a, &warm);
      const SolverSummary& s = again.solution.summary;
      std::printf(
          "recompute   scale %g: %s, %d iterations (warm start), %.2f s; max |u| %.3f mm (%.0f%% of the spool)\n",
          a.scale, toString(s.status), s.pronto->iterations, s.time_s, 1e3 * again.max_abs_u,
          100.0 * again.max_abs_u / table.params.u_max);
      ok = ok && s.status == SolverStatus::Converged;
    }
    // 5. Online: estimate and re-plan during the trial, the planner beside the loop.
    if (!a.record.empty()) {
      ConsistentMotionOptions mo;
      mo.q_p = 0.156;
      mo.q_v = 0.395;
      mo.r = 1.0;
      SeismicJob job;
      job.motion = mo;
      job.window = std::array<double, 2>{a.t0, a.t1};
      job.ends.lead_in = 0.5;
      job.ends.settle = 0.5;
      job.ends.taper = 0.5;
      const Accelerogram ground = windowSeismic(job, record);
      const ConsistentMotion motion(ground, job.motion);
      job.problem.table = table.params;
      job.problem.P1 = areTerminalWeight(table.params, job.problem.Q, job.problem.R);
      OnlineOptions oo;
      oo.kp = servo.kp;
      oo.min_estimation_window = 0.5;
      oo.estimate = {FitUnknown::table(TableParameter::Mt)};
      OnlinePlanner planner(motion, job.problem, oo);
      const SolverSummary& first_plan = planner.prepare();
      TableParams heavier = table.params;
      heavier.Mt *= 1.15;
      const ShaketableModel<double> truth(heavier);
      FixedStepPlant<ShaketableModel<double>> plant(truth, planner.dt() / 8, ShaketableModel<double>::State::Zero());
      double worst_tick_us = 0.0;
      std::size_t ticks = 0;
      if (first_plan.converged()) {
        std::thread planning([&] { planner.run(); });
        for (std::size_t k = 0;; ++k) {
          // the loop waits for each plan here so that the example runs as fast as it can;
          // paced by the clock, a lab's loop never waits (docs/online.md)
          while (!planner.readyFor(k)) std::this_thread::sleep_for(std::chrono::microseconds(50));
          const auto t_start = std::chrono::steady_clock::now();
          const auto& x = plant.state();
          const OnlineCommand c = planner.command(k);
          if (c.mode == OnlineMode::Stopped) break;
          const double u = planner.servo(c, x(0), x(1));
          planner.observe(k, {u, x(0), x(1), heavier.Ap / heavier.Mt * x(2), x(2)});
          for (int i = 0; i < 8; ++i) plant.step(ShaketableModel<double>::Input(u));
          worst_tick_us =
              std::max(worst_tick_us,
                       std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t_start).count());
          ++ticks;
        }
        planner.finish();
        planning.join();
      }
      std::printf(
          "online      %zu ticks, %zu re-plans in force, %zu late; Mt %.1f kg (table %.1f kg); worst tick %.2f us; "
          "%s\n",
          ticks, planner.plansTaken(), planner.missedDeadlines(), planner.estimate().Mt, heavier.Mt, worst_tick_us,
          planner.fault() == OnlineFault::None ? "completed" : toString(planner.fault()));
      ok = ok && first_plan.converged() && planner.fault() == OnlineFault::None && planner.plansTaken() > 0;
    }
    std::printf(
        "%s\n",
        ok ? "ok"
           : "FAILED: a solve did not converge, the loop did not track within 1 mm, or the online trial stopped");
    return ok ? 0 : 1;
  } catch (const InputError& e) {
    std::fprintf(stderr, "lab_loop: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lab_loop: failure: %s\n", e.what());
    return 3;
  }
}
