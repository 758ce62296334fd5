#pragma once
// Shared fixtures for flight/core tests: random actors with Xavier-scaled weights,
// realistic random observations, weight-file construction.
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "flight/core/actor.hpp"
#include "flight/core/actor_spec.hpp"
#include "flight/core/observation.hpp"
#include "flight/core/weight_file.hpp"

namespace flight::test {

inline ActorDescriptor gatDesc(uint32_t hidden, uint32_t dn = 3, uint32_t dk = 16,
                               uint32_t dh = 16) {
  ActorDescriptor d;
  d.variant = ActorVariant::kGat;
  d.neighbour_dim = dn;
  d.key_dim = dk;
  d.attn_dim = dh;
  d.hidden1 = hidden;
  d.hidden2 = hidden;
  return d;
}

// desc with an action history of `h` entries and the given hidden activation (L2F: 32, tanh).
inline ActorDescriptor withHistory(ActorDescriptor d, uint32_t h,
                                   HiddenActivation act = HiddenActivation::kTanh) {
  d.action_history = h;
  d.hidden_activation = act;
  return d;
}

inline ActorDescriptor mlpDesc(uint32_t hidden) {
  ActorDescriptor d;
  d.variant = ActorVariant::kMlp;
  d.neighbour_dim = kNeighbourDim;
  d.key_dim = 0;
  d.attn_dim = 0;
  d.hidden1 = hidden;
  d.hidden2 = hidden;
  return d;
}

// Float weights owned by the test; Xavier-uniform matrices, small uniform biases (what a
// freshly initialised or lightly trained network looks like).
struct RandomActor {
  ActorDescriptor desc;
  std::array<std::vector<float>, kTensorCount> storage;

  RandomActor(const ActorDescriptor& d, uint32_t seed, float gain = 1.0f) : desc(d) {
    std::mt19937 rng(seed);
    for (int i = 0; i < kTensorCount; ++i) {
      const TensorShape s = tensorShape(d, static_cast<TensorId>(i));
      storage[i].resize(static_cast<size_t>(s.size()));
      if (s.is_bias) {
        std::uniform_real_distribution<float> u(-0.1f, 0.1f);
        for (float& x : storage[i]) x = u(rng);
      } else if (s.size() > 0) {
        const float a = gain * std::sqrt(6.0f / static_cast<float>(s.rows + s.cols));
        std::uniform_real_distribution<float> u(-a, a);
        for (float& x : storage[i]) x = u(rng);
      }
    }
  }
  FloatTensors tensors() const {
    FloatTensors t;
    for (int i = 0; i < kTensorCount; ++i)
      t.t[i] = storage[i].empty() ? nullptr : storage[i].data();
    return t;
  }
  float& at(TensorId id, int k) { return storage[static_cast<int>(id)][static_cast<size_t>(k)]; }
};

// Normalisation roughly mapping flight ranges to unit scale.
inline Normalisation realisticNorm() {
  Normalisation n = identityNormalisation();
  for (int a = 0; a < 3; ++a) {
    n.self_scale[kObsPosition + a] = 1.0f / 1.5f;
    n.self_scale[kObsVelocity + a] = 1.0f / 0.8f;
    n.self_scale[kObsOmega + a] = 1.0f / 2.0f;
    n.self_scale[kObsGoal + a] = 1.0f / 0.5f;
    n.neighbour_scale[a] = 1.0f / 0.5f;
    n.neighbour_scale[3 + a] = 1.0f / 0.8f;
  }
  n.self_offset[kObsPosition + 2] = 1.0f;  // altitude around 1 m
  return n;
}

// Random raw observation from a random but physically plausible swarm snapshot; with
// history_length > 0 also a random action history (drawn after everything else, so the
// rest of the sample is the same as without).
inline Observation randomObservation(std::mt19937& rng, const ObservationConfig& cfg = {},
                                     int history_length = 0) {
  std::uniform_real_distribution<float> uxy(-2.5f, 2.5f), uz(0.3f, 2.0f), u1(-1.0f, 1.0f);
  std::normal_distribution<float> nv(0.0f, 0.5f), nw(0.0f, 1.5f), ntilt(0.0f, 0.15f);
  UavState s;
  s.pos_m = {uxy(rng), uxy(rng), uz(rng)};
  s.vel_m_s = {nv(rng), nv(rng), nv(rng)};
  const float yaw = 3.14159f * u1(rng);
  // yaw * small tilt, then normalised by the builder
  s.att_q = {std::cos(0.5f * yaw), ntilt(rng), ntilt(rng), std::sin(0.5f * yaw)};
  s.omega_rad_s = {nw(rng), nw(rng), nw(rng)};
  std::uniform_int_distribution<int> ncount(0, 6);
  const int n = ncount(rng);
  std::vector<NeighbourState> cand(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    cand[static_cast<size_t>(i)].id = i + 1;
    cand[static_cast<size_t>(i)].pos_m = {s.pos_m[0] + 1.2f * u1(rng), s.pos_m[1] + 1.2f * u1(rng),
                                          s.pos_m[2] + 0.5f * u1(rng)};
    cand[static_cast<size_t>(i)].vel_m_s = {nv(rng), nv(rng), nv(rng)};
  }
  const Vec3f slot{s.pos_m[0] + 1.5f * u1(rng), s.pos_m[1] + 1.5f * u1(rng), 1.0f};
  const Action prev{u1(rng), u1(rng), u1(rng), u1(rng)};
  ActionHistory hist;
  hist.reset(history_length);
  for (int t = 0; t < history_length; ++t) hist.push({u1(rng), u1(rng), u1(rng), u1(rng)});
  Observation o;
  (void)buildObservation(0, s, cand.data(), n, slot, prev, cfg, &o, &hist);
  return o;
}

// What makeWeightFile writes (the default observation config); `a` must outlive it.
inline WeightFileSource weightSource(const RandomActor& a,
                                     const Normalisation& norm = realisticNorm(),
                                     const Observation* golden = nullptr) {
  WeightFileSource src;
  src.desc = a.desc;
  src.tensors = a.tensors();
  src.norm = norm;
  src.provenance.config_hash = 0x1122334455667788ull;
  src.provenance.seed = 7;
  src.provenance.train_steps = 123456;
  const char algo[] = "PER-MADDPG-GAT";
  for (size_t i = 0; i < sizeof algo; ++i) src.provenance.algo[i] = algo[i];
  src.golden_input = golden;
  return src;
}

inline std::vector<uint8_t> makeWeightFile(const RandomActor& a,
                                           const Normalisation& norm = realisticNorm(),
                                           const Observation* golden = nullptr) {
  const WeightFileSource src = weightSource(a, norm, golden);
  size_t need = 0;
  (void)writeWeightFile(src, nullptr, 0, &need);
  std::vector<uint8_t> buf(need);
  size_t written = 0;
  if (writeWeightFile(src, buf.data(), buf.size(), &written) != Status::kOk) buf.clear();
  return buf;
}

}  // namespace flight::test
