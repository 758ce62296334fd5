#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "flight/core/frames.hpp"
#include "plot/axes.hpp"
#include "plot/figures.hpp"

namespace plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const cv::Scalar kLinkColour(170, 170, 170);
const cv::Scalar kGoalColour(0, 170, 255);
const cv::Scalar kJoinColour(60, 160, 30);
const cv::Scalar kCurveColour(180, 119, 31);

// Renders frames of one run. The axes backgrounds and the faded full error curve are drawn
// once into base_; each frame copies it and draws the moving parts.
class VideoRenderer {
 public:
  VideoRenderer(const metrics::Trajectory& trajectory,
                const std::vector<metrics::StepError>& errors, const RunVideoOptions& opt)
      : traj_(trajectory), errors_(errors), opt_(opt) {
    if (traj_.empty()) throw std::runtime_error("video: empty trajectory");
    W_ = opt.width_px;
    H_ = opt.height_px;
    left_w_ = static_cast<int>(H_ * 0.98);
    // Tracks by id, one entry per step index, NaN where not alive.
    double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0, zmax = 0.0;
    for (std::size_t i = 0; i < traj_.size(); ++i) {
      for (const auto& u : traj_[i].uavs) {
        auto& t = tracks_[u.id];
        t.resize(traj_.size(), {kNaN, kNaN, kNaN});
        if (!u.alive) continue;
        t[i] = u.pos_m;
        x0 = std::min(x0, u.pos_m.x);
        x1 = std::max(x1, u.pos_m.x);
        y0 = std::min(y0, u.pos_m.y);
        y1 = std::max(y1, u.pos_m.y);
        zmax = std::max(zmax, u.pos_m.z);
      }
    }
    if (!std::isfinite(x0)) throw std::runtime_error("video: no UAV is ever alive");
    if (opt.scenario) {
      for (const auto& wp : opt.scenario->waypoints) {
        const metrics::Vec3 w = metrics::toVec3(wp.pos_m);
        x0 = std::min(x0, w.x);
        x1 = std::max(x1, w.x);
        y0 = std::min(y0, w.y);
        y1 = std::max(y1, w.y);
        zmax = std::max(zmax, w.z);
      }
    }
    const double m = 0.4;
    lim_ = {x0 - m, x1 + m, y0 - m, y1 + m, zmax + m};
    for (const auto& e : errors_) {
      if (std::isfinite(e.swarm_error_m)) emax_ = std::max(emax_, e.swarm_error_m);
      err_steps_.push_back(e.step);
      err_values_.push_back(e.swarm_error_m);
    }
    if (opt.scenario) {
      event_steps_ = metrics::eventSteps(*opt.scenario);
    } else {
      std::set<int> steps;
      for (const auto& c : metrics::topologyChanges(traj_)) steps.insert(c.step);
      event_steps_.assign(steps.begin(), steps.end());
    }
    changes_ = metrics::topologyChanges(traj_);

    base_ = cv::Mat(H_, W_, CV_8UC3, kWhite);
    Panels p = panels(base_);
    p.top.drawBackground();
    p.side.drawBackground();
    p.side.hline(0.0, kGrey, LineStyle::kSolid, 3.0);
    p.err.drawBackground();
    p.err.line(err_steps_, err_values_, cv::Scalar(215, 215, 215), 1.5);
    for (int k : event_steps_) p.err.vline(k, kBlack, LineStyle::kDashed, 1.0);
    if (opt.scenario) {
      for (std::size_t k = 0; k < opt.scenario->waypoints.size(); ++k) {
        const metrics::Vec3 w = metrics::toVec3(opt.scenario->waypoints[k].pos_m);
        p.top.marker(w.x, w.y, Marker::kStar, kGoalColour, 14.0);
        p.top.text(w.x, w.y, fmt::format("WP{}", k + 1), kBlack, 9.0, -7.0, 0.45);
        p.side.marker(w.x, w.z, Marker::kStar, kGoalColour, 14.0);
      }
    }
  }

  std::size_t frameCount() const { return videoFrameCount(traj_.size(), opt_.stride); }

