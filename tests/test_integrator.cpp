// The CVODES wrapper's quadratures: q' = g(t, x) integrated alongside the states, reset
// to 0 by every reset(), read after step() and advance().
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "shaketraj/solvers/integrator.hpp"

using namespace shaketraj;

namespace {

// x = (cos t, -sin t) from x'' = -x; quadratures int x1^2 dt and int t x2 dt.
class OscillatorWithQuadratures final : public OdeRhs {
 public:
  bool rhs(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xd) override {
    xd << x(1), -x(0);
    return true;
  }
  bool quadrature(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> qd) override {
    qd << x(0) * x(0), t * x(1);
    return true;
  }
};

Eigen::Vector2d exactQuadratures(double t) {
  // int_0^t cos^2 = t/2 + sin(2t)/4;  int_0^t -s sin s ds = t cos t - sin t
  return {0.5 * t + 0.25 * std::sin(2 * t), t * std::cos(t) - std::sin(t)};
}

}  // namespace

TEST(Integrator, QuadraturesAlongsideTheStates) {
  OscillatorWithQuadratures f;
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  Integrator integ(Eigen::Vector2d::Ones(), o, Eigen::Vector2d::Ones());
  const Eigen::Vector2d x0(1.0, 0.0);
  Eigen::VectorXd x(2), q(2);
  for (int run = 0; run < 2; ++run) {  // the second run checks that reset() zeroes q
    integ.reset(f, 0.0, x0);
    const double T = 3.0;
    double t = 0.0;
    while (t < T) {
      t = integ.step(T, x);
      integ.quadratures(q);
      const Eigen::Vector2d e = exactQuadratures(t);
      ASSERT_NEAR(q(0), e(0), 1e-8) << "t = " << t;
      ASSERT_NEAR(q(1), e(1), 1e-8) << "t = " << t;
    }
    EXPECT_EQ(t, T);
    integ.advance(4.0, x);
    integ.quadratures(q);
    EXPECT_NEAR(q(0), exactQuadratures(4.0)(0), 1e-8);
    EXPECT_NEAR(q(1), exactQuadratures(4.0)(1), 1e-8);
    EXPECT_NEAR(x(0), std::cos(4.0), 1e-8);
  }
}

TEST(Integrator, QuadraturesNeedAQuadratureScale) {
  OscillatorWithQuadratures f;
  Integrator integ(Eigen::Vector2d::Ones());
  integ.reset(f, 0.0, Eigen::Vector2d(1.0, 0.0));
  Eigen::VectorXd x(2), q(2);
  integ.advance(1.0, x);
  EXPECT_THROW(integ.quadratures(q), std::logic_error);
}
