#include "shaketraj/io/record.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace shaketraj {

namespace {

struct Line {
  int number;  // 1-based
  std::string text;
};

std::string hexByte(unsigned char c) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02x", c);
  return b;
}

// The lines of a record, read from a stream in blocks, one at a time: a reader holds one
// block and one line, never the whole input. A byte that no text record holds (a control
// character other than tab, CR, form feed) or a line longer than the limit stops the
// reading at that line with an InputError: binary data is refused within its first block.
class LineSource {
 public:
  LineSource(std::istream& in, std::string file, const RecordReadOptions& options, std::uintmax_t size_hint)
      : in_(in), file_(std::move(file)), max_line_(options.max_line_length), size_hint_(size_hint), buf_(kBlock) {}

  // The next line (without its '\n' and a trailing '\r'); false at the end of the input.
  bool next(Line& line) {
    std::string text;
    bool any = false;
    while (true) {
      if (pos_ == len_) {
        if (eof_) break;
        in_.read(buf_.data(), static_cast<std::streamsize>(buf_.size()));
        len_ = static_cast<std::size_t>(in_.gcount());
        pos_ = 0;
        if (len_ == 0) {
          eof_ = true;
          if (in_.bad()) throw InputError(file_, number_ + 1, "", "read error");
          break;
        }
      }
      any = true;
      const std::size_t start = pos_;
      while (pos_ < len_ && buf_[pos_] != '\n') {
        const auto c = static_cast<unsigned char>(buf_[pos_]);
        if ((c < 0x20 && c != '\t' && c != '\r' && c != '\f') || c == 0x7f)
          throw InputError(file_, number_ + 1, "",
                           "not a text record: byte " + hexByte(c) + " at column " +
                               std::to_string(text.size() + (pos_ - start) + 1) + " (a binary file?)");
        ++pos_;
      }
      text.append(buf_.data() + start, pos_ - start);
      if (text.size() > max_line_)
        throw InputError(file_, number_ + 1, "",
                         "line longer than " + std::to_string(max_line_) + " characters: not a record line");
      if (pos_ < len_) {  // at the '\n'
        ++pos_;
        break;
      }
    }
    if (!any) return false;
    if (!text.empty() && text.back() == '\r') text.pop_back();  // CRLF files exist (PEER, Windows exports)
    line.number = ++number_;
    line.text = std::move(text);
    return true;
  }

  // The size of the whole input in bytes, when known (0 otherwise).
  std::uintmax_t sizeHint() const { return size_hint_; }

 private:
  static constexpr std::size_t kBlock = 1 << 16;  // bytes read at a time
  std::istream& in_;
  std::string file_;
  std::size_t max_line_;
  std::uintmax_t size_hint_;
  std::vector<char> buf_;
  std::size_t pos_ = 0, len_ = 0;
  bool eof_ = false;
  int number_ = 0;
};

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

