#pragma once
// A number as the messages and the CSV cells of the parsers and writers quote it.

#include <cstdio>
#include <string>

namespace shaketraj::detail {

/// `v` as printf's "%.<digits>g" (default 6 significant digits).
inline std::string numberText(double v, int digits = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace shaketraj::detail
