#pragma once
// What swarm_view knows about the swarm, built from the DDS samples it receives (no DDS
// here: the callers feed the generated message types), and the three channels it serves:
//   /swarm/scene    foxglove.SceneUpdate: per UAV a body with arms (in its frame uav_<id>),
//                   its slot, its trail; the formation ring and the waypoint (frame world)
//   /swarm/tf       foxglove.FrameTransforms: world -> uav_<id>
//   /swarm/metrics  step, live count, E, slot error, last event
// E and the slot error are tools/metrics' (metrics::swarmErrorSeries with the flight core's
// slot geometry), computed on the latest state of every live UAV.
// Not thread-safe: the caller serialises (DDS callbacks vs the publishing thread).
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "Swarm.h"
#include "flight/core/formation.hpp"
#include "metrics/trajectory.hpp"
#include "swarm_view/json_text.hpp"

namespace swarm_view {

/// A UAV silent for more than this many steps behind the newest state is no longer drawn
/// (a removed UAV also leaves on the simulator's event). The bridge reads states as an
/// observer (best effort, and at the lowest CPU priority in lockstep), so it may lose a few
/// of one UAV's states while it hears the others': 50 steps (0.5 s simulated) keeps such a
/// UAV drawn.
inline constexpr std::uint32_t kStaleSteps = 50;
/// Trail: one point every kTrailEverySteps steps, the last kTrailPoints of them (10 s at
/// 100 Hz, a point per 0.2 s; the trails are most of a scene message).
inline constexpr std::uint32_t kTrailEverySteps = 20;
inline constexpr std::size_t kTrailPoints = 50;
/// /swarm/scene's positions are rounded to this [m] (a display needs no more; unrounded
/// doubles made the scene text three times longer). /swarm/tf carries them unrounded.
inline constexpr double kSceneResolution_m = 1e-4;
/// /swarm/metrics carries the newest this many events, numbered, so that a client that reads
/// at a lower rate than events happen still sees each of them.
inline constexpr std::size_t kRecentEvents = 32;

struct Metrics {
  std::uint32_t step = 0;
  int live = 0;
  double swarm_error_m = 0.0;  ///< NaN with no live UAV
  double slot_error_m = 0.0;   ///< NaN when no live UAV holds a slot
  std::string last_event;      ///< empty until the first event
};

class SwarmModel {
 public:
  void onState(const swarm_msgs::msg::UavState& s);
  void onMission(const swarm_msgs::msg::FormationCommand& m);
  /// The slot a flight node flies to (MotorCommand.slot); a change is an event.
  void onCommand(const swarm_msgs::msg::MotorCommand& c);
  void onEvent(const swarm_msgs::msg::SimEvent& e);
  /// Replay: a UAV that has no trajectory row any more leaves the scene at once.
  void drop(int id);
  /// Replay: an event read from the run (a loss, a join), listed like the simulator's.
  void onNote(std::string text);

  std::uint32_t step() const { return step_; }
  /// Simulated time of the newest state [ns]: the timestamp of every message served.
  std::uint64_t timeNs() const;
  /// Incremented by every state, mission, slot or event change.
  std::uint64_t version() const { return version_; }
  int liveCount() const;
  Metrics metrics() const;

  /// /swarm/scene: a foxglove.SceneUpdate, serialised. Its entities' structure is serialised
  /// once (json_text.hpp) and again only when it changes; each update fills in the timestamp
  /// and the points.
  std::string sceneText() const;
  nlohmann::json frameTransforms() const;
  nlohmann::json metricsJson() const;

 private:
  // One UAV's entities as templates, and the slot and lagging state they were built with.
  struct UavText {
    bool valid = false;
    int slot = -1;
    bool lagging = false;
    JsonTemplate body;         // holes (model.cpp): timestamp
    JsonTemplate trail;        // timestamp, points
    JsonTemplate slot_marker;  // timestamp, sphere position, line points
  };
  struct Uav {
    swarm_msgs::msg::UavState state;
    int slot = -1;
    std::deque<std::string> trail;  // the kept trail points, rounded, as JSON text
    std::uint32_t trail_step = 0;   // step of the newest trail point
    mutable UavText text;           // sceneText()'s cache
  };
  void buildUavText(int id, const Uav& u) const;
  bool live(const Uav& u) const;
  /// The live UAVs as one frame of tools/metrics' trajectory type.
  metrics::Frame liveFrame() const;
  flight::FormationSpec shape() const;  // the mission's formation (a polygon without one)

  std::map<int, Uav> uavs_;
  std::map<int, int> slots_;  // slots heard before the UAV's first state
  bool have_mission_ = false;
  swarm_msgs::msg::FormationCommand mission_;
  std::uint32_t step_ = 0;
  double time_s_ = 0.0;
  std::uint64_t version_ = 0;
  std::string last_event_;
  std::deque<std::pair<std::uint64_t, std::string>> recent_;  // (number, text), newest last
  std::uint64_t events_ = 0;
  // sceneText()'s cache: the last scene's size (to reserve the next), the templates that are
  // not a UAV's, and what writes points.
  mutable std::size_t scene_bytes_ = 0;
  mutable JsonTemplate deletions_, ring_, waypoint_;  // waypoint_: empty after a new mission
  mutable PointWriter points_;
  void addEvent(std::string text);
};

/// One-line description of a simulator event ("step 200: uav 3 removed").
std::string describeEvent(const swarm_msgs::msg::SimEvent& e);

}  // namespace swarm_view
