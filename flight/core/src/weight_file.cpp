#include "flight/core/weight_file.hpp"

#include <cmath>
#include <cstring>

#include "flight/core/observation.hpp"

namespace flight {

namespace {

// Field offsets (weight_file.hpp layout table).
constexpr size_t kOffMagic = 0;
constexpr size_t kOffVersion = 4;
constexpr size_t kOffTotalSize = 8;
constexpr size_t kOffDescriptor = 12;
constexpr size_t kOffObsConfig = 48;
constexpr size_t kOffNorm = 56;
constexpr size_t kOffProvenance = 304;
constexpr size_t kOffGoldenIn = 368;
constexpr size_t kOffGoldenOut = 556;
constexpr size_t kOffTensors = 572;
constexpr size_t kCrcSize = 4;
static_assert(kOffTensors == kWeightHeaderSize, "layout table and code disagree");
static_assert(kOffNorm + 4 * (2 * kSelfDim + 2 * kNeighbourDim) == kOffProvenance, "norm");
static_assert(kOffProvenance + 24 + kProvenanceAlgoLen == kOffGoldenIn, "provenance");
static_assert(kOffGoldenIn + 4 * (kSelfDim + kMaxNeighbors * kNeighbourDim) + 4 +
                      4 * kMaxNeighbors == kOffGoldenOut, "golden input");
static_assert(kOffGoldenOut + 4 * kActionDim == kOffTensors, "golden output");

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

size_t pad4(size_t n) { return (n + 3u) & ~static_cast<size_t>(3u); }

// Bytes tensor `s` occupies in the file.
size_t tensorBytes(const TensorShape& s) {
  if (s.size() == 0) return 0;
  if (s.is_bias) return 4u * static_cast<size_t>(s.rows);
  return 4u * static_cast<size_t>(s.rows) + pad4(static_cast<size_t>(s.size()));
}

struct CrcTable {
  uint32_t v[256];
};
constexpr CrcTable makeCrcTable() {
  CrcTable t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t.v[i] = c;
  }
  return t;
}
constexpr CrcTable kCrcTable = makeCrcTable();

void writeDescriptor(uint8_t* p, const ActorDescriptor& d) {
  putU32(p + 0, static_cast<uint32_t>(d.variant));
  putU32(p + 4, d.self_dim);
  putU32(p + 8, d.neighbour_dim);
  putU32(p + 12, d.max_neighbors);
  putU32(p + 16, d.key_dim);
  putU32(p + 20, d.attn_dim);
  putU32(p + 24, d.hidden1);
  putU32(p + 28, d.hidden2);
  putU32(p + 32, d.action_dim);
}

ActorDescriptor readDescriptor(const uint8_t* p) {
  ActorDescriptor d;
  d.variant = static_cast<ActorVariant>(getU32(p + 0));
  d.self_dim = getU32(p + 4);
  d.neighbour_dim = getU32(p + 8);
  d.max_neighbors = getU32(p + 12);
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
  for (int j = 0; j < kMaxNeighbors; ++j) {
    for (int e = 0; e < kNeighbourDim; ++e) putF32(p + 4 * (j * kNeighbourDim + e), o.neighbours[j][e]);
  }
  p += 4 * kMaxNeighbors * kNeighbourDim;
  putU32(p, static_cast<uint32_t>(o.neighbour_count));
  p += 4;
  for (int j = 0; j < kMaxNeighbors; ++j) putU32(p + 4 * j, static_cast<uint32_t>(o.neighbour_ids[j]));
}

Observation readObservation(const uint8_t* p) {
  Observation o;
  for (int e = 0; e < kSelfDim; ++e) o.self[e] = getF32(p + 4 * e);
  p += 4 * kSelfDim;
  for (int j = 0; j < kMaxNeighbors; ++j) {
    for (int e = 0; e < kNeighbourDim; ++e) o.neighbours[j][e] = getF32(p + 4 * (j * kNeighbourDim + e));
  }
  p += 4 * kMaxNeighbors * kNeighbourDim;
  o.neighbour_count = static_cast<int>(getU32(p));
  p += 4;
  for (int j = 0; j < kMaxNeighbors; ++j) o.neighbour_ids[j] = static_cast<int32_t>(getU32(p + 4 * j));
  return o;
}

// A fixed, plausible golden input: hovering slightly tilted, two neighbours in range.
Observation builtinGoldenInput(const ObservationConfig& cfg) {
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
  const Action prev{0.05f, -0.02f, 0.03f, 0.0f};
  ObservationConfig c = cfg;
  if (c.comm_radius_m < 0.6f) c.comm_radius_m = 0.6f;  // keep both neighbours in view
  Observation o;
  (void)buildObservation(0, self, n, 2, slot, prev, c, &o);
  return o;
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
  return o.neighbour_count >= 0 && o.neighbour_count <= kMaxNeighbors;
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

// Destination arrays in QuantizedActor for tensor id (scale array or bias array).
QuantLinear* layerFor(QuantizedActor* a, TensorId id) {
  switch (id) {
    case TensorId::kWq: return &a->wq;
    case TensorId::kWk: return &a->wk;
    case TensorId::kWv: return &a->wv;
    case TensorId::kWo: return &a->wo;
    case TensorId::kW1: return &a->w1;
    case TensorId::kW2: return &a->w2;
    case TensorId::kW3: return &a->w3;
    default: return nullptr;
  }
}
float* scaleArrayFor(QuantizedActor* a, TensorId id) {
  switch (id) {
    case TensorId::kWq: return a->wq_scale.data();
    case TensorId::kWk: return a->wk_scale.data();
    case TensorId::kWv: return a->wv_scale.data();
    case TensorId::kWo: return a->wo_scale.data();
    case TensorId::kW1: return a->w1_scale.data();
    case TensorId::kW2: return a->w2_scale.data();
    case TensorId::kW3: return a->w3_scale.data();
    default: return nullptr;
  }
}
float* biasArrayFor(QuantizedActor* a, TensorId id) {
  switch (id) {
    case TensorId::kBo: return a->bo.data();
    case TensorId::kB1: return a->b1.data();
    case TensorId::kB2: return a->b2.data();
    case TensorId::kB3: return a->b3.data();
    default: return nullptr;
  }
}

}  // namespace

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  uint32_t c = crc ^ 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = kCrcTable.v[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

size_t weightFileSize(const ActorDescriptor& desc) {
  if (validateDescriptor(desc) != Status::kOk) return 0;
  size_t n = kWeightHeaderSize;
  for (int i = 0; i < kTensorCount; ++i) n += tensorBytes(tensorShape(desc, static_cast<TensorId>(i)));
  return n + kCrcSize;
}

Status sealWeightFile(uint8_t* data, size_t size) {
  if (data == nullptr || size < kWeightHeaderSize + kCrcSize) return Status::kInvalidArgument;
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
  if (!(src.obs_config.comm_radius_m > 0.0f) || !std::isfinite(src.obs_config.comm_radius_m) ||
      !(src.obs_config.goal_clip_m > 0.0f) || !std::isfinite(src.obs_config.goal_clip_m)) {
    return Status::kBadObservationConfig;
  }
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
  const Observation golden =
      src.golden_input != nullptr ? *src.golden_input : builtinGoldenInput(src.obs_config);
  if (!finiteObs(golden)) return Status::kBadGoldenInput;

  std::memset(out, 0, size);
  for (size_t i = 0; i < 4; ++i) out[kOffMagic + i] = kWeightMagic[i];
  putU32(out + kOffVersion, kWeightFormatVersion);
  putU32(out + kOffTotalSize, static_cast<uint32_t>(size));
  writeDescriptor(out + kOffDescriptor, src.desc);
  putF32(out + kOffObsConfig, src.obs_config.comm_radius_m);
  putF32(out + kOffObsConfig + 4, src.obs_config.goal_clip_m);
  uint8_t* p = out + kOffNorm;
  for (int e = 0; e < kSelfDim; ++e) putF32(p + 4 * e, src.norm.self_offset[e]);
  p += 4 * kSelfDim;
  for (int e = 0; e < kSelfDim; ++e) putF32(p + 4 * e, src.norm.self_scale[e]);
  p += 4 * kSelfDim;
  for (int e = 0; e < kNeighbourDim; ++e) putF32(p + 4 * e, src.norm.neighbour_offset[e]);
  p += 4 * kNeighbourDim;
  for (int e = 0; e < kNeighbourDim; ++e) putF32(p + 4 * e, src.norm.neighbour_scale[e]);
  putU64(out + kOffProvenance, src.provenance.config_hash);
  putU64(out + kOffProvenance + 8, src.provenance.seed);
  putU64(out + kOffProvenance + 16, src.provenance.train_steps);
  std::memcpy(out + kOffProvenance + 24, src.provenance.algo.data(), kProvenanceAlgoLen);
  writeObservation(out + kOffGoldenIn, golden);

  p = out + kOffTensors;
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

  // Golden output = what the reader's int8 path computes on these very bytes.
  QuantizedActor actor;
  const Status ps = parseWeightFile(out, size, &actor, nullptr);
  if (ps != Status::kOk) return ps;
  Action u{};
  const Status fs = actorForwardInt8(actor, golden, &u);
  if (fs != Status::kOk) return fs;
  for (int k = 0; k < kActionDim; ++k) putF32(out + kOffGoldenOut + 4 * k, u[k]);
  return sealWeightFile(out, size);
}

Status parseWeightFile(const uint8_t* data, size_t size, QuantizedActor* actor,
                       WeightFileInfo* info) {
  if (actor == nullptr) return Status::kInvalidArgument;
  actor->valid = false;
  if (data == nullptr) return Status::kInvalidArgument;
  if (size < kWeightHeaderSize + kCrcSize) return Status::kTruncated;
  for (size_t i = 0; i < 4; ++i) {
    if (data[kOffMagic + i] != kWeightMagic[i]) return Status::kBadMagic;
  }
  const uint32_t version = getU32(data + kOffVersion);
  if (version != kWeightFormatVersion) return Status::kBadVersion;
  const uint32_t total = getU32(data + kOffTotalSize);
  if (total > size) return Status::kTruncated;
  if (total != size || total < kWeightHeaderSize + kCrcSize) return Status::kSizeMismatch;
  if (crc32(data, size - kCrcSize) != getU32(data + size - kCrcSize)) return Status::kCrcMismatch;

  const ActorDescriptor desc = readDescriptor(data + kOffDescriptor);
  const Status ds = validateDescriptor(desc);
  if (ds != Status::kOk) return ds;
  if (weightFileSize(desc) != size) return Status::kSizeMismatch;

  QuantizedActor& a = *actor;
  a.desc = desc;
  a.obs_config.comm_radius_m = getF32(data + kOffObsConfig);
  a.obs_config.goal_clip_m = getF32(data + kOffObsConfig + 4);
  if (!(a.obs_config.comm_radius_m > 0.0f) || !std::isfinite(a.obs_config.comm_radius_m) ||
      !(a.obs_config.goal_clip_m > 0.0f) || !std::isfinite(a.obs_config.goal_clip_m)) {
    return Status::kBadObservationConfig;
  }
  const uint8_t* p = data + kOffNorm;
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
  inf.provenance.config_hash = getU64(data + kOffProvenance);
  inf.provenance.seed = getU64(data + kOffProvenance + 8);
  inf.provenance.train_steps = getU64(data + kOffProvenance + 16);
  std::memcpy(inf.provenance.algo.data(), data + kOffProvenance + 24, kProvenanceAlgoLen);
  bool nul = false;
  for (char c : inf.provenance.algo) nul = nul || c == '\0';
  if (!nul) return Status::kBadProvenance;
  inf.golden_input = readObservation(data + kOffGoldenIn);
  for (int k = 0; k < kActionDim; ++k) inf.golden_output[k] = getF32(data + kOffGoldenOut + 4 * k);
  if (!finiteObs(inf.golden_input)) return Status::kBadGoldenInput;
  for (float u : inf.golden_output) {
    if (!std::isfinite(u) || u < -1.0f || u > 1.0f) return Status::kBadGoldenInput;
  }

  p = data + kOffTensors;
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

Status runGoldenSelfTest(const QuantizedActor& actor, const WeightFileInfo& info) {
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

Status loadWeightFile(const uint8_t* data, size_t size, QuantizedActor* actor,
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
