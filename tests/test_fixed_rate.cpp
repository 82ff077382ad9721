// control/fixed_rate.hpp: the RK4 plant's order of accuracy, the drive player, the servo
// law and the loop's bookkeeping. (That the loop allocates nothing is tests/alloc.)
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "shaketraj/control/fixed_rate.hpp"
#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/table_params.hpp"

using namespace shaketraj;
using Model = ShaketableModel<double>;

namespace {

// The table from rest under a constant 0.3 mm spool opening for 0.25 s, at step h.
Model::State endState(const Model& m, double h) {
  FixedStepPlant<Model> plant(m, h, Model::State::Zero());
  Model::Input u;
  u << 3e-4;
  const int n = static_cast<int>(std::lround(0.25 / h));
  for (int k = 0; k < n; ++k) plant.step(u);
  EXPECT_NEAR(plant.time(), 0.25, 1e-12);
  return plant.state();
}

}  // namespace

TEST(FixedRate, PlantIsFourthOrder) {
  const Model m(referenceTableA());
  const Model::State ref = endState(m, 1.0 / 16384);
  const Eigen::Vector4d scale = m.stateScale();
  double err[3];
  const double steps[3] = {1.0 / 512, 1.0 / 1024, 1.0 / 2048};
  for (int i = 0; i < 3; ++i) err[i] = ((endState(m, steps[i]) - ref).cwiseQuotient(scale)).norm();
  // Halving the step divides the error by about 16 (fourth order).
  EXPECT_GT(err[0] / err[1], 12.0) << err[0] << " " << err[1];
  EXPECT_GT(err[1] / err[2], 12.0) << err[1] << " " << err[2];
  EXPECT_LT(err[1], 1e-4);
  EXPECT_THROW(FixedStepPlant<Model>(m, 0.0, Model::State::Zero()), std::invalid_argument);
}

TEST(FixedRate, PlayerHoldsTheLastSampleAndServoClips) {
  DriveSignal d;
  d.rate_hz = 100;
  d.u = {1e-4, 2e-4, 3e-4};
  d.x_ref = {0.01, 0.02, 0.03};
  DrivePlayer p(d);
  double u = 0, x = 0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_FALSE(p.finished());
    p.next(u, x);
    EXPECT_EQ(u, d.u[k]);
    EXPECT_EQ(x, d.x_ref[k]);
  }
  EXPECT_TRUE(p.finished());
  p.next(u, x);
  EXPECT_EQ(u, 3e-4);
  EXPECT_EQ(p.index(), 3u);
  p.rewind();
  EXPECT_EQ(p.index(), 0u);
  DriveSignal empty;
  EXPECT_THROW(DrivePlayer{empty}, std::invalid_argument);

  DisplacementServo s{0.02, 0.001, 1.5e-3};
  EXPECT_DOUBLE_EQ(s.command(1e-4, 0.01, 0.0, 0.1), 1e-4 + 0.02 * 0.01 - 0.001 * 0.1);
  EXPECT_EQ(s.command(1e-3, 0.1, 0.0, 0.0), 1.5e-3);
  EXPECT_EQ(s.command(-1e-3, -0.1, 0.0, 0.0), -1.5e-3);
}

TEST(FixedRate, LoopFollowsTheServoAndCountsTicks) {
  const Model m(referenceTableA());
  // Reference 5 mm, no feed-forward: the servo alone drives the table there.
  DriveSignal d;
  d.rate_hz = 1024;
  d.u.assign(3 * 1024, 0.0);
  d.x_ref.assign(3 * 1024, 5e-3);
  FixedRateLoop<Model> loop(m, d, DisplacementServo{0.02, 0.0, 1.5e-3}, Model::State::Zero());
  int ticks = 0;
  while (loop.tick()) ++ticks;
  EXPECT_EQ(ticks + 1, 3 * 1024);
  EXPECT_EQ(loop.ticks(), 3u * 1024u);
  EXPECT_NEAR(loop.maxAbsError(), 5e-3, 1e-12);  // the first tick, at rest
  EXPECT_LT(std::abs(loop.lastError()), 5e-5);    // settled (1.5 Hz loop, 3 s)
  EXPECT_NEAR(loop.plant().time(), 3.0, 1e-9);
}
