#include "shaketraj/signal/synthetic.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "signal/matrix_exponential.hpp"

namespace shaketraj {

namespace {
// Standard normal deviates from the raw 64-bit engine output, specified here bit for bit.
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniformOpen(), u2 = uniformOpen();
    const double rad = std::sqrt(-2.0 * std::log(u1));
    const double ang = 2.0 * std::numbers::pi * u2;
    spare_ = rad * std::sin(ang);
    has_spare_ = true;
    return rad * std::cos(ang);
  }

 private:
  double uniformOpen() {  // (0, 1]: 53 random bits, never 0 (log)
    return (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
  }
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};
}  // namespace

Accelerogram synthesizeRecord(const SyntheticRecordOptions& o) {
  if (!(o.duration > 0.0) || !(o.dt > 0.0) || o.duration < 2.0 * o.dt || !(o.target_pga > 0.0) ||
      !(o.ground_frequency > 0.0) || !(o.ground_damping > 0.0) || !(o.filter_frequency >= 0.0) ||
      !(o.filter_damping > 0.0) || !(o.rise_time >= 0.0) || !(o.strong_end >= o.rise_time) || !(o.decay_rate >= 0.0))
    throw std::invalid_argument("synthesizeRecord: inconsistent options");
  const auto n = static_cast<std::size_t>(std::llround(o.duration / o.dt)) + 1;
  // States (x_g, x_g', x_f, x_f'); white noise w held over each step (exact ZOH step).
  //   x_g'' + 2 zg wg x_g' + wg^2 x_g = -w          (Kanai-Tajimi ground filter)
  //   a_KT = -(2 zg wg x_g' + wg^2 x_g)              (its absolute acceleration)
  //   x_f'' + 2 zf wf x_f' + wf^2 x_f = a_KT         (Clough-Penzien second filter)
  //   a = x_f'' = a_KT - 2 zf wf x_f' - wf^2 x_f     (|H| ~ w^2 at low frequency)
  const double wg = o.ground_frequency, zg = o.ground_damping, wf = o.filter_frequency, zf = o.filter_damping;
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -wg * wg;
  M(1, 1) = -2.0 * zg * wg;
  M(1, 4) = -1.0;
  M(2, 3) = 1.0;
  M(3, 0) = -wg * wg;
  M(3, 1) = -2.0 * zg * wg;
  M(3, 2) = -wf * wf;
  M(3, 3) = -2.0 * zf * wf;
  const Eigen::Matrix<double, 5, 5> E = detail::expm((M * o.dt).eval());
  const bool clough_penzien = wf > 0.0;
  NormalSource noise(o.seed);
  Eigen::Matrix<double, 5, 1> z = Eigen::Matrix<double, 5, 1>::Zero();
  Accelerogram r;
  r.dt = o.dt;
  r.t0 = 0.0;
  r.a.resize(n);
  double peak = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = o.dt * static_cast<double>(k);
    const double a_kt = -(2.0 * zg * wg * z(1) + wg * wg * z(0));
    const double a = clough_penzien ? a_kt - 2.0 * zf * wf * z(3) - wf * wf * z(2) : a_kt;
    const double env = t < o.rise_time ? (t / o.rise_time) * (t / o.rise_time)
                                       : (t <= o.strong_end ? 1.0 : std::exp(-o.decay_rate * (t - o.strong_end)));
    r.a[k] = env * a;
    peak = std::max(peak, std::abs(r.a[k]));
    z(4) = noise.next();
    z = (E * z).eval();
  }
  if (!(peak > 0.0)) throw std::invalid_argument("synthesizeRecord: the record is identically zero");
  for (double& v : r.a) v *= o.target_pga / peak;
  r.source = "shaketraj synth (seed " + std::to_string(o.seed) + ")";
  r.description = clough_penzien ? "Clough-Penzien filtered white noise" : "Kanai-Tajimi filtered white noise";
  return r;
}

}  // namespace shaketraj
