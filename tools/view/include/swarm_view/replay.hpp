#pragma once
// swarm_view --replay DIR: a finished run served like a live one. DIR/trajectory.csv (the
// simulator's ground truth, read with the metrics library's reader) drives the scene;
// DIR/swarm_error.csv gives E and the slot error; DIR/ground.csv (when present) the waypoint.
//   ReplayTimeline  where playback stands: play, pause, speed, seek (pure logic, wall time in)
//   ReplayScene     the SwarmModel of one frame of the run, fed as the live bridge is fed
// Control (spec capability `parameters`, so Foxglove's Parameters panel and the page both
// use it): kParamPlaying (bool), kParamSpeed (number), kParamTimeS and kParamStep (seek).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/run_metrics.hpp"
#include "metrics/trajectory.hpp"
#include "sim/scenario.hpp"
#include "swarm_view/model.hpp"

namespace swarm_view {

inline constexpr const char* kParamPlaying = "replay/playing";
inline constexpr const char* kParamSpeed = "replay/speed";
inline constexpr const char* kParamTimeS = "replay/time_s";
inline constexpr const char* kParamStep = "replay/step";
/// Playback speed range (1 = real time).
inline constexpr double kMinReplaySpeed = 0.05;
inline constexpr double kMaxReplaySpeed = 100.0;

/// Playback position over frames at increasing simulated times.
class ReplayTimeline {
 public:
  /// `times_s`: each frame's simulated time, non-decreasing, at least one (else
  /// std::invalid_argument). Starts playing at speed 1 from the first frame.
  explicit ReplayTimeline(std::vector<double> times_s);

  double startS() const { return times_.front(); }
  double endS() const { return times_.back(); }
  double positionS() const { return position_s_; }
  /// The last frame at or before the position.
  std::size_t frame() const { return frame_; }
  std::size_t frameCount() const { return times_.size(); }
  bool playing() const { return playing_; }
  bool ended() const { return position_s_ >= endS(); }
  double speed() const { return speed_; }
  /// Changes with every change of frame, play state or speed.
  std::uint64_t revision() const { return revision_; }

  /// Plays on; from the start when at the end.
  void play();
  void pause();
  /// False (and no change) outside [kMinReplaySpeed, kMaxReplaySpeed] or not finite.
  bool setSpeed(double speed);
  /// Moves to `t_s`, clamped to the run; keeps playing or paused. False for a non-finite t.
  bool seek(double t_s);
  /// Moves to frame `k` (clamped).
  void seekFrame(std::size_t k);
  /// While playing, advances by `wall_dt_s` x speed; stops (paused) at the end.
  void advance(double wall_dt_s);

 private:
  void moveTo(double t_s);
  std::vector<double> times_;
  double position_s_ = 0.0;
  std::size_t frame_ = 0;
  bool playing_ = true;
  double speed_ = 1.0;
  std::uint64_t revision_ = 0;
};

/// A finished run as swarm_view replays it.
struct ReplayRun {
  metrics::Trajectory trajectory;
  std::vector<metrics::StepError> errors;  ///< one per frame, same steps
  std::optional<sim::Scenario> scenario;   ///< radius and shape for the ring and slots
  struct Target {
    int step = 0;
    int waypoint_index = 0;
    metrics::Vec3 pos_m;
  };
  std::vector<Target> targets;  ///< ground.csv by step (empty without it)
  std::string warning;          ///< why ground.csv was not used, if it was there
};

/// Reads DIR/trajectory.csv and DIR/swarm_error.csv (required) and DIR/ground.csv (optional:
/// an unreadable one is skipped, with `warning` saying why).
/// Throws std::runtime_error with a one-line reason naming the file: missing, unreadable,
/// corrupt, or a swarm_error.csv whose steps are not the trajectory's.
ReplayRun loadReplayRun(const std::string& dir, std::optional<sim::Scenario> scenario);

/// The swarm model at one frame of a run: the frames up to it are fed to a SwarmModel as
/// UavStates (and MotorCommand slots), so the scene, the trail and the slot events are the
/// live bridge's. Moving forward feeds the new frames; moving back, or far ahead, rebuilds
/// from the frames the trail needs.
class ReplayScene {
 public:
  explicit ReplayScene(const ReplayRun& run);
  void moveTo(std::size_t frame);
  std::size_t frame() const { return frame_; }
  const SwarmModel& model() const { return model_; }
  /// The model's metrics with E, the slot error and the live count of swarm_error.csv, and a
  /// "replay" object (playing, speed, time_s, start_s, end_s, step, first_step, last_step).
  nlohmann::json metricsJson(const ReplayTimeline& timeline) const;

 private:
  void reset();
  void feed(std::size_t frame);
  const ReplayRun& run_;
  SwarmModel model_;
  std::size_t frame_ = 0;
  std::size_t target_ = 0;  // next ground.csv row to apply
  bool mission_sent_ = false;
};

}  // namespace swarm_view
