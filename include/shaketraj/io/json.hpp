#pragma once
/// \file json.hpp
/// The JSON value of the result files (summary.json and friends): nlohmann-json's
/// `ordered_json` (objects keep the order of insertion) behind the small interface the
/// writers use, with our settings on top: numbers are written in the shortest form that
/// reads back exactly (an integral value as an integer), a non-finite number as null (JSON has no NaN or infinity),
/// invalid UTF-8 in a string (a record header in Latin-1) replaced rather than thrown on, and arrays of scalars kept on
/// one line.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace shaketraj {

/// A JSON value: null, bool, number, string, array or object.
class Json {
 public:
  Json() = default;  ///< null
  Json(std::nullptr_t) {}
  Json(bool b) : v_(b) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(i) {}
  Json(long i) : v_(i) {}
  Json(unsigned long i) : v_(i) {}
  Json(std::string s) : v_(std::move(s)) {}
  Json(const char* s) : v_(std::string(s)) {}

  /// An empty JSON array.
  static Json array() { return Json(nlohmann::ordered_json::array()); }
  /// An empty JSON object.
  static Json object() { return Json(nlohmann::ordered_json::object()); }
  /// An array of numbers.
  static Json numbers(const std::vector<double>& xs);

  /// Adds (or replaces) `key` of an object (a null value becomes an object); returns
  /// *this for chaining. Throws std::logic_error on any other kind of value.
  Json& set(const std::string& key, Json value);
  /// Appends to an array (a null value becomes an array); returns *this. Throws
  /// std::logic_error on any other kind of value.
  Json& push(Json value);

  /// The text, indented by `indent` spaces per level (0: one line).
  std::string dump(int indent = 2) const;

  /// The nlohmann-json value.
  const nlohmann::ordered_json& value() const { return v_; }

 private:
  explicit Json(nlohmann::ordered_json v) : v_(std::move(v)) {}
  nlohmann::ordered_json v_;
};

}  // namespace shaketraj
