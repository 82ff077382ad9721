#include "shaketraj/io/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "shaketraj/io/atomic_file.hpp"

extern char** environ;  // the process environment (POSIX), passed to gnuplot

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

bool gnuplotAvailable() {
  // An executable file named gnuplot in a directory of PATH, as `command -v` finds it.
  const char* path = std::getenv("PATH");
  if (!path) return false;
  for (std::string_view dirs(path); !dirs.empty();) {
    const std::size_t colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    dirs = colon == std::string_view::npos ? std::string_view() : dirs.substr(colon + 1);
    const std::string file = (dir.empty() ? std::string(".") : std::string(dir)) + "/gnuplot";
    std::error_code ec;
    if (std::filesystem::is_regular_file(file, ec) && ::access(file.c_str(), X_OK) == 0) return true;
  }
  return false;
}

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
    // 10 significant digits (std::to_chars, general format: what the stream's precision 10 writes).
    std::string block;
    char b[64];
    for (std::size_t k : pixelReduction(series[i].x, series[i].y, columns)) {
      const std::to_chars_result x = std::to_chars(b, b + 32, series[i].x[k], std::chars_format::general, 10);
      *x.ptr = ' ';
      const std::to_chars_result y =
          std::to_chars(x.ptr + 1, b + sizeof b, series[i].y[k], std::chars_format::general, 10);
      *y.ptr = '\n';
      block.append(b, y.ptr + 1);
    }
    s << block;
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

// Runs `argv` (argv[0] looked up in PATH) with its standard streams on /dev/null, without
// a shell; true when it exits with 0.
bool runQuietly(const std::vector<std::string>& argv) {
  posix_spawn_file_actions_t io;
  if (::posix_spawn_file_actions_init(&io) != 0) return false;
  ::posix_spawn_file_actions_addopen(&io, 0, "/dev/null", O_RDONLY, 0);
  ::posix_spawn_file_actions_addopen(&io, 1, "/dev/null", O_WRONLY, 0);
  ::posix_spawn_file_actions_addopen(&io, 2, "/dev/null", O_WRONLY, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, args[0], &io, nullptr, args.data(), environ);
  ::posix_spawn_file_actions_destroy(&io);
  if (spawned != 0) return false;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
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
    const bool ran = wrote && runQuietly({"gnuplot", script_path});
    ::unlink(script_path.c_str());
    return ran;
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
