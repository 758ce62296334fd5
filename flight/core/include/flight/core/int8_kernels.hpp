#pragma once
// int8 (weights) x int16 (activations) -> int32 dot-product kernels behind
// quantLinearForward (actor.hpp). All paths do the same exact integer arithmetic, so the
// actor's output is bit-identical whichever is compiled (tests/unit/core checks the
// emulated DSP path against the portable one on the host):
//   * portable C++ (auto-vectorised by GCC at -O3: NEON on aarch64),
//   * AVX2 (x86-64-v3 host builds),
//   * Arm DSP/SIMD32 (Cortex-M4: SXTB16 + SMLAD, two MACs per instruction); off Arm its
//     intrinsics are emulated so the same code can be unit-tested on the host.
// |sum| <= kMaxHidden * 127 * 32767 < 2^31 (static_assert in actor.cpp).
#include <cstdint>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif
#if defined(__ARM_FEATURE_DSP) && defined(__ARM_FEATURE_SIMD32)
#include <arm_acle.h>
#define FLIGHT_CORE_ARM_DSP 1
#endif

namespace flight {
namespace kernels {

inline int32_t dotInt8x16(const int8_t* __restrict w, const int16_t* __restrict x, int n) {
  // 16x16 -> 32 products: the pattern compilers map to pmaddwd / SMLAD.
  // |sum| <= kMaxHidden * 127 * 32767 < 2^31 (static_assert below).
  int32_t acc = 0;
  for (int i = 0; i < n; ++i) acc += static_cast<int32_t>(static_cast<int16_t>(w[i]) * x[i]);
  return acc;
}
inline void dotInt8x16Rows4(const int8_t* __restrict w, int n, const int16_t* __restrict x,
                            int32_t* acc) {
  const int8_t* __restrict w0 = w;
  const int8_t* __restrict w1 = w + n;
  const int8_t* __restrict w2 = w + 2 * n;
  const int8_t* __restrict w3 = w + 3 * n;
  int i = 0;
  int32_t a0 = 0, a1 = 0, a2 = 0, a3 = 0;
#if defined(__AVX2__)
  // Same integer arithmetic as the portable loop below (exact, so results are
  // bit-identical across paths); 16 columns x 4 rows per step.
  __m256i s0 = _mm256_setzero_si256(), s1 = s0, s2 = s0, s3 = s0;
  for (; i + 16 <= n; i += 16) {
    const __m256i xv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + i));
    const auto row = [&](const int8_t* wr) {
      return _mm256_madd_epi16(
          _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(wr + i))), xv);
    };
    s0 = _mm256_add_epi32(s0, row(w0));
    s1 = _mm256_add_epi32(s1, row(w1));
    s2 = _mm256_add_epi32(s2, row(w2));
    s3 = _mm256_add_epi32(s3, row(w3));
  }
  // 8-column step for the remainder (e.g. W1's 25 + dh columns) with exact-size loads.
  __m128i t0 = _mm_setzero_si128(), t1 = t0, t2 = t0, t3 = t0;
  for (; i + 8 <= n; i += 8) {
    const __m128i xv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(x + i));
    const auto row = [&](const int8_t* wr) {
      return _mm_madd_epi16(
          _mm_cvtepi8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(wr + i))), xv);
    };
    t0 = _mm_add_epi32(t0, row(w0));
    t1 = _mm_add_epi32(t1, row(w1));
    t2 = _mm_add_epi32(t2, row(w2));
    t3 = _mm_add_epi32(t3, row(w3));
  }
  const auto fold = [](__m256i v, __m128i t) {
    return _mm_add_epi32(_mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1)),
                         t);
  };
  // One hadd tree for the four row sums instead of four horizontal reductions.
  const __m128i r = _mm_hadd_epi32(_mm_hadd_epi32(fold(s0, t0), fold(s1, t1)),
                                   _mm_hadd_epi32(fold(s2, t2), fold(s3, t3)));
  a0 = _mm_extract_epi32(r, 0);
  a1 = _mm_extract_epi32(r, 1);
  a2 = _mm_extract_epi32(r, 2);
  a3 = _mm_extract_epi32(r, 3);
#endif
  for (; i < n; ++i) {
    const int16_t xi = x[i];
    a0 += static_cast<int32_t>(static_cast<int16_t>(w0[i]) * xi);
    a1 += static_cast<int32_t>(static_cast<int16_t>(w1[i]) * xi);
    a2 += static_cast<int32_t>(static_cast<int16_t>(w2[i]) * xi);
    a3 += static_cast<int32_t>(static_cast<int16_t>(w3[i]) * xi);
  }
  acc[0] = a0;
  acc[1] = a1;
  acc[2] = a2;
  acc[3] = a3;
}

