#include "imdial/formats/box.h"
#include "imdial/formats/text.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace imdial {
namespace {

TEST(Iou, IdenticalBoxesAlmostOneBecauseOfEpsilon) {
  Box a{0, 0, 10, 10};
  EXPECT_DOUBLE_EQ(iou(a, a), 100.0 / (100.0 + 1e-6));
  EXPECT_LT(iou(a, a), 1.0);
}

TEST(Iou, HandComputedPartialOverlap) {
  // inter = 5 x 5 = 25; union = 100 + 100 - 25 = 175.
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {5, 5, 15, 15}), 25.0 / (175.0 + 1e-6));
}

TEST(Iou, NoPlusOnePixel) {
  // A 1-pixel-wide box has width 1 (x2 - x1), not 2.
  EXPECT_DOUBLE_EQ(iou({0, 0, 1, 1}, {0, 0, 1, 1}), 1.0 / (1.0 + 1e-6));
}

TEST(Iou, DisjointAndTouchingBoxesHaveZeroIntersection) {
  EXPECT_EQ(iou({0, 0, 10, 10}, {20, 20, 30, 30}), 0.0);
  EXPECT_EQ(iou({0, 0, 10, 10}, {10, 0, 20, 10}), 0.0);  // touching edges
}

TEST(Box, ClipAndRescale) {
  EXPECT_EQ(clip({-5, 10, 700, 500}, {640, 480}), (Box{0, 10, 640, 480}));
  EXPECT_EQ(rescale({64, 48, 320, 240}, {640, 480}, {512, 512}), (Box{51.2, 51.2, 256, 256}));
  EXPECT_FALSE((Box{3, 0, 2, 5}).proper());
  EXPECT_TRUE((Box{0, 0, 1, 1}).proper());
}

TEST(Box, EncloseRotatedAboutTopLeftCornerClockwise) {
  // 90 degrees clockwise on screen (y down): width now points down, height to the left.
  Box b = enclose_rotated(100, 50, 40, 20, 90);
  EXPECT_NEAR(b.x1, 80, 1e-9);
  EXPECT_NEAR(b.y1, 50, 1e-9);
  EXPECT_NEAR(b.x2, 100, 1e-9);
  EXPECT_NEAR(b.y2, 90, 1e-9);
  Box same = enclose_rotated(100, 50, 40, 20, 0);
  EXPECT_EQ(same, (Box{100, 50, 140, 70}));
}

TEST(Box, ToStringIsShortest) { EXPECT_EQ(to_string(Box{60, 180.5, 140, 330.25}), "60,180.5,140,330.25"); }

TEST(SplitFourNumbers, EveryFieldExactlyOneNumber) {
  auto n = split_four_numbers("1,2.5,-3,1e2");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->tokens[1], "2.5");
  EXPECT_EQ(n->values[3], 100);
  EXPECT_TRUE(split_four_numbers("nan,1,2,inf"));  // numbers to from_chars; the commands judge them
  for (const char* bad : {"1,2,3", "1,2,3,4,5", "1,2,3,", ",1,2,3", "1, 2,3,4", "1,2,3,4x", "1e,2,3,4", ""})
    EXPECT_FALSE(split_four_numbers(bad)) << bad;
  auto b = box_from_text("10,20,30,40");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, (Box{10, 20, 30, 40}));
  EXPECT_EQ(box_from_text("1,2,3").error().message, "'1,2,3' is not a box x1,y1,x2,y2");
}

TEST(NaturalLess, DigitRunsAsNumbers) {
  EXPECT_TRUE(natural_less("learn3", "learn12"));
  EXPECT_FALSE(natural_less("learn12", "learn3"));
  EXPECT_TRUE(natural_less("ls-9", "ls-10"));
  EXPECT_TRUE(natural_less("ls-10", "ls-10-2"));  // a renamed duplicate after its original
  EXPECT_TRUE(natural_less("ls-10-2", "ls-11"));
  EXPECT_TRUE(natural_less("7", "07"));  // equal numbers: fewer leading zeros first
  EXPECT_FALSE(natural_less("07", "7"));
  EXPECT_TRUE(natural_less("a007b", "a8"));
  EXPECT_TRUE(natural_less("a", "b"));
  EXPECT_TRUE(natural_less("a", "a1"));
  EXPECT_FALSE(natural_less("x", "x"));
  EXPECT_TRUE(natural_less("99999999999999999999998", "99999999999999999999999"));  // no overflow
  // A strict weak order: sorting a shuffled set gives one order.
  std::vector<std::string> v = {"ls-10", "ls-9", "a", "ls-010", "ls-1", "b2", "b10", "ls-10-2", ""};
  std::sort(v.begin(), v.end(), [](const std::string& x, const std::string& y) { return natural_less(x, y); });
  EXPECT_EQ(v, (std::vector<std::string>{"", "a", "b2", "b10", "ls-1", "ls-9", "ls-10", "ls-010", "ls-10-2"}));
}

TEST(BoxFromText, CoordinatesMustBeFinite) {
  EXPECT_EQ(box_from_text("nan,1,2,3").error().message, "coordinate nan is not a finite number");
  EXPECT_FALSE(box_from_text("0,0,inf,1").ok());
  EXPECT_EQ(to_string(*box_from_text(to_string(Box{0.5, 1, 639.25, 480}))), "0.5,1,639.25,480");
}

}  // namespace
}  // namespace imdial
