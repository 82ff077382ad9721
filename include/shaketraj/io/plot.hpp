#pragma once
/// \file plot.hpp
/// PNG plots through gnuplot, when it is installed. Plots are a convenience: every function
/// here returns false (and writes nothing) when gnuplot is missing or fails, never throws
/// for that, so a missing plot never fails a computation.

#include <string>
#include <vector>

namespace shaketraj {

/// One curve: y over x, with its legend.
struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;  ///< a dashed line (e.g. the reference under a result)
};

/// Axes and labels of a plot.
struct PlotOptions {
  std::string title;
  std::string xlabel, ylabel;
  bool log_x = false;
  int width = 900, height = 600;  ///< pixels
};

/// One panel of a stacked figure: its curves and y label.
struct PlotPanel {
  std::string ylabel;
  std::vector<PlotSeries> series;
};

/// True when a `gnuplot` executable is on the PATH.
bool gnuplotAvailable();

/// Writes a PNG at `png_path` (atomically). Returns false when gnuplot is not available or fails.
bool plotLinesPng(const std::string& png_path, const std::vector<PlotSeries>& series, const PlotOptions& options);

/// Writes a PNG of panels stacked vertically over a shared x axis (options.xlabel under
/// the last one, options.title above the first; options.ylabel is unused, each panel has
/// its own). Returns false when gnuplot is not available or fails.
bool plotPanelsPng(const std::string& png_path, const std::vector<PlotPanel>& panels, const PlotOptions& options);

}  // namespace shaketraj
