// Cross-check of the three solvers on paper Example II (data/hybrid.yaml: table A, the
// building of docs/models.md, 2 Hz): the fixed-start period from the Newton fixed point x0 of the period map
// (eq. 17 with P1 from the ARE) by PRONTO, the Ipopt Hermite–Simpson transcription on a few
// grids (its grid convergence) and NLopt single shooting; then the periodic optimum by
// PRONTO (solvePeriodicOptimum) and by the periodic Ipopt transcription. Figures, not
// pass/fail (tests/test_periodic_backends.cpp asserts the agreement). Usage:
//   build/bench/bench_periodic_backends [--grids 0.004,0.002,0.001] [--no-nlopt]
//                                       [--node-dt 0.002] [--end-node-dt 0.000125] [--levels 0]
//                                       [--ratio 1.5] [--memory 400] [--scaling input] [--rtol 1e-9]
//                                       [--crtol 1e-7] [--rescale 0.01] [--max-evals 3000] [--progress]
//                                       [--no-optimum] [--T 0.5] [--open-loop]
// The NLopt flags set ShootingOptions (shooting.hpp): node_dt, end_node_dt,
// grading_ratio, continuation_levels, lbfgs_memory, node_scaling (input | spacing), adjoint.rtol
// (atol 1e-2 rtol), continuation_rtol, rescale_factor, max_evaluations,
// and a progress line per evaluation on stderr; --open-loop: Feedback::None (the nodes are u,
// not the feedforward of the LQR-prestabilised loop).
// --T shortens the fixed-start horizon to [0, T] (the terminal term then at T; the periodic
// optimum is always over the full period).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "shaketraj/problems/hybrid.hpp"
#include "shaketraj/solvers/periodic_fixed_point.hpp"
#include "shaketraj/solvers/periodic_optimum.hpp"
#include "shaketraj/solvers/shooting.hpp"
#include "shaketraj/solvers/transcription.hpp"

using namespace shaketraj;
using Model = HybridPeriodicProblem::Model;
using PeriodSolution = shaketraj::Solution<Model>;

namespace {

struct Args {
  std::vector<double> grids{0.004, 0.002, 0.001};
  bool nlopt = true;
  ShootingOptions shooting;  // --node-dt, --end-node-dt, --levels, --memory, --uniform-scaling, --progress
  bool optimum = true;
  double T = 0.0;  // fixed-start horizon [s]; 0: the period
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_periodic_backends: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--grids") {
      a.grids.clear();
      std::stringstream s(next());
      std::string item;
      while (std::getline(s, item, ',')) a.grids.push_back(std::stod(item));
    } else if (k == "--no-nlopt") {
      a.nlopt = false;
    } else if (k == "--node-dt") {
      a.shooting.node_dt = std::stod(next());
    } else if (k == "--end-node-dt") {
      a.shooting.end_node_dt = std::stod(next());
    } else if (k == "--levels") {
      a.shooting.continuation_levels = std::stoi(next());
    } else if (k == "--ratio") {
      a.shooting.grading_ratio = std::stod(next());
    } else if (k == "--max-evals") {
      a.shooting.max_evaluations = std::stoi(next());
    } else if (k == "--rescale") {
      a.shooting.rescale_factor = std::stod(next());
    } else if (k == "--crtol") {
      a.shooting.continuation_rtol = std::stod(next());
    } else if (k == "--memory") {
      a.shooting.lbfgs_memory = std::stoi(next());
    } else if (k == "--scaling") {
      const std::string v = next();
      if (v != "input" && v != "spacing") {
        std::fprintf(stderr, "bench_periodic_backends: --scaling input | spacing, got %s\n", v.c_str());
        std::exit(2);
      }
      a.shooting.node_scaling =
          v == "input" ? ShootingOptions::NodeScaling::InputScale : ShootingOptions::NodeScaling::Spacing;
    } else if (k == "--rtol") {
      a.shooting.adjoint.rtol = std::stod(next());
      a.shooting.adjoint.atol = 1e-2 * a.shooting.adjoint.rtol;
    } else if (k == "--open-loop") {
      a.shooting.feedback = ShootingOptions::Feedback::None;
    } else if (k == "--progress") {
      a.shooting.progress = [](const std::string& l) { std::fprintf(stderr, "%s\n", l.c_str()); };
    } else if (k == "--T") {
      a.T = std::stod(next());
    } else if (k == "--no-optimum") {
      a.optimum = false;
    } else {
      std::fprintf(stderr, "bench_periodic_backends: unknown argument %s\n", k.c_str());
      std::exit(2);
    }
  }
  return a;
}

