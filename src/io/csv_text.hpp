#pragma once
// Splitting the text of a CSV line (the measured-trial readers of identify and iterate).

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace shaketraj::detail {

/// `s` without leading and trailing blanks, tabs and carriage returns.
inline std::string trimCsvField(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// The comma-separated fields of `line`, each trimmed; a trailing comma gives an empty last
/// field.
inline std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, ',')) out.push_back(trimCsvField(cur));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// Reads `field` whole as a finite number into `x`; false for an empty field, trailing
/// characters, or an infinite or NaN value.
inline bool parseFiniteField(const std::string& field, double& x) {
  const char* begin = field.c_str();
  char* end = nullptr;
  x = std::strtod(begin, &end);
  return !field.empty() && end == begin + field.size() && std::isfinite(x);
}

}  // namespace shaketraj::detail
