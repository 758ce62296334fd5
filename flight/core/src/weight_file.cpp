#include "flight/core/weight_file.hpp"

#include <cmath>
#include <cstring>

#include "flight/core/observation.hpp"

namespace flight {

namespace {

// Field offsets (weight_file.hpp layout tables). v2 = v1 with the descriptor 8 bytes
// longer (action_history, hidden_activation) and the golden history (16 H bytes) between
// the golden output and the tensors; v3 = v2 with the observation config 8 bytes longer
// (goal_lead_s, state_input).
constexpr size_t kOffMagic = 0;
constexpr size_t kOffVersion = 4;
constexpr size_t kOffTotalSize = 8;
constexpr size_t kOffDescriptor = 12;
constexpr size_t kDescriptorSizeV1 = 36;
constexpr size_t kDescriptorSizeV2 = 44;
constexpr size_t kObsConfigSizeV1 = 8;
constexpr size_t kObsConfigSizeV3 = 16;
constexpr size_t kCrcSize = 4;

struct Layout {
  size_t obs_config, norm, provenance, golden_in, golden_out, golden_history, tensors;
};
constexpr Layout layoutFor(size_t descriptor_size, size_t obs_size, size_t history_floats) {
  return Layout{
      kOffDescriptor + descriptor_size,
      kOffDescriptor + descriptor_size + obs_size,
      kOffDescriptor + descriptor_size + obs_size + 248,
      kOffDescriptor + descriptor_size + obs_size + 248 + 64,
      kOffDescriptor + descriptor_size + obs_size + 248 + 64 + 188,
      kOffDescriptor + descriptor_size + obs_size + 248 + 64 + 188 + 16,
      kOffDescriptor + descriptor_size + obs_size + 248 + 64 + 188 + 16 + 4 * history_floats};
}
Layout layout(uint32_t version, const ActorDescriptor& d) {
  if (version == kWeightFormatVersionV1) return layoutFor(kDescriptorSizeV1, kObsConfigSizeV1, 0);
  const size_t h = static_cast<size_t>(historyInputDim(d));
  return layoutFor(kDescriptorSizeV2,
                   version == kWeightFormatVersionV2 ? kObsConfigSizeV1 : kObsConfigSizeV3, h);
}
constexpr Layout kV1 = layoutFor(kDescriptorSizeV1, kObsConfigSizeV1, 0);
constexpr Layout kV2 = layoutFor(kDescriptorSizeV2, kObsConfigSizeV1, 0);
constexpr Layout kV3 = layoutFor(kDescriptorSizeV2, kObsConfigSizeV3, 0);
static_assert(kV1.tensors == kWeightHeaderSizeV1, "v1 layout table and code disagree");
static_assert(kV2.tensors == kWeightHeaderSizeV2, "v2 layout table and code disagree");
static_assert(kV3.tensors == kWeightHeaderSize, "v3 layout table and code disagree");
static_assert(kV1.golden_in == 368 && kV1.golden_out == 556, "v1 offsets are frozen");
static_assert(kV1.provenance - kV1.norm == 4 * (2 * kSelfDim + 2 * kNeighbourDim), "norm");
static_assert(kV1.golden_in - kV1.provenance == 24 + kProvenanceAlgoLen, "provenance");
static_assert(kV1.golden_out - kV1.golden_in ==
                  4 * (kSelfDim + kMaxNeighbours * kNeighbourDim) + 4 + 4 * kMaxNeighbours,
              "golden input");
static_assert(kV1.golden_history - kV1.golden_out == 4 * kActionDim, "golden output");

// Explicit little-endian byte access: correct on any host endianness and alignment.
uint32_t getU32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
uint64_t getU64(const uint8_t* p) {
  return static_cast<uint64_t>(getU32(p)) | (static_cast<uint64_t>(getU32(p + 4)) << 32);
}
float getF32(const uint8_t* p) {
  const uint32_t bits = getU32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
void putU32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}
void putU64(uint8_t* p, uint64_t v) {
  putU32(p, static_cast<uint32_t>(v));
  putU32(p + 4, static_cast<uint32_t>(v >> 32));
}
void putF32(uint8_t* p, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  putU32(p, bits);
}

size_t pad4(size_t n) {
  return (n + 3u) & ~static_cast<size_t>(3u);
}

// Bytes tensor `s` occupies in the file.
size_t tensorBytes(const TensorShape& s) {
  if (s.size() == 0) return 0;
  if (s.is_bias) return 4u * static_cast<size_t>(s.rows);
  return 4u * static_cast<size_t>(s.rows) + pad4(static_cast<size_t>(s.size()));
}

// CRC-32 by nibbles (a 16-entry table, 64 bytes, instead of the byte-wise 1 KiB one): the
// file is checked once at boot, and the microcontroller's flash budget has the kilobyte
// better spent (docs/embedded.md). Entry i is i run through 4 steps of the reflected
// polynomial.
struct CrcTable {
  uint32_t v[16];
};
constexpr CrcTable makeCrcTable() {
  CrcTable t{};
  for (uint32_t i = 0; i < 16; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 4; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t.v[i] = c;
  }
  return t;
}
constexpr CrcTable kCrcTable = makeCrcTable();

void writeDescriptor(uint8_t* p, const ActorDescriptor& d) {
  putU32(p + 36, d.action_history);
  putU32(p + 40, static_cast<uint32_t>(d.hidden_activation));
  putU32(p + 0, static_cast<uint32_t>(d.variant));
  putU32(p + 4, d.self_dim);
  putU32(p + 8, d.neighbour_dim);
  putU32(p + 12, d.max_neighbours);
  putU32(p + 16, d.key_dim);
  putU32(p + 20, d.attn_dim);
  putU32(p + 24, d.hidden1);
  putU32(p + 28, d.hidden2);
  putU32(p + 32, d.action_dim);
}

// v1 has no history and ReLU hidden layers (what every v1 writer produced).
ActorDescriptor readDescriptor(const uint8_t* p, uint32_t version) {
  ActorDescriptor d;
  if (version == kWeightFormatVersionV1) {
    d.action_history = 0;
    d.hidden_activation = HiddenActivation::kRelu;
  } else {
    d.action_history = getU32(p + 36);
    d.hidden_activation = static_cast<HiddenActivation>(getU32(p + 40));
  }
  d.variant = static_cast<ActorVariant>(getU32(p + 0));
  d.self_dim = getU32(p + 4);
  d.neighbour_dim = getU32(p + 8);
  d.max_neighbours = getU32(p + 12);
  d.key_dim = getU32(p + 16);
  d.attn_dim = getU32(p + 20);
  d.hidden1 = getU32(p + 24);
  d.hidden2 = getU32(p + 28);
  d.action_dim = getU32(p + 32);
  return d;
}

void writeObservation(uint8_t* p, const Observation& o) {
  for (int e = 0; e < kSelfDim; ++e) putF32(p + 4 * e, o.self[e]);
  p += 4 * kSelfDim;
  for (int j = 0; j < kMaxNeighbours; ++j) {
    for (int e = 0; e < kNeighbourDim; ++e)
      putF32(p + 4 * (j * kNeighbourDim + e), o.neighbours[j][e]);
  }
  p += 4 * kMaxNeighbours * kNeighbourDim;
  putU32(p, static_cast<uint32_t>(o.neighbour_count));
  p += 4;
  for (int j = 0; j < kMaxNeighbours; ++j)
    putU32(p + 4 * j, static_cast<uint32_t>(o.neighbour_ids[j]));
}

Observation readObservation(const uint8_t* p) {
  Observation o;
  for (int e = 0; e < kSelfDim; ++e) o.self[e] = getF32(p + 4 * e);
  p += 4 * kSelfDim;
  for (int j = 0; j < kMaxNeighbours; ++j) {
    for (int e = 0; e < kNeighbourDim; ++e)
      o.neighbours[j][e] = getF32(p + 4 * (j * kNeighbourDim + e));
  }
  p += 4 * kMaxNeighbours * kNeighbourDim;
  o.neighbour_count = static_cast<int>(getU32(p));
  p += 4;
  for (int j = 0; j < kMaxNeighbours; ++j)
    o.neighbour_ids[j] = static_cast<int32_t>(getU32(p + 4 * j));
  return o;
}

// A fixed, plausible golden input: hovering slightly tilted, two neighbours in range, and
// (H > 0) a history of small commands that differ per entry and rotor, so that a reader
// which drops, reorders or mis-offsets the history fails the self-test.
Observation builtinGoldenInput(const ObservationConfig& cfg, int history_length) {
  UavState self;
  self.pos_m = {0.1f, -0.2f, 0.9f};
  self.vel_m_s = {0.05f, 0.02f, -0.03f};
  self.att_q = {0.998f, 0.03f, -0.02f, 0.05f};
  self.omega_rad_s = {0.1f, -0.2f, 0.05f};
  NeighbourState n[2];
  n[0].id = 1;
  n[0].pos_m = {0.35f, -0.1f, 1.0f};
  n[0].vel_m_s = {0.0f, 0.1f, 0.0f};
  n[1].id = 2;
  n[1].pos_m = {-0.15f, 0.1f, 0.95f};
  n[1].vel_m_s = {-0.05f, 0.0f, 0.02f};
  const Vec3f slot{0.3f, 0.0f, 1.0f};
  Action prev{0.05f, -0.02f, 0.03f, 0.0f};
  ActionHistory hist;
  hist.reset(history_length);
  for (int t = history_length - 1; t >= 0; --t) {  // oldest first: entry t is pushed first
    Action u;
    for (int k = 0; k < kActionDim; ++k) {
      u[k] = 0.3f * static_cast<float>(((t * 7 + k * 3) % 11) - 5) / 5.0f;  // |u| <= 0.3
    }
    if (t == 0) u = prev;
    hist.push(u);
  }
  ObservationConfig c = cfg;
  if (c.comm_radius_m < 0.6f) c.comm_radius_m = 0.6f;  // keep both neighbours in view
  Observation o;
  (void)buildObservation(0, self, n, 2, slot, prev, c, &o, &hist);
  return o;
}

// History entries in [-1, 1] (what ActionHistory stores), the first `floats` only.
bool historyInRange(const Observation& o, int floats) {
  for (int i = 0; i < floats; ++i) {
    const float v = o.history[i];
    if (!(v >= -1.0f && v <= 1.0f)) return false;
  }
  return true;
}

bool finiteObs(const Observation& o) {
  for (float x : o.self) {
    if (!std::isfinite(x)) return false;
  }
  for (const auto& row : o.neighbours) {
    for (float x : row) {
      if (!std::isfinite(x)) return false;
    }
  }
  return o.neighbour_count >= 0 && o.neighbour_count <= kMaxNeighbours;
}

bool finiteNorm(const Normalisation& n) {
  for (int e = 0; e < kSelfDim; ++e) {
    if (!std::isfinite(n.self_offset[e]) || !std::isfinite(n.self_scale[e])) return false;
  }
  for (int e = 0; e < kNeighbourDim; ++e) {
    if (!std::isfinite(n.neighbour_offset[e]) || !std::isfinite(n.neighbour_scale[e])) return false;
  }
  return true;
}

// Destination arrays in QuantisedActor for tensor id (scale array or bias array).
QuantLinear* layerFor(QuantisedActor* a, TensorId id) {
  switch (id) {
    case TensorId::kWq:
      return &a->wq;
    case TensorId::kWk:
      return &a->wk;
    case TensorId::kWv:
      return &a->wv;
    case TensorId::kWo:
      return &a->wo;
    case TensorId::kW1:
      return &a->w1;
    case TensorId::kW2:
      return &a->w2;
    case TensorId::kW3:
      return &a->w3;
    default:
      return nullptr;
  }
}
float* scaleArrayFor(QuantisedActor* a, TensorId id) {
  switch (id) {
    case TensorId::kWq:
      return a->wq_scale.data();
    case TensorId::kWk:
      return a->wk_scale.data();
    case TensorId::kWv:
      return a->wv_scale.data();
    case TensorId::kWo:
      return a->wo_scale.data();
    case TensorId::kW1:
      return a->w1_scale.data();
    case TensorId::kW2:
      return a->w2_scale.data();
    case TensorId::kW3:
      return a->w3_scale.data();
    default:
      return nullptr;
  }
}
float* biasArrayFor(QuantisedActor* a, TensorId id) {
  switch (id) {
    case TensorId::kBo:
      return a->bo.data();
    case TensorId::kB1:
      return a->b1.data();
    case TensorId::kB2:
      return a->b2.data();
    case TensorId::kB3:
      return a->b3.data();
    default:
      return nullptr;
  }
}

}  // namespace

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  uint32_t c = crc ^ 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) {
    c ^= data[i];
    c = kCrcTable.v[c & 0xFu] ^ (c >> 4);
    c = kCrcTable.v[c & 0xFu] ^ (c >> 4);
  }
  return c ^ 0xFFFFFFFFu;
}

