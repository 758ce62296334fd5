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
    default:
      return flight::Status::kInvalidArgument;
  }
  return flight::Status::kOk;
}

}  // namespace flight_node
