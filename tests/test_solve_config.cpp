// The `shaketraj solve` configuration (solve_config): the issue's example as written,
// inline tables, defaults, and errors that name the file, line and key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "shaketraj/io/json.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/models/table_params.hpp"

using namespace shaketraj;

namespace {

const std::string kSource = SHAKETRAJ_SOURCE_DIR;
// A config "stored" at the project root, as the issue's example is written.
const std::string kRootOrigin = kSource + "/job.yaml";

const char* kSyntheticJob = R"(table: data/table_a.yaml
record: {path: data/synthetic_default.csv, format: csv, units: g}
)";

InputError errorOf(const std::string& yaml, const std::string& origin = kRootOrigin) {
  try {
    parseSolveConfig(yaml, origin);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return InputError("", 0, "", "none");
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(SolveConfig, TheIssueExampleAsWritten) {
  const std::string yaml = R"(table: data/table_a.yaml          # a file, or an inline mapping of the table keys
record:
  path: data/records/elcentro_1940_ns.csv
  format: csv                      # csv | at2 | column
  units: g                         # g | m/s^2 | cm/s^2
  scale: 1.0
  window: [0, 10]                  # optional; eq. 13 runs on the whole record first
prepare:                           # eq. 13 weights on position and velocity, and R
  Q: [0.156, 0.395]
  R: 1.0
weights:                           # eq. 14, SI units
  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]   # diagonal; a 4x4 matrix also accepted
  R: 1.0e6
  P1: are                          # or a 4x4 matrix; or replace Q/R by design: {poles: [...]}
bounds: {u_max: 1.5e-3, stroke: 0.245}
solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}
output: {directory: out/elcentro}
)";
  const SolveConfig c = parseSolveConfig(yaml, kRootOrigin);
  EXPECT_EQ(c.table.params.Mt, referenceTableA().Mt);
  ASSERT_TRUE(c.window.has_value());
  EXPECT_EQ((*c.window)[1], 10.0);
  EXPECT_FALSE(c.record.window.has_value()) << "the record is read whole";
  EXPECT_EQ(c.record.units, AccelUnits::G);
  EXPECT_EQ(c.record.path, kSource + "/data/records/elcentro_1940_ns.csv");
  EXPECT_DOUBLE_EQ(c.motion.q_p, 0.156);
  EXPECT_DOUBLE_EQ(c.motion.q_v, 0.395);
  EXPECT_DOUBLE_EQ(c.motion.r, 1.0);
  EXPECT_DOUBLE_EQ(c.problem.Q(0, 0), 1e4);
  EXPECT_DOUBLE_EQ(c.problem.Q(3, 3), 1e-12);
  EXPECT_DOUBLE_EQ(c.problem.R, 1e6);
  const Eigen::Matrix4d are = areTerminalWeight(c.problem.table, c.problem.Q, c.problem.R);
  EXPECT_TRUE(c.problem.P1.isApprox(are, 1e-12));
  EXPECT_DOUBLE_EQ(c.problem.u_max, 1.5e-3);
  EXPECT_DOUBLE_EQ(c.problem.stroke, 0.245);
  EXPECT_EQ(c.problem.x0, Eigen::Vector4d::Zero()) << "equilibrium at rest unless given";
  EXPECT_DOUBLE_EQ(c.solver.pronto.driver.tolerance, 1e-8);
  EXPECT_EQ(c.solver.pronto.driver.max_iterations, 100);
  EXPECT_EQ(c.output_directory, "out/elcentro");
}

