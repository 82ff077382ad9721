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

DriveSignal resampleDrive(const std::vector<double>& t, const std::vector<double>& u, const std::vector<double>& x,
                          double rate_hz, double t_offset) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("resampleDrive: the rate must be positive [Hz]");
  if (t.size() < 2 || u.size() != t.size() || x.size() != t.size())
    throw std::invalid_argument("resampleDrive: t, u, x need the same size, at least 2");
  DriveSignal d;
  d.rate_hz = rate_hz;
  d.t0 = t.front() + t_offset;
  const double span = t.back() - t.front();
  const auto n = static_cast<std::size_t>(std::floor(span * rate_hz * (1 + 1e-12))) + 1;
  const CatmullRom iu(t, u), ix(t, x);
  d.u.reserve(n);
  d.x_ref.reserve(n);
  std::size_t ku = 0, kx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ti = std::min(t.back(), t.front() + static_cast<double>(i) / rate_hz);
    d.u.push_back(iu(ti, ku));
    d.x_ref.push_back(ix(ti, kx));
  }
  return d;
}

}  // namespace shaketraj
