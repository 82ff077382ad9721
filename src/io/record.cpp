#include "shaketraj/io/record.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace shaketraj {

namespace {

struct Line {
  int number;  // 1-based
  std::string text;
};

std::vector<Line> splitLines(const std::string& text) {
  std::vector<Line> out;
  std::size_t pos = 0;
  int number = 1;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string s = text.substr(pos, end - pos);
    if (!s.empty() && s.back() == '\r') s.pop_back();  // CRLF files exist (PEER, Windows exports)
    out.push_back({number++, std::move(s)});
    pos = end + 1;
  }
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool isBlankOrComment(const std::string& s) {
  const std::string t = trim(s);
  return t.empty() || t[0] == '#';
}

std::vector<std::string> whitespaceTokens(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) out.push_back(tok);
  return out;
}

// A whole token as a finite number; anything else is an InputError at that line.
double parseNumber(std::string token, const std::string& file, int line, const std::string& what) {
  // Fortran writers sometimes use D exponents (1.0D-03).
  for (char& c : token)
    if (c == 'D' || c == 'd') c = 'E';
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (token.empty() || end == begin || *end != '\0')
    throw InputError(file, line, what, "expected a number, got '" + token + "'");
  if (!std::isfinite(v)) throw InputError(file, line, what, "value is not finite ('" + token + "')");
  return v;
}

