#pragma once
/// \file spectrum_plot.hpp
/// The figure of `shaketraj spectrum`: the pseudo-acceleration over the period (log axis),
/// in m/s^2, the unit of the CSV it goes with (spectrumCsv: `psa_m_s2`).

#include <string>

#include "shaketraj/io/plot.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace shaketraj {

/// A one-curve figure: its series and axes.
struct SpectrumFigure {
  PlotSeries series;    ///< PSA [m/s^2] over the period [s]
  PlotOptions options;  ///< labels (y: "PSA [m/s^2]"), log period axis, title
};

/// The figure of spectrum `s` of the record `source`.
SpectrumFigure spectrumFigure(const ResponseSpectrum& s, const std::string& source);

}  // namespace shaketraj
