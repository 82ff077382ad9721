#include "shaketraj/control/drive_signal.hpp"

#include <cmath>
#include <stdexcept>

namespace shaketraj {

namespace {

// Derivative at `at` of the parabola through (t[a], y[a]), (t[b], y[b]), (t[c], y[c]).
double parabolaSlope(const std::vector<double>& t, const std::vector<double>& y, std::size_t a, std::size_t b,
                     std::size_t c, double at) {
  const double ta = t[a], tb = t[b], tc = t[c];
  return y[a] * ((at - tb) + (at - tc)) / ((ta - tb) * (ta - tc)) +
         y[b] * ((at - ta) + (at - tc)) / ((tb - ta) * (tb - tc)) +
         y[c] * ((at - ta) + (at - tb)) / ((tc - ta) * (tc - tb));
}

// Cubic Hermite with the slopes of local parabolas (centred inside, one-sided at the
// ends), on a possibly non-uniform grid: exact for quadratics. Two points: the chord.
class CatmullRom {
 public:
  CatmullRom(const std::vector<double>& t, const std::vector<double>& y) : t_(t), y_(y), m_(t.size()) {
    const std::size_t n = t.size();
    if (n == 2) {
      m_[0] = m_[1] = (y[1] - y[0]) / (t[1] - t[0]);
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = i == 0 ? 0 : (i + 1 == n ? n - 3 : i - 1);
      m_[i] = parabolaSlope(t, y, a, a + 1, a + 2, t[i]);
    }
  }
  double operator()(double t, std::size_t& k) const {
    while (k + 2 < t_.size() && t > t_[k + 1]) ++k;
    const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y_[k] + (s3 - 2 * s2 + s) * h * m_[k] + (-2 * s3 + 3 * s2) * y_[k + 1] +
           (s3 - s2) * h * m_[k + 1];
  }

 private:
  const std::vector<double>& t_;
  const std::vector<double>& y_;
  std::vector<double> m_;
};

}  // namespace

const char* unitSymbol(CommandUnit unit) {
  switch (unit) {
    case CommandUnit::Metre:
      return "m";
    case CommandUnit::Volt:
      return "V";
    case CommandUnit::Percent:
      return "%";
    case CommandUnit::MilliAmpere:
      return "mA";
  }
  return "?";
}

DriveSignal resampleDrive(const DriveSource& src, double rate_hz, double t_offset, const DriveScaling& scaling) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("resampleDrive: the rate must be positive [Hz]");
  const std::vector<double>& t = src.t;
  if (t.size() < 2 || src.u.size() != t.size() || src.x_ref.size() != t.size() || src.v_ref.size() != t.size() ||
      src.a_ref.size() != t.size())
    throw std::invalid_argument("resampleDrive: t, u, x_ref, v_ref, a_ref need the same size, at least 2");
  if (scaling.unit != CommandUnit::Metre && (!(scaling.u_max > 0.0) || !(std::abs(scaling.full_scale) > 0.0)))
    throw std::invalid_argument("resampleDrive: the command scaling needs u_max > 0 and a nonzero full scale");
  DriveSignal d;
  d.rate_hz = rate_hz;
  d.t0 = t.front() + t_offset;
  d.scaling = scaling;
  const double span = t.back() - t.front();
  // floor(span * rate) + 1 samples; a span that is a whole number of periods up to
  // rounding keeps its last sample.
  constexpr double kRounding = 1e-12;
  const auto n = static_cast<std::size_t>(std::floor(span * rate_hz * (1 + kRounding))) + 1;
  const CatmullRom iu(t, src.u), ix(t, src.x_ref), iv(t, src.v_ref), ia(t, src.a_ref);
  for (std::vector<double>* c : {&d.command, &d.u, &d.x_ref, &d.v_ref, &d.a_ref}) c->reserve(n);
  std::size_t ku = 0, kx = 0, kv = 0, ka = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ti = std::min(t.back(), t.front() + static_cast<double>(i) / rate_hz);
    const double u = iu(ti, ku);
    d.u.push_back(u);
    d.command.push_back(scaling.command(u));
    d.x_ref.push_back(ix(ti, kx));
    d.v_ref.push_back(iv(ti, kv));
    d.a_ref.push_back(ia(ti, ka));
  }
  return d;
}

}  // namespace shaketraj
