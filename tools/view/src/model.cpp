#include "swarm_view/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "flight/core/airframe.hpp"
#include "flight_node/mission_codec.hpp"
#include "metrics/formation_geometry.hpp"
#include "metrics/run_metrics.hpp"

namespace swarm_view {

namespace msg = swarm_msgs::msg;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Display sizes [m]; the arm length is the airframe's.
constexpr double kBodySide_m = 0.03;
constexpr double kBodyHeight_m = 0.012;
constexpr double kArmWidth_m = 0.006;
constexpr double kRotorDiameter_m = 0.045;
constexpr double kSlotMarker_m = 0.04;
constexpr double kWaypointMarker_m = 0.06;
constexpr int kRingSegments = 64;

json stamp(double t_s) {
  const long long ns = std::llround(std::max(t_s, 0.0) * 1e9);
  return {{"sec", ns / 1000000000}, {"nsec", ns % 1000000000}};
}
// What the scene draws travels rounded (kSceneResolution_m, kSceneColourStep): a double
// prints with up to 17 digits, a rounded one with its few (the division, not a multiplication
// by the inverse, makes the result the double nearest the short decimal).
double roundTo(double v, double step) {
  return std::round(v / step) * step;
}
constexpr double kSceneColourStep = 1e-3;
json vec(double x, double y, double z) {
  return {{"x", x}, {"y", y}, {"z", z}};
}
json point(double x, double y, double z) {  // a scene position, rounded
  const double r = kSceneResolution_m;
  return vec(roundTo(x, r), roundTo(y, r), roundTo(z, r));
}
json quatZ(double yaw) {  // rotation about +z
  return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}};
}
json pose(double x, double y, double z, const json& q = quatZ(0.0)) {
  return {{"position", point(x, y, z)}, {"orientation", q}};
}
json rgba(double r, double g, double b, double a = 1.0) {
  const double c = kSceneColourStep;
  return {{"r", roundTo(r, c)}, {"g", roundTo(g, c)}, {"b", roundTo(b, c)}, {"a", roundTo(a, c)}};
}
// A distinct colour per UAV id (golden-angle hue walk).
json uavColour(int id, double a = 1.0) {
  const double h = std::fmod(id * 0.61803398875, 1.0) * 6.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
      break;
  }
  return rgba(0.2 + 0.7 * r, 0.2 + 0.7 * g, 0.2 + 0.7 * b, a);
}
// The holes of the scene's templates (json_text.hpp).
constexpr int kStampHole = 0;  // every entity's timestamp (and the deletion's)
constexpr int kPointsHole = 1, kPositionHole = 2, kEndsHole = 3;

// An entity whose timestamp is the hole kStampHole.
json entity(const std::string& id, const std::string& frame, bool frame_locked) {
  return {{"timestamp", JsonTemplate::hole(kStampHole)},
          {"frame_id", frame},
          {"id", id},
          {"lifetime", stamp(0.0)},
          {"frame_locked", frame_locked},
          {"metadata", json::array()},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}
void appendScenePoint(PointWriter& w, std::string& out, double x, double y, double z) {
  const double r = kSceneResolution_m;
  w.append(out, roundTo(x, r), roundTo(y, r), roundTo(z, r));
}
// A line primitive whose points are hole `points_hole`.
json line(int type, int points_hole, const json& colour, double thickness) {
  return {{"type", type},
          {"pose", pose(0, 0, 0)},
          {"thickness", thickness},
          {"scale_invariant", true},
          {"points", JsonTemplate::hole(points_hole)},
          {"color", colour},
          {"colors", json::array()},
          {"indices", json::array()}};
}
constexpr int kLineStrip = 0, kLineLoop = 1, kLineList = 2;
constexpr int kDeleteAll = 1;

json numberOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

std::string uavFrame(int id) {
  return "uav_" + std::to_string(id);
}

}  // namespace

std::string describeEvent(const msg::SimEvent& e) {
  const char* what = "event";
  switch (e.kind()) {
    case msg::EVENT_REMOVED:
      what = "removed";
      break;
    case msg::EVENT_ADDED:
      what = "joined";
      break;
    case msg::EVENT_CRASHED:
      what = "crashed";
      break;
    case msg::EVENT_COLLIDED:
      what = "collided";
      break;
    case msg::EVENT_LAGGING:
      what = "lagging";
      break;
    case msg::EVENT_FAILED:
      what = "failed (silent)";
      break;
    case msg::EVENT_STARTED:
      what = "simulator started";
      break;
    case msg::EVENT_FINISHED:
      what = "run finished";
      break;
    case msg::EVENT_READMITTED:
      what = "re-admitted";
      break;
    default:
      break;
  }
  std::string out = "step " + std::to_string(e.step()) + ": ";
  if (e.id() != 0xFFFF) out += "uav " + std::to_string(e.id()) + " ";
  return out + what;
}

