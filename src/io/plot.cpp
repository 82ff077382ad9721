#include "shaketraj/io/plot.hpp"

#include <cstdio>
#include <cstdlib>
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

bool plotLinesPng(const std::string& png_path, const std::vector<PlotSeries>& series, const PlotOptions& options) {
  if (series.empty() || !gnuplotAvailable()) return false;
  return produceFileAtomically(png_path, [&](const std::string& tmp) {
    std::ostringstream s;
    s.precision(10);
    s << "set terminal pngcairo size " << options.width << "," << options.height << "\n"
      << "set output " << quoted(tmp) << "\n"
      << "set title " << quoted(options.title) << " noenhanced\n"
      << "set xlabel " << quoted(options.xlabel) << " noenhanced\n"
      << "set ylabel " << quoted(options.ylabel) << " noenhanced\n"
      << "set grid\n";
    if (options.log_x) s << "set logscale x\n";
    for (std::size_t i = 0; i < series.size(); ++i) {
      s << "$d" << i << " << EOD\n";
      for (std::size_t k = 0; k < series[i].x.size() && k < series[i].y.size(); ++k)
        s << series[i].x[k] << " " << series[i].y[k] << "\n";
      s << "EOD\n";
    }
    s << "plot ";
    for (std::size_t i = 0; i < series.size(); ++i)
      s << (i ? ", " : "") << "$d" << i << " with lines lw 2 title " << quoted(series[i].title) << " noenhanced";
    s << "\nunset output\n";
    FILE* pipe = ::popen("gnuplot 2>/dev/null", "w");
    if (!pipe) return false;
    const std::string script = s.str();
    const bool wrote = std::fwrite(script.data(), 1, script.size(), pipe) == script.size();
    const int rc = ::pclose(pipe);
    return wrote && rc == 0;
  });
}

}  // namespace shaketraj
