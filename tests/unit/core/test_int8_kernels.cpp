// The dot-product kernels must agree exactly (integer arithmetic): the AVX2/portable path
// used here, and the Cortex-M4 SMLAD path, which off Arm runs on emulated intrinsics.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "flight/core/int8_kernels.hpp"

namespace flight {
namespace {

int32_t reference(const int8_t* w, const int16_t* x, int n) {
  int64_t acc = 0;
  for (int i = 0; i < n; ++i) acc += static_cast<int64_t>(w[i]) * x[i];
  return static_cast<int32_t>(acc);
}

TEST(Int8Kernels, AllPathsEqualTheExactSumAtExtremeValues) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> wd(-127, 127), xd(-32767, 32767), pick(0, 3);
  for (int n : {1, 3, 4, 5, 6, 7, 8, 9, 15, 16, 17, 31, 41, 57, 64, 255, 256}) {
    for (int trial = 0; trial < 50; ++trial) {
      // Unaligned starts (+1): weights are zero-copy views into an arbitrary file buffer.
      std::vector<int8_t> wbuf(static_cast<size_t>(4 * n + 1));
      std::vector<int16_t> x(static_cast<size_t>(n));
      for (auto& v : wbuf)
        v = static_cast<int8_t>(pick(rng) == 0 ? (wd(rng) > 0 ? 127 : -127) : wd(rng));
      for (auto& v : x)
        v = static_cast<int16_t>(pick(rng) == 0 ? (xd(rng) > 0 ? 32767 : -32767) : xd(rng));
      const int8_t* w = wbuf.data() + 1;
      int32_t rows4[4], dsp4[4];
      kernels::dotInt8x16Rows4(w, n, x.data(), rows4);
      std::vector<int16_t> xr = x;
      kernels::reorderForDsp(xr.data(), n);
      kernels::dotInt8x16DspRows4(w, n, xr.data(), dsp4);
      for (int r = 0; r < 4; ++r) {
        const int8_t* wr = w + r * n;
        const int32_t ref = reference(wr, x.data(), n);
        ASSERT_EQ(kernels::dotInt8x16(wr, x.data(), n), ref) << n;
        ASSERT_EQ(rows4[r], ref) << n;
        ASSERT_EQ(kernels::dotInt8x16Dsp(wr, xr.data(), n), ref) << n;
        ASSERT_EQ(dsp4[r], ref) << n;
      }
    }
  }
}

TEST(Int8Kernels, DspOrderSwapsTheMiddleOfCompleteGroupsOnly) {
  std::vector<int16_t> x = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  kernels::reorderForDsp(x.data(), 10);
  EXPECT_EQ(x, (std::vector<int16_t>{0, 2, 1, 3, 4, 6, 5, 7, 8, 9}));
}

TEST(Int8Kernels, Simd32HelpersMatchTheirArmDefinitions) {
  // Bytes (lsb first) 0x81 0x7F 0x01 0xFE = -127, 127, 1, -2.
  const uint32_t w = 0xFE017F81u;
  const uint32_t even = kernels::sxtb16(w);     // (-127, 1)
  const uint32_t odd = kernels::sxtb16Ror8(w);  // (127, -2)
  EXPECT_EQ(static_cast<int16_t>(even & 0xFFFFu), -127);
  EXPECT_EQ(static_cast<int16_t>(even >> 16), 1);
  EXPECT_EQ(static_cast<int16_t>(odd & 0xFFFFu), 127);
  EXPECT_EQ(static_cast<int16_t>(odd >> 16), -2);
  // smlad(a, b, acc) = acc + lo*lo + hi*hi, signed.
  const uint32_t a = (static_cast<uint32_t>(static_cast<uint16_t>(-3))) | (5u << 16);
  const uint32_t b = 7u | (static_cast<uint32_t>(static_cast<uint16_t>(-11)) << 16);
  EXPECT_EQ(kernels::smlad(a, b, 100), 100 + (-3) * 7 + 5 * (-11));
}

}  // namespace
}  // namespace flight