// ---- Arm DSP (SIMD32) path --------------------------------------------------------------
// sxtb16(x): two int16 lanes from bytes 0 and 2; sxtb16Ror8: from bytes 1 and 3;
// smlad(a, b, acc) = acc + lo(a) lo(b) + hi(a) hi(b), lanes signed 16 bit.
#if defined(FLIGHT_CORE_ARM_DSP)
inline uint32_t sxtb16(uint32_t x) {
  return static_cast<uint32_t>(__sxtb16(static_cast<int8x4_t>(x)));
}
inline uint32_t sxtb16Ror8(uint32_t x) {
  return static_cast<uint32_t>(
      __sxtb16(static_cast<int8x4_t>((x >> 8) | (x << 24)) /* ROR #8, folded into SXTB16 */));
}
inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  return __smlad(static_cast<int16x2_t>(a), static_cast<int16x2_t>(b), acc);
}
#else
inline uint32_t lanes(int32_t lo, int32_t hi) {
  return (static_cast<uint32_t>(lo) & 0xFFFFu) | (static_cast<uint32_t>(hi) << 16);
}
inline int32_t lane(uint32_t x, int k) {
  return static_cast<int16_t>(static_cast<uint16_t>(x >> (16 * k)));
}
inline uint32_t sxtb16(uint32_t x) {
  return lanes(static_cast<int8_t>(static_cast<uint8_t>(x)),
               static_cast<int8_t>(static_cast<uint8_t>(x >> 16)));
}
inline uint32_t sxtb16Ror8(uint32_t x) {
  return sxtb16((x >> 8) | (x << 24));
}
inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  return acc + lane(a, 0) * lane(b, 0) + lane(a, 1) * lane(b, 1);
}
#endif

// The SMLAD kernels want x in "DSP order": inside every complete group of 4 the middle
// two swapped, (x0, x2, x1, x3), so that the two lanes SXTB16 extracts from a weight word,
// (w0, w2) and (w1, w3), meet (x0, x2) and (x1, x3) without repacking (the CMSIS-NN
// trick). The tail (n % 4 elements) stays in natural order.
inline void reorderForDsp(int16_t* x, int n) {
  for (int i = 0; i + 4 <= n; i += 4) {
    const int16_t t = x[i + 1];
    x[i + 1] = x[i + 2];
    x[i + 2] = t;
  }
}

// Four rows per pass: per 4 columns, 2 loads of x shared by 4 rows, then per row one word
// load, two SXTB16 and two SMLAD (4 MACs). memcpy loads: the zero-copy weights may be
// unaligned (LDR tolerates that on Cortex-M4; memcpy keeps it defined C++).
inline void dotInt8x16DspRows4(const int8_t* __restrict w, int n, const int16_t* __restrict xr,
                               int32_t* acc) {
  int32_t a[4] = {0, 0, 0, 0};
  const int n4 = n & ~3;
  for (int i = 0; i < n4; i += 4) {
    uint32_t x02, x13;
    std::memcpy(&x02, xr + i, 4);
    std::memcpy(&x13, xr + i + 2, 4);
    // Unrolled even at -Os (MinSizeRel, the MCU build): otherwise a[] lives on the stack.
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r) {
      uint32_t wq;
      std::memcpy(&wq, w + r * n + i, 4);
      a[r] = smlad(sxtb16(wq), x02, a[r]);
      a[r] = smlad(sxtb16Ror8(wq), x13, a[r]);
    }
  }
  for (int i = n4; i < n; ++i) {
    for (int r = 0; r < 4; ++r)
      a[r] += static_cast<int32_t>(static_cast<int16_t>(w[r * n + i]) * xr[i]);
  }
  for (int r = 0; r < 4; ++r) acc[r] = a[r];
}

inline int32_t dotInt8x16Dsp(const int8_t* __restrict w, const int16_t* __restrict xr, int n) {
  int32_t acc = 0;
  const int n4 = n & ~3;
  for (int i = 0; i < n4; i += 4) {
    uint32_t wq, x02, x13;
    std::memcpy(&wq, w + i, 4);
    std::memcpy(&x02, xr + i, 4);
    std::memcpy(&x13, xr + i + 2, 4);
    acc = smlad(sxtb16(wq), x02, acc);
    acc = smlad(sxtb16Ror8(wq), x13, acc);
  }
  for (int i = n4; i < n; ++i) acc += static_cast<int32_t>(static_cast<int16_t>(w[i]) * xr[i]);
  return acc;
}

}  // namespace kernels
}  // namespace flight
