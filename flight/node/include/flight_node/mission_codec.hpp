#pragma once
// The formation shape on the wire (swarm_msgs::msg::FormationCommand.shape, the SHAPE_*
// constants of idl/Swarm.idl) and in the flight core (flight::FormationShape, the one shape
// enum: the scenario's `shape` is it too, sim/scenario.hpp). Every program that puts a
// shape on the wire or takes one off it converts here: the ground station (swarm_ground,
// swarm_eval), the flight node and the live view.
#include <cstdint>

#include "flight/core/formation.hpp"
#include "flight/core/status.hpp"
#include "swarm_msgs/Swarm.h"

namespace flight_node {

// The IDL's values are the core's enum values: checked here, at compile time.
static_assert(static_cast<uint8_t>(flight::FormationShape::kPolygon) ==
              swarm_msgs::msg::SHAPE_POLYGON);
static_assert(static_cast<uint8_t>(flight::FormationShape::kLine) == swarm_msgs::msg::SHAPE_LINE);
static_assert(static_cast<uint8_t>(flight::FormationShape::kV) == swarm_msgs::msg::SHAPE_V);
static_assert(static_cast<uint8_t>(flight::FormationShape::kGrid) == swarm_msgs::msg::SHAPE_GRID);
static_assert(static_cast<uint8_t>(flight::FormationShape::kLayers) ==
              swarm_msgs::msg::SHAPE_LAYERS);

inline uint8_t shapeToWire(flight::FormationShape shape) {
  return static_cast<uint8_t>(shape);
}

// kInvalidArgument (and *shape unchanged) for a code that names no shape.
inline flight::Status shapeFromWire(uint8_t code, flight::FormationShape* shape) {
  switch (code) {
    case swarm_msgs::msg::SHAPE_POLYGON:
      *shape = flight::FormationShape::kPolygon;
      break;
    case swarm_msgs::msg::SHAPE_LINE:
      *shape = flight::FormationShape::kLine;
      break;
    case swarm_msgs::msg::SHAPE_V:
      *shape = flight::FormationShape::kV;
      break;
    case swarm_msgs::msg::SHAPE_GRID:
      *shape = flight::FormationShape::kGrid;
      break;
    case swarm_msgs::msg::SHAPE_LAYERS:
      *shape = flight::FormationShape::kLayers;
      break;
    default:
      return flight::Status::kInvalidArgument;
  }
  return flight::Status::kOk;
}

// The formation a command names (shape, R as size_m, the layers' spacing and count; heading
// 0). kInvalidArgument (and *spec unchanged) for an unknown shape or a geometry
// flight::formationSlots refuses (non-finite or non-positive sizes, bad layers).
inline flight::Status formationFromWire(const swarm_msgs::msg::FormationCommand& m,
                                        flight::FormationSpec* spec) {
  flight::FormationSpec f;
  if (shapeFromWire(m.shape(), &f.shape) != flight::Status::kOk) {
    return flight::Status::kInvalidArgument;
  }
  f.size_m = static_cast<float>(m.radius_m());
  if (f.shape == flight::FormationShape::kLayers) {
    f.layer_spacing_m = static_cast<float>(m.layer_spacing_m());
    f.layer_count = m.layer_count();
  }
  flight::SlotArray probe{};
  if (flight::formationSlots(f, 1, {0.0f, 0.0f, 1.0f}, &probe) != flight::Status::kOk) {
    return flight::Status::kInvalidArgument;
  }
  *spec = f;
  return flight::Status::kOk;
}

inline void formationToWire(const flight::FormationSpec& f, swarm_msgs::msg::FormationCommand* m) {
  m->shape(shapeToWire(f.shape));
  m->radius_m(f.size_m);
  m->layer_spacing_m(f.layer_spacing_m);
  m->layer_count(static_cast<uint8_t>(f.layer_count));
}

}  // namespace flight_node