namespace {

size_t fileSizeFor(const ActorDescriptor& desc, uint32_t version) {
  if (validateDescriptor(desc) != Status::kOk) return 0;
  size_t n = layout(version, desc).tensors;
  for (int i = 0; i < kTensorCount; ++i)
    n += tensorBytes(tensorShape(desc, static_cast<TensorId>(i)));
  return n + kCrcSize;
}

}  // namespace

size_t weightFileSize(const ActorDescriptor& desc) {
  return fileSizeFor(desc, kWeightFormatVersion);
}

Status sealWeightFile(uint8_t* data, size_t size) {
  if (data == nullptr || size < kWeightHeaderSizeV1 + kCrcSize) return Status::kInvalidArgument;
  putU32(data + size - kCrcSize, crc32(data, size - kCrcSize));
  return Status::kOk;
}

Status writeWeightFile(const WeightFileSource& src, uint8_t* out, size_t capacity,
                       size_t* written) {
  const Status ds = validateDescriptor(src.desc);
  if (ds != Status::kOk) return ds;
  const size_t size = weightFileSize(src.desc);
  if (written != nullptr) *written = size;
  if (out == nullptr || capacity < size) return Status::kBufferTooSmall;
  if (!validObservationConfig(src.obs_config)) return Status::kBadObservationConfig;
  if (!finiteNorm(src.norm)) return Status::kNonFiniteWeight;
  bool nul = false;
  for (char c : src.provenance.algo) nul = nul || c == '\0';
  if (!nul) return Status::kBadProvenance;
  for (int i = 0; i < kTensorCount; ++i) {
    const TensorShape s = tensorShape(src.desc, static_cast<TensorId>(i));
    if (s.size() == 0) continue;
    if (src.tensors.t[i] == nullptr) return Status::kInvalidArgument;
    for (int k = 0; k < s.size(); ++k) {
      if (!std::isfinite(src.tensors.t[i][k])) return Status::kNonFiniteWeight;
    }
  }
  const int hist_floats = historyInputDim(src.desc);
  const Observation golden =
      src.golden_input != nullptr
          ? *src.golden_input
          : builtinGoldenInput(src.obs_config, static_cast<int>(src.desc.action_history));
  if (!finiteObs(golden) || !historyInRange(golden, hist_floats)) return Status::kBadGoldenInput;
  const Layout L = layout(kWeightFormatVersion, src.desc);

  std::memset(out, 0, size);
  for (size_t i = 0; i < 4; ++i) out[kOffMagic + i] = kWeightMagic[i];
  putU32(out + kOffVersion, kWeightFormatVersion);
  putU32(out + kOffTotalSize, static_cast<uint32_t>(size));
  writeDescriptor(out + kOffDescriptor, src.desc);
  putF32(out + L.obs_config, src.obs_config.comm_radius_m);
  putF32(out + L.obs_config + 4, src.obs_config.goal_clip_m);
  putF32(out + L.obs_config + 8, src.obs_config.goal_lead_s);
  putU32(out + L.obs_config + 12, static_cast<uint32_t>(src.obs_config.state_input));
  uint8_t* p = out + L.norm;
  for (int e = 0; e < kSelfDim; ++e) putF32(p + 4 * e, src.norm.self_offset[e]);
  p += 4 * kSelfDim;
  for (int e = 0; e < kSelfDim; ++e) putF32(p + 4 * e, src.norm.self_scale[e]);
  p += 4 * kSelfDim;
  for (int e = 0; e < kNeighbourDim; ++e) putF32(p + 4 * e, src.norm.neighbour_offset[e]);
  p += 4 * kNeighbourDim;
  for (int e = 0; e < kNeighbourDim; ++e) putF32(p + 4 * e, src.norm.neighbour_scale[e]);
  putU64(out + L.provenance, src.provenance.config_hash);
  putU64(out + L.provenance + 8, src.provenance.seed);
  putU64(out + L.provenance + 16, src.provenance.train_steps);
  std::memcpy(out + L.provenance + 24, src.provenance.algo.data(), kProvenanceAlgoLen);
  writeObservation(out + L.golden_in, golden);
  for (int i = 0; i < hist_floats; ++i) putF32(out + L.golden_history + 4 * i, golden.history[i]);

  p = out + L.tensors;
  for (int i = 0; i < kTensorCount; ++i) {
    const TensorShape s = tensorShape(src.desc, static_cast<TensorId>(i));
    if (s.size() == 0) continue;
    const float* t = src.tensors.t[i];
    if (s.is_bias) {
      for (int r = 0; r < s.rows; ++r) putF32(p + 4 * r, t[r]);
      p += 4 * static_cast<size_t>(s.rows);
      continue;
    }
    uint8_t* q = p + 4 * static_cast<size_t>(s.rows);
    for (int r = 0; r < s.rows; ++r) {
      float max_abs = 0.0f;
      for (int c = 0; c < s.cols; ++c) {
        const float a = std::fabs(t[r * s.cols + c]);
        max_abs = a > max_abs ? a : max_abs;
      }
      // An all-zero row still gets a positive scale: the reader rejects scale <= 0.
      const float scale = max_abs > 0.0f ? max_abs / 127.0f : 1.0f;
      putF32(p + 4 * r, scale);
      for (int c = 0; c < s.cols; ++c) {
        const float v = t[r * s.cols + c] / scale;
        int iv = static_cast<int>(v + (v >= 0.0f ? 0.5f : -0.5f));
        iv = iv > 127 ? 127 : (iv < -127 ? -127 : iv);
        q[r * s.cols + c] = static_cast<uint8_t>(static_cast<int8_t>(iv));
      }
    }
    p += tensorBytes(s);
  }
  (void)sealWeightFile(out, size);

  // Golden output = what the reader's int8 path computes on these very bytes (the golden
  // input included, as the reader sees it).
  QuantisedActor actor;
  WeightFileInfo info;
  const Status ps = parseWeightFile(out, size, &actor, &info);
  if (ps != Status::kOk) return ps;
  Action u{};
  const Status fs = actorForwardInt8(actor, info.golden_input, &u);
  if (fs != Status::kOk) return fs;
  for (int k = 0; k < kActionDim; ++k) putF32(out + L.golden_out + 4 * k, u[k]);
  return sealWeightFile(out, size);
}

