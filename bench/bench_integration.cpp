// Integration figures: one forward simulation and one adjoint gradient of table A over 10 s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/adjoint.hpp"
#include "shaketraj/solvers/riccati_ode.hpp"
#include "shaketraj/solvers/simulation.hpp"

using namespace shaketraj;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHorizon = 10.0;   // [s]
constexpr double kNodeStep = 5e-3;  // spool node spacing of the adjoint benchmark [s]

// A smooth drive: two sines, a third of the spool stroke in total.
double drive(const TableParams& p, double t) {
  return p.u_max / 3 * (0.7 * std::sin(2 * kPi * 1.0 * t) + 0.3 * std::sin(2 * kPi * 4.0 * t));
}

void BM_TableForwardSimulation10s(benchmark::State& state) {
  const TableParams p = referenceTableA();
  const ShaketableModel<double> table(p);
  OpenLoopInput u(1, [&](double t, Eigen::Ref<Eigen::VectorXd> out) { out(0) = drive(p, t); });
  SimulationResult r;
  for (auto _ : state) {
    r = simulate(table, u, Eigen::Vector4d::Zero(), 0.0, kHorizon);
    benchmark::DoNotOptimize(r.trajectory.state.size());
  }
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["rhs_evals"] = static_cast<double>(r.stats.rhs_evals);
  state.counters["jac_evals"] = static_cast<double>(r.stats.jac_evals);
}
BENCHMARK(BM_TableForwardSimulation10s)->Unit(benchmark::kMillisecond);

// Spool nodes every 5 ms, piecewise-linear or C1 cubic between them.
template <class Input>
void BM_TableAdjointGradient10s(benchmark::State& state) {
  const TableParams p = referenceTableA();
  const ShaketableModel<double> table(p);
  const int N = static_cast<int>(std::lround(kHorizon / kNodeStep));
  std::vector<double> grid(static_cast<std::size_t>(N) + 1);
  Eigen::MatrixXd nodes(1, N + 1);
  for (int k = 0; k <= N; ++k) {
    grid[static_cast<std::size_t>(k)] = kHorizon * k / N;
    nodes(0, k) = drive(p, grid[static_cast<std::size_t>(k)]);
  }
  const Eigen::MatrixXd Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1e6);
  const TableLinearization L = linearizeAtMidStroke(p);
  const Eigen::MatrixXd P1 = solveContinuousAre(L.A, L.B, Q, R);
  QuadraticTrackingCost cost(Q, R, P1, [](double t, Eigen::Ref<Eigen::VectorXd> xd) {
    const double a = 2e-3, w = 2 * kPi * 1.0;
    xd << a * std::sin(w * t), a * w * std::cos(w * t), 0.0, 0.0;
  });
  Input u(grid, nodes);
  CostGradient g;
  for (auto _ : state) {
    g = computeCostGradient(table, cost, u, Eigen::Vector4d::Zero());
    benchmark::DoNotOptimize(g.input_gradient.data());
  }
  state.counters["nodes"] = N + 1;
  state.counters["fwd_steps"] = static_cast<double>(g.stats.forward.steps);
  state.counters["bwd_steps"] = static_cast<double>(g.stats.backward.steps);
  state.counters["checkpoints"] = g.stats.checkpoints;
}
BENCHMARK(BM_TableAdjointGradient10s<PiecewiseLinearInput>)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TableAdjointGradient10s<CubicHermiteInput>)->Unit(benchmark::kMillisecond);

void BM_TableRiccati10s(benchmark::State& state) {
  // The regulator sweep of PRONTO on the mid-stroke linearisation (LTI stand-in).
  const TableParams p = referenceTableA();
  const ShaketableModel<double> table(p);
  const TableLinearization L = linearizeAtMidStroke(p);
  const Eigen::MatrixXd Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1e6);
  const Eigen::MatrixXd A = L.A, B = L.B;
  auto coeffs = constantWeights(
      [&](double, Eigen::Ref<Eigen::MatrixXd> a, Eigen::Ref<Eigen::MatrixXd> b) {
        a = A;
        b = B;
      },
      Q, R);
  // From P(T) = 0, so that the sweep has a transient to resolve (from the ARE it would
  // stay put and take a handful of steps).
  const Eigen::MatrixXd PT = Eigen::MatrixXd::Zero(4, 4);
  RiccatiSolution s;
  for (auto _ : state) {
    s = solveRiccati(coeffs, PT, 0.0, kHorizon, table.stateScale(), table.inputScale());
    benchmark::DoNotOptimize(s.stats().steps);
  }
  state.counters["steps"] = static_cast<double>(s.stats().steps);
}
BENCHMARK(BM_TableRiccati10s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
