#pragma once
// Independent checks on YAML inputs for the config-parser fuzz targets.
#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

namespace swarm_fuzz {

// True if any mapping anywhere in the document repeats a (scalar) key. yaml-cpp keeps
// both entries and node[key] finds the first, so a repeated key's later value is never
// read nor range-checked by a parser that only looks keys up: "uavs: 3\nuavs: 70" parses
// as 3 UAVs. A strict parser must refuse such a document. False when the text is not YAML.
inline bool hasDuplicateKey(const YAML::Node& n, int depth = 0) {
  if (depth > 64) return false;
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (kv.first.IsScalar() && !seen.insert(kv.first.Scalar()).second) return true;
      if (hasDuplicateKey(kv.second, depth + 1)) return true;
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n)
      if (hasDuplicateKey(e, depth + 1)) return true;
  }
  return false;
}

inline bool textHasDuplicateKey(const std::string& text) {
  try {
    return hasDuplicateKey(YAML::Load(text));
  } catch (const YAML::Exception&) {
    return false;
  }
}

}  // namespace swarm_fuzz