TEST(SolveConfig, ShippedConfigsLoad) {
  const SolveConfig s = loadSolveConfig(kSource + "/data/synthetic.yaml");
  EXPECT_EQ(s.record.path, kSource + "/data/synthetic_default.csv");
  EXPECT_FALSE(s.window.has_value());
  // The El Centro jobs name the shipped record relative to themselves: they load from any
  // working directory.
  const std::string elcentro = kSource + "/data/records/elcentro_1940_ns.csv";
  ASSERT_TRUE(std::filesystem::exists(elcentro));
  const SolveConfig e = loadSolveConfig(kSource + "/data/elcentro.yaml");
  EXPECT_EQ(e.record.path, elcentro);
  EXPECT_EQ(e.table.params.Mt, referenceTableA().Mt);
  EXPECT_TRUE(e.window.has_value());
  const SolveConfig full = loadSolveConfig(kSource + "/data/elcentro_full.yaml");
  EXPECT_EQ(full.record.path, elcentro);
  EXPECT_FALSE(full.window.has_value());
}

TEST(SolveConfig, InlineTableAndDefaults) {
  // Table A's file, indented under `table:` (a block mapping), renamed.
  std::ifstream in(kSource + "/data/table_a.yaml");
  std::string yaml = "table:\n  name: inline A\n", line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line.rfind("name:", 0) != 0) yaml += "  " + line + "\n";
  yaml += "record: {path: data/synthetic_default.csv}\n";
  const SolveConfig c = parseSolveConfig(yaml, kRootOrigin);
  EXPECT_EQ(c.table.name, "inline A");
  EXPECT_DOUBLE_EQ(c.problem.u_max, c.table.params.u_max) << "the bound defaults to the table's spool limit";
  EXPECT_DOUBLE_EQ(c.problem.stroke, 0.98 * c.table.params.x0);
  EXPECT_TRUE(c.problem.pressure_bounds);
  EXPECT_EQ(c.solver.method, SeismicSolverOptions::Method::Pronto);
  EXPECT_EQ(c.output_directory, "out/solve");
}

TEST(SolveConfig, BackEndMethodsAndTheirKeys) {
  const std::string head = "table: data/table_a.yaml\nrecord: {path: data/synthetic_default.csv}\n";
  const SolveConfig a = parseSolveConfig(
      head +
          "solver: {method: ipopt, grid_dt: 0.004, tolerance: 1.0e-7, max_iterations: 50, hessian: limited-memory}\n",
      kRootOrigin);
  EXPECT_EQ(a.solver.method, SeismicSolverOptions::Method::Ipopt);
  EXPECT_DOUBLE_EQ(a.solver.ipopt.grid_dt, 0.004);
  EXPECT_DOUBLE_EQ(a.solver.ipopt.tolerance, 1e-7);
  EXPECT_EQ(a.solver.ipopt.max_iterations, 50);
  EXPECT_FALSE(a.solver.ipopt.exact_hessian);
  const SolveConfig b = parseSolveConfig(
      head +
          "solver: {method: nlopt, node_dt: 0.002, grid_dt: 0.005, tolerance: 1.0e-9, max_iterations: 40, "
          "rtol: 1.0e-8, algorithm: mma, checkpoint_steps: 200, end_node_dt: 0.0005, lbfgs_memory: 50, "
          "feedback: none}\n",
      kRootOrigin);
  EXPECT_EQ(b.solver.method, SeismicSolverOptions::Method::Nlopt);
  EXPECT_DOUBLE_EQ(b.solver.nlopt.node_dt, 0.002);
  EXPECT_DOUBLE_EQ(b.solver.nlopt.output_dt, 0.005);
  EXPECT_DOUBLE_EQ(b.solver.nlopt.relative_tolerance, 1e-9);
  EXPECT_EQ(b.solver.nlopt.max_evaluations, 40);
  EXPECT_DOUBLE_EQ(b.solver.nlopt.adjoint.rtol, 1e-8);
  EXPECT_EQ(b.solver.nlopt.algorithm, ShootingOptions::Algorithm::MMA);
  EXPECT_EQ(b.solver.nlopt.adjoint.checkpoint_steps, 200);
  EXPECT_DOUBLE_EQ(b.solver.nlopt.end_node_dt, 5e-4);
  EXPECT_EQ(b.solver.nlopt.lbfgs_memory, 50);
  EXPECT_EQ(b.solver.nlopt.feedback, ShootingOptions::Feedback::None);
  EXPECT_EQ(parseSolveConfig(head + "solver: {method: nlopt}\n", kRootOrigin).solver.nlopt.feedback,
            ShootingOptions::Feedback::Lqr);
  EXPECT_EQ(parseSolveConfig(head, kRootOrigin).solver.method, SeismicSolverOptions::Method::Pronto);
}

