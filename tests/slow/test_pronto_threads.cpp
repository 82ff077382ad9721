// PRONTO holds no global state: each solver owns its SUNDIALS context, so two solves run
// on two threads and give exactly the serial results.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/solvers/pronto.hpp"

using namespace shaketraj;
using Model = ShaketableModel<double>;

namespace {

// A 3 Hz table sine, ramped in, with the inertial pressure (amplitude a differs per problem).
TrackingProblem<Model> sineProblem(const Model& m, double amplitude) {
  TrackingProblem<Model> pr;
  pr.model = &m;
  pr.T = 0.5;
  const double k = m.params().Mt / m.params().Ap;
  pr.reference = [amplitude, k](double t, Model::State& xd, Model::Input& ud) {
    const double w = 2 * M_PI * 3, r = 1.0 - std::exp(-t / 0.05), dr = std::exp(-t / 0.05) / 0.05;
    const double ddr = -dr / 0.05;
    const double s = std::sin(w * t), c = std::cos(w * t);
    const double x = amplitude * r * s, v = amplitude * (dr * s + r * w * c);
    const double a = amplitude * (ddr * s + 2 * dr * w * c - r * w * w * s);
    xd << x, v, k * a, 0.0;
    ud.setZero();
  };
  pr.Q = Eigen::Vector4d(1e4, 1e2, 1e-12, 1e-12).asDiagonal();
  pr.R(0, 0) = 1e6;
  const TableLinearization L = linearizeAtMidStroke(m.params());
  pr.P1 = solveContinuousAre(L.A, L.B, pr.Q, pr.R);
  pr.addBounds(4, -m.params().u_max, m.params().u_max, "spool u");
  return pr;
}

}  // namespace

TEST(ProntoThreads, TwoSolvesOnTwoThreadsReproduceSerialResults) {
  const Model m(referenceTableA());
  const TrackingProblem<Model> p1 = sineProblem(m, 0.01), p2 = sineProblem(m, 0.02);
  ProntoSolverOptions o;
  o.backend = ProntoBackend::Continuous;
  const auto s1 = solvePronto(p1, o);
  const auto s2 = solvePronto(p2, o);
  ASSERT_TRUE(s1.summary.converged()) << s1.summary.fullReport();
  ASSERT_TRUE(s2.summary.converged()) << s2.summary.fullReport();

  Solution<Model> t1, t2;
  std::thread a([&] { t1 = solvePronto(p1, o); });
  std::thread b([&] { t2 = solvePronto(p2, o); });
  a.join();
  b.join();
  EXPECT_EQ(t1.summary.objective, s1.summary.objective);
  EXPECT_EQ(t2.summary.objective, s2.summary.objective);
  EXPECT_EQ(t1.summary.pronto->iterations, s1.summary.pronto->iterations);
  EXPECT_EQ(t1.summary.evaluations, s1.summary.evaluations);
  ASSERT_EQ(t1.u.size(), s1.u.size());
  ASSERT_EQ(t2.u.size(), s2.u.size());
  for (std::size_t k = 0; k < s1.u.size(); ++k) ASSERT_EQ(t1.u[k](0), s1.u[k](0)) << "sample " << k;
  for (std::size_t k = 0; k < s2.u.size(); ++k) ASSERT_EQ(t2.u[k](0), s2.u[k](0)) << "sample " << k;
  EXPECT_NE(s1.summary.objective, s2.summary.objective) << "the two problems differ";
}
