#pragma once
// Formation geometry: the virtual structure (paper "Formation planning"). Slots are
// absolute world positions around a centre (the swarm centre or the mission target).
#include <array>
#include <cstdint>

#include "flight/core/status.hpp"
#include "flight/core/types.hpp"

namespace flight {

enum class FormationShape : uint8_t {
  kPolygon = 0,  // regular N-gon of circumradius R (N=1: centre; N=2: two points 2R apart)
  kLine = 1,     // along the heading axis' normal, spacing = size_m, centred
  kV = 2,        // apex ahead, two arms trailing at +-45 deg, spacing = size_m, centroid at centre
  kGrid = 3,     // ceil(sqrt(N)) columns, spacing = size_m, centred
  kLayers = 4,   // layer_count regular polygons stacked layer_spacing_m apart in altitude,
                 // vertices above each other, all slots on the sphere of radius size_m
};

constexpr float kDefaultLayerSpacing_m = 0.25f;
constexpr int kDefaultLayerCount = 2;
constexpr int kMaxLayerCount = 8;

struct FormationSpec {
  FormationShape shape = FormationShape::kPolygon;
  float size_m = 0.3f;       // polygon: circumradius R; others: spacing between neighbours
  float heading_rad = 0.0f;  // rotation of the whole shape about world z
  // kLayers only: altitude between neighbouring layers, and how many there are. Layer j of L
  // sits at h_j = (j - (L - 1) / 2) * spacing above the centre; its polygon has circumradius
  // sqrt(size_m^2 - h_j^2), so every slot is size_m from the centre and the paper's E is 0
  // in formation. Needs size_m > (L - 1) / 2 * spacing.
  float layer_spacing_m = kDefaultLayerSpacing_m;
  int layer_count = kDefaultLayerCount;
};

using SlotArray = std::array<Vec3f, kMaxAgents>;

// Writes n slots (slot k for k < n) around `centre_m`, all at the centre's altitude except
// for kLayers (layer by layer, the lowest first; layer j holds n / L slots, one more for
// j < n % L).
// Slot order is deterministic (counter-clockwise from the heading for polygons), so every
// UAV computes the same list. kInvalidArgument for n outside [1, kMaxAgents] or a
// non-finite / non-positive size, or kLayers with a layer count outside [1, kMaxLayerCount],
// a non-positive spacing or size_m <= (L - 1) / 2 * spacing; kNonFiniteInput for a non-finite
// centre.
Status formationSlots(const FormationSpec& spec, int n, const Vec3f& centre_m, SlotArray* slots);

// Radius to use in the swarm error for this shape and count: R for polygons and layers with
// N >= 2, 0 for N = 1 (a single slot sits at the centre).
float formationRadius(const FormationSpec& spec, int n);

// Swarm error E = (1/N) sum_i | ||p_i - c|| - R |, c = (1/N) sum_j p_j (paper Eq. 10;
// docs/design.md#metrics-keys). Returns 0 for n <= 0. The one definition of E: the trainer
// calls the float one, the host tools (the metrics, swarm_ground) the double one, which
// is the same code (formation.cpp) in the precision the tools compute in (frames.hpp).
// No onboard code calls the double one (the firmware's --gc-sections drops it).
float swarmError(const Vec3f* pos_m, int n, float radius_m);
double swarmError(const std::array<double, 3>* pos_m, int n, double radius_m);

// Settle threshold [m]: a swarm whose E stays below this is "in formation" (the metrics'
// settle_step and recovery_steps, the trainer's settled episodes; docs/design.md#metrics-keys).
constexpr double kSettleThreshold_m = 0.05;

}  // namespace flight