std::string formatNumber(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Units hinted by a column name: "accel_g", "acc [cm/s^2]", "a (m/s2)".
std::optional<AccelUnits> unitsFromColumnName(const std::string& name) {
  const std::string n = lower(trim(name));
  std::vector<std::string> candidates;
  for (auto [open, close] : {std::pair{'[', ']'}, std::pair{'(', ')'}}) {
    const std::size_t b = n.find(open), e = n.rfind(close);
    if (b != std::string::npos && e != std::string::npos && e > b)
      candidates.push_back(trim(n.substr(b + 1, e - b - 1)));
  }
  const std::size_t us = n.find('_');
  if (us != std::string::npos) candidates.push_back(n.substr(us + 1));
  for (const std::string& c : candidates)
    if (auto u = parseAccelUnits(c)) return u;
  return std::nullopt;
}

// Spec units win over file units, but a contradiction is an error rather than a silent choice.
AccelUnits resolveUnits(const std::optional<AccelUnits>& from_spec, const std::optional<AccelUnits>& from_file,
                        const std::string& file, int line, const std::string& what_file_said) {
  if (from_spec && from_file && *from_spec != *from_file)
    throw InputError(file, line, "units",
                     "the configured units contradict the file, which says '" + what_file_said + "'");
  if (from_spec) return *from_spec;
  if (from_file) return *from_file;
  throw InputError(file, line, "units",
                   "unknown units: give them in the config (units: g | m/s^2 | cm/s^2) or in the file header");
}

struct TimedSamples {
  std::vector<double> t, a;
  std::vector<int> lines;
};

// Checks that time increases with a uniform step and returns that step.
double uniformStep(const TimedSamples& s, const std::string& file, double tolerance) {
  const std::size_t n = s.t.size();
  if (n < 2) throw InputError(file, s.lines.empty() ? 0 : s.lines.back(), "", "need at least two samples");
  // Steps are checked against the first one, so that a missing or repeated sample is
  // reported at its own line; the mean step is returned (it carries less rounding).
  const double first_step = s.t[1] - s.t[0];
  const double dt = (s.t.back() - s.t.front()) / static_cast<double>(n - 1);
  for (std::size_t i = 1; i < n; ++i) {
    const double step = s.t[i] - s.t[i - 1];
    if (!(step > 0.0))
      throw InputError(
          file, s.lines[i], "time",
          "time does not increase (t = " + formatNumber(s.t[i]) + " after " + formatNumber(s.t[i - 1]) + ")");
    if (std::abs(step - first_step) > tolerance * first_step)
      throw InputError(file, s.lines[i], "time",
                       "non-uniform time step: " + formatNumber(step) + " s here, " + formatNumber(first_step) +
                           " s at the start (a missing or repeated sample?)");
  }
  return dt;
}

void checkGivenDt(const std::optional<double>& given, double found, const std::string& file, double tolerance) {
  if (given && std::abs(*given - found) > tolerance * found)
    throw InputError(
        file, 0, "dt",
        "the configured dt " + formatNumber(*given) + " s contradicts the file's " + formatNumber(found) + " s");
}

Accelerogram parseCsv(const std::vector<Line>& lines, const RecordSpec& spec, const RecordReadOptions& opt) {
  const std::string& file = spec.path;
  auto splitCsv = [](const std::string& s) {
    std::vector<std::string> cells;
    std::size_t pos = 0;
    while (true) {
      const std::size_t c = s.find(',', pos);
      std::string cell = trim(s.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
      if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') cell = cell.substr(1, cell.size() - 2);
      cells.push_back(std::move(cell));
      if (c == std::string::npos) break;
      pos = c + 1;
    }
    return cells;
  };
  std::size_t i = 0;
  while (i < lines.size() && isBlankOrComment(lines[i].text)) ++i;
  if (i == lines.size()) throw InputError(file, 0, "", "the file is empty: expected a header row and samples");
  const Line& header_line = lines[i++];
  const std::vector<std::string> header = splitCsv(header_line.text);
  int time_col = -1, acc_col = -1;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string h = lower(header[c]);
    if (h.empty()) continue;
    if (time_col < 0 && h[0] == 't') time_col = static_cast<int>(c);
    if (acc_col < 0 && h[0] == 'a') acc_col = static_cast<int>(c);
  }
  if (time_col < 0 || acc_col < 0) {
    char* end = nullptr;
    std::strtod(header.front().c_str(), &end);
    const bool numeric = end != header.front().c_str();
    throw InputError(file, header_line.number, "header",
                     numeric ? std::string("expected a header row (e.g. 'time_s,accel_g'), found numbers")
                             : "the header needs a time column (name starting with 't') and an acceleration column "
                               "(name starting with 'a'), got '" +
                                   header_line.text + "'");
  }
  const std::optional<AccelUnits> header_units = unitsFromColumnName(header[static_cast<std::size_t>(acc_col)]);
  const AccelUnits units =
      resolveUnits(spec.units, header_units, file, header_line.number, header[static_cast<std::size_t>(acc_col)]);

  TimedSamples s;
  for (; i < lines.size(); ++i) {
    if (isBlankOrComment(lines[i].text)) continue;
    const std::vector<std::string> cells = splitCsv(lines[i].text);
    if (cells.size() != header.size())
      throw InputError(file, lines[i].number, "",
                       "wrong column count: " + std::to_string(cells.size()) + " values, the header has " +
                           std::to_string(header.size()));
    s.t.push_back(parseNumber(cells[static_cast<std::size_t>(time_col)], file, lines[i].number,
                              header[static_cast<std::size_t>(time_col)]));
    s.a.push_back(parseNumber(cells[static_cast<std::size_t>(acc_col)], file, lines[i].number,
                              header[static_cast<std::size_t>(acc_col)]));
    s.lines.push_back(lines[i].number);
  }
  if (s.a.empty()) throw InputError(file, header_line.number, "", "no samples after the header");
  const double dt = uniformStep(s, file, opt.time_step_tolerance);
  checkGivenDt(spec.dt, dt, file, opt.time_step_tolerance);
  Accelerogram r;
  r.dt = dt;
  r.t0 = s.t.front();
  r.a = std::move(s.a);
  const double f = toMetersPerSecondSquared(units);
  for (double& v : r.a) v *= f;
  r.description = header[static_cast<std::size_t>(acc_col)];
  return r;
}

Accelerogram parseColumn(const std::vector<Line>& lines, const RecordSpec& spec, const RecordReadOptions& opt) {
  const std::string& file = spec.path;
  TimedSamples s;
  std::size_t columns = 0;
  int first_line = 0;
  for (const Line& l : lines) {
    if (isBlankOrComment(l.text)) continue;
    const std::vector<std::string> tok = whitespaceTokens(l.text);
    if (columns == 0) {
      if (tok.size() > 2)
        throw InputError(file, l.number, "",
                         "wrong column count: expected 1 (acceleration) or 2 (time, acceleration) columns, got " +
                             std::to_string(tok.size()));
      columns = tok.size();
      first_line = l.number;
    } else if (tok.size() != columns) {
      throw InputError(file, l.number, "",
                       "wrong column count: " + std::to_string(tok.size()) + " values, line " +
                           std::to_string(first_line) + " has " + std::to_string(columns));
    }
    if (columns == 2) s.t.push_back(parseNumber(tok[0], file, l.number, "time"));
    s.a.push_back(parseNumber(tok.back(), file, l.number, "acceleration"));
    s.lines.push_back(l.number);
  }
  if (s.a.empty()) throw InputError(file, 0, "", "the file is empty: expected acceleration samples");
  if (!spec.units)
    throw InputError(file, 0, "units", "unknown units: plain text carries none; give units: g | m/s^2 | cm/s^2");
  Accelerogram r;
  if (columns == 2) {
    r.dt = uniformStep(s, file, opt.time_step_tolerance);
    checkGivenDt(spec.dt, r.dt, file, opt.time_step_tolerance);
    r.t0 = s.t.front();
  } else {
    if (!spec.dt) throw InputError(file, 0, "dt", "a one-column file needs the sampling step dt");
    if (!(*spec.dt > 0.0)) throw InputError(file, 0, "dt", "dt must be positive");
    r.dt = *spec.dt;
    r.t0 = 0.0;
  }
  r.a = std::move(s.a);
  const double f = toMetersPerSecondSquared(*spec.units);
  for (double& v : r.a) v *= f;
  return r;
}

// NPTS as written in a header: digits only (the regex), but possibly too many for any type.
long long parseCount(const std::string& digits, const std::string& file, int line) {
  constexpr std::size_t kMaxDigits = 15;  // 1e15 samples: far beyond any record, far below overflow
  if (digits.size() > kMaxDigits) throw InputError(file, line, "NPTS", "NPTS = " + digits + " is not a sample count");
  return std::stoll(digits);
}

Accelerogram parseAt2(const std::vector<Line>& lines, const RecordSpec& spec, const RecordReadOptions& opt) {
  const std::string& file = spec.path;
  if (lines.empty() || std::all_of(lines.begin(), lines.end(), [](const Line& l) { return trim(l.text).empty(); }))
    throw InputError(file, 0, "", "the file is empty: expected a PEER AT2 header and values");
  // The NPTS/DT line is line 4 in PEER files; search a few more in case of extra title lines.
  constexpr std::size_t kHeaderSearchLines = 10;
  static const std::regex npts_re(R"(NPTS\s*=\s*([0-9]+))", std::regex::icase);
  static const std::regex dt_re(R"(DT\s*=\s*([-+0-9.EeDd]+))", std::regex::icase);
  static const std::regex old_re(R"(^\s*([0-9]+)\s+([-+0-9.EeDd]+)\s+NPTS\s*,?\s*DT)", std::regex::icase);
  static const std::regex units_re(R"(UNITS\s+OF\s+(\S+))", std::regex::icase);
  std::size_t header_idx = lines.size();
  long long npts = -1;
  double dt = 0.0;
  for (std::size_t i = 0; i < std::min(lines.size(), kHeaderSearchLines); ++i) {
    std::smatch m1, m2;
    if (std::regex_search(lines[i].text, m1, npts_re) && std::regex_search(lines[i].text, m2, dt_re)) {
      npts = parseCount(m1[1].str(), file, lines[i].number);
      dt = parseNumber(m2[1].str(), file, lines[i].number, "DT");
      header_idx = i;
      break;
    }
    if (std::regex_search(lines[i].text, m1, old_re)) {
      npts = parseCount(m1[1].str(), file, lines[i].number);
      dt = parseNumber(m1[2].str(), file, lines[i].number, "DT");
      header_idx = i;
      break;
    }
  }
  if (header_idx == lines.size())
    throw InputError(file, 0, "NPTS", "not a PEER AT2 file: no 'NPTS=..., DT=...' line in the first 10 lines");
  if (!(dt > 0.0)) throw InputError(file, lines[header_idx].number, "DT", "DT must be positive");

  std::optional<AccelUnits> file_units;
  std::string units_text;
  int units_line = lines[header_idx].number;
  for (std::size_t i = 0; i < header_idx; ++i) {
    const std::string up = lower(lines[i].text);
    if (up.find("velocity") != std::string::npos || up.find("displacement") != std::string::npos)
      throw InputError(file, lines[i].number, "",
                       "this is a velocity or displacement file (VT2/DT2), not an acceleration record");
    std::smatch m;
    if (std::regex_search(lines[i].text, m, units_re)) {
      units_text = m[1].str();
      units_line = lines[i].number;
      // PEER writes G, CM/SEC/SEC, CM/S/S; drop trailing punctuation.
      std::string u = lower(units_text);
      while (!u.empty() && (u.back() == ',' || u.back() == '.')) u.pop_back();
      std::string normalized;
      for (std::size_t p = 0; p < u.size();) {
        if (u.compare(p, 3, "sec") == 0) {
          normalized += 's';
          p += 3;
        } else {
          normalized += u[p++];
        }
      }
      file_units = parseAccelUnits(normalized);
      if (!file_units && !spec.units)
        throw InputError(file, units_line, "units", "unknown units '" + units_text + "' in the header");
    }
  }
  const AccelUnits units = resolveUnits(spec.units, file_units, file, units_line, units_text);

  // Reserve what the header announces, but never more than the file can hold (a value
  // takes at least two characters with its separator): a huge NPTS must not allocate.
  std::size_t room = 0;
  for (std::size_t i = header_idx + 1; i < lines.size(); ++i) room += lines[i].text.size() / 2 + 1;
  std::vector<double> values;
  values.reserve(std::min(npts > 0 ? static_cast<std::size_t>(npts) : 0, room));
  int last_line = lines[header_idx].number;
  for (std::size_t i = header_idx + 1; i < lines.size(); ++i) {
    const std::vector<std::string> tok = whitespaceTokens(lines[i].text);
    if (tok.empty()) continue;
    for (const std::string& t : tok) values.push_back(parseNumber(t, file, lines[i].number, "value"));
    last_line = lines[i].number;
  }
  if (values.empty()) throw InputError(file, last_line, "", "no values after the NPTS line");
  if (static_cast<long long>(values.size()) != npts)
    throw InputError(file, last_line, "NPTS",
                     "the header announces " + std::to_string(npts) + " points but the file holds " +
                         std::to_string(values.size()) + " (truncated or corrupt file?)");
  checkGivenDt(spec.dt, dt, file, opt.time_step_tolerance);
  Accelerogram r;
  r.dt = dt;
  r.t0 = 0.0;
  r.a = std::move(values);
  const double f = toMetersPerSecondSquared(units);
  for (double& v : r.a) v *= f;
  if (header_idx >= 2) r.description = trim(lines[1].text);
  return r;
}

RecordFormat resolveFormat(const RecordSpec& spec) {
  if (spec.format != RecordFormat::Auto) return spec.format;
  const std::string p = lower(spec.path);
  auto ends = [&](const std::string& suffix) {
    return p.size() >= suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends(".at2")) return RecordFormat::At2;
  if (ends(".csv")) return RecordFormat::Csv;
  return RecordFormat::Column;
}

}  // namespace

