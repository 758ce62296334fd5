// Fuzz target: the trainer's YAML config loader (trainer::loadTrainConfig), the boundary
// swarm_train exposes to --config FILE. Contract (trainer/config.hpp): loads and
// validates; throws std::runtime_error("<file>: <key>: <reason>").
// Invariants checked:
//  * no crash / UB / hang; only std::runtime_error escapes;
//  * the message starts with the file name and is one line (F1b, fixed in 57031cc);
//  * an accepted config has what the trainer relies on: actor_hidden of exactly two
//    widths in 1..256 (the flight core's capacity), critic widths in 1..256, dk/dh in
//    1..32, attention distance|kinematic, spawn_z_max >= spawn_z_min, coll_d_avoid >
//    coll_d_min, and no repeated key in what the loader reads (F5, fixed in 57031cc);
//    `name` / `description` are scalars (F15, fixed).
// loadTrainConfig takes a path: the input is written to a per-process file in /dev/shm
// (or /tmp) once per execution.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>

#include "fuzz_input.hpp"
#include "trainer/config.hpp"
#include "yaml_checks.hpp"

namespace {

const std::string& path() {
  static const std::string p = [] {
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    return std::string(dir) + "/swarm_fuzz_train_" + std::to_string(getpid()) + ".yaml";
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(path().c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  const std::string text(reinterpret_cast<const char*>(data), size);
  trainer::TrainConfig c;
  try {
    c = trainer::loadTrainConfig(path());
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (std::getenv("SWARM_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "rejected: %s\n", e.what());
    // F1b / F5 fixed in 57031cc: always checked now.
    FUZZ_CHECK(what.rfind(path() + ": ", 0) == 0);
    FUZZ_CHECK(what.find('\n') == std::string::npos);
    return 0;
  }
  FUZZ_CHECK(c.net.actor_hidden.size() == 2);
  for (int w : c.net.actor_hidden) FUZZ_CHECK(w >= 1 && w <= 256);
  FUZZ_CHECK(!c.net.critic_hidden.empty() && c.net.critic_hidden.size() <= 4);
  for (int w : c.net.critic_hidden) FUZZ_CHECK(w >= 1 && w <= 256);
  FUZZ_CHECK(c.net.dk >= 1 && c.net.dk <= 32 && c.net.dh >= 1 && c.net.dh <= 32);
  FUZZ_CHECK(c.net.attention == "distance" || c.net.attention == "kinematic");
  FUZZ_CHECK(c.env.spawn_z_max_m >= c.env.spawn_z_min_m);
  FUZZ_CHECK(c.reward.coll_d_avoid_m > c.reward.coll_d_min_m);
  FUZZ_CHECK(c.source_text == text);
  // Repeated keys anywhere the loader reads (F5, fixed in 57031cc). `name` and
  // `description` are never read: they must be scalars, or a mapping there would hide
  // whatever it holds (F15, fixed).
  const YAML::Node root = YAML::Load(text);
  std::set<std::string> top;
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    FUZZ_CHECK(top.insert(k).second);
    if (k == "name" || k == "description") {
      FUZZ_CHECK(kv.second.IsScalar() || kv.second.IsNull());
      continue;
    }
    FUZZ_CHECK(!swarm_fuzz::hasDuplicateKey(kv.second));
  }
  return 0;
}
