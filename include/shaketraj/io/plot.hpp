#pragma once
/// \file plot.hpp
/// PNG plots through gnuplot, when it is installed. Plots are a convenience: every function
/// here returns false (and writes nothing) when gnuplot is missing or fails, never throws
/// for that, so a missing plot never fails a computation.
///
/// A series longer than the pixels can show is reduced before it goes to gnuplot: per
/// pixel column, its first, smallest, largest and last point (in x order), so that every
/// peak and the line between columns are drawn as the full series would be, and the full
/// El Centro figure (53 740 points in each of its series) is drawn from about 4 000.

#include <cstddef>
#include <string>
#include <vector>

namespace shaketraj {

/// One curve: y over x, with its legend.
struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;  ///< a dashed line (e.g. the reference under a result)
};

/// A horizontal line across a panel (a bound), with its legend (none when empty).
struct PlotLevel {
  double y = 0.0;     ///< its height, in the panel's y units
  std::string title;  ///< legend entry; lines with the same title share one entry
};

/// Axes and labels of a plot.
struct PlotOptions {
  std::string title;
  std::string xlabel, ylabel;
  bool log_x = false;
  int width = 900, height = 600;  ///< pixels
  /// Reduce each series to its first, smallest, largest and last point per pixel column
  /// (of `width` columns over the series' x span) when it has more than 4 points per column.
  /// Default on; the drawing is the same as the full series'.
  bool reduce_to_pixels = true;
};

/// One panel of a stacked figure: its curves, bound lines and labels.
struct PlotPanel {
  std::string ylabel;
  std::vector<PlotSeries> series;
  std::vector<PlotLevel> levels{};  ///< horizontal lines (bounds), dotted
  std::string title{};              ///< above the panel (none when empty)
  /// The panel's own x axis: when `xlabel` is not empty this panel is labelled with it
  /// (and `log_x` applies), instead of sharing the figure's x label.
  std::string xlabel{};
  bool log_x = false;
};

/// True when a `gnuplot` executable is on the PATH.
bool gnuplotAvailable();

/// Indices of the points of (x, y) that draw the same line at `columns` pixel columns over
/// [x.front(), x.back()]: per column the first, smallest, largest and last point, in x
/// order (at most 4 per column). Every index when x is not non-decreasing, or when there
/// are no more than 4 * columns points.
std::vector<std::size_t> pixelReduction(const std::vector<double>& x, const std::vector<double>& y, int columns);

/// Writes a PNG at `png_path` (atomically). Returns false when gnuplot is not available or fails.
bool plotLinesPng(const std::string& png_path, const std::vector<PlotSeries>& series, const PlotOptions& options);

/// Writes a PNG of panels stacked vertically over a shared x axis (options.xlabel under
/// the last panel on it, options.title above the first; options.ylabel is unused, each
/// panel has its own; a panel with its own xlabel has its own x axis). Returns false when
/// gnuplot is not available or fails.
bool plotPanelsPng(const std::string& png_path, const std::vector<PlotPanel>& panels, const PlotOptions& options);

/// The gnuplot script plotPanelsPng runs, writing its PNG to `output` (for tests and for
/// a look at what is drawn).
std::string panelsScript(const std::vector<PlotPanel>& panels, const PlotOptions& options, const std::string& output);

}  // namespace shaketraj
