#include "imdial/runtime/sweep_plot.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "imdial/formats/atomic_file.h"
#include "imdial/formats/chart.h"
#include "imdial/formats/json.h"

namespace imdial::runtime {
namespace {

std::string num(double v) {
  std::string s;
  append_json_number(s, v);
  return s;
}

// The paper's colours for T = 1, 2, 3 (blue, red, green), then more.
Colour colour_for(int index) {
  static const Colour kColours[] = {{30, 90, 200}, {210, 40, 40}, {40, 160, 60}, {160, 60, 160},
                                    {230, 140, 0}, {120, 120, 120}};
  return kColours[static_cast<std::size_t>(index) % std::size(kColours)];
}

// Figure 4 as a line chart: per T (sorted by lambda) its upper bound dashed, then its accuracy
// solid with dots; y in percent on multiples of 10 around the data, x at 10 steps over the range.
chart::LineChart figure(const std::vector<SweepRow>& rows, const SweepPlotOptions& o) {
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
  double y0 = std::max(0.0, std::floor(ymin * 10 - 1e-9) * 10), y1 = std::min(100.0, std::ceil(ymax * 10 + 1e-9) * 10);
  if (y1 - y0 < 10) y1 = std::min(100.0, y0 + 10), y0 = y1 - 10;

  chart::LineChart c;
  c.title = o.title;
  c.x_label = "lambda (rationality)";
  c.y_label = o.y_label;
  c.width = o.width;
  c.height = o.height;
  c.x = {xmin, xmax, 1, {}, (xmax - xmin) / 10 < 0.1 ? 2 : 1};
  for (int i = 0; i <= 10; ++i) c.x.ticks.push_back(xmin + (xmax - xmin) * i / 10);
  c.y = {y0, y1, 100, {}, 0};
  for (double y = y0; y <= y1 + 1e-9; y += 10) c.y.ticks.push_back(y);

  int idx = 0;
  for (const auto& [t, v] : series) {
    const Colour colour = colour_for(idx++);
    // The upper bound of T is the mean of its rows' values (they are equal in a real sweep: the
    // candidates do not depend on lambda).
    double ub = 0;
    for (const SweepRow& r : v) ub += r.upper_bound;
    ub /= static_cast<double>(v.size());
    c.series.push_back({{{xmin, ub}, {xmax, ub}}, colour, chart::LineStyle::kDashed, false});
    chart::Series accuracy{{}, colour, chart::LineStyle::kSolid, true};
    for (const SweepRow& r : v) accuracy.points.emplace_back(r.lambda, r.accuracy);
    c.series.push_back(std::move(accuracy));
    const std::string name = "T=" + std::to_string(t);
    c.legend.push_back({name, colour, chart::LineStyle::kSolid, true, 0.5, 22});
    c.legend.push_back({name + " upper bound", colour, chart::LineStyle::kDashed, false, 0.45, 30});
  }
  return c;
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
  auto bytes = chart::render_png(figure(rows, o));
  if (!bytes) return make_error("cannot encode the plot as PNG", png.string());
  return write_file_atomically(png, *bytes);
}

}  // namespace imdial::runtime