TEST(SolveConfig, ProntoDiscretization) {
  const std::string head = "table: data/table_a.yaml\nrecord: {path: data/synthetic_default.csv}\n";
  // the default: PRONTO on its discrete back end at Example I's step
  const SolveConfig a = parseSolveConfig(head, kRootOrigin);
  EXPECT_EQ(a.solver.pronto.backend, ProntoBackend::Discrete);
  EXPECT_DOUBLE_EQ(a.solver.pronto.discrete.step, kSeismicDiscreteStep);
  EXPECT_EQ(a.solver.pronto.discrete.max_step_halvings, 2);
  EXPECT_EQ(parseSolveConfig(head + "solver: {discretization: {max_step_halvings: 0}}\n", kRootOrigin)
                .solver.pronto.discrete.max_step_halvings,
            0);
  const SolveConfig b =
      parseSolveConfig(head +
                           "solver: {method: pronto, tolerance: 1.0e-9, max_iterations: 7, newton: false, "
                           "discretization: {scheme: rk4, step: 5.0e-4}}\n",
                       kRootOrigin);
  const SeismicSolverOptions& bo = b.solver;
  EXPECT_EQ(bo.method, SeismicSolverOptions::Method::Pronto);
  EXPECT_EQ(bo.pronto.backend, ProntoBackend::Discrete);
  EXPECT_DOUBLE_EQ(bo.pronto.discrete.step, 5e-4);
  EXPECT_DOUBLE_EQ(bo.pronto.driver.tolerance, 1e-9);
  EXPECT_EQ(bo.pronto.driver.max_iterations, 7);
  EXPECT_FALSE(bo.pronto.driver.newton);
  EXPECT_EQ(a.solver.pronto.driver.cold_start_first_order, 1);
  EXPECT_EQ(parseSolveConfig(head + "solver: {cold_start_first_order: 0}\n", kRootOrigin)
                .solver.pronto.driver.cold_start_first_order,
            0);
  {
    const InputError e = errorOf(head + "solver: {cold_start_first_order: -1}\n");
    EXPECT_EQ(e.key(), "solver.cold_start_first_order");
  }
  {
    const InputError e = errorOf(head + "solver: {method: ipopt, cold_start_first_order: 1}\n");
    EXPECT_EQ(e.key(), "solver.cold_start_first_order");
    EXPECT_TRUE(contains(e.what(), "pronto")) << e.what();
  }
  // CVODES, with its own keys
  for (const char* word : {"continuous", "none"}) {
    const SolveConfig c = parseSolveConfig(
        head + "solver: {discretization: " + word + ", rtol: 1.0e-9, grid_dt: 2.0e-3, tolerance: 1.0e-7}\n",
        kRootOrigin);
    EXPECT_EQ(c.solver.pronto.backend, ProntoBackend::Continuous) << word;
    EXPECT_DOUBLE_EQ(c.solver.pronto.continuous.integrator.rtol, 1e-9);
    EXPECT_DOUBLE_EQ(c.solver.pronto.continuous.grid_dt, 2e-3);
    EXPECT_DOUBLE_EQ(c.solver.pronto.driver.tolerance, 1e-7);
  }
  {
    const InputError e = errorOf(head + "solver: {rtol: 1.0e-9}\n");
    EXPECT_EQ(e.key(), "solver.rtol");
    EXPECT_TRUE(contains(e.what(), "discretization: continuous")) << e.what();
  }
  {
    const InputError e = errorOf(head + "solver: {discretization: {scheme: euler}}\n");
    EXPECT_EQ(e.key(), "solver.discretization.scheme");
    EXPECT_TRUE(contains(e.what(), "rk4")) << e.what();
  }
  {
    const InputError e = errorOf(head + "solver: {discretization: {step: -1.0e-3}}\n");
    EXPECT_EQ(e.key(), "solver.discretization.step");
  }
  {
    const InputError e = errorOf(head + "solver: {discretization: {max_step_halvings: -1}}\n");
    EXPECT_EQ(e.key(), "solver.discretization.max_step_halvings");
  }
  {
    const InputError e = errorOf(head + "solver: {discretization: {stepsize: 1.0e-3}}\n");
    EXPECT_EQ(e.key(), "solver.discretization.stepsize");
  }
  {
    const InputError e = errorOf(head + "solver: {discretization: implicit}\n");
    EXPECT_EQ(e.key(), "solver.discretization");
  }
  {
    const InputError e = errorOf(head + "solver: {method: ipopt, discretization: continuous}\n");
    EXPECT_EQ(e.key(), "solver.discretization");
    EXPECT_TRUE(contains(e.what(), "pronto")) << e.what();
  }
}

