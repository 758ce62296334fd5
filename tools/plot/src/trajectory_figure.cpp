#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "flight/core/frames.hpp"
#include "plot/axes.hpp"
#include "plot/figures.hpp"

namespace plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const cv::Scalar kGoalColour(0, 170, 255);  // amber
const cv::Scalar kJoinColour(60, 160, 30);  // green
const cv::Scalar kCrashColour(30, 30, 30);

struct Track {
  std::vector<double> x, y, z;
  bool started = false;
  metrics::Vec3 start;
};

bool scheduledRemoval(const std::optional<sim::Scenario>& sc, int id, int step) {
  if (!sc) return false;
  for (const auto& e : sc->events) {
    if (e.kind == sim::ScenarioEvent::Kind::kRemove && e.remove_id == id &&
        (e.step == step || e.step + 1 == step)) {
      return true;
    }
  }
  return false;
}

}  // namespace

cv::Mat renderTrajectoryFigure(const metrics::Trajectory& trajectory,
                               const TrajectoryFigureOptions& opt) {
  if (trajectory.empty()) throw std::runtime_error("trajectory figure: empty trajectory");
  const double s = opt.size.supersample;
  const int W = opt.size.width_px, H = opt.size.height_px;
  cv::Mat canvas(static_cast<int>(H * s), static_cast<int>(W * s), CV_8UC3, kWhite);

  // Tracks by id, NaN where the UAV is not alive (breaks the line); the centroid path.
  std::map<int, Track> tracks;
  std::vector<double> cx, cy, cz;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0, zmax = 0.0;
  auto grow = [&](const metrics::Vec3& p) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
    zmax = std::max(zmax, p.z);
  };
  for (const auto& f : trajectory) {
    std::vector<metrics::Vec3> alive;
    for (const auto& u : f.uavs) {
      Track& t = tracks[u.id];
      if (u.alive) {
        if (!t.started) {
          t.started = true;
          t.start = u.pos_m;
        }
        t.x.push_back(u.pos_m.x);
        t.y.push_back(u.pos_m.y);
        t.z.push_back(u.pos_m.z);
        alive.push_back(u.pos_m);
        grow(u.pos_m);
      } else {
        t.x.push_back(kNaN);
        t.y.push_back(kNaN);
        t.z.push_back(kNaN);
      }
    }
    const auto c = metrics::centroid(alive);
    cx.push_back(c.x);
    cy.push_back(c.y);
    cz.push_back(c.z);
  }
  if (!std::isfinite(x0)) throw std::runtime_error("trajectory figure: no UAV is ever alive");
  if (opt.scenario) {
    for (const auto& wp : opt.scenario->waypoints) grow(metrics::toVec3(wp.pos_m));
  }
  const double margin = 0.35;
  if (opt.full_map) {
    x0 = -flight::kMapHalfWidth_m;
    x1 = flight::kMapHalfWidth_m;
    y0 = -flight::kMapHalfWidth_m;
    y1 = flight::kMapHalfWidth_m;
    zmax = flight::kMapHeight_m;
  } else {
    x0 -= margin;
    x1 += margin;
    y0 -= margin;
    y1 += margin;
    zmax += margin;
  }

  // Layout: top view on the left (square-ish), side view top right, legend below it.
  const int left_w = static_cast<int>(W * 0.52);
  Axes top(canvas, cv::Rect(0, 0, left_w, H), s);
  top.setLimits(x0, x1, y0, y1);
  top.setEqualAspect();
  top.setTitle("top view (x-y)");
  top.setXLabel("x [m]");
  top.setYLabel("y [m]");
  const int side_h = static_cast<int>(H * 0.55);
  Axes side(canvas, cv::Rect(left_w, 0, W - left_w, side_h), s);
  side.setLimits(top.x0(), top.x1(), 0.0, opt.full_map ? flight::kMapHeight_m : zmax);
  side.setEqualAspect();
  if (side.y0() < -0.05) {  // widened symmetrically: keep the ground near the bottom edge
    const double shift = -0.05 - side.y0();
    side.setLimits(side.x0(), side.x1(), side.y0() + shift, side.y1() + shift);
  }
  side.setTitle("side view (x-z)");
  side.setXLabel("x [m]");
  side.setYLabel("z [m]");
  top.drawBackground();
  side.drawBackground();
  side.hline(0.0, kGrey, LineStyle::kSolid, 3.0);  // ground

  // Tracks.
  std::map<int, cv::Scalar> colour_of;
  for (const auto& [id, t] : tracks) {
    if (!t.started) continue;
    colour_of[id] = paletteColour(static_cast<std::size_t>(id));  // same colour per id as the video
    top.line(t.x, t.y, colour_of[id], 1.6);
    side.line(t.x, t.z, colour_of[id], 1.6);
  }
  top.line(cx, cy, kBlack, 1.4, LineStyle::kDotted);
  side.line(cx, cz, kBlack, 1.4, LineStyle::kDotted);

  // Goals.
  if (opt.scenario) {
    for (std::size_t k = 0; k < opt.scenario->waypoints.size(); ++k) {
      const metrics::Vec3 p = metrics::toVec3(opt.scenario->waypoints[k].pos_m);
      top.marker(p.x, p.y, Marker::kStar, kGoalColour, 16.0);
      top.text(p.x, p.y, fmt::format("WP{}", k + 1), kBlack, 10.0, -8.0);
      side.marker(p.x, p.z, Marker::kStar, kGoalColour, 16.0);
    }
  }

  // Start markers.
  for (const auto& [id, t] : tracks) {
    if (!t.started) continue;
    top.marker(t.start.x, t.start.y, Marker::kCircle, colour_of[id], 11.0, 2.0);
    side.marker(t.start.x, t.start.z, Marker::kCircle, colour_of[id], 11.0, 2.0);
  }

  // Topology events.
  bool any_removed = false, any_crashed = false, any_joined = false;
  for (const auto& c : metrics::topologyChanges(trajectory)) {
    if (c.kind == metrics::TopologyChange::Kind::kJoined) {
      any_joined = true;
      top.marker(c.pos_m.x, c.pos_m.y, Marker::kTriangleFilled, kJoinColour, 14.0);
      side.marker(c.pos_m.x, c.pos_m.z, Marker::kTriangleFilled, kJoinColour, 14.0);
      top.text(c.pos_m.x, c.pos_m.y, fmt::format("{} joined @{}", c.id, c.step), kJoinColour, 10.0,
               16.0);
      continue;
    }
    const bool removed = scheduledRemoval(opt.scenario, c.id, c.step);
    const cv::Scalar col = removed ? kRed : kCrashColour;
    (removed ? any_removed : any_crashed) = true;
    top.marker(c.pos_m.x, c.pos_m.y, Marker::kX, col, 14.0, 3.0);
    side.marker(c.pos_m.x, c.pos_m.z, Marker::kX, col, 14.0, 3.0);
    const char* what = removed ? "removed" : (opt.scenario ? "crashed" : "lost");
    top.text(c.pos_m.x, c.pos_m.y, fmt::format("{} {} @{}", c.id, what, c.step), col, 10.0, 16.0);
  }

  // Final formation: slots around the final centroid, the polygon through the UAVs in slot
  // order, the ring of radius R.
  const metrics::Frame& last = trajectory.back();
  const auto alive = metrics::aliveUavs(last);
  const auto c = metrics::aliveCentroid(last);
  bool any_slot = false;
  if (!alive.empty()) {
    top.circle(c.x, c.y, opt.radius_m, kGrey, 1.2, LineStyle::kDashed);
    std::vector<const metrics::UavSample*> by_slot;
    for (const auto* u : alive) {
      if (u->slot >= 0) by_slot.push_back(u);
    }
    // Outline of the final polygon: the UAVs in angular order about the centroid (slot
    // order would draw a star while slots are still duplicated or unassigned).
    const bool polygon = !opt.scenario || opt.scenario->shape == flight::FormationShape::kPolygon;
    if (polygon && alive.size() >= 3) {
      std::vector<const metrics::UavSample*> ring(alive.begin(), alive.end());
      std::sort(ring.begin(), ring.end(), [&](auto* a, auto* b) {
        return std::atan2(a->pos_m.y - c.y, a->pos_m.x - c.x) <
               std::atan2(b->pos_m.y - c.y, b->pos_m.x - c.x);
      });
      std::vector<double> px, py;
      for (const auto* u : ring) {
        px.push_back(u->pos_m.x);
        py.push_back(u->pos_m.y);
      }
      px.push_back(px.front());
      py.push_back(py.front());
      top.line(px, py, cv::Scalar(90, 90, 90), 1.2);
    }
    const int slot_count = metrics::slotCount(last);
    for (const auto* u : by_slot) {
      any_slot = true;
      const auto sp = opt.slot_geometry(u->slot, slot_count, c, opt.radius_m);
      top.marker(sp.x, sp.y, Marker::kSquare, kBlack, 12.0, 1.5);
      side.marker(sp.x, sp.z, Marker::kSquare, kBlack, 12.0, 1.5);
    }
  }
  for (const auto* u : alive) {
    top.marker(u->pos_m.x, u->pos_m.y, Marker::kCircleFilled, colour_of[u->id], 10.0);
    side.marker(u->pos_m.x, u->pos_m.z, Marker::kCircleFilled, colour_of[u->id], 10.0);
    top.text(u->pos_m.x, u->pos_m.y, std::to_string(u->id), kBlack, 7.0, -7.0, 0.45);
  }
  top.drawFrame();
  side.drawFrame();

  // Legends below the side view: UAV colours, then symbols.
  std::vector<LegendEntry> uavs, symbols;
  for (const auto& [id, col] : colour_of) uavs.push_back({fmt::format("UAV {}", id), col});
  symbols.push_back({"start", kBlack, LineStyle::kSolid, false, Marker::kCircle});
  symbols.push_back({"end", kBlack, LineStyle::kSolid, false, Marker::kCircleFilled});
  if (any_slot)
    symbols.push_back({"slot at end", kBlack, LineStyle::kSolid, false, Marker::kSquare});
  symbols.push_back({fmt::format("R = {:.2f} m ring", opt.radius_m), kGrey, LineStyle::kDashed});
  symbols.push_back({"centroid", kBlack, LineStyle::kDotted});
  if (opt.scenario && !opt.scenario->waypoints.empty())
    symbols.push_back({"goal (waypoint)", kGoalColour, LineStyle::kSolid, false, Marker::kStar});
  if (any_removed)
    symbols.push_back({"removed (event)", kRed, LineStyle::kSolid, false, Marker::kX});
  if (any_crashed)
    symbols.push_back(
        {opt.scenario ? "crashed" : "lost", kCrashColour, LineStyle::kSolid, false, Marker::kX});
  if (any_joined)
    symbols.push_back(
        {"joined (event)", kJoinColour, LineStyle::kSolid, false, Marker::kTriangleFilled});
  // Split the UAV list into columns of at most the symbol count so many UAVs still fit.
  const int legend_y = static_cast<int>((side_h + 10) * s);
  int legend_x = static_cast<int>((left_w + 80) * s);
  const std::size_t per_col = std::max<std::size_t>(symbols.size(), 6);
  for (std::size_t i = 0; i < uavs.size(); i += per_col) {
    std::vector<LegendEntry> col(
        uavs.begin() + static_cast<long>(i),
        uavs.begin() + static_cast<long>(std::min(uavs.size(), i + per_col)));
    drawLegend(canvas, col, {legend_x, legend_y}, s);
    legend_x += legendSize(col, s).width + static_cast<int>(12 * s);
  }
  drawLegend(canvas, symbols, {legend_x, legend_y}, s);
  if (!opt.title.empty()) {
    // Bottom right, under the legends.
    const auto ts = textSize(opt.title, 0.6, s);
    putTextScaled(canvas, opt.title, {W * s - ts.width - 16 * s, H * s - 16 * s}, 0.6, kBlack, s);
  }
  return downsample(canvas, s);
}

}  // namespace plot
