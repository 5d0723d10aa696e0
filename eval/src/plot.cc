#include "imdial/eval/plot.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/image_codecs.h"
#include "imdial/formats/json.h"

namespace imdial::eval {
namespace {

std::string num(double v) {
  std::string s;
  append_json_number(s, v);
  return s;
}

std::string tick_label(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The paper's colours for T = 1, 2, 3 (blue, red, green), then more (BGR).
cv::Scalar colour_for(int index) {
  static const cv::Scalar kColours[] = {{200, 90, 30}, {40, 40, 210}, {60, 160, 40}, {160, 60, 160},
                                        {0, 140, 230}, {120, 120, 120}};
  return kColours[static_cast<std::size_t>(index) % std::size(kColours)];
}

void dashed_line(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c, int thickness) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const double dash = 9, gap = 6;
  for (double s = 0; s < len; s += dash + gap) {
    const double e = std::min(len, s + dash);
    cv::Point2d p = a + (b - a) * (s / len), q = a + (b - a) * (e / len);
    cv::line(img, p, q, c, thickness, cv::LINE_AA);
  }
}

void text(cv::Mat& img, const std::string& s, cv::Point org, double scale, const cv::Scalar& c, int thickness = 1) {
  cv::putText(img, s, org, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base);
}

}  // namespace

std::string format_sweep_csv(const std::vector<SweepRow>& rows) {
  std::vector<SweepRow> sorted = rows;
  std::stable_sort(sorted.begin(), sorted.end(), [](const SweepRow& a, const SweepRow& b) {
    return a.rounds != b.rounds ? a.rounds < b.rounds : a.lambda < b.lambda;
  });
  std::string out = "lambda,rounds,accuracy,upper_bound,hits,n\n";
  for (const SweepRow& r : sorted) {
    out += num(r.lambda) + "," + std::to_string(r.rounds) + "," + num(r.accuracy) + "," + num(r.upper_bound) + ",";
    out += (r.hits >= 0 ? std::to_string(r.hits) : "") + "," + (r.n >= 0 ? std::to_string(r.n) : "") + "\n";
  }
  return out;
}

Status write_sweep_outputs(const std::vector<SweepRow>& rows, const std::filesystem::path& csv,
                           const std::filesystem::path& png, const SweepPlotOptions& o) {
  if (rows.empty()) return make_error("no sweep results to plot");
  for (const SweepRow& r : rows) {
    if (!std::isfinite(r.lambda) || !(r.accuracy >= 0 && r.accuracy <= 1) || !(r.upper_bound >= 0 && r.upper_bound <= 1))
      return make_error("sweep row lambda=" + num(r.lambda) + " T=" + std::to_string(r.rounds) +
                        ": accuracy and upper bound must be in [0, 1]");
    if (r.rounds < 1) return make_error("sweep row: rounds must be at least 1");
  }
  if (o.width < 320 || o.height < 240) return make_error("plot size must be at least 320x240");
  if (!csv.empty())
    if (auto s = write_file_atomically(csv, format_sweep_csv(rows)); !s) return s;
  if (png.empty()) return {};

  // Series per T, sorted by lambda; the upper bound of T is the mean of its rows' values (they are
  // equal in a real sweep: the candidates do not depend on lambda).
  std::map<int, std::vector<SweepRow>> series;
  for (const SweepRow& r : rows) series[r.rounds].push_back(r);
  for (auto& [t, v] : series)
    std::sort(v.begin(), v.end(), [](const SweepRow& a, const SweepRow& b) { return a.lambda < b.lambda; });

  double xmin = rows[0].lambda, xmax = rows[0].lambda, ymin = 1, ymax = 0;
  for (const SweepRow& r : rows) {
    xmin = std::min(xmin, r.lambda);
    xmax = std::max(xmax, r.lambda);
    ymin = std::min({ymin, r.accuracy, r.upper_bound});
    ymax = std::max({ymax, r.accuracy, r.upper_bound});
  }
  if (xmax - xmin < 1e-9) {
    xmin -= 0.05;
    xmax += 0.05;
  }
  // y in percent, on multiples of 10 around the data.
  double y0 = std::max(0.0, std::floor(ymin * 10 - 1e-9) * 10), y1 = std::min(100.0, std::ceil(ymax * 10 + 1e-9) * 10);
  if (y1 - y0 < 10) y1 = std::min(100.0, y0 + 10), y0 = y1 - 10;

  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 78, right = 190, top = 52, bottom = 62;
  const cv::Rect plot(left, top, o.width - left - right, o.height - top - bottom);
  auto px = [&](double lambda) { return plot.x + (lambda - xmin) / (xmax - xmin) * plot.width; };
  auto py = [&](double frac) { return plot.y + plot.height - (100 * frac - y0) / (y1 - y0) * plot.height; };
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);