TEST(SolveConfig, TheProblemStartsAndEndsAtRestAroundTheWindow) {
  const SolveConfig base = parseSolveConfig(std::string(kSyntheticJob), kRootOrigin);
  const Accelerogram rec = readRecord(base.record);
  const double dt = rec.dt;
  SolveConfig whole = base;
  const Accelerogram g = windowProblem(whole, rec);
  const RestEnds ends;  // the defaults
  ASSERT_TRUE(whole.problem.record_window.has_value());
  EXPECT_EQ((*whole.problem.record_window)[0], rec.t0);
  EXPECT_DOUBLE_EQ((*whole.problem.record_window)[1], rec.endTime());
  EXPECT_NEAR(whole.problem.t_begin, rec.t0 - ends.lead_in, 1e-9) << "the lead-in before the record";
  EXPECT_NEAR(whole.problem.t_end, rec.endTime() + ends.settle, 1e-9) << "the settle after it";
  EXPECT_EQ(g.t0, whole.problem.t_begin);
  EXPECT_NEAR(g.endTime(), whole.problem.t_end, 1e-9);
  EXPECT_EQ(whole.problem.x0, Eigen::Vector4d::Zero()) << "at rest";
  const auto lead = static_cast<std::size_t>(std::llround(ends.lead_in / dt));
  for (std::size_t k = 0; k < lead; ++k) ASSERT_EQ(g.a[k], 0.0) << k;
  for (std::size_t k = 0; k < rec.size(); ++k) ASSERT_EQ(g.a[lead + k], rec.a[k]) << "the record itself, untapered";
  for (std::size_t k = lead + rec.size(); k < g.size(); ++k) ASSERT_EQ(g.a[k], 0.0) << k;

  // A window cut from the middle: the record's samples around it faded in and out over the
  // taper, inside the lead-in and the settle; the window itself untouched.
  SolveConfig late = parseSolveConfig(
      "table: data/table_a.yaml\nrecord: {path: data/synthetic_default.csv, window: [5, 8]}\n", kRootOrigin);
  const Accelerogram gl = windowProblem(late, rec);
  EXPECT_NEAR(late.problem.t_begin, 5.0 - ends.lead_in, 1e-9);
  EXPECT_NEAR(late.problem.t_end, 8.0 + ends.settle, 1e-9);
  EXPECT_EQ(late.problem.x0, Eigen::Vector4d::Zero()) << "a later window starts at rest too";
  auto at = [&](const Accelerogram& a, double t) {
    return a.a[static_cast<std::size_t>(std::llround((t - a.t0) / dt))];
  };
  auto record = [&](double t) { return rec.a[static_cast<std::size_t>(std::llround((t - rec.t0) / dt))]; };
  for (double t = 5.0; t <= 8.0 + 1e-9; t += dt) ASSERT_EQ(at(gl, t), record(t)) << t;
  EXPECT_EQ(at(gl, 5.0 - ends.taper - dt), 0.0) << "before the taper: at rest";
  EXPECT_NEAR(at(gl, 5.0 - ends.taper / 2), 0.5 * record(5.0 - ends.taper / 2), 1e-12) << "half way up the taper";
  EXPECT_NEAR(at(gl, 8.0 + ends.taper / 4), 0.5 * (1 + std::cos(M_PI / 4)) * record(8.0 + ends.taper / 4), 1e-12);
  EXPECT_EQ(at(gl, 8.0 + ends.taper + dt), 0.0) << "after the taper: at rest";
  EXPECT_NE(record(5.0 - ends.taper / 2), 0.0);

  // A taper longer than the lead-in is shortened to it.
  SolveConfig short_lead = parseSolveConfig(
      "table: data/table_a.yaml\nrecord: {path: data/synthetic_default.csv, window: [5, 8]}\n"
      "ends: {lead_in: 0.5, settle: 0, taper: 1, end_layer: 0.1}\n",
      kRootOrigin);
  const Accelerogram gs = windowProblem(short_lead, rec);
  EXPECT_NEAR(short_lead.problem.t_begin, 4.5, 1e-9);
  EXPECT_NEAR(short_lead.problem.t_end, 8.0, 1e-9);
  EXPECT_EQ(short_lead.problem.end_layer, 0.1);
  EXPECT_EQ(at(gs, 4.5), 0.0);
  EXPECT_NEAR(at(gs, 4.75), 0.5 * record(4.75), 1e-12);

  SolveConfig given = parseSolveConfig(
      "table: data/table_a.yaml\nrecord: {path: data/synthetic_default.csv, window: [5, 8]}\n"
      "initial_state: [0.01, 0, 1.0e5, 0]\n",
      kRootOrigin);
  windowProblem(given, rec);
  EXPECT_EQ(given.problem.x0, Eigen::Vector4d(0.01, 0, 1.0e5, 0)) << "a given initial state is kept";

  SolveConfig w = parseSolveConfig(
      "table: data/table_a.yaml\nrecord: {path: data/synthetic_default.csv, window: [5, 30]}\n", kRootOrigin);
  try {
    windowProblem(w, rec);
    FAIL() << "a window past the record's end must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "record.window");
    EXPECT_EQ(e.line(), 2);
    EXPECT_TRUE(contains(e.what(), "not inside the record")) << e.what();
  }
}

