#include "io/yaml_node.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace shaketraj::detail {

namespace {
std::string joinKeys(const std::vector<const char*>& keys) {
  std::string s;
  for (const char* k : keys) {
    if (!s.empty()) s += ", ";
    s += k;
  }
  return s;
}
}  // namespace

ConfigNode ConfigNode::loadFile(const std::string& path) {
  // A device or a FIFO would be read without end (or block): only regular files are configs.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw InputError(path, 0, "",
                     std::filesystem::is_directory(st) ? "is a directory, not a configuration file"
                                                       : "not a regular file (a device or a FIFO?): a configuration is "
                                                         "read from a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file (does it exist and is it readable?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return loadText(ss.str(), path);
}

ConfigNode ConfigNode::loadText(const std::string& text, const std::string& origin) {
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsDefined() || n.IsNull()) throw InputError(origin, 0, "", "the file is empty; expected a YAML mapping");
    return ConfigNode(n, origin);
  } catch (const YAML::Exception& e) {
    throw InputError(origin, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "malformed YAML: " + e.msg);
  }
}

int ConfigNode::line() const {
  const YAML::Mark m = node_.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

void ConfigNode::fail(const std::string& problem) const { throw InputError(file_, line(), path_, problem); }

ConfigNode ConfigNode::child(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a mapping with the key '" + key + "'");
  YAML::Node c = node_[key];
  if (!c.IsDefined() || c.IsNull()) throw InputError(file_, line(), childPath(key), "missing required key");
  return ConfigNode(c, file_, childPath(key));
}

ConfigNode ConfigNode::at(std::size_t i) const {
  if (!node_.IsSequence()) fail("expected a sequence");
  if (i >= node_.size()) fail("expected at least " + std::to_string(i + 1) + " elements");
  return ConfigNode(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

void ConfigNode::requireMapWithKeys(const std::vector<const char*>& allowed) const {
  if (!node_.IsMap()) fail("expected a mapping with keys among: " + joinKeys(allowed));
  std::vector<std::pair<std::string, int>> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YAML::Mark m = it->first.Mark();
    const int key_line = m.line >= 0 ? m.line + 1 : 0;
    if (!it->first.IsScalar())
      throw InputError(file_, key_line, path_, "a key must be plain text, not a list or a mapping");
    const std::string k = it->first.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) throw InputError(file_, key_line, childPath(k), "unknown key; expected one of: " + joinKeys(allowed));
    // yaml-cpp keeps one of two equal keys silently; a config that says a thing twice is
    // ambiguous.
    for (const auto& [other, other_line] : seen)
      if (other == k)
        throw InputError(file_, key_line, childPath(k),
                         "duplicate key (first given on line " + std::to_string(other_line) + ")");
    seen.emplace_back(k, key_line);
  }
}

double ConfigNode::asNumber() const {
  if (!node_.IsScalar()) fail("expected a number");
  const std::string s = node_.Scalar();
  double v = 0.0;
  try {
    std::size_t pos = 0;
    v = std::stod(s, &pos);
    if (pos != s.size()) fail("expected a number, got '" + s + "'");
  } catch (const std::logic_error&) {
    fail("expected a number, got '" + s + "'");
  }
  if (!std::isfinite(v)) fail("expected a finite number, got '" + s + "'");
  return v;
}

std::string ConfigNode::asString() const {
  if (!node_.IsScalar()) fail("expected a text value");
  return node_.Scalar();
}

bool ConfigNode::asBool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  const std::string s = node_.Scalar();
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  fail("expected true or false, got '" + s + "'");
}

int ConfigNode::asInt() const {
  const double v = asNumber();
  if (v != std::floor(v) || std::abs(v) > 2.0e9) fail("expected a whole number, got " + node_.Scalar());
  return static_cast<int>(v);
}

std::vector<double> ConfigNode::asNumbers() const {
  if (node_.IsScalar()) return {asNumber()};
  if (!node_.IsSequence()) fail("expected a number or a sequence of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).asNumber());
  return out;
}

double positive(const ConfigNode& n, const std::string& key) {
  const ConfigNode c = n.child(key);
  const double v = c.asNumber();
  if (!(v > 0.0)) c.fail("must be positive, got " + c.asString());
  return v;
}

double nonNegative(const ConfigNode& n, const std::string& key) {
  const ConfigNode c = n.child(key);
  const double v = c.asNumber();
  if (!(v >= 0.0)) c.fail("must be >= 0, got " + c.asString());
  return v;
}

}  // namespace shaketraj::detail
