// The two-story building (paper eq. 15) and its frequency response (docs/models.md#the-two-story-building).
#include <gtest/gtest.h>

#include "shaketraj/models/building.hpp"
#include "shaketraj/solvers/integrator.hpp"

using namespace shaketraj;

TEST(Building, SteadyStateEqualsFrequencyResponse) {
  const BuildingParams b;
  const SineForce w;
  const auto X = buildingFrequencyResponse(b, w);
  const double W = w.Omega;
  // x_i(t) = |X_i| sin(W t + arg X_i)
  auto steady = [&](double t) {
    Eigen::Vector4d s;
    s << std::abs(X[0]) * std::sin(W * t + std::arg(X[0])), W * std::abs(X[0]) * std::cos(W * t + std::arg(X[0])),
        std::abs(X[1]) * std::sin(W * t + std::arg(X[1])), W * std::abs(X[1]) * std::cos(W * t + std::arg(X[1]));
    return s;
  };
  const BuildingModel<double> m(b);
  OpenLoopRhs<BuildingModel<double>> rhs(m, [&](double t) { return Eigen::Matrix<double, 1, 1>(w(t)); });
  const double T = 2 * M_PI / W;
  std::vector<double> times;
  for (int k = 0; k <= 500; ++k) times.push_back(5 * T * k / 500.0);
  IntegratorOptions opt;
  opt.method = IntegratorOptions::Method::Adams;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  // Starting on the steady state, the free response is zero: the run stays on it.
  const Eigen::MatrixXd Xs = integrateOnGrid(rhs, steady(0.0), times, Eigen::Vector4d(0.01, 0.1, 0.01, 0.1), opt);
  double peak = 0, err = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Eigen::Vector4d s = steady(times[k]);
    peak = std::max(peak, s.cwiseAbs().maxCoeff());
    err = std::max(err, (Xs.col(static_cast<Eigen::Index>(k)) - s).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(err / peak, 1e-6);
  // And it is the forced response: residual of M x'' + C x' + K x = [0; w] at t = 0.3.
  const double t = 0.3;
  const Eigen::Vector4d s = steady(t);
  const Eigen::Vector2d q(s(0), s(2)), qd(s(1), s(3)), qdd = -W * W * q;
  const Eigen::Vector2d res = b.mass() * qdd + b.damping() * qd + b.stiffness() * q - Eigen::Vector2d(0, w(t));
  EXPECT_LT(res.norm(), 1e-9 * w.w0);
}

TEST(HybridModel, ReducesToTheBuildingWhenTheTablePlaysFloorOne) {
  // The floor-2 equation of the hybrid system is the building's; the table line is the
  // platen's force balance with the story's reaction.
  const TableParams tp = referenceTableA();
  const BuildingParams b;
  const SineForce w;
  const HybridModel<double> h(tp, b, w);
  HybridModel<double>::Data d;
  Eigen::Matrix<double, 6, 1> x;
  x << 0.01, 0.1, 2e5, 0.0, 0.02, -0.3;
  h.calc(d, x, Eigen::Matrix<double, 1, 1>(1e-4), 0.1);
  EXPECT_NEAR(d.f(5), (b.k2 * (x(0) - x(4)) + b.c2 * (x(1) - x(5)) + w(0.1)) / b.m2, 1e-12);
  EXPECT_NEAR(d.f(1), (tp.Ap * x(2) - b.c2 * (x(1) - x(5)) - b.k2 * (x(0) - x(4))) / tp.Mt, 1e-12);
}