TEST(SolveConfig, EndsErrorsNameTheKey) {
  const std::string head(kSyntheticJob);
  {
    const InputError e = errorOf(head + "ends: {settle: -1}\n");
    EXPECT_EQ(e.key(), "ends.settle");
    EXPECT_EQ(e.line(), 3);
  }
  {
    const InputError e = errorOf(head + "ends: {lead_in: .nan}\n");
    EXPECT_EQ(e.key(), "ends.lead_in");
  }
  {
    const InputError e = errorOf(head + "ends: {lead: 1}\n");
    EXPECT_EQ(e.key(), "ends.lead");
  }
  {
    const InputError e = errorOf(head + "prepare: {rest_tail: 5}\n");
    EXPECT_EQ(e.key(), "prepare.rest_tail");
    EXPECT_TRUE(contains(e.what(), "ends.settle")) << e.what();
  }
}

TEST(SolveConfig, DriveBlockCommandUnits) {
  const std::string head(kSyntheticJob);
  const SolveConfig d = parseSolveConfig(head + "drive: {rate: 1024}\n", kRootOrigin);
  ASSERT_TRUE(d.drive_rate_hz.has_value());
  EXPECT_EQ(*d.drive_rate_hz, 1024.0);
  EXPECT_EQ(d.drive_scaling.unit, CommandUnit::Volt) << "default +-10 V = +-the table's u_max";
  EXPECT_EQ(d.drive_scaling.full_scale, 10.0);
  EXPECT_EQ(d.drive_scaling.offset, 0.0);
  EXPECT_EQ(d.drive_scaling.u_max, d.table.params.u_max);
  const SolveConfig p = parseSolveConfig(head + "drive: {rate: 500, command: {unit: \"%\"}}\n", kRootOrigin);
  EXPECT_EQ(p.drive_scaling.unit, CommandUnit::Percent);
  EXPECT_EQ(p.drive_scaling.full_scale, 100.0);
  const SolveConfig ma = parseSolveConfig(
      head + "drive: {rate: 500, command: {unit: mA, full_scale: 8, offset: 12, u_max: 1.0e-3}}\n", kRootOrigin);
  EXPECT_EQ(ma.drive_scaling.unit, CommandUnit::MilliAmpere);
  EXPECT_EQ(ma.drive_scaling.full_scale, 8.0);
  EXPECT_EQ(ma.drive_scaling.offset, 12.0);
  EXPECT_EQ(ma.drive_scaling.u_max, 1.0e-3);
  EXPECT_EQ(parseSolveConfig(head + "drive: {rate: 500, command: {unit: m}}\n", kRootOrigin).drive_scaling.unit,
            CommandUnit::Metre);
  EXPECT_EQ(errorOf(head + "drive: {rate: 500, command: {unit: furlong}}\n").key(), "drive.command.unit");
  EXPECT_EQ(errorOf(head + "drive: {rate: 500, command: {unit: V, full_scale: 0}}\n").key(),
            "drive.command.full_scale");
  EXPECT_EQ(errorOf(head + "drive: {rate: 500, command: {u_max: -1}}\n").key(), "drive.command.u_max");
  EXPECT_EQ(errorOf(head + "drive: {rate: 500, command: {unit: m, offset: 1}}\n").key(), "drive.command");
  EXPECT_EQ(errorOf(head + "drive: {rate: 500, command: {volts: 10}}\n").key(), "drive.command.volts");
}

