#include "plot/axes.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace plot {

namespace {

constexpr int kShift = 4;  // fixed-point bits for sub-pixel anti-aliased drawing
constexpr double kShiftScale = 16.0;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kPi = 3.14159265358979323846;

cv::Point fixedPoint(cv::Point2d p) {
  // Far-off points (data outside the limits) are clamped so the fixed-point ints cannot
  // overflow; OpenCV clips what remains to the image.
  constexpr double kLimit = 1e6;
  const double x = std::clamp(p.x, -kLimit, kLimit);
  const double y = std::clamp(p.y, -kLimit, kLimit);
  return {static_cast<int>(std::lround(x * kShiftScale)),
          static_cast<int>(std::lround(y * kShiftScale))};
}

int px(double v) {
  return std::max(1, static_cast<int>(std::lround(v)));
}

}  // namespace

const cv::Scalar& paletteColour(std::size_t i) {
  static const cv::Scalar kPalette[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

double niceStep(double lo, double hi, int target) {
  double range = hi - lo;
  if (!(range > 0.0) || !std::isfinite(range)) range = std::max(std::fabs(lo), 1.0);
  const double raw = range / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  double nice = 10.0;
  if (f <= 1.0)
    nice = 1.0;
  else if (f <= 2.0)
    nice = 2.0;
  else if (f <= 2.5)
    nice = 2.5;
  else if (f <= 5.0)
    nice = 5.0;
  return nice * mag;
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  const double step = niceStep(lo, hi, target);
  std::vector<double> ticks;
  const double eps = step * 1e-9;
  for (double k = std::ceil((lo - eps) / step); k * step <= hi + eps; k += 1.0) {
    double v = k * step;
    if (std::fabs(v) < eps) v = 0.0;  // no "-0"
    ticks.push_back(v);
    if (ticks.size() > 100) break;
  }
  return ticks;
}

std::string formatTick(double v, double step, double max_abs) {
  std::string suffix;
  double div = 1.0;
  if (max_abs >= 1e6) {
    div = 1e6;
    suffix = "M";
  } else if (max_abs >= 1e4) {
    div = 1e3;
    suffix = "k";
  }
  const double s = step / div;
  int decimals = 0;
  // Enough decimals that consecutive ticks differ in their label (2.5 x 10^k needs one more).
  while (decimals < 6 && std::fabs(s * std::pow(10.0, decimals) -
                                   std::round(s * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  if (v == 0.0 && !suffix.empty()) return "0";  // not "0k"
  return fmt::format("{:.{}f}{}", v / div, decimals, suffix);
}

cv::Size textSize(const std::string& s, double font_scale, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, font_scale * scale, px(thickness * scale), &baseline);
}

void putTextScaled(cv::Mat& canvas, const std::string& s, cv::Point2d org, double font_scale,
                   const cv::Scalar& colour, double scale, int thickness) {
  cv::putText(canvas, s, cv::Point(static_cast<int>(org.x), static_cast<int>(org.y)), kFont,
              font_scale * scale, colour, px(thickness * scale), cv::LINE_AA);
}

void drawMarkerPx(cv::Mat& canvas, cv::Point2d c, Marker m, const cv::Scalar& colour,
                  double size_px, double thickness_px) {
  const int t = px(thickness_px);
  const double r = size_px / 2.0;
  auto poly = [&](const std::vector<cv::Point2d>& pts, bool filled) {
    std::vector<cv::Point> fp;
    for (const auto& p : pts) fp.push_back(fixedPoint(p));
    if (filled) {
      cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{fp}, colour, cv::LINE_AA, kShift);
    } else {
      cv::polylines(canvas, fp, true, colour, t, cv::LINE_AA, kShift);
    }
  };
  switch (m) {
    case Marker::kNone:
      break;
    case Marker::kCircle:
      cv::circle(canvas, fixedPoint(c), static_cast<int>(r * kShiftScale), colour, t, cv::LINE_AA,
                 kShift);
      break;
    case Marker::kCircleFilled:
      cv::circle(canvas, fixedPoint(c), static_cast<int>(r * kShiftScale), colour, cv::FILLED,
                 cv::LINE_AA, kShift);
      break;
    case Marker::kSquare:
      poly({{c.x - r, c.y - r}, {c.x + r, c.y - r}, {c.x + r, c.y + r}, {c.x - r, c.y + r}}, false);
      break;
    case Marker::kTriangle:
    case Marker::kTriangleFilled:
      poly({{c.x, c.y - r * 1.15}, {c.x + r, c.y + r * 0.6}, {c.x - r, c.y + r * 0.6}},
           m == Marker::kTriangleFilled);
      break;
    case Marker::kDiamond:
      poly({{c.x, c.y - r * 1.2}, {c.x + r, c.y}, {c.x, c.y + r * 1.2}, {c.x - r, c.y}}, true);
      break;
    case Marker::kCross:
      cv::line(canvas, fixedPoint({c.x - r, c.y}), fixedPoint({c.x + r, c.y}), colour, t,
               cv::LINE_AA, kShift);
      cv::line(canvas, fixedPoint({c.x, c.y - r}), fixedPoint({c.x, c.y + r}), colour, t,
               cv::LINE_AA, kShift);
      break;
    case Marker::kX:
      cv::line(canvas, fixedPoint({c.x - r, c.y - r}), fixedPoint({c.x + r, c.y + r}), colour, t,
               cv::LINE_AA, kShift);
      cv::line(canvas, fixedPoint({c.x - r, c.y + r}), fixedPoint({c.x + r, c.y - r}), colour, t,
               cv::LINE_AA, kShift);
      break;
    case Marker::kStar: {
      std::vector<cv::Point2d> pts;
      for (int k = 0; k < 10; ++k) {
        const double a = -kPi / 2.0 + k * kPi / 5.0;
        const double rr = (k % 2 == 0) ? r * 1.3 : r * 0.55;
        pts.push_back({c.x + rr * std::cos(a), c.y + rr * std::sin(a)});
      }
      poly(pts, true);
      break;
    }
  }
}

cv::Mat downsample(const cv::Mat& canvas, double scale) {
  if (scale <= 1.0) return canvas;
  cv::Mat out;
  cv::resize(canvas, out, cv::Size(), 1.0 / scale, 1.0 / scale, cv::INTER_AREA);
  return out;
}

Axes::Axes(cv::Mat& canvas, cv::Rect outer, double scale)
    : canvas_(canvas), scale_(scale), outer_(outer) {
  // Margins (output px): room for the y tick labels + y label on the left, x tick labels +
  // x label below, the title above.
  const int left = 78, right = 16, top = 40, bottom = 58;
  const cv::Rect inner(outer.x + left, outer.y + top, std::max(10, outer.width - left - right),
                       std::max(10, outer.height - top - bottom));
  plot_ = cv::Rect(static_cast<int>(inner.x * scale), static_cast<int>(inner.y * scale),
                   static_cast<int>(inner.width * scale), static_cast<int>(inner.height * scale));
  plot_ &= cv::Rect(0, 0, canvas.cols, canvas.rows);
}

void Axes::setLimits(double x0, double x1, double y0, double y1) {
  // A zero-width range (one sample, constant curve) would divide by zero below.
  if (!(x1 > x0)) {
    x0 -= 0.5;
    x1 = x0 + 1.0;
  }
  if (!(y1 > y0)) {
    y0 -= 0.5;
    y1 = y0 + 1.0;
  }
  x0_ = x0;
  x1_ = x1;
  y0_ = y0;
  y1_ = y1;
}

void Axes::setEqualAspect() {
  const double sx = plot_.width / (x1_ - x0_);
  const double sy = plot_.height / (y1_ - y0_);
  if (sx > sy) {
    const double half = 0.5 * plot_.width / sy;
    const double c = 0.5 * (x0_ + x1_);
    x0_ = c - half;
    x1_ = c + half;
  } else {
    const double half = 0.5 * plot_.height / sx;
    const double c = 0.5 * (y0_ + y1_);
    y0_ = c - half;
    y1_ = c + half;
  }
}

cv::Point2d Axes::toPlot(double x, double y) const {
  return {(x - x0_) / (x1_ - x0_) * plot_.width, (y1_ - y) / (y1_ - y0_) * plot_.height};
}

cv::Point2d Axes::toCanvas(double x, double y) const {
  const auto p = toPlot(x, y);
  return {p.x + plot_.x, p.y + plot_.y};
}

void Axes::drawBackground() {
  const double s = scale_;
  cv::rectangle(canvas_, plot_, kWhite, cv::FILLED);
  const auto xt = niceTicks(x0_, x1_, std::max(3, plot_.width / static_cast<int>(110 * s)));
  const auto yt = niceTicks(y0_, y1_, std::max(3, plot_.height / static_cast<int>(70 * s)));
  const double xstep = niceStep(x0_, x1_, std::max(3, plot_.width / static_cast<int>(110 * s)));
  const double ystep = niceStep(y0_, y1_, std::max(3, plot_.height / static_cast<int>(70 * s)));
  const double xmax = std::max(std::fabs(x0_), std::fabs(x1_));
  const double ymax = std::max(std::fabs(y0_), std::fabs(y1_));
  const double font = 0.5;
  for (double v : xt) {
    const auto p = toCanvas(v, y0_);
    cv::line(canvas_, fixedPoint({p.x, static_cast<double>(plot_.y)}),
             fixedPoint({p.x, static_cast<double>(plot_.y + plot_.height)}), kLightGrey, px(s),
             cv::LINE_AA, kShift);
    cv::line(canvas_, fixedPoint({p.x, p.y}), fixedPoint({p.x, p.y + 6 * s}), kBlack, px(s),
             cv::LINE_AA, kShift);
    const std::string label = formatTick(v, xstep, xmax);
    const auto ts = textSize(label, font, s);
    putTextScaled(canvas_, label, {p.x - ts.width / 2.0, p.y + 10 * s + ts.height}, font, kBlack,
                  s);
  }
  for (double v : yt) {
    const auto p = toCanvas(x0_, v);
    cv::line(canvas_, fixedPoint({static_cast<double>(plot_.x), p.y}),
             fixedPoint({static_cast<double>(plot_.x + plot_.width), p.y}), kLightGrey, px(s),
             cv::LINE_AA, kShift);
    cv::line(canvas_, fixedPoint({p.x - 6 * s, p.y}), fixedPoint({p.x, p.y}), kBlack, px(s),
             cv::LINE_AA, kShift);
    const std::string label = formatTick(v, ystep, ymax);
    const auto ts = textSize(label, font, s);
    putTextScaled(canvas_, label, {p.x - 10 * s - ts.width, p.y + ts.height / 2.0}, font, kBlack,
                  s);
  }
  const double label_font = 0.55;
  if (!xlabel_.empty()) {
    const auto ts = textSize(xlabel_, label_font, s);
    putTextScaled(canvas_, xlabel_,
                  {plot_.x + plot_.width / 2.0 - ts.width / 2.0, plot_.y + plot_.height + 48 * s},
                  label_font, kBlack, s);
  }
  if (!ylabel_.empty()) {
    // OpenCV has no rotated text: draw it on a strip, rotate the strip, darken-blend it in.
    const auto ts = textSize(ylabel_, label_font, s);
    cv::Mat strip(ts.height + static_cast<int>(8 * s), ts.width + static_cast<int>(4 * s),
                  canvas_.type(), kWhite);
    putTextScaled(strip, ylabel_, {2 * s, static_cast<double>(ts.height) + 2 * s}, label_font,
                  kBlack, s);
    cv::Mat rotated;
    cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = std::max(0, static_cast<int>(outer_.x * s + 4 * s));
    const int y = std::max(0, static_cast<int>(plot_.y + plot_.height / 2.0 - rotated.rows / 2.0));
    const cv::Rect dst =
        cv::Rect(x, y, rotated.cols, rotated.rows) & cv::Rect(0, 0, canvas_.cols, canvas_.rows);
    cv::Mat roi = canvas_(dst);
    cv::min(roi, rotated(cv::Rect(0, 0, dst.width, dst.height)), roi);
  }
  if (!title_.empty()) {
    const double title_font = 0.65;
    const auto ts = textSize(title_, title_font, s, 1);
    putTextScaled(canvas_, title_, {plot_.x + plot_.width / 2.0 - ts.width / 2.0, plot_.y - 14 * s},
                  title_font, kBlack, s, 1);
  }
}

void Axes::drawFrame() {
  cv::rectangle(canvas_, plot_, kBlack, px(scale_), cv::LINE_AA);
}

void drawPolylinePx(cv::Mat& roi, const std::vector<cv::Point2d>& pts, const cv::Scalar& colour,
                    double thickness, LineStyle style, double scale) {
  if (pts.size() < 2) return;
  const int t = px(thickness);
  if (style == LineStyle::kSolid) {
    std::vector<cv::Point> fp;
    fp.reserve(pts.size());
    for (const auto& p : pts) fp.push_back(fixedPoint(p));
    cv::polylines(roi, fp, false, colour, t, cv::LINE_AA, kShift);
    return;
  }
  // Dash pattern in pixels, scaled with the line so thick dashes stay dashes.
  const double on = style == LineStyle::kDashed ? 9.0 * scale + 2.0 * thickness : 1.0 * thickness;
  const double off = style == LineStyle::kDashed ? 6.0 * scale + thickness : 2.5 * thickness;
  double phase = 0.0;  // position inside the current on+off period
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d a = pts[i - 1], b = pts[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double pos = 0.0;
    while (pos < len) {
      const bool drawing = phase < on;
      const double remain = drawing ? on - phase : on + off - phase;
      const double seg = std::min(remain, len - pos);
      if (drawing) {
        const cv::Point2d p0 = a + (b - a) * (pos / len);
        const cv::Point2d p1 = a + (b - a) * ((pos + seg) / len);
        cv::line(roi, fixedPoint(p0), fixedPoint(p1), colour, t, cv::LINE_AA, kShift);
      }
      pos += seg;
      phase += seg;
      if (phase >= on + off) phase -= on + off;
    }
  }
}

void Axes::line(const std::vector<double>& xs, const std::vector<double>& ys,
                const cv::Scalar& colour, double thickness_px, LineStyle style) {
  cv::Mat roi = canvas_(plot_);
  std::vector<cv::Point2d> run;
  const std::size_t n = std::min(xs.size(), ys.size());
  for (std::size_t i = 0; i <= n; ++i) {
    if (i == n || !std::isfinite(xs[i]) || !std::isfinite(ys[i])) {
      drawPolylinePx(roi, run, colour, thickness_px * scale_, style, scale_);
      run.clear();
      continue;
    }
    run.push_back(toPlot(xs[i], ys[i]));
  }
}

void Axes::band(const std::vector<double>& xs, const std::vector<double>& lo,
                const std::vector<double>& hi, const cv::Scalar& colour, double alpha) {
  cv::Mat roi = canvas_(plot_);
  cv::Mat overlay = roi.clone();
  const std::size_t n = std::min({xs.size(), lo.size(), hi.size()});
  std::vector<cv::Point> upper, lower;
  auto flush = [&]() {
    if (upper.size() >= 2) {
      std::vector<cv::Point> poly = upper;
      poly.insert(poly.end(), lower.rbegin(), lower.rend());
      cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{poly}, colour, cv::LINE_AA, kShift);
    }
    upper.clear();
    lower.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(lo[i]) || !std::isfinite(hi[i])) {
      flush();
      continue;
    }
    upper.push_back(fixedPoint(toPlot(xs[i], hi[i])));
    lower.push_back(fixedPoint(toPlot(xs[i], lo[i])));
  }
  flush();
  cv::addWeighted(overlay, alpha, roi, 1.0 - alpha, 0.0, roi);
}

void Axes::marker(double x, double y, Marker m, const cv::Scalar& colour, double size_px,
                  double thickness_px) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  cv::Mat roi = canvas_(plot_);
  drawMarkerPx(roi, toPlot(x, y), m, colour, size_px * scale_, thickness_px * scale_);
}

