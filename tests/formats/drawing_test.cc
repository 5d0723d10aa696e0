// The scene drawer: boxes on the pixels their Box and pixel rule say, caption bands (height,
// wrapping at the width, ASCII folding), text, PNG files.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "imdial/formats/drawing.h"
#include "imdial/formats/image_codecs.h"
#include "support/pixels.h"
#include "support/test_support.h"

namespace imdial {
namespace {

using imdial::testing::count_colour;

const Colour kRed{255, 0, 0};
const cv::Vec3b kRedBgr(0, 0, 255);

cv::Mat black(int w, int h) { return cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0)); }
bool red_at(const cv::Mat& img, int x, int y) { return img.at<cv::Vec3b>(y, x) == kRedBgr; }

TEST(DrawBox, RoundedInclusiveDrawsBothCornersRounded) {
  cv::Mat img = black(100, 80);
  draw_box(img, Box{10.4, 20.6, 50.5, 60.2}, {kRed, 1, false, BoxPixels::kRoundedInclusive});
  EXPECT_TRUE(red_at(img, 10, 21));  // (round 10.4, round 20.6)
  EXPECT_TRUE(red_at(img, 51, 60));  // (round 50.5, round 60.2), drawn
  EXPECT_TRUE(red_at(img, 30, 21));  // top edge
  EXPECT_TRUE(red_at(img, 51, 40));  // right edge
  EXPECT_FALSE(red_at(img, 52, 60));
  EXPECT_FALSE(red_at(img, 10, 20));
  EXPECT_FALSE(red_at(img, 30, 40)) << "an outline, not filled";
  EXPECT_EQ(count_colour(img, kRedBgr, 1), 2 * (42 + 40) - 4);  // 42 columns x 40 rows, once round
}

TEST(DrawBox, RoundedHalfOpenLeavesTheLastRowAndColumn) {
  cv::Mat img = black(100, 80);
  draw_box(img, Box{10.4, 20.6, 50.5, 60.2}, {kRed, 1, false, BoxPixels::kRoundedHalfOpen});
  EXPECT_TRUE(red_at(img, 10, 21));
  EXPECT_TRUE(red_at(img, 50, 59));
  EXPECT_FALSE(red_at(img, 51, 60));
  EXPECT_FALSE(red_at(img, 51, 40));
  cv::Mat empty = black(100, 80);
  draw_box(empty, Box{10, 10, 10, 30}, {kRed, 1, false, BoxPixels::kRoundedHalfOpen});
  EXPECT_EQ(count_colour(empty, kRedBgr, 1), 0) << "an empty rectangle draws nothing";
}

TEST(DrawBox, TruncatedInclusiveCutsTheFractions) {
  cv::Mat img = black(100, 80);
  draw_box(img, Box{10.4, 20.6, 50.5, 60.2}, {kRed, 1, false, BoxPixels::kTruncatedInclusive});
  EXPECT_TRUE(red_at(img, 10, 20));
  EXPECT_TRUE(red_at(img, 50, 60));
  EXPECT_TRUE(red_at(img, 30, 20));  // top edge on row int(20.6)
  EXPECT_FALSE(red_at(img, 30, 21));
  EXPECT_FALSE(red_at(img, 51, 60));
}

TEST(DrawBox, ThicknessAndSmoothing) {
  cv::Mat thin = black(100, 80), thick = black(100, 80), smooth = black(100, 80);
  const Box b{20, 20, 60, 60};
  draw_box(thin, b, {kRed, 1});
  draw_box(thick, b, {kRed, 3});
  draw_box(smooth, b, {kRed, 3, true});
  EXPECT_GT(count_colour(thick, kRedBgr, 1), 2 * count_colour(thin, kRedBgr, 1));
  // Smoothed edges blend into the background: some pixels are neither red nor black.
  const int partial = static_cast<int>(smooth.total()) - count_colour(smooth, kRedBgr, 1) -
                      count_colour(smooth, cv::Vec3b(0, 0, 0), 1);
  const int partial_sharp = static_cast<int>(thick.total()) - count_colour(thick, kRedBgr, 1) -
                            count_colour(thick, cv::Vec3b(0, 0, 0), 1);
  EXPECT_EQ(partial_sharp, 0);
  EXPECT_GT(partial, 0);
}

