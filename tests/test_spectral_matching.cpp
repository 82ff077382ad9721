// Spectral matching (signal/spectral_matching.hpp): the motion matches its target spectrum
// at every control frequency, starts and ends at rest, is deterministic, and scales.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "shaketraj/signal/ground_motion.hpp"
#include "shaketraj/signal/spectral_matching.hpp"

using namespace shaketraj;

namespace {

SpectralMatchOptions shortMotion() {
  SpectralMatchOptions o;
  o.envelope = {1.0, 5.0, 1.0};
  o.f_min = 0.9;
  o.f_max = 33.3;
  return o;
}

struct Target {
  std::vector<double> f, a;
};

Target ac156Target(double sds) {
  Target t;
  t.f = fractionalOctaveFrequencies(1.3, 33.3, 6);
  t.a = ac156Spectrum(sds, 0.0).at(t.f);
  return t;
}

}  // namespace

// AC156's ratio of 0.4 between its rigid and flexible values asks for the resonant build-up
// of a long strong part: 20 s, as the standard asks.
TEST(SpectralMatching, MatchesTheTargetAtEveryControlFrequency) {
  const Target t = ac156Target(0.5);
  SpectralMatchOptions o = shortMotion();
  o.envelope = {5.0, 20.0, 5.0};
  SpectralMatcher m(o);
  const SpectralMatchReport rep = m.match(t.f, t.a);
  EXPECT_TRUE(rep.converged()) << rep.worst_ratio << " at " << rep.worst_f << " Hz after " << rep.iterations;
  EXPECT_LT(rep.iterations, 30);
  ASSERT_EQ(m.spectrum().size(), t.f.size());
  for (std::size_t j = 0; j < t.f.size(); ++j) EXPECT_NEAR(m.spectrum()[j] / t.a[j], 1.0, 0.03) << t.f[j] << " Hz";
  // the spectrum reported is the motion's
  const std::vector<double> again = testResponseSpectrum(m.motion(), 2e-3, t.f);
  for (std::size_t j = 0; j < t.f.size(); ++j) EXPECT_DOUBLE_EQ(again[j], m.spectrum()[j]);
}

TEST(SpectralMatching, TheMotionStartsAndEndsAtRest) {
  const Target t = ac156Target(0.5);
  SpectralMatcher m(shortMotion());
  m.match(t.f, t.a);
  const std::vector<double>& a = m.motion();
  ASSERT_EQ(a.size(), 3501u);  // 7 s at 2 ms
  EXPECT_EQ(a.front(), 0.0);
  EXPECT_NEAR(a.back(), 0.0, 1e-12);
  std::vector<double> v, d;
  integrateAcceleration(a, 2e-3, v, d);
  const GroundMotionParameters gm = groundMotionParameters(a, 2e-3);
  EXPECT_LT(std::abs(v.back()), 1e-12 * gm.pgv);
  EXPECT_LT(std::abs(d.back()), 1e-12 * gm.pgd);
  // most of the energy is in the strong part [1, 6] s
  EXPECT_GT(gm.t5, 0.5);
  EXPECT_LT(gm.t95, 6.5);
}

TEST(SpectralMatching, IsDeterministicAndScales) {
  const Target t = ac156Target(0.5);
  SpectralMatcher a(shortMotion()), b(shortMotion());
  a.match(t.f, t.a);
  b.match(t.f, t.a);
  EXPECT_EQ(a.motion(), b.motion());
  SpectralMatchOptions other = shortMotion();
  other.seed = 2;
  SpectralMatcher c(other);
  c.match(t.f, t.a);
  EXPECT_NE(a.motion(), c.motion());
  const std::vector<double> before = a.spectrum();
  a.scale(3.0);
  const std::vector<double> after = testResponseSpectrum(a.motion(), 2e-3, t.f);
  for (std::size_t j = 0; j < t.f.size(); ++j) EXPECT_NEAR(after[j], 3.0 * before[j], 1e-9 * after[j]);
}

// With a record's phases the synthesis keeps the record's time structure: a record whose
// energy is in its second half gives a motion whose energy comes later than random phases'.
TEST(SpectralMatching, StartsFromARecordsPhases) {
  const Target t = ac156Target(0.5);
  SpectralMatchOptions o = shortMotion();
  o.envelope = {5.0, 20.0, 5.0};
  std::vector<double> source(15001, 0.0);
  SpectralMatcher random(o);
  random.match(t.f, t.a);
  // the record: the random motion itself, 5 s later
  for (std::size_t k = 0; k + 2500 < source.size(); ++k) source[k + 2500] = random.motion()[k];
  SpectralMatcher from(o, source);
  const SpectralMatchReport rep = from.match(t.f, t.a);
  // Phases that are not random can keep the top of the band, where the spectrum tends to the
  // peak acceleration and no amplitude alone moves it, a few percent off (here 5 %).
  EXPECT_LT(std::abs(rep.worst_ratio - 1.0), 0.1) << rep.worst_ratio << " at " << rep.worst_f;
  const double t5_random = groundMotionParameters(random.motion(), 2e-3).t5;
  const double t5_from = groundMotionParameters(from.motion(), 2e-3).t5;
  EXPECT_GT(t5_from, t5_random + 2.0) << t5_from << " against " << t5_random;
}

TEST(SpectralMatching, RefusesBadSettings) {
  SpectralMatchOptions o = shortMotion();
  o.f_max = 300.0;  // above the Nyquist frequency of 2 ms
  EXPECT_THROW(SpectralMatcher{o}, std::invalid_argument);
  o = shortMotion();
  o.envelope.strong = 0.0;
  EXPECT_THROW(SpectralMatcher{o}, std::invalid_argument);
  SpectralMatcher m(shortMotion());
  EXPECT_THROW(m.match({1.0, 2.0}, {1.0}), std::invalid_argument);
  EXPECT_THROW(m.match({2.0, 1.0}, {1.0, 1.0}), std::invalid_argument);
}

TEST(ResampleLinear, SamplesThePiecewiseLinearRecord) {
  Accelerogram r;
  r.dt = 0.01;
  r.t0 = 5.0;
  r.a = {0.0, 1.0, -1.0};
  const std::vector<double> s = resampleLinear(r, 0.004);
  ASSERT_EQ(s.size(), 6u);  // 0, 4, 8, 12, 16, 20 ms
  EXPECT_NEAR(s[1], 0.4, 1e-12);
  EXPECT_NEAR(s[3], 1.0 - 2 * 0.2, 1e-12);
  EXPECT_NEAR(s[5], -1.0, 1e-12);
}