double toMetersPerSecondSquared(AccelUnits units) {
  switch (units) {
    case AccelUnits::G:
      return kStandardGravity;
    case AccelUnits::MPerS2:
      return 1.0;
    case AccelUnits::CmPerS2:
      return 0.01;
  }
  return 1.0;
}

std::optional<AccelUnits> parseAccelUnits(const std::string& name) {
  std::string n = lower(trim(name));
  if (n == "g") return AccelUnits::G;
  if (n == "m/s^2" || n == "m/s2" || n == "m/s/s" || n == "mps2" || n == "m/s**2" || n == "ms2")
    return AccelUnits::MPerS2;
  if (n == "cm/s^2" || n == "cm/s2" || n == "cm/s/s" || n == "cmps2" || n == "gal" || n == "cm/s**2" || n == "cms2")
    return AccelUnits::CmPerS2;
  return std::nullopt;
}

std::optional<RecordFormat> parseRecordFormat(const std::string& name) {
  const std::string n = lower(trim(name));
  if (n == "auto") return RecordFormat::Auto;
  if (n == "csv") return RecordFormat::Csv;
  if (n == "at2") return RecordFormat::At2;
  if (n == "column") return RecordFormat::Column;
  return std::nullopt;
}

Accelerogram applyWindow(const Accelerogram& record, double t_begin, double t_end, const std::string& origin) {
  try {
    return windowOf(record, t_begin, t_end);
  } catch (const std::invalid_argument& e) {
    throw InputError(origin, 0, "window", e.what());
  }
}