void Axes::vline(double x, const cv::Scalar& colour, LineStyle style, double thickness_px) {
  cv::Mat roi = canvas_(plot_);
  const auto p = toPlot(x, y0_);
  drawPolylinePx(roi, {{p.x, 0.0}, {p.x, static_cast<double>(plot_.height)}}, colour,
                 thickness_px * scale_, style, scale_);
}

void Axes::hline(double y, const cv::Scalar& colour, LineStyle style, double thickness_px) {
  cv::Mat roi = canvas_(plot_);
  const auto p = toPlot(x0_, y);
  drawPolylinePx(roi, {{0.0, p.y}, {static_cast<double>(plot_.width), p.y}}, colour,
                 thickness_px * scale_, style, scale_);
}

void Axes::text(double x, double y, const std::string& s, const cv::Scalar& colour, double dx_px,
                double dy_px, double font_scale) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  cv::Mat roi = canvas_(plot_);
  const auto p = toPlot(x, y);
  const cv::Point2d org{p.x + dx_px * scale_, p.y + dy_px * scale_};
  putTextScaled(roi, s, org, font_scale, kWhite, scale_, 4);
  putTextScaled(roi, s, org, font_scale, colour, scale_);
}

void Axes::circle(double x, double y, double r, const cv::Scalar& colour, double thickness_px,
                  LineStyle style) {
  std::vector<double> xs, ys;
  constexpr int kSegments = 120;
  for (int k = 0; k <= kSegments; ++k) {
    const double a = 2.0 * kPi * k / kSegments;
    xs.push_back(x + r * std::cos(a));
    ys.push_back(y + r * std::sin(a));
  }
  line(xs, ys, colour, thickness_px, style);
}