  // Grid and ticks: y every 10 points, x at 10 steps over the range.
  for (double y = y0; y <= y1 + 1e-9; y += 10) {
    const int yy = static_cast<int>(std::lround(py(y / 100)));
    cv::line(img, {plot.x, yy}, {plot.x + plot.width, yy}, grid, 1);
    cv::line(img, {plot.x - 5, yy}, {plot.x, yy}, black, 1);
    const std::string l = tick_label(y, 0);
    text(img, l, {plot.x - 9 - text_size(l, 0.45).width, yy + 5}, 0.45, black);
  }
  const int xticks = 10;
  const int decimals = (xmax - xmin) / xticks < 0.1 ? 2 : 1;
  for (int i = 0; i <= xticks; ++i) {
    const double x = xmin + (xmax - xmin) * i / xticks;
    const int xx = static_cast<int>(std::lround(px(x)));
    cv::line(img, {xx, plot.y}, {xx, plot.y + plot.height}, grid, 1);
    cv::line(img, {xx, plot.y + plot.height}, {xx, plot.y + plot.height + 5}, black, 1);
    const std::string l = tick_label(x, decimals);
    text(img, l, {xx - text_size(l, 0.45).width / 2, plot.y + plot.height + 22}, 0.45, black);
  }
  cv::rectangle(img, plot, black, 1);

  // Lines: accuracy solid with markers, upper bound dashed.
  int idx = 0;
  for (const auto& [t, v] : series) {
    const cv::Scalar c = colour_for(idx++);
    double ub = 0;
    for (const SweepRow& r : v) ub += r.upper_bound;
    ub /= static_cast<double>(v.size());
    dashed_line(img, {px(xmin), py(ub)}, {px(xmax), py(ub)}, c, 2);
    for (std::size_t i = 0; i + 1 < v.size(); ++i)
      cv::line(img, cv::Point2d(px(v[i].lambda), py(v[i].accuracy)), cv::Point2d(px(v[i + 1].lambda), py(v[i + 1].accuracy)),
               c, 2, cv::LINE_AA);
    for (const SweepRow& r : v) cv::circle(img, cv::Point2d(px(r.lambda), py(r.accuracy)), 4, c, cv::FILLED, cv::LINE_AA);
  }

  // Legend, right of the plot.
  int ly = plot.y + 14;
  idx = 0;
  for (const auto& [t, v] : series) {
    const cv::Scalar c = colour_for(idx++);
    const int lx = plot.x + plot.width + 16;
    cv::line(img, {lx, ly}, {lx + 28, ly}, c, 2, cv::LINE_AA);
    cv::circle(img, {lx + 14, ly}, 4, c, cv::FILLED, cv::LINE_AA);
    text(img, "T=" + std::to_string(t), {lx + 36, ly + 5}, 0.5, black);
    ly += 22;
    dashed_line(img, {static_cast<double>(lx), static_cast<double>(ly)}, {lx + 28.0, static_cast<double>(ly)}, c, 2);
    text(img, "T=" + std::to_string(t) + " upper bound", {lx + 36, ly + 5}, 0.45, black);
    ly += 30;
  }

  // Title and axis labels (the y label drawn horizontally, then turned).
  const cv::Size ts = text_size(o.title, 0.7, 2);
  text(img, o.title, {(o.width - ts.width) / 2, 32}, 0.7, black, 2);
  const std::string xl = "lambda (rationality)";
  text(img, xl, {plot.x + (plot.width - text_size(xl, 0.55).width) / 2, o.height - 16}, 0.55, black);
  const cv::Size ys = text_size(o.y_label, 0.55);
  cv::Mat label(ys.height + 10, ys.width + 6, CV_8UC3, cv::Scalar(255, 255, 255));
  text(label, o.y_label, {3, ys.height + 3}, 0.55, black);
  cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int lxp = 8, lyp = plot.y + (plot.height - label.rows) / 2;
  if (lyp >= 0 && lyp + label.rows <= img.rows) label.copyTo(img(cv::Rect(lxp, lyp, label.cols, label.rows)));

  std::vector<unsigned char> bytes;
  if (!image_codecs::imencode(".png", img, bytes)) return make_error("cannot encode the plot as PNG", png.string());
  return write_file_atomically(png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace imdial::eval
