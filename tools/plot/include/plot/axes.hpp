#pragma once
// A minimal 2-D plotting layer on OpenCV: one Axes maps data coordinates onto a rectangle of
// a canvas and draws grid, ticks, labels, lines, bands, markers and a legend with
// anti-aliased primitives. Figures are drawn at `scale` times the output size and shrunk
// afterwards (supersampling), so every size here is given in output pixels.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace plot {

enum class LineStyle { kSolid, kDashed, kDotted };
enum class Marker {
  kNone,
  kCircle,
  kCircleFilled,
  kSquare,
  kTriangle,
  kTriangleFilled,
  kCross,
  kX,
  kStar,
  kDiamond
};

// Ten distinguishable colours (matplotlib "tab10"), BGR.
const cv::Scalar& paletteColour(std::size_t i);
inline const cv::Scalar kBlack(0, 0, 0);
inline const cv::Scalar kGrey(150, 150, 150);
inline const cv::Scalar kLightGrey(225, 225, 225);
inline const cv::Scalar kWhite(255, 255, 255);
inline const cv::Scalar kRed(0, 0, 150);  // dark red: palette entry 3 is the plain red of UAV 3

struct LegendEntry {
  std::string label;
  cv::Scalar colour = kBlack;
  LineStyle style = LineStyle::kSolid;
  bool line = true;
  Marker marker = Marker::kNone;
  bool band = false;  // a filled patch behind the line (mean +- std)
};

// kAuto: the corner whose box covers the fewest already drawn data pixels.
enum class Corner { kTopLeft, kTopRight, kBottomLeft, kBottomRight, kAuto };

// Tick positions: multiples of a 1-2-2.5-5 x 10^k step covering [lo, hi], about `target` of them.
std::vector<double> niceTicks(double lo, double hi, int target = 6);
// Step of niceTicks for this range.
double niceStep(double lo, double hi, int target = 6);
// A label for tick `v` given the tick step: enough decimals for the step, k/M suffixes when
// the values are large (env steps).
std::string formatTick(double v, double step, double max_abs);

class Axes {
 public:
  // `outer` is the subplot area (output pixels) including room for tick labels, axis labels
  // and the title; the plot rectangle is what is left inside the margins.
  Axes(cv::Mat& canvas, cv::Rect outer, double scale);

  void setLimits(double x0, double x1, double y0, double y1);
  // Widens the narrower axis so one data unit spans the same number of pixels on both axes
  // (maps: metres in x and z must look alike).
  void setEqualAspect();
  void setTitle(std::string t) { title_ = std::move(t); }
  void setXLabel(std::string t) { xlabel_ = std::move(t); }
  void setYLabel(std::string t) { ylabel_ = std::move(t); }

  // Background, grid, ticks, tick labels, axis labels, title. Call before the data.
  void drawBackground();
  // The frame around the plot rectangle; call after the data so lines do not cover it.
  void drawFrame();

  // NaN values break the line (no sample, no segment).
  void line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& colour,
            double thickness_px = 2.0, LineStyle style = LineStyle::kSolid);
  // Filled area between lo and hi, blended with `alpha`.
  void band(const std::vector<double>& xs, const std::vector<double>& lo,
            const std::vector<double>& hi, const cv::Scalar& colour, double alpha = 0.25);
  void marker(double x, double y, Marker m, const cv::Scalar& colour, double size_px = 8.0,
              double thickness_px = 2.0);
  void vline(double x, const cv::Scalar& colour, LineStyle style, double thickness_px = 1.5);
  void hline(double y, const cv::Scalar& colour, LineStyle style, double thickness_px = 1.5);
  // Text at data point (x, y), offset by (dx, dy) output pixels, clipped to the plot area,
  // on a white halo so it stays readable over lines.
  void text(double x, double y, const std::string& s, const cv::Scalar& colour, double dx_px = 6.0,
            double dy_px = -6.0, double font_scale = 0.5);
  // Circle of radius r (data units of x) around (x, y).
  void circle(double x, double y, double r, const cv::Scalar& colour, double thickness_px,
              LineStyle style = LineStyle::kSolid);
  void legend(const std::vector<LegendEntry>& entries, Corner corner = Corner::kTopRight,
              double band_alpha = 0.25);

  // Data -> canvas pixel (supersampled canvas coordinates).
  cv::Point2d toCanvas(double x, double y) const;
  cv::Rect plotRect() const { return plot_; }
  double x0() const { return x0_; }
  double x1() const { return x1_; }
  double y0() const { return y0_; }
  double y1() const { return y1_; }

 private:
  cv::Point2d toPlot(double x, double y) const;  // pixel inside the plot ROI

  cv::Mat& canvas_;
  double scale_;
  cv::Rect outer_;
  cv::Rect plot_;
  double x0_ = 0.0, x1_ = 1.0, y0_ = 0.0, y1_ = 1.0;
  std::string title_, xlabel_, ylabel_;
};

// Text helpers on a raw canvas (sizes in output pixels times `scale`).
void putTextScaled(cv::Mat& canvas, const std::string& s, cv::Point2d org, double font_scale,
                   const cv::Scalar& colour, double scale, int thickness = 1);
cv::Size textSize(const std::string& s, double font_scale, double scale, int thickness = 1);
// Draws a marker centred at a canvas pixel; sizes in canvas pixels (already scaled).
void drawMarkerPx(cv::Mat& canvas, cv::Point2d c, Marker m, const cv::Scalar& colour,
                  double size_px, double thickness_px);
// Polyline through canvas pixels, solid/dashed/dotted; thickness in canvas pixels, `scale`
// sizes the dash pattern.
void drawPolylinePx(cv::Mat& canvas, const std::vector<cv::Point2d>& pts, const cv::Scalar& colour,
                    double thickness, LineStyle style, double scale);
// Legend box with its top-left corner at a canvas pixel; legendSize gives its size first.
cv::Size legendSize(const std::vector<LegendEntry>& entries, double scale);
void drawLegend(cv::Mat& canvas, const std::vector<LegendEntry>& entries, cv::Point origin,
                double scale, double band_alpha = 0.25);
// Shrinks a supersampled canvas to the output size (area averaging = anti-aliasing).
cv::Mat downsample(const cv::Mat& canvas, double scale);

}  // namespace plot
