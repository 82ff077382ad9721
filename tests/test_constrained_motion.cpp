// Constrained consistent motion (eq. 13 with stroke, velocity and acceleration limits) by Ipopt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "shaketraj/io/record.hpp"
#include "shaketraj/signal/consistent_motion.hpp"
#include "shaketraj/signal/constrained_motion.hpp"
#include "shaketraj/signal/ground_motion.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;

namespace {

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Largest residual of one step of the discretised dynamics (x_d, v_d the exact integrals of
// the piecewise-linear a_c over each interval).
double dynamicsResidual(const ConstrainedMotion& m) {
  const double h = m.dt();
  const std::vector<double>&x = m.position(), &v = m.velocity(), &w = m.correctedAcceleration();
  double r = std::max(std::abs(x[0]), std::abs(v[0]));
  for (std::size_t k = 0; k + 1 < m.size(); ++k) {
    r = std::max(r, std::abs(x[k + 1] - x[k] - h * v[k] - h * h * (w[k] / 3.0 + w[k + 1] / 6.0)));
    r = std::max(r, std::abs(v[k + 1] - v[k] - 0.5 * h * (w[k] + w[k + 1])));
  }
  return r;
}

// The cost of the feasible trajectory whose corrected acceleration is `ac`.
double costOf(const Accelerogram& rec, const std::vector<double>& ac, const ConsistentMotionOptions& w,
              double* peak_x) {
  std::vector<double> v, x;
  integrateAcceleration(ac, rec.dt, v, x);
  if (peak_x) *peak_x = maxAbs(x);
  return discretisedMotionCost(rec, x, v, ac, w);
}

}  // namespace

TEST(ConstrainedMotion, InactiveLimitsReproduceTheExactFilter) {
  const Accelerogram rec = synthesizeRecord();
  const ConsistentMotion exact(rec);
  ConstrainedMotionOptions o;
  o.limits.stroke = 10.0 * maxAbs(exact.position());
  o.limits.velocity = 10.0 * maxAbs(exact.velocity());
  const ConstrainedMotion m = solveConstrainedMotion(rec, o);
  ASSERT_TRUE(m.summary().converged()) << m.summary().fullReport();
  EXPECT_TRUE(m.summary().active.empty());
  // The QP's a_c is piecewise linear, the exact optimum's is a + u* with u* smooth: they differ
  // only by the interpolation error of u*, about (w_c dt)^2/12 = 3e-6 of u*, itself a few % of
  // the motion's scale (observed: 4e-9 relative).
  const double sx = maxAbs(exact.position()), sv = maxAbs(exact.velocity());
  double ex = 0.0, ev = 0.0;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    ex = std::max(ex, std::abs(m.position()[k] - exact.position()[k]));
    ev = std::max(ev, std::abs(m.velocity()[k] - exact.velocity()[k]));
  }
  std::printf("QP vs exact filter: max |dx| %.3e m (of %.3e), max |dv| %.3e m/s (of %.3e)\n", ex, sx, ev, sv);
  EXPECT_LT(ex, 1e-6 * sx);
  EXPECT_LT(ev, 1e-6 * sv);
  EXPECT_LT(dynamicsResidual(m), 1e-12);
  // eval(t) is the sample at sample times and integrates a_c in between.
  const ConstrainedMotion::Point p = m.eval(m.time(100));
  EXPECT_EQ(p.x, m.position()[100]);
  const ConstrainedMotion::Point q = m.eval(m.time(100) + 0.5 * rec.dt);
  EXPECT_NEAR(q.a_c, 0.5 * (m.correctedAcceleration()[100] + m.correctedAcceleration()[101]), 1e-12);
}

