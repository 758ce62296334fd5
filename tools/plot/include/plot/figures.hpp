#pragma once
// The paper's figures as functions returning an image (BGR, 8-bit), and the run video.
// swarm_plot (src/main.cpp) only parses the command line and loads files into these inputs.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "flight/core/actor_spec.hpp"
#include "flight/core/observation.hpp"
#include "metrics/run_metrics.hpp"
#include "metrics/trajectory.hpp"
#include "sim/scenario.hpp"

namespace plot {

struct FigureSize {
  int width_px = 1400;
  int height_px = 850;
  double supersample = 2.0;  // drawn at this multiple, then shrunk: smooth text and lines
};

// ---- Training curves (paper Figure 2) ----
struct SeedCurve {
  std::vector<double> x;  // e.g. env steps or episodes, increasing
  std::vector<double> y;  // e.g. mean episode reward
};
struct AlgorithmCurves {
  std::string label;
  std::vector<SeedCurve> seeds;
};
struct TrainingFigureOptions {
  std::string title = "Training curves (mean +/- std over seeds)";  // Hershey fonts are ASCII only
  std::string xlabel = "environment steps";
  std::string ylabel = "episode reward";
  int smooth_window = 0;  // centred moving average over this many log rows; 0 = rows / 50
  int grid_points = 400;  // common x grid the seeds are interpolated onto
  FigureSize size;
};
// Per algorithm: every seed smoothed, interpolated onto a common grid over the union of the
// seeds' x ranges; the line is the mean over the seeds covering a grid point, the band
// mean +- sample std where at least two seeds cover it.
struct BandCurve {
  std::vector<double> x, mean, std;
  std::vector<int> count;  // seeds covering each grid point
};
BandCurve meanStdBand(const std::vector<SeedCurve>& seeds, int smooth_window, int grid_points);
std::vector<double> movingAverage(const std::vector<double>& y, int window);
cv::Mat renderTrainingFigure(const std::vector<AlgorithmCurves>& algos,
                             const TrainingFigureOptions& opt);

// ---- Swarm error against step (Figures 4, 7, 10) ----
struct ErrorSeries {
  std::string label;
  std::vector<metrics::StepError> series;
};
struct ErrorFigureOptions {
  std::string title = "Swarm error";
  std::vector<int> event_steps;       // dashed vertical lines
  std::optional<double> threshold_m;  // dotted horizontal line (e.g. 0.05 m settle bound)
  std::optional<double> y_max_m;      // clip tall spikes; auto when absent
  FigureSize size;
};
cv::Mat renderErrorFigure(const std::vector<ErrorSeries>& runs, const ErrorFigureOptions& opt);

// ---- A metric against named levels (tools/robustness-eval: slot error per disturbance) ----
struct LevelSeries {
  std::string label;           // the controller
  std::vector<double> values;  // one per level; NaN = no value
};
struct LevelsFigureOptions {
  std::string title = "Slot error against disturbance level";
  std::string ylabel = "slot error p95 [m]";
  FigureSize size{1500, 800, 2.0};
};
cv::Mat renderLevelsFigure(const std::vector<std::string>& levels,
                           const std::vector<LevelSeries>& series, const LevelsFigureOptions& opt);

// ---- Trajectories, top and side view (Figures 3, 5, 8) ----
struct TrajectoryFigureOptions {
  std::string title;
  double radius_m = 0.3;  // R, for the final formation ring and slots
  metrics::SlotGeometry slot_geometry = metrics::coreSlotGeometry(flight::FormationShape::kPolygon);
  std::optional<sim::Scenario> scenario;  // waypoints (goal markers), removal events
  bool full_map = false;                  // show the whole 6 x 6 x 3 m map instead of the data
  FigureSize size{1600, 820, 2.0};
};
cv::Mat renderTrajectoryFigure(const metrics::Trajectory& trajectory,
                               const TrajectoryFigureOptions& opt);

// ---- Video of a run ----
struct RunVideoOptions {
  double radius_m = 0.3;
  metrics::SlotGeometry slot_geometry = metrics::coreSlotGeometry(flight::FormationShape::kPolygon);
  std::optional<sim::Scenario> scenario;
  double comm_radius_m = flight::kCommRadius_m;  // neighbour links drawn within this (d_c)
  int max_neighbours = flight::kMaxNeighbours;   // links to the K nearest inside d_c; 0 = all
  int stride = 2;                                // one video frame every this many steps
  double fps = 50.0;                             // 100 Hz / stride 2 at 50 fps = real time
  double trail_s = 1.0;                          // length of the fading track behind each UAV
  int width_px = 1280;
  int height_px = 720;
  std::string fourcc = "mp4v";
};
// Writes the MP4; returns the number of frames written. Throws std::runtime_error when the
// writer cannot be opened (codec missing) or the trajectory is empty.
int writeRunVideo(const metrics::Trajectory& trajectory,
                  const std::vector<metrics::StepError>& errors, const std::string& out_path,
                  const RunVideoOptions& opt);
// Frames of a video of `rows` trajectory rows: every stride-th row, and the last row always
// (a run of 800 steps has rows 0..800; at stride 2 that is 401 frames ending on step 800).
std::size_t videoFrameCount(std::size_t rows, int stride);
// One frame of that video (frame k shows row min(k * stride, rows - 1)), for tests and
// previews.
cv::Mat renderRunVideoFrame(const metrics::Trajectory& trajectory,
                            const std::vector<metrics::StepError>& errors, std::size_t frame_index,
                            const RunVideoOptions& opt);

// Writes a PNG; throws std::runtime_error naming the file if it cannot.
void writePng(const std::string& path, const cv::Mat& image);

}  // namespace plot