TEST(SolveConfig, ErrorsNameTheKeyAndLine) {
  const std::string head(kSyntheticJob);
  {
    const InputError e = errorOf(head + "solver: {method: pronto, tolerence: 1.0e-8}\n");
    EXPECT_EQ(e.key(), "solver.tolerence");
    EXPECT_EQ(e.line(), 3);
    EXPECT_TRUE(contains(e.what(), "unknown key")) << e.what();
  }
  {
    const InputError e = errorOf(head + "weigths: {Q: [1, 1, 1, 1], R: 1}\n");
    EXPECT_EQ(e.key(), "weigths");
  }
  {
    const InputError e = errorOf(head + "solver: {method: casadi}\n");
    EXPECT_EQ(e.key(), "solver.method");
    EXPECT_TRUE(contains(e.what(), "pronto | ipopt | nlopt")) << e.what();
  }
  {
    const InputError e = errorOf(head + "solver: {method: ipopt, newton: false}\n");
    EXPECT_EQ(e.key(), "solver.newton");
    EXPECT_TRUE(contains(e.what(), "pronto")) << e.what();
  }
  {
    const InputError e = errorOf(head + "solver: {method: nlopt, hessian: exact}\n");
    EXPECT_EQ(e.key(), "solver.hessian");
  }
  {
    const InputError e = errorOf(head + "solver: {method: nlopt, checkpoint_steps: 0}\n");
    EXPECT_EQ(e.key(), "solver.checkpoint_steps");
    const InputError f = errorOf(head + "solver: {method: pronto, checkpoint_steps: 100}\n");
    EXPECT_EQ(f.key(), "solver.checkpoint_steps");  // applies to nlopt only
  }
  {
    const InputError e = errorOf(head + "solver: {method: nlopt, lbfgs_memory: 0}\n");
    EXPECT_EQ(e.key(), "solver.lbfgs_memory");
    const InputError f = errorOf(head + "solver: {method: nlopt, end_node_dt: -1.0e-4}\n");
    EXPECT_EQ(f.key(), "solver.end_node_dt");
    const InputError g = errorOf(head + "solver: {method: ipopt, end_node_dt: 1.0e-4}\n");
    EXPECT_EQ(g.key(), "solver.end_node_dt");  // applies to nlopt only
    const InputError h = errorOf(head + "solver: {method: nlopt, feedback: pid}\n");
    EXPECT_EQ(h.key(), "solver.feedback");
    EXPECT_TRUE(contains(h.what(), "lqr | none")) << h.what();
    const InputError i = errorOf(head + "solver: {method: pronto, feedback: lqr}\n");
    EXPECT_EQ(i.key(), "solver.feedback");  // applies to nlopt only
  }
  {
    const InputError e = errorOf(head + "solver: {method: ipopt, hessian: bfgs}\n");
    EXPECT_EQ(e.key(), "solver.hessian");
  }
  {
    const InputError e = errorOf(head + "bounds: {stroke: 0.3}\n");
    EXPECT_EQ(e.key(), "bounds.stroke");
    EXPECT_TRUE(contains(e.what(), "half stroke")) << e.what();
  }
  {
    const InputError e = errorOf(head + "bounds: {u_max: 0.01}\n");
    EXPECT_EQ(e.key(), "bounds.u_max");
  }
  {
    const InputError e = errorOf(head + "prepare: {Q: [0.156]}\n");
    EXPECT_EQ(e.key(), "prepare.Q");
  }
  {
    const InputError e = errorOf(head + "prepare: {Q: [0.1, 0.4], corner_frequency: 0.1}\n");
    EXPECT_EQ(e.key(), "prepare");
  }
  {
    const InputError e = errorOf(head + "initial_state: [0, 0, 0]\n");
    EXPECT_EQ(e.key(), "initial_state");
  }
  {
    const InputError e = errorOf(head + "initial_state: [0, 0, 3.0e7, 0]\n");
    EXPECT_TRUE(contains(e.what(), "outside [Pr, Ps]")) << e.what();
  }
  {
    const InputError e = errorOf("table: data/table_a.yaml\nrecord: {path: data/no_such_record.csv}\n");
    EXPECT_EQ(e.key(), "record.path");
    EXPECT_EQ(e.line(), 2);
    EXPECT_TRUE(contains(e.what(), "no such record file")) << e.what();
  }
  {
    const InputError e = errorOf("table: data/no_such_table.yaml\nrecord: {path: data/synthetic_default.csv}\n");
    EXPECT_TRUE(contains(e.what(), "no_such_table.yaml")) << e.what();
  }
  {
    const InputError e = errorOf("record: {path: data/synthetic_default.csv}\n");
    EXPECT_EQ(e.key(), "table");
  }
}

