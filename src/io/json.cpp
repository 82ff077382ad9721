#include "shaketraj/io/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace shaketraj {

namespace {

void writeString(std::string& out, const std::string& s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
}

void newline(std::string& out, int indent, int level) {
  if (indent <= 0) return;
  out += '\n';
  out.append(static_cast<std::size_t>(indent * level), ' ');
}

}  // namespace

Json Json::numbers(const std::vector<double>& xs) {
  Json j = array();
  for (double x : xs) j.push(x);
  return j;
}

Json& Json::set(const std::string& key, Json value) {
  if (std::holds_alternative<std::monostate>(v_)) v_ = Object{};
  auto* o = std::get_if<Object>(&v_);
  if (!o) throw std::logic_error("Json::set on a value that is not an object");
  for (auto& kv : *o)
    if (kv.first == key) {
      kv.second = std::move(value);
      return *this;
    }
  o->emplace_back(key, std::move(value));
  return *this;
}

Json& Json::push(Json value) {
  if (std::holds_alternative<std::monostate>(v_)) v_ = Array{};
  auto* a = std::get_if<Array>(&v_);
  if (!a) throw std::logic_error("Json::push on a value that is not an array");
  a->push_back(std::move(value));
  return *this;
}

std::string Json::dump(int indent) const {
  std::string out;
  write(out, indent, 0);
  if (indent > 0) out += '\n';
  return out;
}

void Json::write(std::string& out, int indent, int level) const {
  if (std::holds_alternative<std::monostate>(v_)) {
    out += "null";
  } else if (const bool* b = std::get_if<bool>(&v_)) {
    out += *b ? "true" : "false";
  } else if (const double* d = std::get_if<double>(&v_)) {
    if (!std::isfinite(*d)) {
      out += "null";
    } else {
      // The shortest of 15..17 significant digits that reads back exactly.
      char buf[32];
      for (int digits = 15; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, *d);
        if (std::strtod(buf, nullptr) == *d) break;
      }
      out += buf;
    }
  } else if (const std::string* s = std::get_if<std::string>(&v_)) {
    writeString(out, *s);
  } else if (const Array* a = std::get_if<Array>(&v_)) {
    // Arrays of scalars stay on one line; nested structures are indented.
    bool flat = true;
    for (const Json& e : *a)
      flat = flat && !std::holds_alternative<Array>(e.v_) && !std::holds_alternative<Object>(e.v_);
    out += '[';
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out += flat ? ", " : ",";
      if (!flat) newline(out, indent, level + 1);
      (*a)[i].write(out, indent, level + 1);
    }
    if (!flat && !a->empty()) newline(out, indent, level);
    out += ']';
  } else {
    const Object& o = std::get<Object>(v_);
    out += '{';
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (i) out += ',';
      newline(out, indent, level + 1);
      writeString(out, o[i].first);
      out += indent > 0 ? ": " : ":";
      o[i].second.write(out, indent, level + 1);
    }
    if (!o.empty()) newline(out, indent, level);
    out += '}';
  }
}

}  // namespace shaketraj