namespace {
constexpr double kLegendFont = 0.5;
constexpr double kLegendRow = 22.0, kLegendSample = 34.0, kLegendPad = 8.0;
}  // namespace

cv::Size legendSize(const std::vector<LegendEntry>& entries, double scale) {
  double text_w = 0.0;
  for (const auto& e : entries)
    text_w = std::max(text_w, static_cast<double>(textSize(e.label, kLegendFont, scale).width));
  const double w = kLegendPad * scale * 3 + kLegendSample * scale + text_w;
  const double h = kLegendPad * scale * 2 + kLegendRow * scale * entries.size();
  return {static_cast<int>(w), static_cast<int>(h)};
}

void drawLegend(cv::Mat& canvas, const std::vector<LegendEntry>& entries, cv::Point origin,
                double scale, double band_alpha) {
  if (entries.empty()) return;
  const double s = scale;
  const double row_h = kLegendRow * s, sample_w = kLegendSample * s, pad = kLegendPad * s;
  const cv::Size size = legendSize(entries, s);
  const double x = origin.x, y = origin.y;
  const cv::Rect box = cv::Rect(origin, size) & cv::Rect(0, 0, canvas.cols, canvas.rows);
  cv::Mat roi = canvas(box);
  cv::Mat white(roi.size(), roi.type(), kWhite);
  cv::addWeighted(white, 0.85, roi, 0.15, 0.0, roi);  // translucent, so data behind stays visible
  cv::rectangle(canvas, box, kGrey, px(s), cv::LINE_AA);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const double cy = y + pad + row_h * (static_cast<double>(i) + 0.5);
    const double sx0 = x + pad, sx1 = x + pad + sample_w;
    if (e.band) {
      cv::Rect patch(static_cast<int>(sx0), static_cast<int>(cy - 7 * s),
                     static_cast<int>(sample_w), static_cast<int>(14 * s));
      patch &= cv::Rect(0, 0, canvas.cols, canvas.rows);
      cv::Mat pr = canvas(patch);
      cv::Mat col(pr.size(), pr.type(), e.colour);
      cv::addWeighted(col, band_alpha, pr, 1.0 - band_alpha, 0.0, pr);
    }
    if (e.line) drawPolylinePx(canvas, {{sx0, cy}, {sx1, cy}}, e.colour, 2.0 * s, e.style, s);
    if (e.marker != Marker::kNone)
      drawMarkerPx(canvas, {(sx0 + sx1) / 2.0, cy}, e.marker, e.colour, 9 * s, 2 * s);
    const auto ts = textSize(e.label, kLegendFont, s);
    putTextScaled(canvas, e.label, {sx1 + pad, cy + ts.height / 2.0}, kLegendFont, kBlack, s);
  }
}

