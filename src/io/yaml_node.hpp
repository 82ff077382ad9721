#pragma once
// Internal: strict reading of YAML config nodes with messages that name the file, the
// line and the dotted key path. Not part of the public API (yaml-cpp stays private).

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "shaketraj/io/errors.hpp"

namespace shaketraj::detail {

/// Where a config value came from, for errors found after parsing.
struct ConfigLocation {
  std::string file;
  int line = 0;
  std::string key;
  /// Raises an InputError at this place.
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(file, line, key, problem); }
};

/// A YAML node, the file it came from and its key path ("weights.Q").
class ConfigNode {
 public:
  ConfigNode(YAML::Node node, std::string file, std::string path = {})
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  /// Parses a whole file; a missing or malformed file is an InputError.
  static ConfigNode loadFile(const std::string& path);
  /// Parses YAML text; `origin` names it in messages.
  static ConfigNode loadText(const std::string& text, const std::string& origin);

  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isScalar() const { return node_.IsScalar(); }
  bool has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull(); }
  std::size_t size() const { return node_.size(); }

  /// Child by key; required (InputError if absent).
  ConfigNode child(const std::string& key) const;
  /// Element of a sequence.
  ConfigNode at(std::size_t i) const;

  /// This node must be a mapping whose keys are all in `allowed`.
  void requireMapWithKeys(std::initializer_list<const char*> allowed) const {
    requireMapWithKeys(std::vector<const char*>(allowed));
  }
  void requireMapWithKeys(const std::vector<const char*>& allowed) const;

  double asNumber() const;       ///< a finite number
  std::string asString() const;  ///< a scalar as text
  bool asBool() const;
  int asInt() const;
  std::vector<double> asNumbers() const;  ///< a sequence of finite numbers (or a single number)

  double number(const std::string& key) const { return child(key).asNumber(); }
  std::optional<double> optNumber(const std::string& key) const {
    return has(key) ? std::optional<double>(number(key)) : std::nullopt;
  }
  std::string string(const std::string& key) const { return child(key).asString(); }
  std::optional<std::string> optString(const std::string& key) const {
    return has(key) ? std::optional<std::string>(string(key)) : std::nullopt;
  }

  /// Raises an InputError at this node: "<file>:<line>: '<path>': <problem>".
  [[noreturn]] void fail(const std::string& problem) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  int line() const;
  ConfigLocation location() const { return {file_, line(), path_}; }
  const YAML::Node& raw() const { return node_; }

 private:
  std::string childPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

/// The number at `key` of `n`, which must be > 0 (an InputError naming the key otherwise).
double positive(const ConfigNode& n, const std::string& key);
/// The number at `key` of `n`, which must be >= 0.
double nonNegative(const ConfigNode& n, const std::string& key);

}  // namespace shaketraj::detail
