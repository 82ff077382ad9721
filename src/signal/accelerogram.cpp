#include "shaketraj/signal/accelerogram.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace shaketraj {

namespace {
std::string secondsText(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

Accelerogram windowOf(const Accelerogram& record, double t_begin, double t_end) {
  if (!(t_end > t_begin))
    throw std::invalid_argument("the window end must be after its start, got [" + secondsText(t_begin) + ", " +
                                secondsText(t_end) + "]");
  const double eps = 1e-9 * record.dt;
  if (t_begin < record.t0 - eps || t_end > record.endTime() + eps)
    throw std::invalid_argument("the window [" + secondsText(t_begin) + ", " + secondsText(t_end) +
                                "] s is outside the record, which spans [" + secondsText(record.t0) + ", " +
                                secondsText(record.endTime()) + "] s");
  const auto first = static_cast<std::size_t>(std::ceil((t_begin - record.t0 - eps) / record.dt));
  const auto last = static_cast<std::size_t>(std::floor((t_end - record.t0 + eps) / record.dt));
  if (last <= first || last >= record.size()) throw std::invalid_argument("the window holds fewer than two samples");
  Accelerogram w = record;
  w.a.assign(record.a.begin() + static_cast<std::ptrdiff_t>(first),
             record.a.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  w.t0 = record.t0 + record.dt * static_cast<double>(first);
  return w;
}

void RestEnds::validate() const {
  for (const double v : {lead_in, settle, taper})
    if (!(v >= 0.0) || !std::isfinite(v))
      throw std::invalid_argument("RestEnds: lead_in, settle and taper must be finite and >= 0 [s]");
}

Accelerogram windowAtRest(const Accelerogram& record, double t_begin, double t_end, const RestEnds& ends) {
  ends.validate();
  windowOf(record, t_begin, t_end);  // checks the window: inside the record, two samples at least
  const double dt = record.dt, eps = 1e-9 * dt;
  // The record's data beyond the window edges that the tapers may use, within the lead-in
  // and the settle.
  const double taper_in = std::min({ends.taper, t_begin - record.t0, ends.lead_in});
  const double taper_out = std::min({ends.taper, record.endTime() - t_end, ends.settle});
  const auto first = static_cast<long long>(std::floor((t_begin - ends.lead_in - record.t0 + eps) / dt));
  const auto last = static_cast<long long>(std::ceil((t_end + ends.settle - record.t0 - eps) / dt));
  const auto n = static_cast<long long>(record.size());
  Accelerogram g = record;
  g.a.assign(static_cast<std::size_t>(last - first + 1), 0.0);
  g.t0 = record.t0 + dt * static_cast<double>(first);
  for (long long k = std::max(first, 0LL); k <= std::min(last, n - 1); ++k) {
    const double t = record.t0 + dt * static_cast<double>(k);
    double w = 0.0;
    if (t >= t_begin - eps && t <= t_end + eps)
      w = 1.0;
    else if (t < t_begin && taper_in > eps && t > t_begin - taper_in)
      w = 0.5 * (1.0 - std::cos(std::numbers::pi * (t - (t_begin - taper_in)) / taper_in));
    else if (t > t_end && taper_out > eps && t < t_end + taper_out)
      w = 0.5 * (1.0 + std::cos(std::numbers::pi * (t - t_end) / taper_out));
    g.a[static_cast<std::size_t>(k - first)] = w * record.a[static_cast<std::size_t>(k)];
  }
  return g;
}

}  // namespace shaketraj
