#pragma once
// The `.qw` weight file (docs/design.md#weight-file): versioned, little-endian, fixed layout,
// CRC-32 sealed. Writer for the host (trainer export), zero-allocation reader/validator
// for the node and the MCU.
//
// LAYOUT v3 (all integers uint32 LE unless noted, floats IEEE-754 binary32 LE):
//   off  size
//     0     4  magic "SWQW"
//     4     4  format_version (= kWeightFormatVersion = 3)
//     8     4  total_size  (bytes of the whole file, CRC included)
//    12    44  descriptor: variant, self_dim, neighbour_dim, max_neighbours, key_dim,
//              attn_dim, hidden1, hidden2, action_dim, action_history (H),
//              hidden_activation (1 ReLU, 2 tanh)
//    56    16  observation config: comm_radius_m, goal_clip_m, goal_lead_s (f32),
//              state_input (u32: 1 absolute, 2 tracking; observation.hpp)
//    72   248  normalisation: self_offset[25], self_scale[25], neighbour_offset[6],
//              neighbour_scale[6] (f32)
//   320    64  provenance: config_hash (u64), seed (u64), train_steps (u64),
//              algo (char[40], NUL-terminated, zero-filled)
//   384   188  golden input: raw Observation = self[25], neighbours[3][6] (f32),
//              neighbour_count (u32), neighbour_ids[3] (i32)
//   572    16  golden output u[4] (f32), computed by the int8 actor at write time
//   588   16H  golden input's action history, newest first, 4 f32 per entry in [-1, 1]
//   588+16H -  tensors in TensorId order, only those present for the variant:
//              matrix: row_scale[rows] (f32), data[rows * cols] (int8), zero padding to a
//              multiple of 4 bytes;  bias: values[rows] (f32)
//   end-4   4  CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) of bytes [0, end-4)
// Older layouts (still read, never written):
// v2: an 8-byte observation config (comm_radius_m, goal_clip_m), so every later offset is 8
//     smaller (tensors at 580 + 16 H); read as goal_lead_s = kLegacyGoalLead_s (0.3 s) and
//     state_input absolute, what every v2 file was trained and flown with.
// v1: v2 without action_history and hidden_activation (a 36-byte descriptor, so every later
//     offset is another 8 smaller: tensors at 572) and without the golden history; read as
//     H = 0, ReLU hidden layers, and like v2.
#include <array>
#include <cstddef>
#include <cstdint>

#include "flight/core/actor.hpp"
#include "flight/core/actor_spec.hpp"
#include "flight/core/observation.hpp"
#include "flight/core/status.hpp"

namespace flight {

constexpr uint32_t kWeightFormatVersion = 3;  // what the writer writes
constexpr uint32_t kWeightFormatVersionV3 = 3;
constexpr uint32_t kWeightFormatVersionV2 = 2;  // still read (lead 0.3 s, absolute state)
constexpr uint32_t kWeightFormatVersionV1 = 1;  // still read (H = 0, ReLU, as v2)
constexpr std::array<uint8_t, 4> kWeightMagic{{'S', 'W', 'Q', 'W'}};
constexpr size_t kWeightHeaderSize = 588;  // v3 fixed part (tensors start at 588 + 16 H)
constexpr size_t kWeightHeaderSizeV2 = 580;
constexpr size_t kWeightHeaderSizeV1 = 572;
constexpr size_t kProvenanceAlgoLen = 40;
// Boot self-test tolerance on each |u_k - golden_k|: the int8 path is deterministic, but a
// different compiler/FPU (FMA contraction, libm tanh/exp) may move u by a few ulp and flip
// the rounding of a quantised activation; a wrong or corrupted weight moves u by far more.
constexpr float kGoldenTolerance = 2e-3f;

struct Provenance {
  uint64_t config_hash = 0;
  uint64_t seed = 0;
  uint64_t train_steps = 0;
  std::array<char, kProvenanceAlgoLen> algo{};  // e.g. "PER-MADDPG-GAT", NUL-terminated
};

// Everything the writer needs; pointers are non-owning.
struct WeightFileSource {
  ActorDescriptor desc{};
  FloatTensors tensors{};  // float weights in TensorId order (see actor_spec.hpp)
  ObservationConfig obs_config{};
  Normalisation norm{};
  Provenance provenance{};
  const Observation* golden_input = nullptr;  // raw obs; null => a built-in fixed one
};

// Bytes a (current-version) file for `desc` occupies, or 0 if desc is invalid.
size_t weightFileSize(const ActorDescriptor& desc);

// Quantises (symmetric per-row int8) and writes the file into out[0, capacity).
// *written = required size in every case where desc is valid (so a call with
// capacity 0 asks for the size and returns kBufferTooSmall). Validates inputs: non-finite
// weights/normalisation -> kNonFiniteWeight, bad descriptor -> its status. The golden
// output is produced by parsing the bytes just written and running actorForwardInt8 on
// them, so it is exactly what the reader computes.
Status writeWeightFile(const WeightFileSource& src, uint8_t* out, size_t capacity, size_t* written);

// Recomputes and stores the CRC of a complete file in place (used by the writer; tests use
// it to build files that are corrupt in one field but correctly sealed).
Status sealWeightFile(uint8_t* data, size_t size);

struct WeightFileInfo {
  uint32_t format_version = 0;
  uint32_t total_size = 0;
  Provenance provenance{};
  Observation golden_input{};  // its history_length is the descriptor's H
  Action golden_output{};
};

// Validates every field of data[0, size) and fills *actor (views into `data`, which must
// outlive it) and *info (optional). Reads v3, v2 and v1 (docs/design.md#weight-file).
// Checks, in order: truncated header, magic, version,
// total_size vs size, CRC, descriptor, descriptor vs size, observation config,
// normalisation, provenance, golden input/output, then per tensor: biases, row scales,
// padding. The first defect found is returned. Does NOT run the golden self-test.
Status parseWeightFile(const uint8_t* data, size_t size, QuantisedActor* actor,
                       WeightFileInfo* info);

// Boot self-test: runs the int8 actor on the stored golden input and compares with the
// stored golden output (kGoldenTolerance). kGoldenMismatch on failure.
Status runGoldenSelfTest(const QuantisedActor& actor, const WeightFileInfo& info);

// parse + self-test: what the node calls. On any failure *actor is left invalid.
Status loadWeightFile(const uint8_t* data, size_t size, QuantisedActor* actor,
                      WeightFileInfo* info);

// CRC-32 (IEEE 802.3, as zlib's crc32()); `crc` chains calls (pass the previous result).
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace flight