  cv::Mat render(std::size_t frame_index) const {
    const std::size_t i = std::min(
        traj_.size() - 1, frame_index * static_cast<std::size_t>(std::max(1, opt_.stride)));
    cv::Mat img = base_.clone();
    Panels p = panels(img);
    const metrics::Frame& f = traj_[i];
    const auto alive = metrics::aliveUavs(f);

    // Trails.
    const double dt = traj_.size() > 1 ? (traj_.back().time_s - traj_.front().time_s) /
                                             static_cast<double>(traj_.size() - 1)
                                       : flight::kControlDt_s;
    const std::size_t trail = static_cast<std::size_t>(opt_.trail_s / std::max(dt, 1e-6));
    const std::size_t first = i > trail ? i - trail : 0;
    for (const auto& [id, t] : tracks_) {
      std::vector<double> xs, ys, zs;
      for (std::size_t k = first; k <= i; ++k) {
        xs.push_back(t[k].x);
        ys.push_back(t[k].y);
        zs.push_back(t[k].z);
      }
      const cv::Scalar col = fade(paletteColour(static_cast<std::size_t>(id)));
      p.top.line(xs, ys, col, 1.5);
      p.side.line(xs, zs, col, 1.5);
    }

    // Neighbour links: each UAV to its K nearest inside d_c (what its observation sees).
    std::set<std::pair<std::size_t, std::size_t>> links;
    for (std::size_t a = 0; a < alive.size(); ++a) {
      std::vector<std::pair<double, std::size_t>> near;
      for (std::size_t b = 0; b < alive.size(); ++b) {
        if (a == b) continue;
        const double d = metrics::distance(alive[a]->pos_m, alive[b]->pos_m);
        if (d <= opt_.comm_radius_m) near.push_back({d, b});
      }
      std::sort(near.begin(), near.end());
      if (opt_.max_neighbours > 0 && near.size() > static_cast<std::size_t>(opt_.max_neighbours)) {
        near.resize(static_cast<std::size_t>(opt_.max_neighbours));
      }
      for (const auto& [d, b] : near) links.insert({std::min(a, b), std::max(a, b)});
    }
    for (const auto& [a, b] : links) {
      const auto& pa = alive[a]->pos_m;
      const auto& pb = alive[b]->pos_m;
      p.top.line({pa.x, pb.x}, {pa.y, pb.y}, kLinkColour, 1.2);
      p.side.line({pa.x, pb.x}, {pa.z, pb.z}, kLinkColour, 1.2);
    }

    // Slots around the current centroid.
    const auto c = metrics::aliveCentroid(f);
    if (!alive.empty()) p.top.circle(c.x, c.y, opt_.radius_m, kLightGrey, 1.0, LineStyle::kDashed);
    const int slot_count = metrics::slotCount(f);
    for (const auto* u : alive) {
      if (u->slot < 0) continue;
      const auto sp = opt_.slot_geometry(u->slot, slot_count, c, opt_.radius_m);
      p.top.marker(sp.x, sp.y, Marker::kSquare, kGrey, 11.0, 1.2);
      p.top.text(sp.x, sp.y, std::to_string(u->slot), kGrey, 7.0, 12.0, 0.38);
      p.side.marker(sp.x, sp.z, Marker::kSquare, kGrey, 11.0, 1.2);
    }

    // Topology changes so far.
    for (const auto& ch : changes_) {
      if (ch.step > f.step) continue;
      if (ch.kind == metrics::TopologyChange::Kind::kJoined) {
        p.top.marker(ch.pos_m.x, ch.pos_m.y, Marker::kTriangle, kJoinColour, 12.0, 1.5);
      } else {
        p.top.marker(ch.pos_m.x, ch.pos_m.y, Marker::kX, kRed, 12.0, 2.0);
        p.top.text(ch.pos_m.x, ch.pos_m.y, fmt::format("{} lost", ch.id), kRed, 8.0, 14.0, 0.42);
        p.side.marker(ch.pos_m.x, ch.pos_m.z, Marker::kX, kRed, 12.0, 2.0);
      }
    }

    // UAVs.
    for (const auto* u : alive) {
      const auto& col = paletteColour(static_cast<std::size_t>(u->id));
      p.top.marker(u->pos_m.x, u->pos_m.y, Marker::kCircleFilled, col, 12.0);
      p.top.text(u->pos_m.x, u->pos_m.y, std::to_string(u->id), kBlack, 8.0, -8.0, 0.5);
      p.side.marker(u->pos_m.x, u->pos_m.z, Marker::kCircleFilled, col, 10.0);
    }
    p.top.drawFrame();
    p.side.drawFrame();

    // Error so far, cursor at this step.
    double e_now = kNaN;
    std::vector<double> xs, ys;
    for (const auto& e : errors_) {
      if (e.step > f.step) break;
      xs.push_back(e.step);
      ys.push_back(e.swarm_error_m);
      e_now = e.swarm_error_m;
    }
    p.err.line(xs, ys, kCurveColour, 2.0);
    p.err.vline(f.step, kGrey, LineStyle::kSolid, 1.0);
    if (std::isfinite(e_now)) p.err.marker(f.step, e_now, Marker::kCircleFilled, kCurveColour, 8.0);
    p.err.drawFrame();

    const std::string head =
        fmt::format("step {}   t = {:.2f} s   alive {}   E = {}", f.step, f.time_s, alive.size(),
                    std::isfinite(e_now) ? fmt::format("{:.3f} m", e_now) : "-");
    putTextScaled(img, head, {left_w_ + 20.0, 30.0}, 0.62, kBlack, 1.0);
    return img;
  }

