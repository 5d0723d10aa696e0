// The chart module: nice ticks, bars as tall as their values, histogram bins, dashed and solid
// series, markers, and the line chart's limits. Pictures are probed by pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/chart.h"
#include "imdial/formats/image_codecs.h"
#include "support/pixels.h"

namespace imdial::chart {
namespace {

using imdial::testing::count_colour;

const cv::Vec3b kBarBgr(180, 119, 31);  // the bars' blue

cv::Mat decode(const Result<std::string>& png) {
  EXPECT_TRUE(png.ok()) << png.error().str();
  if (!png) return {};
  const cv::Mat bytes(1, static_cast<int>(png->size()), CV_8U, const_cast<char*>(png->data()));
  return image_codecs::imdecode(bytes, cv::IMREAD_COLOR);
}

bool near(const cv::Vec3b& p, const cv::Vec3b& c, int tol = 40) {
  return std::abs(p[0] - c[0]) < tol && std::abs(p[1] - c[1]) < tol && std::abs(p[2] - c[2]) < tol;
}

// A bar as the picture shows it: how many columns (rows, for horizontal bars) it spans, and the
// longest run of its colour across them.
struct Bar {
  int thickness = 0;
  int length = 0;
};

// The bars of a picture in reading order: the runs of columns (rows) that hold the colour.
std::vector<Bar> bars_of(const cv::Mat& img, const cv::Vec3b& colour, bool horizontal) {
  const int lanes = horizontal ? img.rows : img.cols, depth = horizontal ? img.cols : img.rows;
  auto at = [&](int lane, int d) { return horizontal ? img.at<cv::Vec3b>(lane, d) : img.at<cv::Vec3b>(d, lane); };
  std::vector<Bar> bars;
  bool in_bar = false;
  for (int lane = 0; lane < lanes; ++lane) {
    int longest = 0;
    for (int d = 0, run = 0; d < depth; ++d) {
      run = near(at(lane, d), colour) ? run + 1 : 0;
      longest = std::max(longest, run);
    }
    if (longest == 0) {
      in_bar = false;
      continue;
    }
    if (!in_bar) bars.emplace_back();
    in_bar = true;
    ++bars.back().thickness;
    bars.back().length = std::max(bars.back().length, longest);
  }
  return bars;
}

TEST(NiceTicks, StepsOfOneTwoOrFiveTimesAPowerOfTenCoveringTheRange) {
  EXPECT_EQ(nice_ticks(0, 10.8, 5, true), (std::vector<double>{0, 2, 4, 6, 8, 10, 12}));
  EXPECT_EQ(nice_ticks(0, 48, 5, true), (std::vector<double>{0, 10, 20, 30, 40, 50}));
  EXPECT_EQ(nice_ticks(0, 2, 5, true), (std::vector<double>{0, 1, 2}));  // integers: no step of 0.5
  const auto fine = nice_ticks(0, 1, 5, false);
  ASSERT_EQ(fine.size(), 6u);
  for (std::size_t i = 0; i < fine.size(); ++i) EXPECT_NEAR(fine[i], 0.2 * static_cast<double>(i), 1e-12);
  const auto wide = nice_ticks(3, 17, 5, false);  // step 2 (raw 2.8): from 4, the first >= 3, to 18
  EXPECT_EQ(wide.front(), 4);
  EXPECT_EQ(wide.back(), 18);
  const auto around_zero = nice_ticks(-1, 1, 4, false);
  ASSERT_EQ(around_zero.size(), 5u);
  EXPECT_FALSE(std::signbit(around_zero[2])) << "no -0 label";
  EXPECT_EQ(nice_ticks(5, 5, 5, true).size(), 2u);  // an empty range becomes [lo, lo + 1]
}

TEST(BarChart, VerticalBarsAreAsTallAsTheirValues) {
  BarChart c;
  c.title = "t";
  c.labels = {"a", "b", "c", "d"};
  c.values = {40, 20, 0, 10};
  const cv::Mat img = decode(render_png(c));
  ASSERT_FALSE(img.empty());
  const auto bars = bars_of(img, kBarBgr, false);
  ASSERT_EQ(bars.size(), 3u) << "a bar of 0 draws nothing";
  EXPECT_GT(bars[0].length, 200);
  EXPECT_NEAR(bars[0].length, 2 * bars[1].length, 2);
  EXPECT_NEAR(bars[0].length, 4 * bars[2].length, 3);
  EXPECT_EQ(bars[0].thickness, bars[2].thickness);
}

TEST(BarChart, HorizontalBarsAreAsLongAsTheirValues) {
  BarChart c;
  c.horizontal = true;
  c.labels = {"one", "two", "three"};
  c.values = {30, 90, 60};
  const cv::Mat img = decode(render_png(c));
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  const auto bars = bars_of(img, kBarBgr, true);
  ASSERT_EQ(bars.size(), 3u);
  EXPECT_GT(bars[1].length, 400);
  EXPECT_NEAR(bars[1].length, 3 * bars[0].length, 3);
  EXPECT_NEAR(2 * bars[1].length, 3 * bars[2].length, 3);
}

TEST(Histogram, BinsAreEquallyWideAndAsTallAsTheirCounts) {
  Histogram h;
  h.origin = 0;
  h.width = 5;
  h.counts = {6, 0, 3, 6};
  const cv::Mat img = decode(render_png(h));
  ASSERT_FALSE(img.empty());
  const auto bins = bars_of(img, kBarBgr, false);
  ASSERT_EQ(bins.size(), 3u) << "an empty bin draws nothing";
  EXPECT_EQ(bins[0].length, bins[2].length);
  EXPECT_NEAR(bins[0].length, 2 * bins[1].length, 2);
  EXPECT_NEAR(bins[0].thickness, bins[1].thickness, 1);
  EXPECT_NEAR(bins[1].thickness, bins[2].thickness, 1);
}

// One horizontal series at y = 0.5 over a 0..1 x 0..1 plot, red, in the given style.
LineChart one_series(LineStyle style, bool markers) {
  LineChart c;
  c.x = {0, 1, 1, {0, 0.5, 1}, 1};
  c.y = {0, 1, 1, {0, 0.5, 1}, 1};
  c.series.push_back({{{0.1, 0.5}, {0.9, 0.5}}, Colour{255, 0, 0}, style, markers});
  return c;
}

// The runs of red along the picture's reddest row.
std::vector<int> red_runs(const cv::Mat& img) {
  const cv::Vec3b red(0, 0, 255);
  int best_row = 0, best = -1;
  for (int y = 0; y < img.rows; ++y) {
    int n = 0;
    for (int x = 0; x < img.cols; ++x) n += near(img.at<cv::Vec3b>(y, x), red);
    if (n > best) best = n, best_row = y;
  }
  std::vector<int> runs;
  for (int x = 0, run = 0; x <= img.cols; ++x) {
    const bool on = x < img.cols && near(img.at<cv::Vec3b>(best_row, x), red);
    if (on) ++run;
    else if (run > 0) runs.push_back(run), run = 0;
  }
  return runs;
}

TEST(LineChart, ADashedSeriesHasGapsASolidOneNone) {
  const cv::Mat dashed = decode(render_png(one_series(LineStyle::kDashed, false)));
  const cv::Mat solid = decode(render_png(one_series(LineStyle::kSolid, false)));
  ASSERT_FALSE(dashed.empty());
  ASSERT_FALSE(solid.empty());
  EXPECT_EQ(dashed.cols, 800);
  EXPECT_EQ(dashed.rows, 560);
  const auto d = red_runs(dashed), s = red_runs(solid);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_GT(s[0], 400);  // 0.1 .. 0.9 of a 532 px plot
  EXPECT_GT(d.size(), 20u);
  for (std::size_t i = 0; i + 1 < d.size(); ++i) EXPECT_LT(d[i], 14) << "dash " << i;
}

TEST(LineChart, MarkersAreDotsOnThePoints) {
  const cv::Vec3b red(0, 0, 255);
  const cv::Mat plain = decode(render_png(one_series(LineStyle::kSolid, false)));
  const cv::Mat dotted = decode(render_png(one_series(LineStyle::kSolid, true)));
  ASSERT_FALSE(plain.empty());
  ASSERT_FALSE(dotted.empty());
  // The first point: x = 78 + 0.1 * 532, y = 52 + 446 / 2. A dot of radius 4 covers 3 px above
  // and below the line's centre; the 2 px line does not.
  const int x = 78 + static_cast<int>(std::lround(0.1 * 532)), y = 52 + 223;
  EXPECT_TRUE(near(dotted.at<cv::Vec3b>(y - 3, x), red));
  EXPECT_TRUE(near(dotted.at<cv::Vec3b>(y + 3, x), red));
  EXPECT_FALSE(near(plain.at<cv::Vec3b>(y - 3, x), red));
  EXPECT_GT(count_colour(dotted, red), count_colour(plain, red) + 40);
}

TEST(LineChart, LegendEntriesStandRightOfThePlot) {
  LineChart c = one_series(LineStyle::kSolid, false);
  c.series.clear();
  c.legend.push_back({"a series", Colour{255, 0, 0}, LineStyle::kSolid, true});
  const cv::Mat img = decode(render_png(c));
  ASSERT_FALSE(img.empty());
  const int plot_right = 800 - 190;
  EXPECT_GT(count_colour(img(cv::Rect(plot_right, 0, 190, img.rows)), {0, 0, 255}), 40);
  EXPECT_EQ(count_colour(img(cv::Rect(0, 0, plot_right, img.rows)), {0, 0, 255}), 0);
}

TEST(LineChart, TooSmallOrEmptyAxisIsAnError) {
  LineChart c = one_series(LineStyle::kSolid, false);
  c.width = 300;
  EXPECT_FALSE(render_png(c).ok());
  c = one_series(LineStyle::kSolid, false);
  c.x.hi = c.x.lo;
  EXPECT_FALSE(render_png(c).ok());
}

}  // namespace
}  // namespace imdial::chart