Status parseWeightFile(const uint8_t* data, size_t size, QuantisedActor* actor,
                       WeightFileInfo* info) {
  if (actor == nullptr) return Status::kInvalidArgument;
  actor->valid = false;
  if (data == nullptr) return Status::kInvalidArgument;
  if (size < kWeightHeaderSizeV1 + kCrcSize) return Status::kTruncated;
  for (size_t i = 0; i < 4; ++i) {
    if (data[kOffMagic + i] != kWeightMagic[i]) return Status::kBadMagic;
  }
  // v2 (absolute input, 0.3 s lead) and v1 (also no history, ReLU) still load:
  // docs/design.md#weight-file.
  const uint32_t version = getU32(data + kOffVersion);
  if (version < kWeightFormatVersionV1 || version > kWeightFormatVersion) {
    return Status::kBadVersion;
  }
  const size_t header = layout(version, ActorDescriptor{}).tensors;  // H = 0: the fixed part
  if (size < header + kCrcSize) return Status::kTruncated;
  const uint32_t total = getU32(data + kOffTotalSize);
  if (total > size) return Status::kTruncated;
  if (total != size || total < header + kCrcSize) return Status::kSizeMismatch;
  if (crc32(data, size - kCrcSize) != getU32(data + size - kCrcSize)) return Status::kCrcMismatch;

  const ActorDescriptor desc = readDescriptor(data + kOffDescriptor, version);
  const Status ds = validateDescriptor(desc);
  if (ds != Status::kOk) return ds;
  if (fileSizeFor(desc, version) != size) return Status::kSizeMismatch;
  const Layout L = layout(version, desc);

  QuantisedActor& a = *actor;
  a.desc = desc;
  a.obs_config.comm_radius_m = getF32(data + L.obs_config);
  a.obs_config.goal_clip_m = getF32(data + L.obs_config + 4);
  a.obs_config.goal_lead_s = kLegacyGoalLead_s;  // v1/v2: the lead they were flown with
  a.obs_config.state_input = StateInput::kAbsolute;
  if (version >= kWeightFormatVersionV3) {
    a.obs_config.goal_lead_s = getF32(data + L.obs_config + 8);
    a.obs_config.state_input = static_cast<StateInput>(getU32(data + L.obs_config + 12));
  }
  if (!validObservationConfig(a.obs_config)) return Status::kBadObservationConfig;
  const uint8_t* p = data + L.norm;
  for (int e = 0; e < kSelfDim; ++e) a.norm.self_offset[e] = getF32(p + 4 * e);
  p += 4 * kSelfDim;
  for (int e = 0; e < kSelfDim; ++e) a.norm.self_scale[e] = getF32(p + 4 * e);
  p += 4 * kSelfDim;
  for (int e = 0; e < kNeighbourDim; ++e) a.norm.neighbour_offset[e] = getF32(p + 4 * e);
  p += 4 * kNeighbourDim;
  for (int e = 0; e < kNeighbourDim; ++e) a.norm.neighbour_scale[e] = getF32(p + 4 * e);
  if (!finiteNorm(a.norm)) return Status::kNonFiniteWeight;

  WeightFileInfo local;
  WeightFileInfo& inf = info != nullptr ? *info : local;
  inf.format_version = version;
  inf.total_size = total;
  inf.provenance.config_hash = getU64(data + L.provenance);
  inf.provenance.seed = getU64(data + L.provenance + 8);
  inf.provenance.train_steps = getU64(data + L.provenance + 16);
  std::memcpy(inf.provenance.algo.data(), data + L.provenance + 24, kProvenanceAlgoLen);
  bool nul = false;
  for (char c : inf.provenance.algo) nul = nul || c == '\0';
  if (!nul) return Status::kBadProvenance;
  inf.golden_input = readObservation(data + L.golden_in);
  const int hist_floats = historyInputDim(desc);
  for (int i = 0; i < hist_floats; ++i) {
    inf.golden_input.history[i] = getF32(data + L.golden_history + 4 * i);
  }
  inf.golden_input.history_length = static_cast<int>(desc.action_history);
  for (int k = 0; k < kActionDim; ++k) inf.golden_output[k] = getF32(data + L.golden_out + 4 * k);
  if (!finiteObs(inf.golden_input) || !historyInRange(inf.golden_input, hist_floats)) {
    return Status::kBadGoldenInput;
  }
  for (float u : inf.golden_output) {
    if (!std::isfinite(u) || u < -1.0f || u > 1.0f) return Status::kBadGoldenInput;
  }

  p = data + L.tensors;
  for (int i = 0; i < kTensorCount; ++i) {
    const TensorId id = static_cast<TensorId>(i);
    const TensorShape s = tensorShape(desc, id);
    if (s.size() == 0) {
      if (QuantLinear* l = layerFor(&a, id)) *l = QuantLinear{};
      continue;
    }
    if (s.is_bias) {
      float* b = biasArrayFor(&a, id);
      if (b == nullptr) return Status::kInvalidArgument;  // unreachable: shape table
      for (int r = 0; r < s.rows; ++r) {
        b[r] = getF32(p + 4 * r);
        if (!std::isfinite(b[r])) return Status::kNonFiniteWeight;
      }
      p += 4 * static_cast<size_t>(s.rows);
      continue;
    }
    float* sc = scaleArrayFor(&a, id);
    QuantLinear* l = layerFor(&a, id);
    if (sc == nullptr || l == nullptr) return Status::kInvalidArgument;  // unreachable
    for (int r = 0; r < s.rows; ++r) {
      sc[r] = getF32(p + 4 * r);
      if (!std::isfinite(sc[r]) || !(sc[r] > 0.0f)) return Status::kBadScale;
    }
    const uint8_t* q = p + 4 * static_cast<size_t>(s.rows);
    const size_t n = static_cast<size_t>(s.size());
    for (size_t k = n; k < pad4(n); ++k) {
      if (q[k] != 0) return Status::kBadPadding;
    }
    l->w = reinterpret_cast<const int8_t*>(q);  // char-type aliasing: well defined
    l->rows = s.rows;
    l->cols = s.cols;
    p += tensorBytes(s);
  }
  a.rebind();
  a.valid = true;
  return Status::kOk;
}

Status runGoldenSelfTest(const QuantisedActor& actor, const WeightFileInfo& info) {
  Action u{};
  const Status s = actorForwardInt8(actor, info.golden_input, &u);
  if (s != Status::kOk) return s;
  for (int k = 0; k < kActionDim; ++k) {
    // Written so that NaN fails too.
    if (!(std::fabs(u[k] - info.golden_output[k]) <= kGoldenTolerance)) {
      return Status::kGoldenMismatch;
    }
  }
  return Status::kOk;
}

Status loadWeightFile(const uint8_t* data, size_t size, QuantisedActor* actor,
                      WeightFileInfo* info) {
  WeightFileInfo local;
  WeightFileInfo* inf = info != nullptr ? info : &local;
  Status s = parseWeightFile(data, size, actor, inf);
  if (s != Status::kOk) return s;
  s = runGoldenSelfTest(*actor, *inf);
  if (s != Status::kOk) actor->valid = false;
  return s;
}

}  // namespace flight
