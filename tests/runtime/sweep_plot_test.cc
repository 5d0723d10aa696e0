// The sweep plot (Figure 4): the CSV, the PNG's size, non-blank, the series' colours drawn.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fixtures.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/atomic_file.h"
#include "imdial/runtime/sweep_plot.h"
#include "support/pixels.h"

namespace imdial::runtime {
namespace {

using imdial::testing::count_colour;

std::vector<SweepRow> paper_like_sweep() {
  std::vector<SweepRow> rows;
  const double ub[] = {0.55, 0.85, 0.88};
  for (int t = 1; t <= 3; ++t)
    for (int l = 0; l <= 10; ++l) {
      const double lambda = l / 10.0;
      const double acc = ub[t - 1] - 0.12 + 0.06 * std::sin(lambda * 2.5) - (t == 1 ? 0.1 : 0);
      rows.push_back({lambda, t, acc, ub[t - 1], static_cast<std::int64_t>(std::lround(acc * 100)), 100});
    }
  return rows;
}

TEST(SweepPlot, WritesCsvAndANonBlankPng) {
  const auto dir = testing::make_temp_dir();
  auto rows = paper_like_sweep();
  std::reverse(rows.begin(), rows.end());  // any order in; sorted out
  ASSERT_TRUE(write_sweep_outputs(rows, dir / "sweep.csv", dir / "sweep.png").ok());
  auto csv = read_input(dir / "sweep.csv", "a file");
  ASSERT_TRUE(csv.ok());
  std::istringstream in(*csv);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "lambda,rounds,accuracy,upper_bound,hits,n");
  EXPECT_EQ(first.rfind("0,1,", 0), 0u) << first;
  EXPECT_EQ(std::count(csv->begin(), csv->end(), '\n'), 34);

  cv::Mat img = cv::imread((dir / "sweep.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 560);
  cv::Mat gray;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  const int non_white = cv::countNonZero(gray < 250);
  EXPECT_GT(non_white, 8000);  // axes, ticks, text, six lines
  EXPECT_LT(non_white, img.total() / 2);
  // The three series colours (blue, red, green as in the paper) are all drawn.
  EXPECT_GT(count_colour(img, {200, 90, 30}), 300);
  EXPECT_GT(count_colour(img, {40, 40, 210}), 300);
  EXPECT_GT(count_colour(img, {60, 160, 40}), 300);
  // Title area (top band) and x tick labels (bottom band) have ink.
  EXPECT_GT(cv::countNonZero(gray(cv::Rect(0, 0, img.cols, 45)) < 128), 200);
  EXPECT_GT(cv::countNonZero(gray(cv::Rect(0, img.rows - 60, img.cols, 60)) < 128), 200);
}

TEST(SweepPlot, RejectsBadRows) {
  const auto dir = testing::make_temp_dir();
  EXPECT_FALSE(write_sweep_outputs({}, dir / "a.csv", dir / "a.png").ok());
  EXPECT_FALSE(write_sweep_outputs({{0.5, 1, 1.5, 0.5}}, dir / "a.csv", dir / "a.png").ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "a.csv"));
}

}  // namespace
}  // namespace imdial::runtime
