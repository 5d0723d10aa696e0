#include "imdial/formats/chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "raster.h"

namespace imdial::chart {
namespace {

using raster::bgr;
using raster::put_text;
using raster::text_size;

const Colour kWhite{255, 255, 255};
const Colour kBlack{0, 0, 0};
const Colour kGrid{225, 225, 225};
// The bar charts' and histograms' ink and bars (`imdial stats --plots`).
const Colour kInk{40, 40, 40};
const Colour kBar{31, 119, 180};  // a calm blue

enum class Align { kLeft, kCentre, kRight };

// `s` with its vertical centre at y and its left end, centre or right end at x.
void text(cv::Mat& img, const std::string& s, int x, int y, double scale, Align align, Colour colour,
          int thickness = 1) {
  const cv::Size sz = text_size(s, scale, thickness);
  const int x0 = align == Align::kLeft ? x : align == Align::kCentre ? x - sz.width / 2 : x - sz.width;
  put_text(img, s, {x0, y + sz.height / 2}, scale, colour, thickness);
}

// `s` turned 90 degrees counter-clockwise (an axis title), on a white patch `pad` pixels wider
// than the text on every side and 4 more under it for the descenders.
cv::Mat vertical_text(const std::string& s, double scale, Colour colour, int pad) {
  const cv::Size sz = text_size(s, scale);
  cv::Mat t(sz.height + 2 * pad + 4, sz.width + 2 * pad, CV_8UC3, bgr(kWhite));
  put_text(t, s, {pad, sz.height + pad}, scale, colour);
  cv::Mat r;
  cv::rotate(t, r, cv::ROTATE_90_COUNTERCLOCKWISE);
  return r;
}

// Copies `patch` with its top-left corner at (x, y), unless it would stick out of `img`.
void paste(cv::Mat& img, const cv::Mat& patch, int x, int y) {
  if (x >= 0 && y >= 0 && x + patch.cols <= img.cols && y + patch.rows <= img.rows)
    patch.copyTo(img(cv::Rect(x, y, patch.cols, patch.rows)));
}

// How an axis's ticks look: the colour of ticks and labels, the labels' size.
struct AxisLook {
  Colour ink;
  double label_scale;
};

// A grid line across the plot at y, a 5 px tick left of the axis, the label right-aligned 9 px
// left of it.
void y_tick(cv::Mat& img, int y, int left, int plot_w, const std::string& label, const AxisLook& look) {
  cv::line(img, {left, y}, {left + plot_w, y}, bgr(kGrid), 1);
  cv::line(img, {left - 5, y}, {left, y}, bgr(look.ink), 1);
  text(img, label, left - 9, y, look.label_scale, Align::kRight, look.ink);
}

// A 5 px tick under the axis at x (`bottom` is the axis's row), the label centred on x with its
// middle at label_y; a grid line up to `top` first when `grid`.
void x_tick(cv::Mat& img, int x, int top, int bottom, bool grid, const std::string& label, int label_y,
            const AxisLook& look) {
  if (grid) cv::line(img, {x, top}, {x, bottom}, bgr(kGrid), 1);
  cv::line(img, {x, bottom}, {x, bottom + 5}, bgr(look.ink), 1);
  text(img, label, x, label_y, look.label_scale, Align::kCentre, look.ink);
}

// ---- Bar charts and histograms: counts, an L of axes, ink of kInk.

const AxisLook kCountsAxis{kInk, 0.42};

std::string number(double v) {
  char buf[32];
  if (std::fabs(v - std::round(v)) < 1e-9) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Shortens `s` with "..." until it fits `width` pixels.
std::string fit(std::string s, double scale, int width) {
  if (text_size(s, scale).width <= width) return s;
  while (s.size() > 1 && text_size(s + "...", scale).width > width) s.pop_back();
  return s + "...";
}

void counts_title(cv::Mat& img, const std::string& s) { text(img, s, img.cols / 2, 22, 0.65, Align::kCentre, kInk, 2); }

void counts_axes(cv::Mat& img, int left, int top, int plot_w, int plot_h) {
  cv::line(img, {left, top}, {left, top + plot_h}, bgr(kInk), 1);
  cv::line(img, {left, top + plot_h}, {left + plot_w, top + plot_h}, bgr(kInk), 1);
}

// The x axis title under the plot and the y axis title turned, left of it.
void counts_axis_titles(cv::Mat& img, const std::string& x_label, const std::string& y_label, int left, int top,
                        int plot_w, int plot_h) {
  text(img, x_label, left + plot_w / 2, img.rows - 22, 0.5, Align::kCentre, kInk);
  const cv::Mat v = vertical_text(y_label, 0.5, kInk, 2);
  const int x = 16, y = top + plot_h / 2;
  paste(img, v, std::clamp(x - v.cols / 2, 0, std::max(0, img.cols - v.cols)),
        std::clamp(y - v.rows / 2, 0, std::max(0, img.rows - v.rows)));
}

// The count ticks up a vertical axis from 0 to ticks.back(), with their grid lines.
void count_ticks(cv::Mat& img, const std::vector<double>& ticks, int left, int top, int plot_w, int plot_h) {
  for (double t : ticks)
    y_tick(img, top + plot_h - static_cast<int>(std::lround(t / ticks.back() * plot_h)), left, plot_w, number(t),
           kCountsAxis);
}

cv::Mat horizontal_bars(const BarChart& c, const std::vector<double>& ticks) {
  const std::size_t n = c.values.size();
  const double top_value = ticks.back();
  // At least 240 px of plot, so a chart of few categories is not a sliver; bars at most 28 px thick.
  const int row = std::max(18, 240 / std::max<int>(1, static_cast<int>(n)));
  const int bar = std::min(row - 6, 28);
  int label_w = 0;
  for (const auto& l : c.labels) label_w = std::max(label_w, text_size(l, 0.42).width);
  label_w = std::min(label_w, 240) + 12;
  const int left = label_w + 10, right = 60, top = 48, bottom = 62;
  const int plot_h = static_cast<int>(n) * row;
  const int width = 900, height = top + plot_h + bottom;
  cv::Mat img(height, width, CV_8UC3, bgr(kWhite));
  counts_title(img, c.title);
  const int plot_w = width - left - right;
  auto x_of = [&](double v) { return left + static_cast<int>(std::lround(v / top_value * plot_w)); };
  for (double t : ticks) x_tick(img, x_of(t), top, top + plot_h, true, number(t), top + plot_h + 15, kCountsAxis);
  for (std::size_t i = 0; i < n; ++i) {
    const int y = top + static_cast<int>(i) * row;
    cv::rectangle(img, cv::Point(left, y + (row - bar) / 2), cv::Point(x_of(c.values[i]), y + (row + bar) / 2), bgr(kBar),
                  cv::FILLED);
    text(img, fit(c.labels[i], 0.42, label_w - 12), left - 8, y + row / 2, 0.42, Align::kRight, kInk);
    text(img, number(c.values[i]), x_of(c.values[i]) + 5, y + row / 2, 0.38, Align::kLeft, kInk);
  }
  counts_axes(img, left, top, plot_w, plot_h);
  text(img, c.x_label, left + plot_w / 2, top + plot_h + 40, 0.5, Align::kCentre, kInk);
  if (!c.y_label.empty()) text(img, c.y_label, 8, top - 14, 0.45, Align::kLeft, kInk);
  return img;
}

cv::Mat vertical_bars(const BarChart& c, const std::vector<double>& ticks) {
  const std::size_t n = c.values.size();
  const double top_value = ticks.back();
  const int slot = std::clamp(560 / std::max<int>(1, static_cast<int>(n)), 18, 70);
  const int left = 78, right = 24, top = 48, bottom = 70;
  const int plot_w = std::max(560, slot * static_cast<int>(n));
  const int width = left + plot_w + right, height = 480;
  const int plot_h = height - top - bottom;
  cv::Mat img(height, width, CV_8UC3, bgr(kWhite));
  counts_title(img, c.title);
  auto y_of = [&](double v) { return top + plot_h - static_cast<int>(std::lround(v / top_value * plot_h)); };
  count_ticks(img, ticks, left, top, plot_w, plot_h);
  const int slot_w = plot_w / std::max<int>(1, static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const int x0 = left + static_cast<int>(i) * slot_w;
    const int pad = std::max(2, slot_w / 6);
    cv::rectangle(img, cv::Point(x0 + pad, y_of(c.values[i])), cv::Point(x0 + slot_w - pad, top + plot_h), bgr(kBar),
                  cv::FILLED);
    if (c.values[i] > 0)
      text(img, number(c.values[i]), x0 + slot_w / 2, y_of(c.values[i]) - 9, 0.38, Align::kCentre, kInk);
    text(img, fit(c.labels[i], 0.42, slot_w - 2), x0 + slot_w / 2, top + plot_h + 14, 0.42, Align::kCentre, kInk);
  }
  counts_axes(img, left, top, plot_w, plot_h);
  counts_axis_titles(img, c.x_label, c.y_label, left, top, plot_w, plot_h);
  return img;
}

// ---- Line charts: a framed plot, black ink, a legend on the right.

const AxisLook kLineAxis{kBlack, 0.45};
const int kLineThickness = 2, kMarkerRadius = 4;

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void segment(cv::Mat& img, cv::Point2d a, cv::Point2d b, Colour colour, LineStyle style) {
  if (style == LineStyle::kSolid) {
    cv::line(img, a, b, bgr(colour), kLineThickness, cv::LINE_AA);
    return;
  }
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const double dash = 9, gap = 6;
  for (double s = 0; s < len; s += dash + gap) {
    const double e = std::min(len, s + dash);
    cv::Point2d p = a + (b - a) * (s / len), q = a + (b - a) * (e / len);
    cv::line(img, p, q, bgr(colour), kLineThickness, cv::LINE_AA);
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target, bool integers) {
  if (!(hi > lo)) hi = lo + 1;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  double step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag;
  if (integers) step = std::max(1.0, std::round(step));
  std::vector<double> ticks;
  // From the first tick >= lo up to the first tick >= hi, so the axis always covers [lo, hi].
  for (double t = std::ceil(lo / step - 1e-9) * step;; t += step) {
    ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);  // no "-0"
    if (t >= hi - step * 1e-9) break;
  }
  return ticks;
}

Result<std::string> render_png(const BarChart& c) {
  const double vmax = c.values.empty() ? 0 : *std::max_element(c.values.begin(), c.values.end());
  const auto ticks = nice_ticks(0, std::max(1.0, vmax * 1.08), 5, true);
  return raster::encode_png(c.horizontal ? horizontal_bars(c, ticks) : vertical_bars(c, ticks));
}

Result<std::string> render_png(const Histogram& c) {
  const std::size_t n = c.counts.size();
  const double cmax = n ? *std::max_element(c.counts.begin(), c.counts.end()) : 0;
  const auto yticks = nice_ticks(0, std::max(1.0, cmax * 1.08), 5, true);
  const double top_value = yticks.back();
  const double x_lo = c.origin, x_hi = c.origin + c.width * static_cast<double>(std::max<std::size_t>(n, 1));
  const int left = 78, right = 30, top = 48, bottom = 70, width = 800, height = 480;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  cv::Mat img(height, width, CV_8UC3, bgr(kWhite));
  counts_title(img, c.title);
  auto x_of = [&](double v) { return left + static_cast<int>(std::lround((v - x_lo) / (x_hi - x_lo) * plot_w)); };
  auto y_of = [&](double v) { return top + plot_h - static_cast<int>(std::lround(v / top_value * plot_h)); };
  count_ticks(img, yticks, left, top, plot_w, plot_h);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = c.origin + c.width * static_cast<double>(i);
    const int xa = x_of(a), xb = x_of(a + c.width);
    if (c.counts[i] > 0)
      cv::rectangle(img, cv::Point(xa + 1, y_of(c.counts[i])), cv::Point(std::max(xa + 1, xb - 1), top + plot_h),
                    bgr(kBar), cv::FILLED);
  }
  for (double t : nice_ticks(x_lo, x_hi, 8, false)) {
    if (t < x_lo - 1e-9 || t > x_hi + 1e-9) continue;
    x_tick(img, x_of(t), top, top + plot_h, false, number(t), top + plot_h + 15, kCountsAxis);
  }
  counts_axes(img, left, top, plot_w, plot_h);
  counts_axis_titles(img, c.x_label, c.y_label, left, top, plot_w, plot_h);
  return raster::encode_png(img);
}

Result<std::string> render_png(const LineChart& c) {
  const int left = 78, right = 190, top = 52, bottom = 62;  // the legend stands in the right margin
  if (c.width < 320 || c.height < 240) return make_error("a line chart needs at least 320x240 pixels");
  if (!(c.x.hi > c.x.lo) || !(c.y.hi > c.y.lo)) return make_error("a line chart's axis needs hi > lo");
  cv::Mat img(c.height, c.width, CV_8UC3, bgr(kWhite));
  const cv::Rect plot(left, top, c.width - left - right, c.height - top - bottom);
  auto px = [&](double v) { return plot.x + (c.x.unit * v - c.x.lo) / (c.x.hi - c.x.lo) * plot.width; };
  auto py = [&](double v) { return plot.y + plot.height - (c.y.unit * v - c.y.lo) / (c.y.hi - c.y.lo) * plot.height; };
  auto at = [&](const std::pair<double, double>& p) { return cv::Point2d(px(p.first), py(p.second)); };

  for (double t : c.y.ticks)
    y_tick(img, static_cast<int>(std::lround(py(t / c.y.unit))), plot.x, plot.width, fixed(t, c.y.decimals), kLineAxis);
  const int axis_y = plot.y + plot.height;
  for (double t : c.x.ticks)
    x_tick(img, static_cast<int>(std::lround(px(t / c.x.unit))), plot.y, axis_y, true, fixed(t, c.x.decimals),
           axis_y + 17, kLineAxis);
  cv::rectangle(img, plot, bgr(kBlack), 1);

  for (const Series& s : c.series) {
    for (std::size_t i = 0; i + 1 < s.points.size(); ++i) segment(img, at(s.points[i]), at(s.points[i + 1]), s.colour, s.style);
    if (s.markers)
      for (const auto& p : s.points) cv::circle(img, at(p), kMarkerRadius, bgr(s.colour), cv::FILLED, cv::LINE_AA);
  }

  const int lx = plot.x + plot.width + 16;
  int ly = plot.y + 14;
  for (const LegendEntry& e : c.legend) {
    segment(img, cv::Point2d(lx, ly), cv::Point2d(lx + 28, ly), e.colour, e.style);
    if (e.marker) cv::circle(img, {lx + 14, ly}, kMarkerRadius, bgr(e.colour), cv::FILLED, cv::LINE_AA);
    put_text(img, e.text, {lx + 36, ly + 5}, e.text_scale, kBlack);
    ly += e.advance;
  }

  // The title and the x axis title centred over the canvas and the plot; the y axis title turned.
  put_text(img, c.title, {(c.width - text_size(c.title, 0.7, 2).width) / 2, 32}, 0.7, kBlack, 2);
  put_text(img, c.x_label, {plot.x + (plot.width - text_size(c.x_label, 0.55).width) / 2, c.height - 16}, 0.55, kBlack);
  const cv::Mat y_title = vertical_text(c.y_label, 0.55, kBlack, 3);
  paste(img, y_title, 8, plot.y + (plot.height - y_title.rows) / 2);
  return raster::encode_png(img);
}

}  // namespace imdial::chart
