#include "flight/core/formation.hpp"

#include <cmath>

#include "flight/core/safety.hpp"

namespace flight {

namespace {
constexpr float kPi = 3.14159265358979f;
}

Status formationSlots(const FormationSpec& spec, int n, const Vec3f& centre_m, SlotArray* slots) {
  if (slots == nullptr || n < 1 || n > kMaxAgents || !isFinite(spec.size_m) ||
      !(spec.size_m > 0.0f) || !isFinite(spec.heading_rad)) {
    return Status::kInvalidArgument;
  }
  if (spec.shape == FormationShape::kLayers &&
      (spec.layer_count < 1 || spec.layer_count > kMaxLayerCount ||
       !isFinite(spec.layer_spacing_m) || !(spec.layer_spacing_m > 0.0f) ||
       !(spec.size_m > 0.5f * static_cast<float>(spec.layer_count - 1) * spec.layer_spacing_m))) {
    return Status::kInvalidArgument;
  }
  if (!isFinite(centre_m)) return Status::kNonFiniteInput;
  // Build in the shape frame (x along the heading, y to its left), centred, then rotate.
  std::array<float, kMaxAgents> lx{}, ly{}, lz{};
  const float s = spec.size_m;
  switch (spec.shape) {
    case FormationShape::kPolygon:
      if (n == 1) break;  // single slot at the centre
      for (int k = 0; k < n; ++k) {
        const float a = 2.0f * kPi * static_cast<float>(k) / static_cast<float>(n);
        lx[k] = s * std::cos(a);
        ly[k] = s * std::sin(a);
      }
      break;
    case FormationShape::kLine:
      for (int k = 0; k < n; ++k)
        ly[k] = (static_cast<float>(k) - 0.5f * static_cast<float>(n - 1)) * s;
      break;
    case FormationShape::kV: {
      // Apex first, then left/right arm alternately, 45 deg behind the apex.
      const float c = std::cos(0.25f * kPi) * s;
      for (int k = 1; k < n; ++k) {
        const float step = static_cast<float>((k + 1) / 2);
        lx[k] = -c * step;
        ly[k] = (k % 2 == 1 ? c : -c) * step;
      }
      break;
    }
    case FormationShape::kGrid: {
      int cols = 1;
      while (cols * cols < n) ++cols;
      for (int k = 0; k < n; ++k) {
        lx[k] = -static_cast<float>(k / cols) * s;  // rows trail behind
        ly[k] = static_cast<float>(k % cols) * s;
      }
      break;
    }
    case FormationShape::kLayers: {
      // Layer j (lowest first) holds n / L slots, one more for j < n % L; a polygon of
      // circumradius sqrt(s^2 - h_j^2) at h_j, so every slot is s from the centre.
      const int layers = spec.layer_count < n ? spec.layer_count : n;
      int k = 0;
      for (int j = 0; j < layers; ++j) {
        const int m = n / layers + (j < n % layers ? 1 : 0);
        const float h =
            (static_cast<float>(j) - 0.5f * static_cast<float>(layers - 1)) * spec.layer_spacing_m;
        const float r = std::sqrt(s * s - h * h);
        for (int i = 0; i < m; ++i, ++k) {
          const float a = 2.0f * kPi * static_cast<float>(i) / static_cast<float>(m);
          lx[k] = r * std::cos(a);
          ly[k] = r * std::sin(a);
          lz[k] = h;
        }
      }
      break;
    }
    default:
      return Status::kInvalidArgument;
  }
  if (spec.shape != FormationShape::kPolygon) {
    // Put the centroid on the centre so E and "centre" mean the same for every shape.
    float mx = 0.0f, my = 0.0f, mz = 0.0f;
    for (int k = 0; k < n; ++k) {
      mx += lx[k];
      my += ly[k];
      mz += lz[k];
    }
    mx /= static_cast<float>(n);
    my /= static_cast<float>(n);
    mz /= static_cast<float>(n);
    for (int k = 0; k < n; ++k) {
      lx[k] -= mx;
      ly[k] -= my;
      lz[k] -= mz;
    }
  }
  const float ch = std::cos(spec.heading_rad), sh = std::sin(spec.heading_rad);
  for (int k = 0; k < n; ++k) {
    (*slots)[k] = {centre_m[0] + ch * lx[k] - sh * ly[k], centre_m[1] + sh * lx[k] + ch * ly[k],
                   centre_m[2] + lz[k]};
  }
  return Status::kOk;
}

float formationRadius(const FormationSpec& spec, int n) {
  if (n <= 1) return 0.0f;
  // Polygons, and layers whose slots all lie on the sphere of radius size_m (exactly so when
  // every layer holds the same count, so that the slots' centroid is the centre).
  if (spec.shape == FormationShape::kPolygon || spec.shape == FormationShape::kLayers) {
    return spec.size_m;
  }
  // Other shapes have no single radius; E is defined for the polygon (paper Eq. 10).
  return 0.0f;
}

namespace {

// E in the scalar type T (float onboard and in the trainer, double in the host tools).
template <typename T>
T swarmErrorOf(const std::array<T, 3>* pos_m, int n, T radius_m) {
  if (pos_m == nullptr || n <= 0) return T(0);
  T c[3] = {T(0), T(0), T(0)};
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) c[a] += pos_m[i][a];
  }
  for (T& v : c) v /= static_cast<T>(n);
  T e = T(0);
  for (int i = 0; i < n; ++i) {
    const T dx = pos_m[i][0] - c[0], dy = pos_m[i][1] - c[1], dz = pos_m[i][2] - c[2];
    e += std::fabs(std::sqrt(dx * dx + dy * dy + dz * dz) - radius_m);
  }
  return e / static_cast<T>(n);
}

}  // namespace

float swarmError(const Vec3f* pos_m, int n, float radius_m) {
  return swarmErrorOf(pos_m, n, radius_m);
}

double swarmError(const std::array<double, 3>* pos_m, int n, double radius_m) {
  return swarmErrorOf(pos_m, n, radius_m);
}

}  // namespace flight