TEST(Json, WritesValidTextRoundTripsNumbersAndNullsNonFinite) {
  Json j = Json::object();
  j.set("a", 1e-12).set("b", 0.1).set("s", "quote \" and \\ and \n").set("nan", std::nan(""));
  j.set("list", Json::numbers({1.0, 2.5})).set("nested", Json::object().set("ok", true));
  const std::string text = j.dump();
  EXPECT_TRUE(contains(text, "\"a\": 1e-12")) << text;
  EXPECT_TRUE(contains(text, "\"b\": 0.1")) << text;
  EXPECT_TRUE(contains(text, "\\\" and \\\\ and \\n")) << text;
  EXPECT_TRUE(contains(text, "\"nan\": null")) << text;
  EXPECT_TRUE(contains(text, "[1, 2.5]")) << text;
  const double third = 1.0 / 3.0;
  const std::string t = Json(third).dump(0);
  EXPECT_EQ(std::strtod(t.c_str(), nullptr), third) << t;
  j.set("a", 2);  // replacing keeps one key, in its place; an integer stays one
  EXPECT_EQ(j.dump().find("\"a\""), j.dump().rfind("\"a\""));
  EXPECT_TRUE(contains(j.dump(0), "{\"a\":2,\"b\":0.1,")) << j.dump(0);
  // a string that is not UTF-8 (a record header in Latin-1) is written, not thrown on
  EXPECT_TRUE(contains(Json(std::string("El Centro \xb0")).dump(0), "El Centro")) << "invalid UTF-8";
  EXPECT_THROW(Json(1.0).set("k", 1), std::logic_error);
}