void Axes::legend(const std::vector<LegendEntry>& entries, Corner corner, double band_alpha) {
  const double pad = 8 * scale_;
  const cv::Size size = legendSize(entries, scale_);
  auto origin = [&](Corner c) {
    double x = plot_.x + pad, y = plot_.y + pad;
    if (c == Corner::kTopRight || c == Corner::kBottomRight)
      x = plot_.x + plot_.width - pad - size.width;
    if (c == Corner::kBottomLeft || c == Corner::kBottomRight)
      y = plot_.y + plot_.height - pad - size.height;
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  if (corner == Corner::kAuto) {
    // Data pixels are whatever is neither white nor grid grey.
    int best = -1;
    for (Corner c :
         {Corner::kTopRight, Corner::kTopLeft, Corner::kBottomRight, Corner::kBottomLeft}) {
      const cv::Rect box = cv::Rect(origin(c), size) & cv::Rect(0, 0, canvas_.cols, canvas_.rows);
      cv::Mat gray;
      cv::cvtColor(canvas_(box), gray, cv::COLOR_BGR2GRAY);
      const int ink = cv::countNonZero(gray < 200);
      if (best < 0 || ink < best) {
        best = ink;
        corner = c;
      }
    }
  }
  drawLegend(canvas_, entries, origin(corner), scale_, band_alpha);
}

}  // namespace plot
