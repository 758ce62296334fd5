#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "plot/axes.hpp"
#include "plot/figures.hpp"

namespace plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Linear interpolation of (x, y) at xq; NaN outside [x.front(), x.back()] or next to a NaN.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (x.empty() || xq < x.front() || xq > x.back()) return kNaN;
  const auto it = std::lower_bound(x.begin(), x.end(), xq);
  const std::size_t i = static_cast<std::size_t>(it - x.begin());
  if (i == 0) return y[0];
  const double t = (xq - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}

}  // namespace

std::vector<double> movingAverage(const std::vector<double>& y, int window) {
  if (window <= 1) return y;
  const int n = static_cast<int>(y.size());
  const int half = window / 2;
  std::vector<double> out(y.size(), kNaN);
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    int count = 0;
    // Centred, truncated at both ends: no lag, so curves of different smoothing line up in x.
    for (int j = std::max(0, i - half); j <= std::min(n - 1, i + half); ++j) {
      if (std::isfinite(y[static_cast<std::size_t>(j)])) {
        sum += y[static_cast<std::size_t>(j)];
        ++count;
      }
    }
    if (count > 0) out[static_cast<std::size_t>(i)] = sum / count;
  }
  return out;
}

BandCurve meanStdBand(const std::vector<SeedCurve>& seeds, int smooth_window, int grid_points) {
  BandCurve b;
  std::vector<SeedCurve> smoothed;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : seeds) {
    SeedCurve c;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      if (!c.x.empty() && s.x[i] <= c.x.back())
        continue;  // keep x strictly increasing (resumed runs)
      c.x.push_back(s.x[i]);
      c.y.push_back(s.y[i]);
    }
    if (c.x.empty()) continue;
    const int w =
        smooth_window > 0 ? smooth_window : std::max(1, static_cast<int>(c.x.size()) / 50);
    c.y = movingAverage(c.y, w);
    lo = std::min(lo, c.x.front());
    hi = std::max(hi, c.x.back());
    smoothed.push_back(std::move(c));
  }
  if (smoothed.empty()) return b;
  const int n = std::max(2, grid_points);
  for (int k = 0; k < n; ++k) {
    const double xq = lo + (hi - lo) * k / (n - 1);
    double sum = 0.0, sum2 = 0.0;
    int count = 0;
    for (const auto& c : smoothed) {
      const double v = interpolate(c.x, c.y, xq);
      if (!std::isfinite(v)) continue;
      sum += v;
      sum2 += v * v;
      ++count;
    }
    b.x.push_back(xq);
    b.count.push_back(count);
    if (count == 0) {
      b.mean.push_back(kNaN);
      b.std.push_back(kNaN);
      continue;
    }
    const double mean = sum / count;
    b.mean.push_back(mean);
    b.std.push_back(
        count >= 2 ? std::sqrt(std::max(0.0, (sum2 - count * mean * mean) / (count - 1))) : kNaN);
  }
  return b;
}

cv::Mat renderTrainingFigure(const std::vector<AlgorithmCurves>& algos,
                             const TrainingFigureOptions& opt) {
  if (algos.empty()) throw std::runtime_error("training figure: no runs");
  const double s = opt.size.supersample;
  cv::Mat canvas(static_cast<int>(opt.size.height_px * s), static_cast<int>(opt.size.width_px * s),
                 CV_8UC3, kWhite);
  std::vector<BandCurve> bands;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& a : algos) {
    bands.push_back(meanStdBand(a.seeds, opt.smooth_window, opt.grid_points));
    const auto& b = bands.back();
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      if (!std::isfinite(b.mean[i])) continue;
      x0 = std::min(x0, b.x[i]);
      x1 = std::max(x1, b.x[i]);
      const double sd = std::isfinite(b.std[i]) ? b.std[i] : 0.0;
      y0 = std::min(y0, b.mean[i] - sd);
      y1 = std::max(y1, b.mean[i] + sd);
    }
  }
  if (!std::isfinite(x0)) throw std::runtime_error("training figure: no finite data points");
  const double pad = 0.05 * (y1 - y0 > 0 ? y1 - y0 : 1.0);
  Axes ax(canvas, cv::Rect(0, 0, opt.size.width_px, opt.size.height_px), s);
  ax.setLimits(x0, x1, y0 - pad, y1 + pad);
  ax.setTitle(opt.title);
  ax.setXLabel(opt.xlabel);
  ax.setYLabel(opt.ylabel);
  ax.drawBackground();
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const auto& b = bands[i];
    std::vector<double> lo(b.x.size()), hi(b.x.size());
    for (std::size_t k = 0; k < b.x.size(); ++k) {
      lo[k] = b.mean[k] - b.std[k];
      hi[k] = b.mean[k] + b.std[k];
    }
    ax.band(b.x, lo, hi, paletteColour(i), 0.22);
  }
  for (std::size_t i = 0; i < bands.size(); ++i) {
    ax.line(bands[i].x, bands[i].mean, paletteColour(i), 2.2);
    const int seeds = static_cast<int>(algos[i].seeds.size());
    legend.push_back(
        {algos[i].label + " (" + std::to_string(seeds) + (seeds == 1 ? " seed)" : " seeds)"),
         paletteColour(i), LineStyle::kSolid, true, Marker::kNone, true});
  }
  ax.drawFrame();
  ax.legend(legend, Corner::kAuto, 0.22);
  return downsample(canvas, s);
}

}  // namespace plot
