#include "shaketraj/io/json.hpp"

#include <cmath>
#include <stdexcept>

namespace shaketraj {

namespace {

using ordered_json = nlohmann::ordered_json;

// A scalar or string as nlohmann-json writes it: escaped, numbers in their shortest
// round-trip form, non-finite numbers as null; a number with an integral value is written
// as an integer (3, not 3.0: a window [3, 4.5], a count of samples), exactly when below
// 2^53 in magnitude.
void writeLeaf(std::string& out, const ordered_json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    constexpr double kExactIntegers = 9007199254740992.0;  // 2^53
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < kExactIntegers) {
      out += std::to_string(static_cast<long long>(d));
      return;
    }
  }
  out += v.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

void newline(std::string& out, int indent, int level) {
  if (indent <= 0) return;
  out += '\n';
  out.append(static_cast<std::size_t>(indent) * static_cast<std::size_t>(level), ' ');
}

// nlohmann-json's own indented dump puts every array element on a line of its own; a
// window or a 4 x 4 matrix reads better as rows, so arrays of scalars stay on one line.
void write(std::string& out, const ordered_json& v, int indent, int level) {
  if (v.is_array()) {
    bool flat = true;
    for (const auto& e : v) flat = flat && !e.is_structured();
    out += '[';
    std::size_t i = 0;
    for (const auto& e : v) {
      if (i++) out += flat ? ", " : ",";
      if (!flat) newline(out, indent, level + 1);
      write(out, e, indent, level + 1);
    }
    if (!flat && !v.empty()) newline(out, indent, level);
    out += ']';
  } else if (v.is_object()) {
    out += '{';
    std::size_t i = 0;
    for (const auto& [key, e] : v.items()) {
      if (i++) out += ',';
      newline(out, indent, level + 1);
      writeLeaf(out, ordered_json(key));
      out += indent > 0 ? ": " : ":";
      write(out, e, indent, level + 1);
    }
    if (!v.empty()) newline(out, indent, level);
    out += '}';
  } else {
    writeLeaf(out, v);
  }
}

}  // namespace

Json Json::numbers(const std::vector<double>& xs) {
  Json j = array();
  for (double x : xs) j.push(x);
  return j;
}

Json& Json::set(const std::string& key, Json value) {
  if (v_.is_null()) v_ = ordered_json::object();
  if (!v_.is_object()) throw std::logic_error("Json::set on a value that is not an object");
  v_[key] = std::move(value.v_);
  return *this;
}

Json& Json::push(Json value) {
  if (v_.is_null()) v_ = ordered_json::array();
  if (!v_.is_array()) throw std::logic_error("Json::push on a value that is not an array");
  v_.push_back(std::move(value.v_));
  return *this;
}

std::string Json::dump(int indent) const {
  std::string out;
  write(out, v_, indent, 0);
  if (indent > 0) out += '\n';
  return out;
}

}  // namespace shaketraj