TEST(ConstrainedMotion, ElCentroTimesThreeStaysInsideTheStrokeOptimally) {
  const std::string path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/elcentro_1940_ns.csv";
  RecordSpec s;
  s.path = path;
  s.scale = 3.0;
  const Accelerogram rec = readRecord(s);
  const double half_stroke = 0.25, stroke_limit = 0.245;  // table A, with a 5 mm margin
  const ConsistentMotionOptions w;

  const ConsistentMotion unconstrained(rec, w);
  const double peak_unconstrained = maxAbs(unconstrained.position());
  EXPECT_GT(peak_unconstrained, half_stroke);  // breaks the stroke

  ConstrainedMotionOptions o;
  o.weights = w;
  o.limits.stroke = stroke_limit;
  const ConstrainedMotion m = solveConstrainedMotion(rec, o);
  std::printf("%s", m.summary().fullReport().c_str());
  ASSERT_TRUE(m.summary().converged()) << m.summary().fullReport();
  const double peak = maxAbs(m.position());
  EXPECT_LE(peak, stroke_limit * (1.0 + 1e-9));
  ASSERT_FALSE(m.summary().active.empty());
  EXPECT_EQ(m.summary().active.front().limit, "stroke");
  // Dynamically consistent, not clipped: x_d and v_d are still the integrals of a_c.
  EXPECT_LT(dynamicsResidual(m), 1e-12);
  // KKT: stationarity recomputed from Ipopt's multipliers, small against the gradient scale
  // (the cost is O(0.05), the multipliers O(1e-2..1)).
  EXPECT_LT(m.summary().max_kkt_stationarity, 1e-7);
  // The stroke multiplier pushes back where the bound is reached and vanishes far from it.
  for (std::size_t k = 0; k < m.size(); ++k) {
    if (std::abs(m.position()[k]) < 0.9 * stroke_limit) {
      EXPECT_LT(std::abs(m.strokeMultiplier()[k]), 1e-6) << k;
    }
    if (m.position()[k] > stroke_limit * (1 - 1e-6)) {
      EXPECT_GT(m.strokeMultiplier()[k], 0.0) << k;
    }
  }

  // The smallest feasible cost: above the unconstrained QP optimum, below every other feasible
  // answer: (a) the unconstrained solution scaled into the stroke, (b) a higher high-pass corner.
  ConstrainedMotionOptions free = o;
  free.limits = {};
  const ConstrainedMotion mf = solveConstrainedMotion(rec, free);
  ASSERT_TRUE(mf.summary().converged());
  const double cost = m.summary().cost;
  EXPECT_GT(cost, mf.summary().cost);
  EXPECT_NEAR(costOf(rec, m.correctedAcceleration(), w, nullptr), cost, 1e-9 * cost);

  const double alpha = stroke_limit / maxAbs(mf.position());
  std::vector<double> scaled = mf.correctedAcceleration();
  for (double& a : scaled) a *= alpha;
  double peak_scaled = 0.0;
  const double cost_scaled = costOf(rec, scaled, w, &peak_scaled);
  EXPECT_LE(peak_scaled, stroke_limit * (1.0 + 1e-12));
  EXPECT_LT(cost, cost_scaled);

  double lo = ConsistentMotionOptions::kDefaultCornerHz, hi = 1.0;  // bisection on the corner until it fits
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    double pk = 0.0;
    costOf(rec, ConsistentMotion(rec, ConsistentMotionOptions::fromCorner(mid)).correctedAcceleration(), w, &pk);
    (pk > stroke_limit ? lo : hi) = mid;
  }
  double peak_corner = 0.0;
  const double cost_corner = costOf(
      rec, ConsistentMotion(rec, ConsistentMotionOptions::fromCorner(hi)).correctedAcceleration(), w, &peak_corner);
  EXPECT_LE(peak_corner, stroke_limit);
  EXPECT_LT(cost, cost_corner);
  std::printf(
      "El Centro x3: unconstrained peak %.4f m; constrained cost %.6g (unconstrained %.6g), scaled %.6g, "
      "corner %.4f Hz %.6g\n",
      peak_unconstrained, cost, mf.summary().cost, cost_scaled, hi, cost_corner);
}

TEST(ConstrainedMotion, VelocityAndAccelerationLimitsAreReportedWhereActive) {
  const Accelerogram rec = synthesizeRecord();
  const ConsistentMotion exact(rec);
  ConstrainedMotionOptions o;
  o.limits.velocity = 0.8 * maxAbs(exact.velocity());
  o.limits.acceleration = 0.9 * maxAbs(exact.correctedAcceleration());
  const ConstrainedMotion m = solveConstrainedMotion(rec, o);
  ASSERT_TRUE(m.summary().converged()) << m.summary().fullReport();
  EXPECT_LE(maxAbs(m.velocity()), *o.limits.velocity * (1.0 + 1e-9));
  EXPECT_LE(maxAbs(m.correctedAcceleration()), *o.limits.acceleration * (1.0 + 1e-9));
  bool velocity_active = false, acceleration_active = false;
  for (const ActiveLimit& a : m.summary().active) {
    velocity_active = velocity_active || a.limit == "velocity";
    acceleration_active = acceleration_active || a.limit == "acceleration";
    EXPECT_LE(a.t_begin, a.t_end);
    // The reported span really is at the bound.
    const auto k = static_cast<std::size_t>(std::llround((a.t_begin - m.t0()) / m.dt()));
    const double value = a.limit == "velocity" ? m.velocity()[k] : m.correctedAcceleration()[k];
    if (a.limit != "stroke") {
      EXPECT_NEAR(value, a.bound, 1e-5 * std::abs(a.bound));
    }
  }
  EXPECT_TRUE(velocity_active);
  EXPECT_TRUE(acceleration_active);
  EXPECT_THROW(
      {
        ConstrainedMotionOptions bad;
        bad.limits.stroke = -1.0;
        solveConstrainedMotion(rec, bad);
      },
      std::invalid_argument);
}