bool SwarmModel::live(const Uav& u) const {
  const auto st = u.state.status();
  return (st == msg::UAV_ALIVE || st == msg::UAV_LAGGING) && u.state.step() + kStaleSteps >= step_;
}

int SwarmModel::liveCount() const {
  int n = 0;
  for (const auto& [id, u] : uavs_) n += live(u) ? 1 : 0;
  return n;
}

std::uint64_t SwarmModel::timeNs() const {
  return static_cast<std::uint64_t>(std::llround(std::max(time_s_, 0.0) * 1e9));
}

void SwarmModel::onState(const msg::UavState& s) {
  // A restarted simulator starts over from step 0.
  if (s.step() + 1000 < step_) {
    uavs_.clear();
    step_ = 0;
  }
  auto [it, fresh] = uavs_.try_emplace(s.id());
  Uav& u = it->second;
  if (fresh) {
    const auto slot = slots_.find(s.id());
    if (slot != slots_.end()) u.slot = slot->second;
  }
  u.state = s;
  if (u.trail.empty() || s.step() >= u.trail_step + kTrailEverySteps || s.step() < u.trail_step) {
    std::string text;
    appendScenePoint(points_, text, s.pos_m()[0], s.pos_m()[1], s.pos_m()[2]);
    u.trail.push_back(std::move(text));
    u.trail_step = s.step();
    while (u.trail.size() > kTrailPoints) u.trail.pop_front();
  }
  if (s.step() > step_) {
    step_ = s.step();
    time_s_ = s.time_s();
  }
  ++version_;
}

void SwarmModel::onMission(const msg::FormationCommand& m) {
  mission_ = m;
  waypoint_ = JsonTemplate();
  have_mission_ = true;
  ++version_;
}

void SwarmModel::onCommand(const msg::MotorCommand& c) {
  const int slot = c.slot();
  auto& known = slots_[c.id()];
  auto it = uavs_.find(c.id());
  if (it == uavs_.end()) {
    known = slot;
    return;
  }
  if (it->second.slot != slot) {
    if (slot >= 0) {
      addEvent("step " + std::to_string(c.step()) + ": uav " + std::to_string(c.id()) +
               " assigned slot " + std::to_string(slot));
    }
    it->second.slot = slot;
    known = slot;
    ++version_;
  }
}

void SwarmModel::onEvent(const msg::SimEvent& e) {
  if (e.kind() == msg::EVENT_STARTED) {
    uavs_.clear();
    step_ = 0;
    time_s_ = 0.0;
  }
  if (e.kind() == msg::EVENT_REMOVED || e.kind() == msg::EVENT_CRASHED ||
      e.kind() == msg::EVENT_COLLIDED || e.kind() == msg::EVENT_FAILED) {
    uavs_.erase(e.id());
    slots_.erase(e.id());
  }
  addEvent(describeEvent(e));
  ++version_;
}

void SwarmModel::drop(int id) {
  uavs_.erase(id);
  slots_.erase(id);
  ++version_;
}

void SwarmModel::onNote(std::string text) {
  addEvent(std::move(text));
  ++version_;
}

void SwarmModel::addEvent(std::string text) {
  last_event_ = text;
  recent_.emplace_back(++events_, std::move(text));
  while (recent_.size() > kRecentEvents) recent_.pop_front();
}

flight::FormationSpec SwarmModel::shape() const {
  flight::FormationSpec s;  // a polygon, also for a bad code
  if (have_mission_) (void)flight_node::formationFromWire(mission_, &s);
  return s;
}

metrics::Frame SwarmModel::liveFrame() const {
  metrics::Frame f;
  f.step = static_cast<int>(step_);
  f.time_s = time_s_;
  for (const auto& [id, u] : uavs_) {
    if (!live(u)) continue;
    metrics::UavSample s;
    s.step = f.step;
    s.id = id;
    s.alive = true;
    s.pos_m = {u.state.pos_m()[0], u.state.pos_m()[1], u.state.pos_m()[2]};
    s.slot = u.slot;
    f.uavs.push_back(s);
  }
  return f;
}