Accelerogram parseRecordText(const std::string& text, const RecordSpec& spec, const RecordReadOptions& options) {
  if (!std::isfinite(spec.scale) || spec.scale == 0.0)
    throw InputError(spec.path, 0, "scale", "the scale factor must be a finite nonzero number");
  const std::vector<Line> lines = splitLines(text);
  Accelerogram r;
  switch (resolveFormat(spec)) {
    case RecordFormat::Csv:
      r = parseCsv(lines, spec, options);
      break;
    case RecordFormat::At2:
      r = parseAt2(lines, spec, options);
      break;
    case RecordFormat::Column:
    case RecordFormat::Auto:
      r = parseColumn(lines, spec, options);
      break;
  }
  r.source = spec.path;
  for (double& v : r.a) v *= spec.scale;
  if (spec.window) r = applyWindow(r, (*spec.window)[0], (*spec.window)[1], spec.path);
  return r;
}

std::string recordToCsv(const Accelerogram& record, const std::string& comment) {
  std::string out;
  std::istringstream lines(comment);
  for (std::string l; std::getline(lines, l);) out += "# " + l + "\n";
  out += "time_s,accel_g\n";
  char buf[64];
  for (std::size_t k = 0; k < record.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.10g,%.10g\n", record.t0 + record.dt * static_cast<double>(k),
                  record.a[k] / kStandardGravity + 0.0);  // + 0.0: no "-0" in the file
    out += buf;
  }
  return out;
}

Accelerogram readRecord(const RecordSpec& spec, const RecordReadOptions& options) {
  std::ifstream in(spec.path, std::ios::binary);
  if (!in) throw InputError(spec.path, 0, "", "cannot open the record file (does it exist and is it readable?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseRecordText(ss.str(), spec, options);
}

}  // namespace shaketraj
