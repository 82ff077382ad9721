// The gnuplot wrapper (io/plot.hpp): the reduction of long series to what the pixels show,
// the script of a stacked figure (bound lines, titles, own x axes), and the spectrum
// figure's units (io/spectrum_plot.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "shaketraj/io/plot.hpp"
#include "shaketraj/io/spectrum_plot.hpp"

using namespace shaketraj;

namespace {

std::size_t count(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t p = s.find(part); p != std::string::npos; p = s.find(part, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(Plot, PixelReductionKeepsEveryColumnsExtremesAndEnds) {
  // 53 740 samples of a chirp with spikes, on 1000 columns.
  const std::size_t n = 53740;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 1e-3 * static_cast<double>(i);
    y[i] = std::sin(0.002 * static_cast<double>(i) * static_cast<double>(i) * 1e-3) + (i % 7919 == 0 ? 5.0 : 0.0);
  }
  const int columns = 1000;
  const std::vector<std::size_t> keep = pixelReduction(x, y, columns);
  EXPECT_LE(keep.size(), 4u * columns);
  EXPECT_GT(keep.size(), 2u * columns);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), n - 1);
  EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
  EXPECT_EQ(std::adjacent_find(keep.begin(), keep.end()), keep.end()) << "no repeats";
  // Every column's smallest and largest value is kept (every spike among them).
  const double span = x.back() - x.front();
  std::vector<double> lo(columns, INFINITY), hi(columns, -INFINITY), klo(columns, INFINITY), khi(columns, -INFINITY);
  auto col = [&](std::size_t i) { return std::min(columns - 1, static_cast<int>(std::floor(x[i] / span * columns))); };
  for (std::size_t i = 0; i < n; ++i) {
    lo[col(i)] = std::min(lo[col(i)], y[i]);
    hi[col(i)] = std::max(hi[col(i)], y[i]);
  }
  for (std::size_t i : keep) {
    klo[col(i)] = std::min(klo[col(i)], y[i]);
    khi[col(i)] = std::max(khi[col(i)], y[i]);
  }
  for (int c = 0; c < columns; ++c) {
    EXPECT_EQ(klo[c], lo[c]) << c;
    EXPECT_EQ(khi[c], hi[c]) << c;
  }
  std::size_t spikes = 0;
  for (std::size_t i : keep) spikes += y[i] > 4.0;
  EXPECT_EQ(spikes, (n - 1) / 7919 + 1);
  // Short series, and a series that is not a function of x, are left whole.
  EXPECT_EQ(pixelReduction({0, 1, 2}, {0, 1, 0}, 1).size(), 3u);
  std::vector<double> back = x;
  std::swap(back[10], back[11]);
  EXPECT_EQ(pixelReduction(back, y, columns).size(), n);
}

TEST(Plot, PanelsScriptDrawsBoundsTitlesAndOwnAxes) {
  const std::size_t n = 20000;
  PlotSeries s{"u", std::vector<double>(n), std::vector<double>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = 1e-3 * static_cast<double>(i);
    s.y[i] = std::sin(s.x[i]);
  }
  PlotPanel top{"u [mm]", {s}, {{1.5, "+-u_max"}, {-1.5, "+-u_max"}}, "spool"};
  PlotPanel mid{"x [mm]", {s}, {}, "displacement"};
  PlotPanel spectra{"PSA [g]", {PlotSeries{"PSA", {0.1, 1.0}, {1.0, 0.5}}}, {}, "spectra", "period [s]"};
  spectra.log_x = true;
  PlotOptions o;
  o.title = "quake.csv, window [0, 20] s: converged";
  o.xlabel = "t [s]";
  o.width = 500;
  const std::string script = panelsScript({top, mid, spectra}, o, "/tmp/out.png");
  EXPECT_NE(script.find("multiplot layout 3,1 title 'quake.csv, window [0, 20] s: converged'"), std::string::npos)
      << script;
  EXPECT_NE(script.find("1.5 with lines lw 1.5 dt 3 lc rgb '#b22222' title '+-u_max'"), std::string::npos);
  EXPECT_NE(script.find("-1.5 with lines lw 1.5 dt 3 lc rgb '#b22222' notitle"), std::string::npos)
      << "one legend entry for both bounds";
  EXPECT_EQ(count(script, "set title 'spool'"), 1u);
  EXPECT_EQ(count(script, "set xlabel 't [s]'"), 1u) << "under the last panel of the shared axis";
  EXPECT_EQ(count(script, "set xlabel 'period [s]'"), 1u);
  EXPECT_EQ(count(script, "\nset logscale x"), 1u);
  EXPECT_EQ(count(script, "\nunset logscale x"), 2u);
  // 20 000 points on 500 columns: at most 4 per column reach gnuplot.
  const std::size_t lines = count(script, "\n");
  EXPECT_LT(lines, 2 * 4 * 500 + 100) << "the series are reduced";
  o.reduce_to_pixels = false;
  EXPECT_GT(count(panelsScript({top, mid, spectra}, o, "/tmp/out.png"), "\n"), 2 * n);
}

TEST(Plot, TheSpectrumFigureIsInTheUnitsOfItsCsv) {
  ResponseSpectrum s;
  s.damping = 0.05;
  s.period = {0.1, 1.0};
  s.psa = {3.0, 1.0};
  s.psv = {0.05, 0.16};
  s.sd = {7.6e-4, 2.5e-2};
  const SpectrumFigure f = spectrumFigure(s, "quake.at2");
  EXPECT_EQ(f.options.ylabel, "PSA [m/s^2]");
  EXPECT_EQ(f.series.y, s.psa) << "the plotted values are the CSV's";
  const std::string csv = spectrumCsv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "period_s,psa_m_s2,psv_m_s,sd_m");
  EXPECT_TRUE(f.options.log_x);
  EXPECT_NE(f.options.title.find("5% damping: quake.at2"), std::string::npos) << f.options.title;
}