// RMS of u_a - u_b over RMS of u_b, u_a evaluated at the times of b by linear interpolation
// (exact where the grids coincide).
// With `margin` > 0, only the times of b at least `margin` from either end count (the
// interior, without the boundary layers of the fixed-start problem).
double relativeRmsDifference(const PeriodSolution& a, const PeriodSolution& b, double margin = 0.0) {
  double du = 0, uu = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < b.t.size(); ++k) {
    const double t = b.t[k];
    if (t < b.t.front() + margin || t > b.t.back() - margin) continue;
    while (j + 2 < a.t.size() && a.t[j + 1] < t) ++j;
    const double s = std::clamp((t - a.t[j]) / (a.t[j + 1] - a.t[j]), 0.0, 1.0);
    const double ua = (1 - s) * a.u[j](0) + s * a.u[j + 1](0);
    du += std::pow(ua - b.u[k](0), 2);
    uu += std::pow(b.u[k](0), 2);
  }
  return std::sqrt(du / uu);
}

// The ends left out of the interior u difference [s]: several times the ~1 ms boundary
// layers of u at the fixed start and under the terminal term.
constexpr double kInteriorMargin = 5e-3;

// The iterations column: PRONTO's and Ipopt's iterations, NLopt's evaluations.
std::size_t iterationsColumn(const SolverSummary& s) {
  return static_cast<std::size_t>(s.pronto ? s.pronto->iterations : s.ipopt ? s.ipopt->iterations : s.evaluations);
}

void row(const char* name, const char* status, double objective, const PeriodSolution& sol, const PeriodSolution* ref,
         double ref_objective, std::size_t iterations, double time_s) {
  const double rel = ref ? (objective - ref_objective) / ref_objective : 0.0;
  const double du = ref ? relativeRmsDifference(sol, *ref) : 0.0;
  const double di = ref ? relativeRmsDifference(sol, *ref, kInteriorMargin) : 0.0;
  std::printf("%-28s %-14s %16.10e %11.3e %11.3e %11.3e %6zu %9.2f\n", name, status, objective, rel, du, di, iterations,
              time_s);
  std::fflush(stdout);
}

