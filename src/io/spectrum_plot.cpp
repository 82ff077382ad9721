#include "shaketraj/io/spectrum_plot.hpp"

#include <cmath>

namespace shaketraj {

SpectrumFigure spectrumFigure(const ResponseSpectrum& s, const std::string& source) {
  SpectrumFigure f;
  f.series = PlotSeries{"PSA", s.period, s.psa};
  f.options.title = "Pseudo-acceleration spectrum, " + std::to_string(static_cast<int>(std::lround(100 * s.damping))) +
                    "% damping: " + source;
  f.options.xlabel = "period [s]";
  f.options.ylabel = "PSA [m/s^2]";  // as spectrumCsv's psa_m_s2
  f.options.log_x = true;
  return f;
}

}  // namespace shaketraj
