#include "shaketraj/io/plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <functional>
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
}  // namespace

bool gnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

namespace {

// The inline data blocks and the plot command of one panel; `first` numbers the blocks.
void writePanel(std::ostringstream& s, const std::vector<PlotSeries>& series, std::size_t first) {
  for (std::size_t i = 0; i < series.size(); ++i) {
    s << "$d" << first + i << " << EOD\n";
    for (std::size_t k = 0; k < series[i].x.size() && k < series[i].y.size(); ++k)
      s << series[i].x[k] << " " << series[i].y[k] << "\n";
    s << "EOD\n";
  }
  s << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i)
    s << (i ? ", " : "") << "$d" << first + i << " with lines lw 2" << (series[i].dashed ? " dt 2" : "") << " title "
      << quoted(series[i].title) << " noenhanced";
  s << "\n";
}

// Runs `body` into a gnuplot script for a PNG at a temporary name, then renames it.
bool runGnuplot(const std::string& png_path, const PlotOptions& options,
                const std::function<void(std::ostringstream&)>& body) {
  if (!gnuplotAvailable()) return false;
  return produceFileAtomically(png_path, [&](const std::string& tmp) {
    std::ostringstream s;
    s.precision(10);
    s << "set terminal pngcairo size " << options.width << "," << options.height << "\n"
      << "set output " << quoted(tmp) << "\n"
      << "set grid\n";
    if (options.log_x) s << "set logscale x\n";
    body(s);
    s << "unset output\n";
    FILE* pipe = ::popen("gnuplot 2>/dev/null", "w");
    if (!pipe) return false;
    const std::string script = s.str();
    const bool wrote = std::fwrite(script.data(), 1, script.size(), pipe) == script.size();
    const int rc = ::pclose(pipe);
    return wrote && rc == 0;
  });
}

}  // namespace

bool plotLinesPng(const std::string& png_path, const std::vector<PlotSeries>& series, const PlotOptions& options) {
  if (series.empty()) return false;
  return runGnuplot(png_path, options, [&](std::ostringstream& s) {
    s << "set title " << quoted(options.title) << " noenhanced\n"
      << "set xlabel " << quoted(options.xlabel) << " noenhanced\n"
      << "set ylabel " << quoted(options.ylabel) << " noenhanced\n";
    writePanel(s, series, 0);
  });
}

bool plotPanelsPng(const std::string& png_path, const std::vector<PlotPanel>& panels, const PlotOptions& options) {
  if (panels.empty()) return false;
  return runGnuplot(png_path, options, [&](std::ostringstream& s) {
    s << "set multiplot layout " << panels.size() << ",1 title " << quoted(options.title) << " noenhanced\n"
      << "set key right top\n";
    std::size_t block = 0;
    for (std::size_t p = 0; p < panels.size(); ++p) {
      s << "set ylabel " << quoted(panels[p].ylabel) << " noenhanced\n"
        << "set xlabel " << quoted(p + 1 == panels.size() ? options.xlabel : std::string()) << " noenhanced\n";
      writePanel(s, panels[p].series, block);
      block += panels[p].series.size();
    }
    s << "unset multiplot\n";
  });
}

}  // namespace shaketraj
