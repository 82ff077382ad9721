#include "shaketraj/io/plot.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

#include "shaketraj/io/atomic_file.hpp"

namespace shaketraj {

namespace {

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "''";  // gnuplot single-quoted strings double the quote
    else
      q += c;
  }
  return q + "'";
}

/// Points per pixel column the reduction keeps: first, smallest, largest, last.
constexpr std::size_t kPointsPerColumn = 4;

}  // namespace

bool gnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::vector<std::size_t> pixelReduction(const std::vector<double>& x, const std::vector<double>& y, int columns) {
  const std::size_t n = std::min(x.size(), y.size());
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  if (columns < 1 || n <= kPointsPerColumn * static_cast<std::size_t>(columns)) return all;
  for (std::size_t i = 1; i < n; ++i)
    if (!(x[i] >= x[i - 1])) return all;  // not a function of x: drawn whole
  const double x0 = x.front(), span = x[n - 1] - x0;
  if (!(span > 0.0) || !std::isfinite(span)) return all;
  std::vector<std::size_t> keep;
  keep.reserve(kPointsPerColumn * static_cast<std::size_t>(columns) + 1);
  auto columnOf = [&](std::size_t i) {
    return std::min(columns - 1, static_cast<int>(std::floor((x[i] - x0) / span * columns)));
  };
  std::size_t first = 0;
  while (first < n) {
    const int c = columnOf(first);
    std::size_t last = first, lo = first, hi = first;
    while (last + 1 < n && columnOf(last + 1) == c) {
      ++last;
      if (y[last] < y[lo]) lo = last;
      if (y[last] > y[hi]) hi = last;
    }
    // In x order, without repeats.
    const std::set<std::size_t> column = {first, lo, hi, last};
    keep.insert(keep.end(), column.begin(), column.end());
    first = last + 1;
  }
  return keep;
}

namespace {

// The inline data blocks and the plot command of one panel; `first` numbers the blocks.
void writePanel(std::ostringstream& s, const std::vector<PlotSeries>& series, const std::vector<PlotLevel>& levels,
                std::size_t first, int columns) {
  for (std::size_t i = 0; i < series.size(); ++i) {
    s << "$d" << first + i << " << EOD\n";
    for (std::size_t k : pixelReduction(series[i].x, series[i].y, columns))
      s << series[i].x[k] << " " << series[i].y[k] << "\n";
    s << "EOD\n";
  }
  s << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i)
    s << (i ? ", " : "") << "$d" << first + i << " with lines lw 2" << (series[i].dashed ? " dt 2" : "") << " title "
      << quoted(series[i].title) << " noenhanced";
  // Bounds: constant functions over the panel's x range, dotted, one legend entry per title.
  std::set<std::string> titled;
  for (const PlotLevel& l : levels) {
    s << (series.empty() && &l == &levels.front() ? "" : ", ") << l.y << " with lines lw 1.5 dt 3 lc rgb '#b22222'";
    if (l.title.empty() || !titled.insert(l.title).second)
      s << " notitle";
    else
      s << " title " << quoted(l.title) << " noenhanced";
  }
  s << "\n";
}

std::string script(const PlotOptions& options, const std::string& output,
                   const std::function<void(std::ostringstream&)>& body) {
  std::ostringstream s;
  s.precision(10);
  s << "set terminal pngcairo size " << options.width << "," << options.height << "\n"
    << "set output " << quoted(output) << "\n"
    << "set grid\n"
    << "set autoscale xfix\n"                         // the x axis spans the data, not the next round number
    << "set offsets 0, 0, graph 0.05, graph 0.05\n";  // bound lines at the extremes stay visible
  if (options.log_x) s << "set logscale x\n";
  body(s);
  s << "unset output\n";
  return s.str();
}

// Runs a gnuplot script made for a PNG at a temporary name, then renames it. The script
// goes to gnuplot as a file: gnuplot reads a pipe a character at a time (the whole El
// Centro figure: 3.8 s through a pipe, 1.0 s from a file).
bool runGnuplot(const std::string& png_path, const std::function<std::string(const std::string&)>& make_script) {
  if (!gnuplotAvailable()) return false;
  return produceFileAtomically(png_path, [&](const std::string& tmp) {
    std::string script_path = (std::filesystem::temp_directory_path() / "shaketraj_plot_XXXXXX").string();
    const int fd = ::mkstemp(script_path.data());
    if (fd < 0) return false;
    const std::string text = make_script(tmp);
    bool wrote = true;
    for (std::size_t done = 0; wrote && done < text.size();) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      wrote = n > 0;
      if (wrote) done += static_cast<std::size_t>(n);
    }
    wrote = ::close(fd) == 0 && wrote;
    const int rc = wrote ? std::system(("gnuplot '" + script_path + "' </dev/null >/dev/null 2>&1").c_str()) : -1;
    ::unlink(script_path.c_str());
    return wrote && rc == 0;
  });
}

int reductionColumns(const PlotOptions& o) { return o.reduce_to_pixels ? o.width : 0; }

}  // namespace

bool plotLinesPng(const std::string& png_path, const std::vector<PlotSeries>& series, const PlotOptions& options) {
  if (series.empty()) return false;
  return runGnuplot(png_path, [&](const std::string& tmp) {
    return script(options, tmp, [&](std::ostringstream& s) {
      s << "set title " << quoted(options.title) << " noenhanced\n"
        << "set xlabel " << quoted(options.xlabel) << " noenhanced\n"
        << "set ylabel " << quoted(options.ylabel) << " noenhanced\n";
      writePanel(s, series, {}, 0, reductionColumns(options));
    });
  });
}

std::string panelsScript(const std::vector<PlotPanel>& panels, const PlotOptions& options, const std::string& output) {
  return script(options, output, [&](std::ostringstream& s) {
    s << "set multiplot layout " << panels.size() << ",1 title " << quoted(options.title) << " noenhanced\n"
      << "set key right top\n";
    // The shared x label goes under the last panel on the shared axis.
    std::size_t last_shared = panels.size();
    for (std::size_t p = 0; p < panels.size(); ++p)
      if (panels[p].xlabel.empty()) last_shared = p;
    std::size_t block = 0;
    for (std::size_t p = 0; p < panels.size(); ++p) {
      const PlotPanel& panel = panels[p];
      const bool own_x = !panel.xlabel.empty();
      const std::string xlabel = own_x ? panel.xlabel : (p == last_shared ? options.xlabel : std::string());
      s << "set title " << quoted(panel.title) << " noenhanced\n"
        << "set ylabel " << quoted(panel.ylabel) << " noenhanced\n"
        << "set xlabel " << quoted(xlabel) << " noenhanced\n"
        << ((own_x ? panel.log_x : options.log_x) ? "set logscale x\n" : "unset logscale x\n");
      writePanel(s, panel.series, panel.levels, block, reductionColumns(options));
      block += panel.series.size();
    }
    s << "unset multiplot\n";
  });
}

bool plotPanelsPng(const std::string& png_path, const std::vector<PlotPanel>& panels, const PlotOptions& options) {
  if (panels.empty()) return false;
  return runGnuplot(png_path, [&](const std::string& tmp) { return panelsScript(panels, options, tmp); });
}

}  // namespace shaketraj
