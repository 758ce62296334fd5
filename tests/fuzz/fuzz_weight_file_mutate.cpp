// Fuzz target: the `.qw` reader on small edits of VALID files written by the core's own
// writer. Raw-byte fuzzing almost never gets past the CRC; this target starts from a
// sealed file, applies the edits the input describes and, when the input asks for it,
// re-seals the CRC (as a buggy exporter or a deliberate forgery would), so every field
// check behind the CRC is exercised.
//
// Input: byte 0 = base file (bits 0-1) and flags (bit 2: re-seal the CRC after editing,
// bit 3: resize the buffer by the signed byte that follows), then edits of 4 bytes each:
// offset (u16, modulo the size), op (u8: 0 xor, 1 set byte, 2 set a float special at the
// 4-aligned offset), value (u8).
//
// Invariants:
//  * accepted  <=>  the independent oracle accepts (weight_file_oracle.hpp);
//  * without re-sealing, an edit confined to one burst of <= 32 bits that changes the file
//    is always rejected (CRC-32 detects every burst error of length <= 32);
//  * an unedited base file is accepted and passes its golden self-test;
//  * an accepted file's int8 actor runs on its golden input without UB (edits of
//    normalisation constants reach the activation quantisation) and gives finite u in
//    [-1, 1] with status kOk, or kActorOverflow where the finite input overflowed inside.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "flight/core/weight_file.hpp"
#include "fuzz_input.hpp"
#include "weight_file_oracle.hpp"

namespace {

const std::vector<std::vector<uint8_t>>& bases() {
  static const std::vector<std::vector<uint8_t>> files = {
      swarm_fuzz::makeValidFile(swarm_fuzz::gatDescriptor(3, 4, 4, 8), 11),
      swarm_fuzz::makeValidFile(swarm_fuzz::gatDescriptor(6, 5, 7, 9), 12),
      swarm_fuzz::makeValidFile(swarm_fuzz::mlpDescriptor(8), 13),
      // Format v2's action history and tanh hidden layers (golden history behind the CRC).
      swarm_fuzz::makeValidFile(swarm_fuzz::withHistory(swarm_fuzz::gatDescriptor(3, 1, 1, 1), 2),
                                14),
  };
  return files;
}

float special(uint8_t v) {
  switch (v % 8) {
    case 0:
      return std::numeric_limits<float>::quiet_NaN();
    case 1:
      return std::numeric_limits<float>::infinity();
    case 2:
      return -std::numeric_limits<float>::infinity();
    case 3:
      return 0.0f;
    case 4:
      return -0.0f;
    case 5:
      return std::numeric_limits<float>::max();
    case 6:
      return std::numeric_limits<float>::denorm_min();
    default:
      return -1.0f;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  swarm_fuzz::ByteReader in(data, size);
  const uint8_t head = in.u8();
  const std::vector<uint8_t>& base = bases()[head & 3u];
  FUZZ_CHECK(!base.empty());
  const bool reseal = (head & 4u) != 0;
  std::vector<uint8_t> buf = base;
  if ((head & 8u) != 0) {
    const int delta = static_cast<int8_t>(in.u8());
    buf.resize(static_cast<size_t>(static_cast<long>(buf.size()) + delta), 0);
  }
  size_t lo = buf.size(), hi = 0;  // edited byte range [lo, hi)
  for (int e = 0; e < 64 && in.remaining() >= 4; ++e) {
    const size_t off = in.u16() % buf.size();
    const uint8_t op = in.u8() % 3, v = in.u8();
    size_t n = 1;
    if (op == 0) {
      buf[off] ^= v;
    } else if (op == 1) {
      buf[off] = v;
    } else {
      const size_t a = off & ~static_cast<size_t>(3);
      if (a + 4 > buf.size()) continue;
      const float f = special(v);
      std::memcpy(&buf[a], &f, 4);  // host order; the CI hosts are little-endian
      n = 4;
      lo = a < lo ? a : lo;
      hi = a + n > hi ? a + n : hi;
      continue;
    }
    lo = off < lo ? off : lo;
    hi = off + n > hi ? off + n : hi;
  }
  if (reseal) (void)flight::sealWeightFile(buf.data(), buf.size());

  flight::QuantisedActor actor;
  flight::WeightFileInfo info;
  const flight::Status ps = flight::parseWeightFile(buf.data(), buf.size(), &actor, &info);
  const bool oracle = swarm_fuzz::oracleAccepts(buf.data(), buf.size());
  FUZZ_CHECK((ps == flight::Status::kOk) == oracle);
  FUZZ_CHECK(actor.valid == (ps == flight::Status::kOk));

  const bool changed = buf != base;
  if (!reseal && changed && buf.size() == base.size() && hi > lo && hi - lo <= 4) {
    FUZZ_CHECK(ps != flight::Status::kOk);  // a <= 32-bit burst must never pass the CRC
  }
  if (!changed) {
    FUZZ_CHECK(ps == flight::Status::kOk);
    flight::QuantisedActor loaded;
    FUZZ_CHECK(flight::loadWeightFile(buf.data(), buf.size(), &loaded, nullptr) ==
               flight::Status::kOk);
  }
  if (ps == flight::Status::kOk) {
    FUZZ_CHECK(swarm_fuzz::viewsInside(actor, buf.data(), buf.size()));
    // Runs the int8 forward pass on what parsing accepts (UB here is always a finding).
    // actor.hpp: finite input => u finite in [-1, 1]; an overflow inside (F8, fixed:
    // extreme-but-finite scales reached through edited constants) is reported as
    // kActorOverflow with saturated u.
    flight::Action u{};
    const flight::Status fs = flight::actorForwardInt8(actor, info.golden_input, &u);
    FUZZ_CHECK(fs == flight::Status::kOk || fs == flight::Status::kActorOverflow);
    for (float x : u) FUZZ_CHECK(std::isfinite(x) && x >= -1.0f && x <= 1.0f);
  }
  return 0;
}
