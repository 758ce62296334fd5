#pragma once
// An independent re-reading of the `.qw` layout (weight_file.hpp's table), used as the
// oracle of the weight-file fuzzers: the reader must accept a buffer exactly when this
// check passes. It shares only the descriptor rules (validateDescriptor/tensorShape, the
// architecture contract) with the reader; the CRC, offsets, byte order and field checks are
// re-implemented here, so a reader that skips a check (e.g. the CRC) is caught.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "flight/core/actor_spec.hpp"
#include "flight/core/observation.hpp"
#include "flight/core/status.hpp"
#include "flight/core/weight_file.hpp"

namespace swarm_fuzz {

inline uint32_t le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
inline float lef32(const uint8_t* p) {
  const uint32_t b = le32(p);
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// Bitwise CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320): no table, unlike the core's.
inline uint32_t bitwiseCrc32(const uint8_t* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

inline bool finiteRange(const uint8_t* p, int count) {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite(lef32(p + 4 * i))) return false;
  return true;
}

// The boot self-test's two refusals of a well-formed file: the golden output differs, or the
// golden input (finite) overflows inside the int8 network (F8: u saturated, kActorOverflow).
inline bool isSelfTestRefusal(flight::Status s) {
  return s == flight::Status::kGoldenMismatch || s == flight::Status::kActorOverflow;
}

// True iff data[0, size) is a well-formed, correctly sealed v3 file, or v2 file (still read:
// an 8-byte observation config, every later field 8 bytes earlier) or v1 file (v2 with a
// 36-byte descriptor, H = 0, ReLU, every later field another 8 bytes earlier, no golden
// history).
inline bool oracleAccepts(const uint8_t* d, size_t size) {
  using namespace flight;
  if (size < kWeightHeaderSizeV1 + 4) return false;
  if (std::memcmp(d, "SWQW", 4) != 0) return false;
  const uint32_t version = le32(d + 4);
  if (version != kWeightFormatVersionV3 && version != kWeightFormatVersionV2 &&
      version != kWeightFormatVersionV1)
    return false;
  const bool v1 = version == kWeightFormatVersionV1;
  const bool v3 = version == kWeightFormatVersionV3;
  const size_t dshift = v1 ? 0 : 8;  // the v2/v3 descriptor is 2 words longer
  const size_t oshift = v3 ? 8 : 0;  // the v3 observation config is 2 words longer
  const size_t shift = dshift + oshift;
  if (size < kWeightHeaderSizeV1 + shift + 4) return false;
  if (le32(d + 8) != size) return false;
  if (bitwiseCrc32(d, size - 4) != le32(d + size - 4)) return false;
  ActorDescriptor desc;
  desc.variant = static_cast<ActorVariant>(le32(d + 12));
  desc.self_dim = le32(d + 16);
  desc.neighbour_dim = le32(d + 20);
  desc.max_neighbours = le32(d + 24);
  desc.key_dim = le32(d + 28);
  desc.attn_dim = le32(d + 32);
  desc.hidden1 = le32(d + 36);
  desc.hidden2 = le32(d + 40);
  desc.action_dim = le32(d + 44);
  desc.action_history = v1 ? 0u : le32(d + 48);
  desc.hidden_activation =
      v1 ? HiddenActivation::kRelu : static_cast<HiddenActivation>(le32(d + 52));
  if (validateDescriptor(desc) != Status::kOk) return false;
  const float radius = lef32(d + 48 + dshift), clip = lef32(d + 52 + dshift);
  if (!(std::isfinite(radius) && radius > 0.0f && std::isfinite(clip) && clip > 0.0f)) return false;
  if (v3) {
    const float lead = lef32(d + 56 + dshift);
    const uint32_t state_input = le32(d + 60 + dshift);
    if (!(std::isfinite(lead) && lead >= 0.0f && lead <= 2.0f)) return false;
    if (state_input != 1u && state_input != 2u) return false;
  }
  if (!finiteRange(d + 56 + shift, 2 * kSelfDim + 2 * kNeighbourDim)) return false;
  bool nul = false;
  for (size_t i = 0; i < kProvenanceAlgoLen; ++i) nul = nul || d[304 + shift + 24 + i] == 0;
  if (!nul) return false;
  const int golden_floats = kSelfDim + kMaxNeighbours * kNeighbourDim;
  if (!finiteRange(d + 368 + shift, golden_floats)) return false;
  const uint32_t count = le32(d + 368 + shift + 4 * golden_floats);
  if (count > static_cast<uint32_t>(kMaxNeighbours)) return false;
  for (int k = 0; k < kActionDim; ++k) {
    const float u = lef32(d + 556 + shift + 4 * k);
    if (!(std::isfinite(u) && u >= -1.0f && u <= 1.0f)) return false;
  }
  size_t off = kWeightHeaderSizeV1 + shift;
  const size_t history_floats = 4u * desc.action_history;
  if (off + 4 * history_floats > size - 4) return false;
  for (size_t i = 0; i < history_floats; ++i) {
    const float h = lef32(d + off + 4 * i);
    if (!(std::isfinite(h) && h >= -1.0f && h <= 1.0f)) return false;
  }
  off += 4 * history_floats;
  for (int i = 0; i < kTensorCount; ++i) {
    const TensorShape s = tensorShape(desc, static_cast<TensorId>(i));
    if (s.size() == 0) continue;
    const size_t rows = static_cast<size_t>(s.rows);
    if (off + 4 * rows > size - 4) return false;
    if (s.is_bias) {
      if (!finiteRange(d + off, s.rows)) return false;
      off += 4 * rows;
      continue;
    }
    for (size_t r = 0; r < rows; ++r) {
      const float sc = lef32(d + off + 4 * r);
      if (!(std::isfinite(sc) && sc > 0.0f)) return false;
    }
    off += 4 * rows;
    const size_t n = static_cast<size_t>(s.size());
    const size_t padded = (n + 3) / 4 * 4;
    if (off + padded > size - 4) return false;
    for (size_t k = n; k < padded; ++k)
      if (d[off + k] != 0) return false;
    off += padded;
  }
  return off + 4 == size;
}

// Every int8 view of an accepted actor must lie inside the file buffer (zero-copy).
inline bool viewsInside(const flight::QuantisedActor& a, const uint8_t* d, size_t size) {
  const flight::QuantLinear* ls[] = {&a.wq, &a.wk, &a.wv, &a.wo, &a.w1, &a.w2, &a.w3};
  for (const flight::QuantLinear* l : ls) {
    if (l->rows == 0) continue;
    const auto* w = reinterpret_cast<const uint8_t*>(l->w);
    const size_t n = static_cast<size_t>(l->rows) * static_cast<size_t>(l->cols);
    if (w < d || w + n > d + size) return false;
  }
  return true;
}

// A valid file written by the core's own writer: Xavier-uniform weights from `seed`.
inline std::vector<uint8_t> makeValidFile(const flight::ActorDescriptor& desc, uint32_t seed) {
  using namespace flight;
  std::mt19937 rng(seed);
  std::vector<std::vector<float>> store(kTensorCount);
  WeightFileSource src;
  src.desc = desc;
  for (int i = 0; i < kTensorCount; ++i) {
    const TensorShape s = tensorShape(desc, static_cast<TensorId>(i));
    store[i].resize(static_cast<size_t>(s.size()));
    const float a = s.is_bias ? 0.1f : std::sqrt(6.0f / static_cast<float>(s.rows + s.cols));
    std::uniform_real_distribution<float> u(-a, a);
    for (float& x : store[i]) x = u(rng);
    src.tensors.t[i] = store[i].empty() ? nullptr : store[i].data();
  }
  src.norm = identityNormalisation();
  for (int e = 0; e < 3; ++e) {
    src.norm.self_scale[kObsPosition + e] = 1.0f / 1.5f;
    src.norm.self_scale[kObsVelocity + e] = 1.0f / 0.8f;
    src.norm.neighbour_scale[e] = 2.0f;
  }
  src.provenance.seed = seed;
  src.provenance.train_steps = 1000;
  const char algo[] = "FUZZ-SEED";
  std::memcpy(src.provenance.algo.data(), algo, sizeof algo);
  size_t need = 0;
  (void)writeWeightFile(src, nullptr, 0, &need);
  std::vector<uint8_t> out(need);
  size_t written = 0;
  if (writeWeightFile(src, out.data(), out.size(), &written) != Status::kOk) out.clear();
  return out;
}

inline flight::ActorDescriptor gatDescriptor(uint32_t dn, uint32_t dk, uint32_t dh,
                                             uint32_t hidden) {
  flight::ActorDescriptor d;
  d.variant = flight::ActorVariant::kGat;
  d.neighbour_dim = dn;
  d.key_dim = dk;
  d.attn_dim = dh;
  d.hidden1 = hidden;
  d.hidden2 = hidden;
  return d;
}

inline flight::ActorDescriptor mlpDescriptor(uint32_t hidden) {
  flight::ActorDescriptor d;
  d.variant = flight::ActorVariant::kMlp;
  d.neighbour_dim = flight::kNeighbourDim;
  d.key_dim = 0;
  d.attn_dim = 0;
  d.hidden1 = hidden;
  d.hidden2 = hidden;
  return d;
}

inline flight::ActorDescriptor withHistory(flight::ActorDescriptor d, uint32_t h) {
  d.action_history = h;
  d.hidden_activation = flight::HiddenActivation::kTanh;
  return d;
}

}  // namespace swarm_fuzz
