// Charts as PNG files' bytes: bar charts and histograms (`imdial stats --plots`) and line charts
// (`imdial sweep`'s Figure 4). Each chart is plain data; render_png lays it out on a white canvas
// (title, axes, ticks, grid, axis titles), draws it with OpenCV imgproc and encodes it through
// image_codecs.h. The same chart gives the same bytes on every run.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "imdial/formats/colour.h"
#include "imdial/formats/error.h"

namespace imdial::chart {

// Bars over named categories, in the given order; values >= 0.
struct BarChart {
  std::string title;
  std::string x_label;  // under the axis of the labels (vertical bars) / of the values (horizontal)
  std::string y_label;
  std::vector<std::string> labels;
  std::vector<double> values;
  bool horizontal = false;  // one row per label, for many or long labels
};

// Counts over a numeric axis: bin i covers [origin + i*width, origin + (i+1)*width).
struct Histogram {
  std::string title;
  std::string x_label;
  std::string y_label;
  double origin = 0;
  double width = 1;
  std::vector<double> counts;
};

// A line chart's axis. Data values times `unit` are axis units (unit 100: fractions shown as
// percent); ticks are positioned as the data value tick/unit, so a point and a tick at the same
// value meet on the same pixel.
struct Axis {
  double lo = 0, hi = 1;      // the range shown, in axis units (hi > lo)
  double unit = 1;
  std::vector<double> ticks;  // in axis units; each gets a grid line and a label
  int decimals = 0;           // of the tick labels ("%.*f")
};

enum class LineStyle { kSolid, kDashed };

// Points joined in the given order (2 px lines), with a filled dot on each when `markers`.
struct Series {
  std::vector<std::pair<double, double>> points;  // (x, y) in data units
  Colour colour;
  LineStyle style = LineStyle::kSolid;
  bool markers = false;
};

// One legend line: a sample of the line (and dot), then the text; `advance` pixels to the next.
struct LegendEntry {
  std::string text;
  Colour colour;
  LineStyle style = LineStyle::kSolid;
  bool marker = false;
  double text_scale = 0.5;
  int advance = 22;
};

// A framed plot with grid lines at every tick of both axes; the legend stands right of the plot.
struct LineChart {
  std::string title, x_label, y_label;
  int width = 800, height = 560;   // at least 320 x 240
  Axis x, y;
  std::vector<Series> series;       // drawn in order
  std::vector<LegendEntry> legend;  // top down
};

// The PNG file's bytes. Errors only for a line chart too small for its margins or an empty axis.
Result<std::string> render_png(const BarChart& chart);
Result<std::string> render_png(const Histogram& chart);
Result<std::string> render_png(const LineChart& chart);

// Tick positions covering [lo, hi] in steps of 1, 2 or 5 times a power of ten, about `target`
// of them: from the first tick >= lo to the first tick >= hi.
std::vector<double> nice_ticks(double lo, double hi, int target = 5, bool integers = false);

}  // namespace imdial::chart
