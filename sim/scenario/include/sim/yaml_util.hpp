#pragma once
// Strict YAML reading shared by the airframe, scenario and training-config loaders: every key must
// be known, every value range-checked, and every error is one line "file: key: reason".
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

// The node-level checks of one file: numbers, integers, booleans, strings and the keys of
// a mapping, each refused in one line "file: key: reason". YamlReader builds on them; a
// reader that walks its own key tables (the trainer's config) uses them directly.
class YamlChecks {
 public:
  explicit YamlChecks(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throwOneLine(file_ + ": " + key + ": " + why);
  }

  // Refuses a key of mapping `n` that is not plain, not known (`known(name)` is false) or
  // repeated: node[key] finds only the first of them, so a second "uavs: 70" after
  // "uavs: 3" would be neither read nor range-checked. `where` names the mapping.
  template <typename IsKnown>
  void checkKeys(const YAML::Node& n, const std::string& where, IsKnown known) const {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) fail(where, "keys must be plain names, not lists or mappings");
      const std::string& k = kv.first.Scalar();
      const std::string name = where == "document" ? k : where + "." + k;
      if (!known(k)) fail(name, "unknown key");
      if (!seen.insert(k).second) fail(name, "repeated key");
    }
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
  bool booleanNode(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "must be true or false, got '" + n.Scalar() + "'");
    }
  }
  std::string stringNode(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a string");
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
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// One mapping of a file, read key by key.
class YamlReader : public YamlChecks {
 public:
  YamlReader(std::string file, YAML::Node node, std::string prefix = "")
      : YamlChecks(std::move(file)), node_(std::move(node)), prefix_(std::move(prefix)) {
    if (!node_.IsMap()) fail(where(), "must be a mapping");
  }

  std::string keyName(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  void allowOnly(std::initializer_list<const char*> keys) const {
    checkKeys(node_, where(), [&keys](const std::string& k) {
      for (const char* a : keys) {
        if (k == a) return true;
      }
      return false;
    });
  }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  YAML::Node get(const std::string& key) const {
    YAML::Node n = node_[key];
    if (!n) fail(keyName(key), "missing");
    return n;
  }

  double number(const std::string& key, double lo, double hi) const {
    return numberNode(get(key), keyName(key), lo, hi);
  }
  double number(const std::string& key, double lo, double hi, double def) const {
    return has(key) ? number(key, lo, hi) : def;
  }
  long long integer(const std::string& key, long long lo, long long hi) const {
    return integerNode(get(key), keyName(key), lo, hi);
  }
  long long integer(const std::string& key, long long lo, long long hi, long long def) const {
    return has(key) ? integer(key, lo, hi) : def;
  }
  bool boolean(const std::string& key) const { return booleanNode(get(key), keyName(key)); }
  std::string string(const std::string& key) const { return stringNode(get(key), keyName(key)); }
  std::array<double, 3> vec3(const std::string& key, double lo, double hi) const {
    return vec3Node(get(key), keyName(key), lo, hi);
  }
  const YAML::Node& node() const { return node_; }

 private:
  std::string where() const { return prefix_.empty() ? "document" : prefix_; }

  YAML::Node node_;
  std::string prefix_;
};

}  // namespace sim::detail
