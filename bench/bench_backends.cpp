// Cross-check of the solvers of Example I (PRONTO on CVODES, discrete-time PRONTO, Ipopt
// transcription, NLopt shooting) on a window of the shipped synthetic record, with the
// transcription's and the discrete PRONTO's grid convergence. The reference row is PRONTO on
// CVODES. Figures, not pass/fail (the tests assert the same on shorter windows). Usage:
//   build/bench/bench_backends [--T 10] [--grids 0.01,0.005,0.002] [--steps 0.001] [--no-nlopt]
//                              [--node-dt 0.002] [--memory 400] [--max-evals 3000] [--rtol 1e-9]
//                              [--export DIR] [--dump DIR] [--u-max 1.5e-3] [--open-loop]
// --node-dt, --memory, --max-evals and --rtol set ShootingOptions::node_dt, lbfgs_memory,
// max_evaluations and adjoint.rtol (with adjoint.atol scaled alike) of the NLopt run (its
// other settings at their defaults).
// --export writes DIR/reference.csv (t, x_d, v_d, dP_d, sP_d on the last grid's points),
// DIR/problem.csv (weights, bounds, grid) and DIR/model_points.csv (f of the C++ model on a
// few (x, u) points), for bench/casadi.
// --u-max sets the spool bound [m] (to make it active); --open-loop runs NLopt on u itself
// (ShootingOptions::Feedback::None) instead of the LQR-prestabilised feedforward.
// --dump writes DIR/u_<method>.csv (t, u [m], x [m] of each solution on its output grid),
// for looking at where two solutions differ.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "shaketraj/io/record.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

struct Args {
  double T = 10.0;
  std::vector<double> grids{0.01, 0.005, 0.002};
  std::vector<double> steps{0.001};  // discrete-time PRONTO steps [s]
  bool nlopt = true;
  double node_dt = 2e-3;
  int lbfgs_memory = ShootingOptions{}.lbfgs_memory;
  int max_evaluations = ShootingOptions{}.max_evaluations;
  double nlopt_rtol = ShootingOptions{}.adjoint.rtol;
  std::string export_dir;
  std::string dump_dir;
  double u_max = 0.0;  // 0: the table's
  bool open_loop = false;
  std::string record;  // a CSV record in g (default: data/synthetic_default.csv)
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_backends: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    auto list = [&](std::vector<double>& v) {
      v.clear();
      std::stringstream s(next());
      std::string item;
      while (std::getline(s, item, ',')) v.push_back(std::stod(item));
    };
    if (k == "--T") {
      a.T = std::stod(next());
    } else if (k == "--grids") {
      list(a.grids);
    } else if (k == "--steps") {
      list(a.steps);
    } else if (k == "--no-nlopt") {
      a.nlopt = false;
    } else if (k == "--node-dt") {
      a.node_dt = std::stod(next());
    } else if (k == "--memory") {
      a.lbfgs_memory = std::stoi(next());
    } else if (k == "--max-evals") {
      a.max_evaluations = std::stoi(next());
    } else if (k == "--rtol") {
      a.nlopt_rtol = std::stod(next());
    } else if (k == "--export") {
      a.export_dir = next();
    } else if (k == "--u-max") {
      a.u_max = std::stod(next());
    } else if (k == "--open-loop") {
      a.open_loop = true;
    } else if (k == "--dump") {
      a.dump_dir = next();
    } else if (k == "--record") {
      a.record = next();
    } else {
      std::fprintf(stderr, "bench_backends: unknown argument %s\n", k.c_str());
      std::exit(2);
    }
  }
  return a;
}

// RMS of u_a - u_b over RMS of u_b, u_a evaluated at the times of b by linear interpolation
// (exact where the grids coincide).
double relativeRmsDifference(const SeismicResult& a, const SeismicResult& b) {
  const auto& ta = a.solution.t;
  double du = 0, uu = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < b.solution.t.size(); ++k) {
    const double t = b.solution.t[k];
    while (j + 2 < ta.size() && ta[j + 1] < t) ++j;
    const double s = std::clamp((t - ta[j]) / (ta[j + 1] - ta[j]), 0.0, 1.0);
    const double ua = (1 - s) * a.solution.u[j](0) + s * a.solution.u[j + 1](0);
    du += std::pow(ua - b.solution.u[k](0), 2);
    uu += std::pow(b.solution.u[k](0), 2);
  }
  return std::sqrt(du / uu);
}

std::string dump_dir;  // --dump

void dump(const char* name, const SeismicResult& r) {
  if (dump_dir.empty()) return;
  std::string file;
  for (const char* c = name; *c; ++c) file += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
  std::ofstream out(dump_dir + "/u_" + file + ".csv");
  out.precision(12);
  out << "t,u,x\n";
  for (std::size_t k = 0; k < r.solution.t.size(); ++k)
    out << r.solution.t[k] << "," << r.solution.u[k](0) << "," << r.solution.x[k](0) << "\n";
}

// The iterations column: PRONTO's and Ipopt's iterations, NLopt's evaluations.
int iterationsColumn(const SolverSummary& s) {
  return s.pronto ? s.pronto->iterations : s.ipopt ? s.ipopt->iterations : s.evaluations;
}