Metrics SwarmModel::metrics() const {
  const metrics::Frame frame = liveFrame();
  Metrics m;
  m.step = step_;
  m.live = static_cast<int>(frame.uavs.size());
  m.last_event = last_event_;
  const double radius = have_mission_ ? mission_.radius_m() : 0.0;
  const auto series =
      metrics::swarmErrorSeries({frame}, radius, metrics::coreSlotGeometry(shape()));
  m.swarm_error_m = series.front().swarm_error_m;
  m.slot_error_m = series.front().slot_error_m;
  return m;
}

json SwarmModel::metricsJson() const {
  const Metrics m = metrics();
  return {{"step", m.step},
          {"time_s", time_s_},
          {"live", m.live},
          {"swarm_error_m", numberOrNull(m.swarm_error_m)},
          {"slot_error_m", numberOrNull(m.slot_error_m)},
          {"last_event", m.last_event},
          {"events", [&] {
             json list = json::array();
             for (const auto& [n, text] : recent_) list.push_back({{"n", n}, {"text", text}});
             return list;
           }()}};
}

json SwarmModel::frameTransforms() const {
  json list = json::array();
  for (const auto& [id, u] : uavs_) {
    if (!live(u)) continue;
    const auto& p = u.state.pos_m();
    const auto& q = u.state.quat_wxyz();
    list.push_back({{"timestamp", stamp(time_s_)},
                    {"parent_frame_id", "world"},
                    {"child_frame_id", uavFrame(id)},
                    {"translation", vec(p[0], p[1], p[2])},
                    {"rotation", {{"x", q[1]}, {"y", q[2]}, {"z", q[3]}, {"w", q[0]}}}});
  }
  return {{"transforms", std::move(list)}};
}

void SwarmModel::buildUavText(int id, const Uav& u) const {
  UavText& t = u.text;
  const bool lagging = u.state.status() == msg::UAV_LAGGING;
  if (t.valid && t.slot == u.slot && t.lagging == lagging) return;

  // The body in its own frame (uav_<id>, /swarm/tf): centre plate, two arms in X, rotors.
  json body = entity(uavFrame(id), uavFrame(id), true);
  const json colour = lagging ? rgba(0.6, 0.6, 0.6) : uavColour(id);
  body["cubes"].push_back({{"pose", pose(0, 0, 0)},
                           {"size", vec(kBodySide_m, kBodySide_m, kBodyHeight_m)},
                           {"color", colour}});
  const double arm = flight::airframe::kArm_m;
  for (double yaw : {kPi / 4, -kPi / 4}) {
    body["cubes"].push_back({{"pose", pose(0, 0, 0, quatZ(yaw))},
                             {"size", vec(2 * arm, kArmWidth_m, kArmWidth_m / 2)},
                             {"color", rgba(0.15, 0.15, 0.15)}});
  }
  for (int k = 0; k < 4; ++k) {
    const double a = kPi / 4 + k * kPi / 2;
    body["cylinders"].push_back(
        {{"pose", pose(arm * std::cos(a), arm * std::sin(a), kArmWidth_m)},
         {"size", vec(kRotorDiameter_m, kRotorDiameter_m, 0.002)},
         {"bottom_scale", 1.0},
         {"top_scale", 1.0},
         {"color", k < 2 ? rgba(0.9, 0.2, 0.2, 0.6) : rgba(0.2, 0.2, 0.9, 0.6)}});
  }
  body["texts"].push_back({{"pose", pose(0, 0, 0.05)},
                           {"billboard", true},
                           {"font_size", 14.0},
                           {"scale_invariant", true},
                           {"color", colour},
                           {"text", "uav " + std::to_string(id)}});
  body["metadata"].push_back({{"key", "slot"}, {"value", std::to_string(u.slot)}});
  t.body = JsonTemplate(body);

  json path = entity("trail_" + std::to_string(id), "world", false);
  path["lines"].push_back(line(kLineStrip, kPointsHole, uavColour(id, 0.7), 2.0));
  t.trail = JsonTemplate(path);

  // The slot marker and a line from the UAV to it.
  json slot = entity("slot_" + std::to_string(id), "world", false);
  slot["spheres"].push_back(
      {{"pose", {{"position", JsonTemplate::hole(kPositionHole)}, {"orientation", quatZ(0.0)}}},
       {"size", vec(kSlotMarker_m, kSlotMarker_m, kSlotMarker_m)},
       {"color", uavColour(id, 0.35)}});
  slot["lines"].push_back(line(kLineList, kEndsHole, uavColour(id, 0.5), 1.0));
  slot["metadata"].push_back({{"key", "slot"}, {"value", std::to_string(u.slot)}});
  t.slot_marker = JsonTemplate(slot);

  t.slot = u.slot;
  t.lagging = lagging;
  t.valid = true;
}

