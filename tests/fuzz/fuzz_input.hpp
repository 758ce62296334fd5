#pragma once
// Byte-stream decoding shared by the fuzz targets. Deliberately not clang's
// FuzzedDataProvider: the same targets also build with GCC as corpus-replay tests
// (replay_main.cpp), where that header does not exist.
//
// Reads past the end return zeros, so every input decodes to *some* message sequence and
// the fuzzer never wastes executions on "input too short".
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace swarm_fuzz {

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : p_(data), n_(size) {}

  bool empty() const { return i_ >= n_; }
  size_t remaining() const { return i_ < n_ ? n_ - i_ : 0; }

  uint8_t u8() { return i_ < n_ ? p_[i_++] : 0; }
  // Low part first, in separate statements: the operands of `|` are unsequenced, and GCC
  // and clang order them differently, which would make a reproducer compiler-dependent.
  uint16_t u16() {
    const uint16_t lo = u8();
    const uint16_t hi = u8();
    return static_cast<uint16_t>(lo | (hi << 8));
  }
  uint32_t u32() {
    const uint32_t lo = u16();
    const uint32_t hi = u16();
    return lo | (hi << 16);
  }
  uint64_t u64() {
    const uint64_t lo = u32();
    const uint64_t hi = u32();
    return lo | (hi << 32);
  }
  bool boolean() { return (u8() & 1u) != 0; }

  // A double biased towards what breaks numeric code: a selector byte picks a special
  // value (NaN, +-inf, huge, tiny, denormal, -0, the range edges the handlers check), raw
  // bits, or a plausible value in [lo, hi] (so deep code paths are reachable too).
  double value(double lo, double hi) {
    const uint8_t sel = u8();
    if (sel < 160) return lo + (hi - lo) * (u16() / 65535.0);  // plausible: most of the time
    switch (sel % 16) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return -std::numeric_limits<double>::quiet_NaN();
      case 2:
        return std::numeric_limits<double>::infinity();
      case 3:
        return -std::numeric_limits<double>::infinity();
      case 4:
        return std::numeric_limits<double>::max();
      case 5:
        return -std::numeric_limits<double>::max();
      case 6:
        return std::numeric_limits<double>::denorm_min();
      case 7:
        return -0.0;
      case 8:
        return 1e30;  // finite, overflows float (handlers convert to float)
      case 9:
        return -1e30;
      case 10:
        return 1000.0;  // the position bound of NodeLogic::validState
      case 11:
        return 3.0;  // the map / radius bound
      case 12:
        return lo;
      case 13:
        return hi;
      default: {
        const uint64_t bits = u64();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
    }
  }
  float valueF(double lo, double hi) { return static_cast<float>(value(lo, hi)); }

 private:
  const uint8_t* p_;
  size_t n_;
  size_t i_ = 0;
};

// Invariant violation: print and abort, so libFuzzer (or the replay driver) records the
// input as a crash with the reason in its log.
[[noreturn]] inline void fail(const char* what, const char* file, int line) {
  std::fprintf(stderr, "FUZZ INVARIANT VIOLATED at %s:%d: %s\n", file, line, what);
  std::fflush(stderr);
  std::abort();
}

}  // namespace swarm_fuzz

#define FUZZ_CHECK(cond)                                        \
  do {                                                          \
    if (!(cond)) ::swarm_fuzz::fail(#cond, __FILE__, __LINE__); \
  } while (0)
