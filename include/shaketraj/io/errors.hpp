#pragma once
/// \file errors.hpp
/// The error the library raises for bad input: a file, a line, a key, what was expected.

#include <stdexcept>
#include <string>

namespace shaketraj {

/// Bad user input (a file, a config key, a value). `what()` is a complete message of the
/// form "<file>:<line>: <key>: <problem>"; the parts are also kept separately.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& problem)
      : std::runtime_error(format(file, line, key, problem)), file_(std::move(file)), line_(line), key_(std::move(key)) {}

  /// The file the problem is in (empty when not known).
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when not known
  /// The dotted key path of the problem (empty when not known).
  const std::string& key() const { return key_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key, const std::string& problem) {
    std::string m = file.empty() ? std::string("<input>") : file;
    if (line > 0) m.append(":").append(std::to_string(line));
    m.append(": ");
    if (!key.empty()) m.append("'").append(key).append("': ");
    m.append(problem);
    return m;
  }
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace shaketraj
