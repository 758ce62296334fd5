#pragma once
// Actor initialisation from an earlier run (algo.init_actor): every run writes its exported
// actor's float parameters to actor_params.bin next to actor.qw; a later run may start its
// actor (and actor target) from that file instead of a random initialisation, e.g. the N = 5
// pentagon from a from-scratch N = 1 hover actor (configs/train/pentagon_scratch.yaml).
//
// File layout (little-endian, this host): u32 magic "ACTP", u32 version, i32 kind (0 MLP,
// 1 GAT), i32 obs dim, i32 action history, i32 tanh hidden (0/1), i32 attn_dn, i32 dk, i32 dh,
// i32 hidden count, i32 widths[count], i32 uavs of the run that wrote it, u64 parameter
// count, float parameters[count] (ParamSet order).
#include <trainer/networks.hpp>

#include <cstdint>
#include <string>

namespace trainer {

/// The bytes of actor_params.bin for this actor, written by a run with `uavs` agents.
std::string serialiseActorParams(const Actor& actor, int uavs);

struct ActorInitInfo {
  int source_uavs = 0;
  bool neighbour_inputs_zeroed = false;
  std::uint64_t fnv1a = 0;  // of the file bytes (recorded in the manifest)
};

/// Loads `bytes` (serialiseActorParams) into `actor`, which must have the same architecture
/// (kind, observation dim, history, activation, widths, attention sizes): otherwise a one-line
/// std::runtime_error naming `what` and the first difference. When the source run had one
/// UAV and this one has more, the weights that carry neighbours into the actor (never
/// trained in the source) are set to zero: an MLP actor's first-layer weights on the
/// neighbour inputs, a GAT actor's attention values Wv (alone, z = 0 and h = tanh(bo)). The
/// new actor then flies each UAV exactly like the source actor until training changes it.
ActorInitInfo initActorFrom(const std::string& bytes, const std::string& what, int uavs,
                            Actor& actor);

}  // namespace trainer
