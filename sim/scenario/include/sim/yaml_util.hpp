#pragma once
// Strict YAML reading shared by the parameter and scenario loaders: every key must be
// known, every value range-checked, and every error is one line "file: key: reason".
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sim::detail {

// Errors quote raw input (values, keys, yaml-cpp's messages), which may hold newlines or
// any byte: escaped here, once per message, so the error stays one printable line.
// A backslash becomes two, so an escape in the message cannot be mistaken for input text.
inline std::string escapeForMessage(const std::string& s) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c >= 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    } else {
      out += ch;
    }
  }
  return out;
}

[[noreturn]] inline void throwOneLine(const std::string& message) {
  throw std::runtime_error(escapeForMessage(message));
}

class YamlReader {
 public:
  YamlReader(std::string file, YAML::Node node, std::string prefix = "")
      : file_(std::move(file)), node_(std::move(node)), prefix_(std::move(prefix)) {
    if (!node_.IsMap()) fail(prefix_.empty() ? "document" : prefix_, "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throwOneLine(file_ + ": " + key + ": " + why);
  }
  std::string keyName(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  // Also refuses a repeated key: node_[key] finds only the first of them, so a second
  // "uavs: 70" after "uavs: 3" would be neither read nor range-checked.
  void allowOnly(std::initializer_list<const char*> keys) const {
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) {
        fail(prefix_.empty() ? "document" : prefix_, "keys must be plain names, not lists or mappings");
      }
      const std::string& k = kv.first.Scalar();
      bool known = false;
      for (const char* a : keys) known = known || k == a;
      if (!known) fail(keyName(k), "unknown key");
      if (!seen.insert(k).second) fail(keyName(k), "repeated key");
    }
  }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  YAML::Node get(const std::string& key) const {
    YAML::Node n = node_[key];
    if (!n) fail(keyName(key), "missing");
    return n;
  }

  static std::string fmtNum(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }
  double numberNode(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    double v = 0.0;
    if (!n.IsScalar()) fail(key, "must be a number");
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      fail(key, "value " + n.Scalar() + " out of range [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
    }
    return v;
  }
  double number(const std::string& key, double lo, double hi) const {
    return numberNode(get(key), keyName(key), lo, hi);
  }
  double number(const std::string& key, double lo, double hi, double def) const {
    return has(key) ? number(key, lo, hi) : def;
  }
  long long integerNode(const YAML::Node& n, const std::string& key, long long lo,
                        long long hi) const {
    if (!n.IsScalar()) fail(key, "must be an integer");
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(key, "must be an integer, got '" + n.Scalar() + "'");
    }
    if (v < lo || v > hi) {
      fail(key, "value " + n.Scalar() + " out of range [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
    }
    return v;
  }
  long long integer(const std::string& key, long long lo, long long hi) const {
    return integerNode(get(key), keyName(key), lo, hi);
  }
  long long integer(const std::string& key, long long lo, long long hi, long long def) const {
    return has(key) ? integer(key, lo, hi) : def;
  }
  bool boolean(const std::string& key) const {
    YAML::Node n = get(key);
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(keyName(key), "must be true or false, got '" + n.Scalar() + "'");
    }
  }
  std::string string(const std::string& key) const {
    YAML::Node n = get(key);
    if (!n.IsScalar()) fail(keyName(key), "must be a string");
    return n.Scalar();
  }
  std::array<double, 3> vec3Node(const YAML::Node& n, const std::string& key, double lo,
                                 double hi) const {
    if (!n.IsSequence() || n.size() != 3) fail(key, "must be a list of 3 numbers");
    std::array<double, 3> v{};
    for (std::size_t i = 0; i < 3; ++i) {
      v[i] = numberNode(n[i], key + "[" + std::to_string(i) + "]", lo, hi);
    }
    return v;
  }
  std::array<double, 3> vec3(const std::string& key, double lo, double hi) const {
    return vec3Node(get(key), keyName(key), lo, hi);
  }
  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  YAML::Node node_;
  std::string prefix_;
};

}  // namespace sim::detail
