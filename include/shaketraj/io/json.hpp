#pragma once
/// \file json.hpp
/// A small JSON value for the result files (summary.json and friends): objects keep the
/// order of insertion, numbers are written with 17 significant digits (round-trip), and a
/// non-finite number is written as null (JSON has no NaN or infinity).

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace shaketraj {

/// A JSON value: null, bool, number, string, array or object.
class Json {
 public:
  using Array = std::vector<Json>;
  using Object = std::vector<std::pair<std::string, Json>>;

  Json() = default;  ///< null
  Json(std::nullptr_t) {}
  Json(bool b) : v_(b) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(static_cast<double>(i)) {}
  Json(long i) : v_(static_cast<double>(i)) {}
  Json(unsigned long i) : v_(static_cast<double>(i)) {}
  Json(std::string s) : v_(std::move(s)) {}
  Json(const char* s) : v_(std::string(s)) {}

  /// An empty JSON array.
  static Json array() {
    Json j;
    j.v_ = Array{};
    return j;
  }
  /// An empty JSON object.
  static Json object() {
    Json j;
    j.v_ = Object{};
    return j;
  }
  /// An array of numbers.
  static Json numbers(const std::vector<double>& xs);

  /// Adds (or replaces) `key` of an object; returns *this for chaining.
  Json& set(const std::string& key, Json value);
  /// Appends to an array; returns *this.
  Json& push(Json value);

  /// The text, indented by `indent` spaces per level (0: one line).
  std::string dump(int indent = 2) const;

 private:
  void write(std::string& out, int indent, int level) const;
  std::variant<std::monostate, bool, double, std::string, Array, Object> v_;
};

}  // namespace shaketraj