 private:
  struct Panels {
    Axes top, side, err;
  };
  struct Limits {
    double x0, x1, y0, y1, zmax;
  };

  static cv::Scalar fade(const cv::Scalar& c) {
    return {0.45 * c[0] + 0.55 * 255.0, 0.45 * c[1] + 0.55 * 255.0, 0.45 * c[2] + 0.55 * 255.0};
  }

  Panels panels(cv::Mat& img) const {
    const int right_w = W_ - left_w_;
    const int side_h = static_cast<int>((H_ - 40) * 0.5);
    Panels p{Axes(img, cv::Rect(0, 0, left_w_, H_), 1.0),
             Axes(img, cv::Rect(left_w_, 40, right_w, side_h), 1.0),
             Axes(img, cv::Rect(left_w_, 40 + side_h, right_w, H_ - 40 - side_h), 1.0)};
    p.top.setLimits(lim_.x0, lim_.x1, lim_.y0, lim_.y1);
    p.top.setEqualAspect();
    p.top.setTitle("top view (x-y)");
    p.top.setXLabel("x [m]");
    p.top.setYLabel("y [m]");
    p.side.setLimits(p.top.x0(), p.top.x1(), 0.0, lim_.zmax);
    p.side.setEqualAspect();
    if (p.side.y0() < -0.05) {
      const double shift = -0.05 - p.side.y0();
      p.side.setLimits(p.side.x0(), p.side.x1(), p.side.y0() + shift, p.side.y1() + shift);
    }
    p.side.setTitle("side view (x-z)");
    p.side.setXLabel("x [m]");
    p.side.setYLabel("z [m]");
    const double sx0 = err_steps_.empty() ? 0.0 : err_steps_.front();
    const double sx1 = err_steps_.empty() ? 1.0 : err_steps_.back();
    p.err.setLimits(sx0, sx1, 0.0, emax_ > 0.0 ? emax_ * 1.05 : 0.1);
    p.err.setTitle("swarm error E");
    p.err.setXLabel("step");
    p.err.setYLabel("E [m]");
    return p;
  }

  const metrics::Trajectory& traj_;
  const std::vector<metrics::StepError>& errors_;
  RunVideoOptions opt_;
  int W_ = 0, H_ = 0, left_w_ = 0;
  std::map<int, std::vector<metrics::Vec3>> tracks_;
  Limits lim_{};
  double emax_ = 0.0;
  std::vector<double> err_steps_, err_values_;
  std::vector<int> event_steps_;
  std::vector<metrics::TopologyChange> changes_;
  cv::Mat base_;
};

}  // namespace

std::size_t videoFrameCount(std::size_t rows, int stride) {
  if (rows == 0) return 0;
  const std::size_t s = static_cast<std::size_t>(std::max(1, stride));
  return (rows - 1 + s - 1) / s + 1;
}

namespace {

void checkOptions(const RunVideoOptions& opt) {
  if (opt.width_px < 320 || opt.height_px < 240)
    throw std::runtime_error("video: frame size must be at least 320x240");
  if (opt.stride < 1) throw std::runtime_error("video: stride must be >= 1");
  if (!(opt.fps > 0.0)) throw std::runtime_error("video: fps must be > 0");
  if (opt.fourcc.size() != 4) throw std::runtime_error("video: fourcc must have 4 characters");
}

}  // namespace

cv::Mat renderRunVideoFrame(const metrics::Trajectory& trajectory,
                            const std::vector<metrics::StepError>& errors, std::size_t frame_index,
                            const RunVideoOptions& opt) {
  checkOptions(opt);
  const VideoRenderer r(trajectory, errors, opt);
  return r.render(frame_index);
}

int writeRunVideo(const metrics::Trajectory& trajectory,
                  const std::vector<metrics::StepError>& errors, const std::string& out_path,
                  const RunVideoOptions& opt) {
  checkOptions(opt);
  const VideoRenderer r(trajectory, errors, opt);
  const int fourcc =
      cv::VideoWriter::fourcc(opt.fourcc[0], opt.fourcc[1], opt.fourcc[2], opt.fourcc[3]);
  cv::VideoWriter writer(out_path, cv::CAP_FFMPEG, fourcc, opt.fps,
                         cv::Size(opt.width_px, opt.height_px), true);
  if (!writer.isOpened()) {
    throw std::runtime_error(out_path + ": cannot open an MP4 writer (FFmpeg backend, fourcc '" +
                             opt.fourcc +
                             "'); is the folder writable and OpenCV built with FFmpeg?");
  }
  int frames = 0;
  for (std::size_t k = 0; k < r.frameCount(); ++k) {
    writer.write(r.render(k));
    ++frames;
  }
  writer.release();
  return frames;
}

}  // namespace plot
