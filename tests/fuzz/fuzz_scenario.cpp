// Fuzz target: the scenario YAML parser (sim::parseScenario), the boundary swarm_run,
// swarm_sim and swarm_ground expose to a scenario file.
//
// Contract (sim/scenario.hpp): unknown keys are an error, every value is range-checked,
// errors are std::runtime_error with one line "<source>: <key>: <reason>".
// Invariants checked:
//  * no crash / UB / hang, and nothing but std::runtime_error escapes (a YAML::Exception,
//    std::bad_alloc, std::out_of_range ... escaping is a finding);
//  * the error message starts with the source name and is one printable line (F1, F1b
//    fixed: raw input is escaped, a non-scalar key is refused with its section);
//  * an accepted scenario satisfies every documented range: 1 <= uavs <= 64, start empty
//    or exactly `uavs` positions strictly inside the map, radius and reach_m in (0, 3],
//    steps in [1, 1e6], waypoints non-empty with z above the ground and forced steps
//    non-decreasing and <= steps, events sorted by step with step < steps, removes
//    naming an id that exists at that step;
//  * a document that repeats a key is not accepted (F5, fixed);
//  * parsing is deterministic (a second parse of the same text gives the same result).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "flight/core/frames.hpp"
#include "fuzz_input.hpp"
#include "sim/scenario.hpp"
#include "yaml_checks.hpp"

namespace {

const char kSource[] = "fuzz.yaml";

bool insideMap(const sim::Vec3& p) {
  const double w = flight::kMapHalfWidth_m;
  for (double c : p)
    if (!std::isfinite(c)) return false;
  return p[0] > -w && p[0] < w && p[1] > -w && p[1] < w && p[2] >= 0.0 &&
         p[2] < flight::kMapHeight_m;
}

void checkAccepted(const sim::Scenario& s) {
  FUZZ_CHECK(!s.name.empty());
  FUZZ_CHECK(s.uavs >= 1 && s.uavs <= 64);
  FUZZ_CHECK(s.start_m.empty() || static_cast<int>(s.start_m.size()) == s.uavs);
  for (const auto& p : s.start_m) FUZZ_CHECK(insideMap(p));
  FUZZ_CHECK(std::isfinite(s.radius_m) && s.radius_m > 0.0 && s.radius_m <= 3.0);
  FUZZ_CHECK(std::isfinite(s.reach_m) && s.reach_m > 0.0 && s.reach_m <= 3.0);
  FUZZ_CHECK(s.steps >= 1 && s.steps <= 1000000);
  FUZZ_CHECK(!s.waypoints.empty());
  long long last_forced = -1;
  for (const auto& w : s.waypoints) {
    FUZZ_CHECK(insideMap(w.pos_m) && w.pos_m[2] > 0.0);
    FUZZ_CHECK(w.at_step >= -1 && w.at_step <= s.steps);
    if (w.at_step >= 0) {
      FUZZ_CHECK(w.at_step >= last_forced);
      last_forced = w.at_step;
    }
  }
  int ids = s.uavs;
  long long last_step = -1;
  for (const auto& e : s.events) {
    FUZZ_CHECK(e.step >= 0 && e.step < s.steps);
    FUZZ_CHECK(e.step >= last_step);
    last_step = e.step;
    if (e.kind == sim::ScenarioEvent::Kind::kAdd) {
      FUZZ_CHECK(insideMap(e.add_pos_m));
      ++ids;
    } else {
      FUZZ_CHECK(e.remove_id >= 0 && e.remove_id < ids);
    }
  }
  FUZZ_CHECK(ids <= 128);
  FUZZ_CHECK(s.addCount() == ids - s.uavs);  // what the sim pre-allocates (simConfigFor)
}

bool same(const sim::Scenario& a, const sim::Scenario& b) {
  if (a.name != b.name || a.uavs != b.uavs || a.seed != b.seed || a.start_m != b.start_m ||
      a.shape != b.shape || a.radius_m != b.radius_m || a.steps != b.steps ||
      a.reach_m != b.reach_m || a.waypoints.size() != b.waypoints.size() ||
      a.events.size() != b.events.size()) {
    return false;
  }
  for (size_t i = 0; i < a.waypoints.size(); ++i)
    if (a.waypoints[i].pos_m != b.waypoints[i].pos_m ||
        a.waypoints[i].at_step != b.waypoints[i].at_step)
      return false;
  for (size_t i = 0; i < a.events.size(); ++i)
    if (a.events[i].step != b.events[i].step || a.events[i].kind != b.events[i].kind ||
        a.events[i].remove_id != b.events[i].remove_id ||
        a.events[i].add_pos_m != b.events[i].add_pos_m)
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::Scenario s;
  try {
    s = sim::parseScenario(text, kSource);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (std::getenv("SWARM_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "rejected: %s\n", e.what());
    FUZZ_CHECK(what.rfind(std::string(kSource) + ": ", 0) == 0);
    for (const char ch : what) {
      const auto b = static_cast<unsigned char>(ch);
      FUZZ_CHECK(b >= 0x20 && b < 0x7f);  // no newline, no raw byte of the input
    }
    return 0;
  }
  // Anything else escaping (YAML::Exception, std::bad_alloc, std::logic_error ...) is not
  // caught here: libFuzzer reports it as a crash with the exception's type.
  checkAccepted(s);
  // A repeated key's second value would be neither read nor range-checked (F5).
  FUZZ_CHECK(!swarm_fuzz::textHasDuplicateKey(text));
  FUZZ_CHECK(same(s, sim::parseScenario(text, kSource)));
  return 0;
}