std::string SwarmModel::sceneText() const {
  const metrics::Frame frame = liveFrame();
  const metrics::Vec3 centre = frame.uavs.empty() ? metrics::Vec3{} : [&] {
    std::vector<metrics::Vec3> pos;
    for (const auto& s : frame.uavs) pos.push_back(s.pos_m);
    return metrics::centroid(pos);
  }();
  const double radius = have_mission_ ? mission_.radius_m() : 0.0;
  const auto geometry = metrics::coreSlotGeometry(shape());
  const int slot_count = metrics::slotCount(frame);

  // A foxglove.SceneUpdate {"deletions": [...], "entities": [...]}. Every update replaces the
  // whole scene (delete all, then every entity): the entities of UAVs that are gone disappear.
  if (deletions_.empty()) {
    const json deletion = {
        {"timestamp", JsonTemplate::hole(kStampHole)}, {"type", kDeleteAll}, {"id", ""}};
    deletions_ = JsonTemplate(json{{"deletions", json::array({deletion})},
                                   {"entities", JsonTemplate::hole(kPointsHole)}});
  }
  const std::string stamp_text = stamp(time_s_).dump();
  std::string entities, points, position, ends;
  entities.reserve(scene_bytes_ + 256);
  entities += '[';
  const auto separate = [&] {
    if (entities.size() > 1) entities += ',';
  };
  for (const auto& [id, u] : uavs_) {
    if (!live(u)) continue;
    buildUavText(id, u);
    const auto& p = u.state.pos_m();
    separate();
    u.text.body.append(entities, {stamp_text});

    points = '[';
    for (const auto& q : u.trail) {
      points += q;
      points += ',';
    }
    appendScenePoint(points_, points, p[0], p[1], p[2]);  // the current position last
    points += ']';
    separate();
    u.text.trail.append(entities, {stamp_text, points});

    if (u.slot >= 0) {
      const metrics::Vec3 at = geometry(u.slot, slot_count, centre, radius);
      if (std::isfinite(at.x)) {
        position.clear();
        appendScenePoint(points_, position, at.x, at.y, at.z);
        ends = '[';
        appendScenePoint(points_, ends, p[0], p[1], p[2]);
        ends += ',';
        ends += position;
        ends += ']';
        separate();
        u.text.slot_marker.append(entities, {stamp_text, {}, position, ends});
      }
    }
  }
  if (!frame.uavs.empty() && radius > 0.0) {
    // The formation ring: the circle E measures against (radius R about the centroid).
    if (ring_.empty()) {
      json ring = entity("formation_ring", "world", false);
      ring["lines"].push_back(line(kLineLoop, kPointsHole, rgba(0.9, 0.9, 0.9, 0.8), 1.5));
      ring_ = JsonTemplate(ring);
    }
    points = '[';
    for (int k = 0; k < kRingSegments; ++k) {
      const double a = 2 * kPi * k / kRingSegments;
      if (k > 0) points += ',';
      appendScenePoint(points_, points, centre.x + radius * std::cos(a),
                       centre.y + radius * std::sin(a), centre.z);
    }
    points += ']';
    separate();
    ring_.append(entities, {stamp_text, points});
  }
  if (have_mission_) {
    if (waypoint_.empty()) {
      const auto& t = mission_.target_m();
      json wp = entity("waypoint", "world", false);
      const double d = kWaypointMarker_m;
      wp["spheres"].push_back({{"pose", pose(t[0], t[1], t[2])},
                               {"size", vec(d, d, d)},
                               {"color", rgba(1.0, 0.8, 0.1, 0.8)}});
      wp["metadata"].push_back(
          {{"key", "waypoint_index"}, {"value", std::to_string(mission_.waypoint_index())}});
      waypoint_ = JsonTemplate(wp);
    }
    separate();
    waypoint_.append(entities, {stamp_text});
  }
  entities += ']';
  std::string out;
  out.reserve(entities.size() + 128);
  deletions_.append(out, {stamp_text, entities});
  scene_bytes_ = entities.size();
  return out;
}

}  // namespace swarm_view