// Units hinted by a column name: "accel_g", "accel_m_s2", "accel_cm_s2", "acc [cm/s^2]",
// "a (m/s2)", "a [m/s²]". Inside brackets the name is taken whole; after the quantity's
// name, an underscore stands for '/' ("m_s2" is m/s2).
std::optional<AccelUnits> unitsFromColumnName(const std::string& name) {
  std::string n = lower(trim(name));
  for (std::size_t p; (p = n.find("\xc2\xb2")) != std::string::npos;) n.replace(p, 2, "^2");  // U+00B2 superscript two
  std::vector<std::string> candidates;
  for (auto [open, close] : {std::pair{'[', ']'}, std::pair{'(', ')'}}) {
    const std::size_t b = n.find(open), e = n.rfind(close);
    if (b != std::string::npos && e != std::string::npos && e > b)
      candidates.push_back(trim(n.substr(b + 1, e - b - 1)));
  }
  const std::size_t us = n.find('_');
  if (us != std::string::npos) {
    std::string tail = n.substr(us + 1);
    candidates.push_back(tail);
    std::replace(tail.begin(), tail.end(), '_', '/');
    candidates.push_back(tail);
  }
  for (const std::string& c : candidates) {
    if (auto u = parseAccelUnits(c)) return u;
    std::string compact;  // "m / s^2", "cm s^-2"
    for (char ch : c)
      if (!std::isspace(static_cast<unsigned char>(ch))) compact.push_back(ch);
    if (auto u = parseAccelUnits(compact)) return u;
  }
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

Accelerogram parseCsv(LineSource& lines, const RecordSpec& spec, const RecordReadOptions& opt) {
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
  Line header_line{0, {}};
  bool found = false;
  while ((found = lines.next(header_line)) && isBlankOrComment(header_line.text)) {
  }
  if (!found) throw InputError(file, 0, "", "the file is empty: expected a header row and samples");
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
  for (Line l; lines.next(l);) {
    if (isBlankOrComment(l.text)) continue;
    const std::vector<std::string> cells = splitCsv(l.text);
    if (cells.size() != header.size())
      throw InputError(file, l.number, "",
                       "wrong column count: " + std::to_string(cells.size()) + " values, the header has " +
                           std::to_string(header.size()));
    s.t.push_back(parseNumber(cells[static_cast<std::size_t>(time_col)], file, l.number,
                              header[static_cast<std::size_t>(time_col)]));
    s.a.push_back(parseNumber(cells[static_cast<std::size_t>(acc_col)], file, l.number,
                              header[static_cast<std::size_t>(acc_col)]));
    s.lines.push_back(l.number);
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

Accelerogram parseColumn(LineSource& lines, const RecordSpec& spec, const RecordReadOptions& opt) {
  const std::string& file = spec.path;
  TimedSamples s;
  std::size_t columns = 0;
  int first_line = 0;
  for (Line l; lines.next(l);) {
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

Accelerogram parseAt2(LineSource& source, const RecordSpec& spec, const RecordReadOptions& opt) {
  const std::string& file = spec.path;
  // The NPTS/DT line is line 4 in PEER files; search a few more in case of extra title lines.
  constexpr std::size_t kHeaderSearchLines = 10;
  std::vector<Line> lines;  // the header lines only; the values are read line by line
  for (Line l; lines.size() < kHeaderSearchLines && source.next(l);) lines.push_back(std::move(l));
  if (lines.empty() || std::all_of(lines.begin(), lines.end(), [](const Line& l) { return trim(l.text).empty(); })) {
    Line more{0, {}};
    bool found = false;
    while ((found = source.next(more)) && trim(more.text).empty()) {
    }
    if (!found) throw InputError(file, 0, "", "the file is empty: expected a PEER AT2 header and values");
    lines.push_back(std::move(more));
  }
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

  // Reserve what the header announces, but never more than the input can hold (a value
  // takes at least two characters with its separator): a huge NPTS must not allocate.
  std::uintmax_t room = source.sizeHint() / 2 + 1;
  std::vector<double> values;
  values.reserve(
      static_cast<std::size_t>(std::min<std::uintmax_t>(npts > 0 ? static_cast<std::uintmax_t>(npts) : 0, room)));
  int last_line = lines[header_idx].number;
  auto take = [&](const Line& l) {
    const std::vector<std::string> tok = whitespaceTokens(l.text);
    if (tok.empty()) return;
    for (const std::string& t : tok) values.push_back(parseNumber(t, file, l.number, "value"));
    last_line = l.number;
  };
  for (std::size_t i = header_idx + 1; i < lines.size(); ++i) take(lines[i]);
  for (Line l; source.next(l);) take(l);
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
  if (n == "m/s^2" || n == "m/s2" || n == "m/s/s" || n == "mps2" || n == "m/s**2" || n == "ms2" || n == "ms^-2" ||
      n == "m*s^-2" || n == "m.s^-2" || n == "ms-2")
    return AccelUnits::MPerS2;
  if (n == "cm/s^2" || n == "cm/s2" || n == "cm/s/s" || n == "cmps2" || n == "gal" || n == "cm/s**2" || n == "cms2" ||
      n == "cms^-2" || n == "cm*s^-2" || n == "cm.s^-2" || n == "cms-2")
    return AccelUnits::CmPerS2;
  return std::nullopt;
}

std::string recordUnitsWarning(const Accelerogram& record, const RecordPlausibility& limits) {
  double pga = 0.0;
  for (double v : record.a) pga = std::max(pga, std::abs(v));
  const double pga_g = pga / kStandardGravity;
  char b[96];
  std::snprintf(b, sizeof b, "PGA %.4g g", pga_g);
  const std::string what = std::string(b) + " (after the unit conversion and scale)";
  std::snprintf(b, sizeof b, "%g g", pga_g > limits.max_pga_g ? limits.max_pga_g : limits.min_pga_g);
  if (pga_g > limits.max_pga_g)
    return record.source + ": " + what + " is above " + b +
           ": are the units right? (a file in cm/s^2 read as g, or in m/s^2 read as g?)";
  if (pga_g < limits.min_pga_g)
    return record.source + ": " + what + " is below " + b +
           ": are the units right? (a file in g read as cm/s^2 or m/s^2?)";
  return {};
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

namespace {

Accelerogram parseRecordStream(std::istream& in, std::uintmax_t size, const RecordSpec& spec,
                               const RecordReadOptions& options) {
  if (!std::isfinite(spec.scale) || spec.scale == 0.0)
    throw InputError(spec.path, 0, "scale", "the scale factor must be a finite nonzero number");
  LineSource lines(in, spec.path, options, size);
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
  // Every sample was finite as read; the conversion to m/s^2 and the scale can overflow.
  for (std::size_t k = 0; k < r.a.size(); ++k)
    if (!std::isfinite(r.a[k])) {
      char b[160];
      std::snprintf(b, sizeof b, "sample %zu (t = %g s) overflows after the unit conversion and scale (%g)", k,
                    r.t0 + r.dt * static_cast<double>(k), spec.scale);
      throw InputError(spec.path, 0, "", b);
    }
  if (spec.window) r = applyWindow(r, (*spec.window)[0], (*spec.window)[1], spec.path);
  return r;
}

}  // namespace

Accelerogram parseRecordText(const std::string& text, const RecordSpec& spec, const RecordReadOptions& options) {
  std::istringstream in(text);
  return parseRecordStream(in, text.size(), spec, options);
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

std::uintmax_t checkRecordFile(const std::string& path, std::uint64_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw InputError(path, 0, "", "cannot open the record file (does it exist and is it readable?)");
  if (!fs::is_regular_file(st))
    throw InputError(path, 0, "",
                     std::string("not a regular file (") +
                         (fs::is_directory(st)        ? "a directory"
                          : fs::is_fifo(st)           ? "a FIFO"
                          : fs::is_character_file(st) ? "a character device"
                          : fs::is_block_file(st)     ? "a block device"
                          : fs::is_socket(st)         ? "a socket"
                                                      : "not a plain file") +
                         "): a record is read from a file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, "", "cannot read the size of the record file: " + ec.message());
  if (size > max_bytes)
    throw InputError(path, 0, "max_bytes",
                     "the file is " + std::to_string(size) + " bytes, above the limit of " + std::to_string(max_bytes) +
                         " bytes (raise record.max_bytes if it really is a record)");
  return size;
}

Accelerogram readRecord(const RecordSpec& spec, const RecordReadOptions& options) {
  const std::uintmax_t size = checkRecordFile(spec.path, spec.max_bytes);
  std::ifstream in(spec.path, std::ios::binary);
  if (!in) throw InputError(spec.path, 0, "", "cannot open the record file (does it exist and is it readable?)");
  return parseRecordStream(in, size, spec, options);
}

}  // namespace shaketraj