// Columns of the band (below row `from`) with any dark ink.
int rightmost_ink(const cv::Mat& img, int from) {
  int right = -1;
  for (int y = from; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (img.at<cv::Vec3b>(y, x)[0] < 128) right = std::max(right, x);
  return right;
}

TEST(CaptionBand, OneRowPerLineUnderACopyOfTheImage) {
  cv::Mat img = black(320, 60);
  draw_box(img, Box{5, 5, 50, 50}, {kRed, 2});
  const CaptionStyle style;  // run --draw's: 18 px lines, 8 px more
  const cv::Mat out = with_caption_band(img, {{"you: a cup"}, {"robot: this one?"}, {"you: yes"}}, style);
  EXPECT_EQ(out.cols, 320);
  EXPECT_EQ(out.rows, 60 + 8 + 3 * 18);
  EXPECT_EQ(cv::norm(out(cv::Rect(0, 0, 320, 60)), img, cv::NORM_INF), 0) << "the image is kept";
  EXPECT_EQ(img.rows, 60) << "the input is not changed";
  EXPECT_GT(rightmost_ink(out, 60), 20);
}

TEST(CaptionBand, AWrappedLineBreaksAtTheWidth) {
  const cv::Mat img(40, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::string text = "one two three four five six seven eight nine ten eleven twelve";
  const CaptionStyle style{0.5, 20, 8, 10, false};
  const cv::Mat wrapped = with_caption_band(img, {{text, {0, 0, 0}, true}}, style);
  const cv::Mat clipped = with_caption_band(img, {{text, {0, 0, 0}, false}}, style);
  EXPECT_EQ(clipped.rows, 40 + 10 + 20);
  EXPECT_GE(wrapped.rows, 40 + 10 + 3 * 20);
  EXPECT_EQ((wrapped.rows - 40 - 10) % 20, 0);
  EXPECT_LE(rightmost_ink(wrapped, 40), 200 - 8) << "wrapped lines keep the right margin";
  EXPECT_GT(rightmost_ink(wrapped, 40), 200 - 40) << "and fill the width";
}

TEST(CaptionBand, AsciiOnlyFoldsBeforeDrawing) {
  const cv::Mat img(10, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  CaptionStyle style;
  style.ascii_only = true;
  const cv::Mat folded = with_caption_band(img, {{"caf\xc3\xa9 \xe2\x98\x95"}}, style);
  const cv::Mat plain = with_caption_band(img, {{"caf? ?"}}, style);
  EXPECT_EQ(cv::norm(folded, plain, cv::NORM_INF), 0);
}

TEST(FoldToAscii, OneQuestionMarkPerCharacterOutsidePrintableAscii) {
  EXPECT_EQ(fold_to_ascii("plain text ~"), "plain text ~");
  EXPECT_EQ(fold_to_ascii("caf\xc3\xa9 \xe2\x98\x95\t!"), "caf? ?" "?!");  // (split: "??!" is a trigraph)
  EXPECT_EQ(fold_to_ascii(""), "");
}

TEST(DrawText, BaselineAtTheGivenRow) {
  cv::Mat img = black(120, 40);
  draw_text(img, "HI", 10, 30, 0.5, kRed, false);
  int lowest = -1, leftmost = img.cols;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (red_at(img, x, y)) lowest = std::max(lowest, y), leftmost = std::min(leftmost, x);
  EXPECT_NEAR(lowest, 30, 1);  // capitals sit on the baseline
  EXPECT_NEAR(leftmost, 10, 2);
}

TEST(WritePng, RoundTripsThePixels) {
  imdial::testing::TempDir dir;
  cv::Mat img = black(64, 48);
  draw_box(img, Box{4, 4, 40, 30}, {kRed, 2});
  ASSERT_TRUE(write_png(img, dir.path() / "a.png").ok());
  const cv::Mat back = image_codecs::imread((dir.path() / "a.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0);
  const Status bad = write_png(img, dir.path() / "no-such-folder" / "a.png");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().str().find("no-such-folder"), std::string::npos) << bad.error().str();
}

}  // namespace
}  // namespace imdial
