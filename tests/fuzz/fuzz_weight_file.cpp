// Fuzz target: the `.qw` reader on arbitrary bytes (flight::parseWeightFile /
// loadWeightFile, the boundary the flight node and the MCU expose to a file on disk).
//
// Invariants checked on every input:
//  * no crash, no out-of-bounds read (ASan), no UB (UBSan), no hang;
//  * parseWeightFile accepts  <=>  the independent oracle (weight_file_oracle.hpp) accepts:
//    the reader never accepts a file whose CRC, size or any field it did not verify, and
//    does not reject a well-formed one;
//  * a rejected parse leaves actor.valid == false; an accepted one has every int8 view
//    inside the buffer;
//  * a file loadWeightFile accepts (parse + golden self-test) flies: FlightCore::init
//    succeeds with it and step() gives finite u in [-1, 1] on hostile own states, and the
//    int8 actor itself gives finite u in [-1, 1] on the stored (finite) golden input.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "flight/core/flight_core.hpp"
#include "flight/core/weight_file.hpp"
#include "fuzz_input.hpp"
#include "weight_file_oracle.hpp"

namespace {

void checkFlies(const uint8_t* data, size_t size, const flight::QuantisedActor& actor,
                const flight::WeightFileInfo& info) {
  flight::Action u{};
  FUZZ_CHECK(flight::actorForwardInt8(actor, info.golden_input, &u) == flight::Status::kOk);
  for (float x : u) FUZZ_CHECK(std::isfinite(x) && x >= -1.0f && x <= 1.0f);

  flight::FlightCoreConfig cfg;
  cfg.mode = flight::ControllerMode::kActor;
  flight::FlightCore core;
  FUZZ_CHECK(core.init(cfg, data, size) == flight::Status::kOk);
  core.setSlot({0.5f, 0.0f, 1.0f});
  const float nan = std::nanf("");
  const flight::UavState states[] = {
      {{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}},
      {{2.9f, -2.9f, 0.1f}, {5.0f, -5.0f, 3.0f}, {0.0f, 1.0f, 0.0f, 0.0f}, {30.0f, -30.0f, 9.0f}},
      {{1e30f, 0.0f, 1.0f}, {0.0f, 1e30f, 0.0f}, {0.5f, 0.5f, 0.5f, 0.5f}, {0.0f, 0.0f, 1e30f}},
      {{nan, 0.0f, 1.0f}, {0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}},
  };
  uint32_t step = 1;
  for (const auto& s : states) {
    const flight::StepOutput out = core.step(s, step++);
    for (float x : out.u) FUZZ_CHECK(std::isfinite(x) && x >= -1.0f && x <= 1.0f);
  }
  // F7 (fixed): a finite own state whose velocity is a float denormal made the GAT
  // query's activation scale overflow (inv = inf, float->int of +-inf/NaN is UB).
  {
    flight::UavState tiny;
    tiny.pos_m = {0.0f, 0.0f, 1.0f};
    tiny.vel_m_s = {1e-40f, 0.0f, 0.0f};
    const flight::StepOutput out = core.step(tiny, step++);
    for (float x : out.u) FUZZ_CHECK(std::isfinite(x) && x >= -1.0f && x <= 1.0f);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  flight::QuantisedActor actor;
  flight::WeightFileInfo info;
  const flight::Status ps = flight::parseWeightFile(data, size, &actor, &info);
  const bool oracle = swarm_fuzz::oracleAccepts(data, size);
  if (ps != flight::Status::kOk) {
    FUZZ_CHECK(!actor.valid);
    FUZZ_CHECK(!oracle);  // a well-formed file was rejected
    return 0;
  }
  FUZZ_CHECK(oracle);  // accepted a file that is not well formed (or not correctly sealed)
  FUZZ_CHECK(actor.valid);
  FUZZ_CHECK(swarm_fuzz::viewsInside(actor, data, size));

  flight::QuantisedActor loaded;
  flight::WeightFileInfo linfo;
  const flight::Status ls = flight::loadWeightFile(data, size, &loaded, &linfo);
  FUZZ_CHECK(ls == flight::Status::kOk || swarm_fuzz::isSelfTestRefusal(ls));
  FUZZ_CHECK(loaded.valid == (ls == flight::Status::kOk));
  if (ls == flight::Status::kOk) checkFlies(data, size, loaded, linfo);
  return 0;
}
