// A metric against named disturbance levels, one line per controller (figures.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "plot/axes.hpp"
#include "plot/figures.hpp"

namespace plot {

cv::Mat renderLevelsFigure(const std::vector<std::string>& levels,
                           const std::vector<LevelSeries>& series, const LevelsFigureOptions& opt) {
  if (levels.empty() || series.empty()) throw std::runtime_error("levels figure: no data");
  double ymax = 0.0;
  for (const auto& s : series) {
    if (s.values.size() != levels.size())
      throw std::runtime_error("levels figure: " + s.label + " has " +
                               std::to_string(s.values.size()) + " values for " +
                               std::to_string(levels.size()) + " levels");
    for (double v : s.values)
      if (std::isfinite(v)) ymax = std::max(ymax, v);
  }
  const double sc = opt.size.supersample;
  cv::Mat canvas(static_cast<int>(opt.size.height_px * sc),
                 static_cast<int>(opt.size.width_px * sc), CV_8UC3, kWhite);
  Axes ax(canvas, cv::Rect(0, 0, opt.size.width_px, opt.size.height_px - 120), sc);
  const double n = static_cast<double>(levels.size());
  ax.setLimits(-0.5, n - 0.5, 0.0, ymax > 0.0 ? ymax * 1.15 : 1.0);
  ax.setTitle(opt.title);
  ax.setXLabel("");
  ax.setYLabel(opt.ylabel);
  ax.drawBackground();
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < series.size(); ++i) {
    std::vector<double> xs;
    for (std::size_t k = 0; k < levels.size(); ++k) xs.push_back(static_cast<double>(k));
    const cv::Scalar c = paletteColour(i);
    ax.line(xs, series[i].values, c, 2.0, LineStyle::kDashed);
    for (std::size_t k = 0; k < levels.size(); ++k) {
      if (std::isfinite(series[i].values[k]))
        ax.marker(xs[k], series[i].values[k], Marker::kCircleFilled, c, 10.0);
    }
    legend.push_back({series[i].label, c, LineStyle::kDashed, true, Marker::kCircleFilled});
  }
  ax.drawFrame();
  ax.legend(legend, Corner::kTopLeft);
  // The level names under the axis, one per position, broken into lines at " + ".
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const cv::Point2d p = ax.toCanvas(static_cast<double>(k), 0.0);
    std::string rest = levels[k];
    double dy = 40.0;
    while (!rest.empty()) {
      const auto cut = rest.find(" + ");
      const std::string part = rest.substr(0, cut);
      const cv::Size ts = textSize(part, 0.45, sc);
      putTextScaled(canvas, part, {p.x - ts.width / 2.0, p.y + dy * sc}, 0.45, kBlack, sc);
      dy += 20.0;
      rest = cut == std::string::npos ? "" : rest.substr(cut + 3);
    }
  }
  return downsample(canvas, sc);
}

}  // namespace plot