void row(const char* name, const SeismicResult& r, const SeismicResult* ref) {
  dump(name, r);
  const SolverSummary& s = r.solution.summary;
  const double rel = ref ? (s.objective - ref->solution.summary.objective) / ref->solution.summary.objective : 0.0;
  const double du = ref ? relativeRmsDifference(r, *ref) : 0.0;
  std::printf("%-26s %-10s %16.10g %11.3e %11.3e %6d %9.2f %9.3g mm\n", name, toString(s.status), s.objective, rel, du,
              iterationsColumn(s), s.time_s, 1e3 * r.max_abs_u);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  dump_dir = args.dump_dir;
  RecordSpec rs;
  rs.path = args.record.empty() ? std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv" : args.record;
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  const Accelerogram rec = readRecord(rs);
  ConsistentMotionOptions mo;  // data/synthetic.yaml: prepare {Q: [0.156, 0.395], R: 1}
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  const ConsistentMotion motion(rec, mo);
  SeismicProblemSpec spec;  // table A, Q = diag(1e4, 1e2, 1e-12, 1e-12), R = 1e6, P1 = are
  spec.table = referenceTableA();
  spec.t_end = args.T;
  if (args.u_max > 0) spec.u_max = args.u_max;
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  std::printf("window [0, %g] s of %s (units g), table A, weights of data/synthetic.yaml, |u| <= %g mm\n", args.T,
              rs.path.c_str(), 1e3 * spec.u_max);
  std::printf("%-26s %-10s %16s %11s %11s %6s %9s %12s\n", "method", "status", "objective", "rel.diff", "u rms diff",
              "iters", "time [s]", "max|u|");

  SeismicSolverOptions po;  // PRONTO on CVODES, defaults (grid 1 ms)
  po.pronto.backend = ProntoBackend::Continuous;
  const SeismicResult pronto = solveSeismic(motion, spec, po);
  row("pronto CVODES (grid 1 ms)", pronto, nullptr);
  for (double h : args.steps) {
    SeismicSolverOptions dop;  // discrete-time PRONTO, RK4
    dop.pronto.backend = ProntoBackend::Discrete;
    dop.pronto.discrete.step = h;
    const SeismicResult r = solveSeismic(motion, spec, dop);
    char name[64];
    std::snprintf(name, sizeof name, "pronto-discrete h = %g ms", 1e3 * h);
    row(name, r, &pronto);
  }

  for (double h : args.grids) {
    SeismicSolverOptions io;
    io.method = SeismicSolverOptions::Method::Ipopt;
    io.ipopt.grid_dt = h;
    const SeismicResult r = solveSeismic(motion, spec, io);
    char name[64];
    std::snprintf(name, sizeof name, "ipopt HS h = %g ms", 1e3 * h);
    row(name, r, &pronto);
  }
  if (args.nlopt) {
    SeismicSolverOptions no;
    no.method = SeismicSolverOptions::Method::Nlopt;
    no.nlopt.node_dt = args.node_dt;
    if (args.open_loop) no.nlopt.feedback = ShootingOptions::Feedback::None;
    no.nlopt.lbfgs_memory = args.lbfgs_memory;
    no.nlopt.max_evaluations = args.max_evaluations;
    no.nlopt.adjoint.atol *= args.nlopt_rtol / no.nlopt.adjoint.rtol;
    no.nlopt.adjoint.rtol = args.nlopt_rtol;
    no.nlopt.progress = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
    const SeismicResult r = solveSeismic(motion, spec, no);
    char name[64];
    std::snprintf(name, sizeof name, "nlopt L-BFGS nodes %g ms", 1e3 * args.node_dt);
    row(name, r, &pronto);
    std::printf("  %s\n", r.solution.summary.message.c_str());
  }
  std::printf(
      "rel.diff: (objective - PRONTO's)/PRONTO's; u rms diff: RMS(u - u_PRONTO)/RMS(u_PRONTO), PRONTO on CVODES\n");

  if (!args.export_dir.empty()) {
    const double h = args.grids.back();
    const int N = static_cast<int>(std::ceil(args.T / h - 1e-9));
    std::ofstream ref(args.export_dir + "/reference.csv");
    ref << "t,x_d,v_d,dP_d,sP_d\n";
    ref.precision(17);
    const double k = spec.table.Mt / spec.table.Ap;
    for (int j = 0; j <= 2 * N; ++j) {
      const double t = j == 2 * N ? args.T : 0.5 * args.T / N * j;
      const ConsistentMotion::Point q = motion.eval(t);
      ref << t << "," << q.x << "," << q.v << "," << k * q.a_c << ",0\n";
    }
    std::ofstream pb(args.export_dir + "/problem.csv");  // the weights, bounds and grid, SI
    pb.precision(17);
    pb << "key,value\nT," << args.T << "\nintervals," << N << "\nR," << spec.R << "\nu_max," << spec.u_max
       << "\nstroke," << spec.stroke << "\n";
    for (int i = 0; i < 4; ++i) pb << "Q" << i << "," << spec.Q(i, i) << "\n";
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) pb << "P1_" << i << j << "," << spec.P1(i, j) << "\n";
    std::ofstream mp(args.export_dir + "/model_points.csv");
    mp << "x,v,dP,sP,u,f_x,f_v,f_dP,f_sP\n";
    mp.precision(17);
    const ShaketableModel<double> model(spec.table);
    ShaketableModel<double>::Data d;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const double span = spec.table.Ps - spec.table.Pr;
    for (int i = 0; i < 20; ++i) {
      ShaketableModel<double>::State x(0.2 * uni(rng), 0.5 * uni(rng), 0.6 * span * uni(rng), 0.3 * span * uni(rng));
      ShaketableModel<double>::Input u(i % 5 == 0 ? 3e-6 * uni(rng) : spec.table.u_max * uni(rng));
      model.calc(d, x, u);
      mp << x(0) << "," << x(1) << "," << x(2) << "," << x(3) << "," << u(0) << "," << d.f(0) << "," << d.f(1) << ","
         << d.f(2) << "," << d.f(3) << "\n";
    }
    std::printf("wrote %s/reference.csv and %s/model_points.csv\n", args.export_dir.c_str(), args.export_dir.c_str());
  }
  return 0;
}
