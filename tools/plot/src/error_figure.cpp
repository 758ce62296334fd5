#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "plot/axes.hpp"
#include "plot/figures.hpp"

namespace plot {

cv::Mat renderErrorFigure(const std::vector<ErrorSeries>& runs, const ErrorFigureOptions& opt) {
  if (runs.empty()) throw std::runtime_error("error figure: no runs");
  const double s = opt.size.supersample;
  cv::Mat canvas(static_cast<int>(opt.size.height_px * s), static_cast<int>(opt.size.width_px * s),
                 CV_8UC3, kWhite);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, ymax = 0.0;
  std::vector<std::vector<double>> xs(runs.size()), ys(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (const auto& e : runs[i].series) {
      xs[i].push_back(e.step);
      ys[i].push_back(e.swarm_error_m);
      x0 = std::min(x0, static_cast<double>(e.step));
      x1 = std::max(x1, static_cast<double>(e.step));
      if (std::isfinite(e.swarm_error_m)) ymax = std::max(ymax, e.swarm_error_m);
    }
  }
  if (!std::isfinite(x0)) throw std::runtime_error("error figure: the runs hold no steps");
  if (opt.threshold_m) ymax = std::max(ymax, *opt.threshold_m);
  if (opt.y_max_m) ymax = *opt.y_max_m;
  Axes ax(canvas, cv::Rect(0, 0, opt.size.width_px, opt.size.height_px), s);
  ax.setLimits(x0, x1, 0.0, ymax > 0.0 ? ymax * 1.05 : 0.1);
  ax.setTitle(opt.title);
  ax.setXLabel("step (100 Hz)");
  ax.setYLabel("swarm error E [m]");
  ax.drawBackground();
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ax.line(xs[i], ys[i], paletteColour(i), 2.0);
    legend.push_back({runs[i].label, paletteColour(i)});
  }
  for (std::size_t k = 0; k < opt.event_steps.size(); ++k) {
    ax.vline(opt.event_steps[k], kBlack, LineStyle::kDashed, 1.5);
    ax.text(opt.event_steps[k], ax.y1(), fmt::format("event @ {}", opt.event_steps[k]), kBlack, 6.0,
            18.0, 0.5);
  }
  if (!opt.event_steps.empty()) legend.push_back({"topology event", kBlack, LineStyle::kDashed});
  if (opt.threshold_m) {
    ax.hline(*opt.threshold_m, kGrey, LineStyle::kDotted, 2.0);
    legend.push_back({fmt::format("E = {:.2f} m", *opt.threshold_m), kGrey, LineStyle::kDotted});
  }
  ax.drawFrame();
  ax.legend(legend, Corner::kAuto);
  return downsample(canvas, s);
}

}  // namespace plot
