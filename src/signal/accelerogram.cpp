#include "shaketraj/signal/accelerogram.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace shaketraj {

namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

Accelerogram windowOf(const Accelerogram& record, double t_begin, double t_end) {
  if (!(t_end > t_begin))
    throw std::invalid_argument("the window end must be after its start, got [" + num(t_begin) + ", " + num(t_end) +
                                "]");
  const double eps = 1e-9 * record.dt;
  if (t_begin < record.t0 - eps || t_end > record.endTime() + eps)
    throw std::invalid_argument("the window [" + num(t_begin) + ", " + num(t_end) +
                                "] s is outside the record, which spans [" + num(record.t0) + ", " +
                                num(record.endTime()) + "] s");
  const auto first = static_cast<std::size_t>(std::ceil((t_begin - record.t0 - eps) / record.dt));
  const auto last = static_cast<std::size_t>(std::floor((t_end - record.t0 + eps) / record.dt));
  if (last <= first || last >= record.size()) throw std::invalid_argument("the window holds fewer than two samples");
  Accelerogram w = record;
  w.a.assign(record.a.begin() + static_cast<std::ptrdiff_t>(first),
             record.a.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  w.t0 = record.t0 + record.dt * static_cast<double>(first);
  return w;
}

}  // namespace shaketraj