// The tests' PRONTO settings for Example II: the fixed point's (tight integration, a
// relative stop) on the continuous back end, the reference of these cross-checks, the
// barrier started at its last weight (the bounds are far from active).
ProntoSolverOptions periodPronto() {
  ProntoSolverOptions o = FixedPointOptions::defaultPronto();
  o.backend = ProntoBackend::Continuous;
  o.driver.barrier.epsilon0 = o.driver.barrier.epsilon_min;
  o.driver.sensitivity = true;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  HybridProblemSpec spec;  // data/hybrid.yaml: table A, Q = 1e-12 I, R = 1e6, P1 = are, u_max 1.5 mm
  spec.table = referenceTableA();
  const HybridPeriodicProblem hp(spec);
  const Eigen::Vector2d s = hp.model().stateScale();

  // The Newton fixed point of the period map, polished from its documented value (docs/hybrid.md).
  FixedPointOptions fo;
  fo.pronto = periodPronto();
  const auto fp = solvePeriodicFixedPoint(hp.problem(Eigen::Vector2d(-38981.416, -769.7528)), fo);
  if (!fp.summary.converged()) {
    std::fprintf(stderr, "bench_periodic_backends: the fixed point did not converge: %s\n",
                 fp.summary.fullReport().c_str());
    return 1;
  }
  const auto pp = hp.problem(fp.x0);
  auto pr = pp;
  if (args.T > 0) pr.T = std::min(args.T, pp.T);
  std::printf(
      "Example II (data/hybrid.yaml), horizon T = %.6g s (period %.6g s) from the Newton fixed point x0 = [%.4f, %.5f] "
      "Pa\n",
      pr.T, pp.T, fp.x0(0), fp.x0(1));
  std::printf("(residual %.2e, %zu period-map evaluations, %.2f s)\n", fp.summary.residual,
              fp.summary.iterations.size(), fp.summary.time_s);
  std::printf("\nfixed start x(0) = x0, eq. 17 objective (P1 from the ARE):\n");
  std::printf("%-28s %-14s %16s %11s %11s %11s %6s %9s\n", "method", "status", "objective", "rel.diff", "u rms diff",
              "interior", "iters", "time [s]");

  const PeriodSolution pronto = solvePronto(pr, periodPronto());
  const double J = pronto.summary.objective;
  row("pronto (grid 1 ms)", toString(pronto.summary.status), J, pronto, nullptr, J, iterationsColumn(pronto.summary),
      pronto.summary.time_s);

  for (double h : args.grids) {
    TranscriptionOptions to;
    to.grid_dt = h;
    const PeriodSolution r = solveByTranscription(pr, to);
    char name[64];
    std::snprintf(name, sizeof name, "ipopt HS h = %g ms", 1e3 * h);
    row(name, toString(r.summary.status), r.summary.objective, r, &pronto, J, iterationsColumn(r.summary),
        r.summary.time_s);
  }
  if (args.nlopt) {
    const PeriodSolution r = solveByShooting(pr, args.shooting);
    char name[64];
    std::snprintf(name, sizeof name, "nlopt L-BFGS nodes %g ms", 1e3 * args.shooting.node_dt);
    row(name, toString(r.summary.status), r.summary.objective, r, &pronto, J, iterationsColumn(r.summary),
        r.summary.time_s);
    std::printf("  %s\n", r.summary.message.c_str());
  }
  std::printf(
      "rel.diff: (objective - PRONTO's)/PRONTO's; u rms diff: RMS(u - u_PRONTO)/RMS(u_PRONTO) on the\n"
      "method's grid interpolated to PRONTO's; interior: the same without the first and last 5 ms; iters: PRONTO / "
      "Ipopt iterations, NLopt evaluations\n");

  if (!args.optimum) return 0;
  std::printf("\nperiodic optimum (x(0) free, x(T) = x(0), running cost only), both started at the fixed point:\n");
  std::printf("%-28s %-14s %16s %11s %11s %11s %6s %9s\n", "method", "status", "objective", "rel.diff", "u rms diff",
              "interior", "iters", "time [s]");
  PeriodicOptimumOptions oo;
  oo.pronto = periodPronto();
  const auto opt = solvePeriodicOptimum(pp, oo);
  const double Jo = opt.summary.objective;
  row("pronto periodic optimum", toString(opt.summary.status), Jo, opt.solution, nullptr, Jo,
      opt.summary.iterations.size(), opt.summary.time_s);
  std::printf("%-28s x0 = [%.4f, %.5f] Pa, %d PRONTO iterations in %zu solves\n", "", opt.x0(0), opt.x0(1),
              opt.summary.pronto_iterations, opt.summary.iterations.size());
  auto prp = pp;
  prp.P1.setZero();
  for (double h : args.grids) {
    TranscriptionOptions to;
    to.periodic = true;
    to.grid_dt = h;
    const PeriodSolution r = solveByTranscription(prp, to);
    char name[64];
    std::snprintf(name, sizeof name, "ipopt periodic h = %g ms", 1e3 * h);
    row(name, toString(r.summary.status), r.summary.objective, r, &opt.solution, Jo, iterationsColumn(r.summary),
        r.summary.time_s);
    const Eigen::Vector2d x0 = r.x.front();
    std::printf("%-28s x0 = [%.4f, %.5f] Pa, ||(x0 - x0_PRONTO) ./ s|| = %.2e\n", "", x0(0), x0(1),
                (x0 - opt.x0).cwiseQuotient(s).norm());
  }
  std::printf("iters: Newton steps (PRONTO solves) of the optimum, Ipopt iterations; s = (Ps - Pr, Ps - Pr)\n");
  return 0;
}
