// PCD reader: round trips over every encoding, PCL-written files, and malformed inputs that
// PCL 1.13 crashes on or silently accepts, each with its exact one-line error.
#include <gtest/gtest.h>

#include "support/test_support.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "imdial/formats/atomic_file.h"
#include "imdial/grasp/cloud.h"

namespace imdial::grasp {
namespace {

OrganizedCloud small_cloud(bool colors, bool labels) {
  OrganizedCloud c;
  c.width = 4;
  c.height = 3;
  for (int i = 0; i < 12; ++i) {
    c.points.push_back(i == 5 ? Eigen::Vector3f::Constant(NAN) : Eigen::Vector3f(0.01f * i, -0.02f * i, 0.5f + 0.001f * i));
    if (colors) c.colors.push_back({static_cast<std::uint8_t>(10 * i), static_cast<std::uint8_t>(255 - i), 7});
    if (labels) c.labels.push_back(i < 6 ? 1 : 20 + i);
  }
  return c;
}

void expect_same(const OrganizedCloud& a, const OrganizedCloud& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.valid(i)) {
      EXPECT_FALSE(b.valid(i)) << i;
      continue;
    }
    EXPECT_EQ(a.points[i], b.points[i]) << i;
  }
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.labels, b.labels);
}

class PcdRoundTrip : public ::testing::TestWithParam<std::tuple<PcdEncoding, bool, bool>> {};

TEST_P(PcdRoundTrip, WriteThenRead) {
  const auto [enc, colors, labels] = GetParam();
  const OrganizedCloud c = small_cloud(colors, labels);
  const std::string bytes = format_pcd(c, enc);
  auto back = parse_pcd(bytes, "mem.pcd");
  ASSERT_TRUE(back.ok()) << back.error().str();
  expect_same(c, *back);
}

INSTANTIATE_TEST_SUITE_P(All, PcdRoundTrip,
                         ::testing::Combine(::testing::Values(PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed),
                                          ::testing::Bool(), ::testing::Bool()));

std::string header(std::string fields, std::string size, std::string type, int w, int h, std::string data,
                   std::string points = "") {
  std::string cnt;
  for (char ch : size)
    if (ch != ' ') cnt += cnt.empty() ? "1" : " 1";
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + cnt + "\nWIDTH " +
         std::to_string(w) + "\nHEIGHT " + std::to_string(h) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         (points.empty() ? std::to_string(w * h) : points) + "\nDATA " + data + "\n";
}

std::string err(std::string_view bytes) {
  auto r = parse_pcd(bytes, "bad.pcd");
  return r.ok() ? "ok" : r.error().str();
}

TEST(PcdMalformed, EmptyFile) { EXPECT_EQ(err(""), "bad.pcd: header: empty file"); }

TEST(PcdMalformed, HeaderlessText) {
  EXPECT_EQ(err("hello world\n1 2 3\n"), "bad.pcd:1: header: 'hello' is not a PCD header keyword (not a PCD file?)");
}

TEST(PcdMalformed, BinaryGarbage) {
  std::string g("\x89PNG\r\n\x1a\n\0\0\0", 11);
  EXPECT_EQ(err(g), "bad.pcd:1: header: '?PNG' is not a PCD header keyword (not a PCD file?)");
}

TEST(PcdMalformed, HeaderOnly) {
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 2, 1, "binary")),
            "bad.pcd:@121: data: truncated: binary data is 0 bytes, POINTS 2 x 12 B needs 24");
}

TEST(PcdMalformed, NoDataLine) {
  EXPECT_EQ(err("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"), "bad.pcd: DATA: missing DATA line in the header");
}

TEST(PcdMalformed, BinaryTruncatedByOneByte) {
  std::string f = format_pcd(small_cloud(false, false), PcdEncoding::kBinary);
  f.pop_back();
  EXPECT_EQ(err(f), "bad.pcd:@165: data: truncated: binary data is 143 bytes, POINTS 12 x 12 B needs 144");
}

TEST(PcdMalformed, PointsLies) {
  // POINTS != W*H, and a header claiming 2e9 points (PCL allocates before checking).
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 2, 1, "ascii", "3") + "1 2 3\n4 5 6\n"),
            "bad.pcd: POINTS: 3 != WIDTH * HEIGHT = 2 * 1");
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 2000000000, 1, "binary") + "abc"),
            "bad.pcd: POINTS: 2000000000 points is above the limit of 50000000");
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 1000, 1000, "ascii") + "1 2 3\n"),
            "bad.pcd:@132: POINTS: 1000000 points cannot fit in the 6 bytes of ascii data");
}

TEST(PcdMalformed, AsciiShortAndNonNumeric) {
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 3, 1, "ascii") + "1 2 3\n4 5 6\n"),
            "bad.pcd:12: data: POINTS says 3 but the file ends after 2 rows");
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 2, 1, "ascii") + "1 2 3\n1 2 foo\n"),
            "bad.pcd:12: data: column 3 (z): 'foo' is not a number");
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 1, 1, "ascii") + "1 2\n"), "bad.pcd:11: data: expected 3 values, found 2");
}

TEST(PcdMalformed, NoXyzOrWrongTypes) {
  EXPECT_EQ(err(header("a b c", "4 4 4", "F F F", 1, 1, "ascii") + "1 2 3\n"),
            "bad.pcd:2: FIELDS: no 'x' field (x, y and z are required)");
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F Q", 1, 1, "ascii") + "1 2 3\n"),
            "bad.pcd:4: TYPE: field 'z': type 'Q' is not I, U or F");
  EXPECT_EQ(err(header("x y z", "4 4 8", "F F F", 1, 1, "ascii") + "1 2 3\n"),
            "bad.pcd:2: FIELDS: field 'z' must be F 4 COUNT 1, is F 8 COUNT 1");
  EXPECT_EQ(err("VERSION 0.7\nFIELDS x y z\nSIZE 4 4\n"), "bad.pcd:3: SIZE: 2 sizes for 3 FIELDS");
  EXPECT_EQ(err(header("x y z", "4 4 4", "F F F", 1, 1, "foo")), "bad.pcd:10: DATA: 'foo' is not ascii, binary or binary_compressed");
}

TEST(PcdMalformed, BadCompressedPayload) {
  const std::string good = format_pcd(small_cloud(true, false), PcdEncoding::kBinaryCompressed);
  const std::size_t data = good.find("DATA binary_compressed\n") + 23;
  std::string f = good;
  f.resize(data + 4);
  EXPECT_EQ(err(f), "bad.pcd:@" + std::to_string(data) + ": data: truncated: binary_compressed data needs an 8-byte size header, found 4 bytes");
  f = good;
  f.resize(good.size() - 5);
  EXPECT_NE(err(f).find("data: truncated: compressed size"), std::string::npos) << err(f);
  f = good;
  std::uint32_t wrong = 999;
  std::memcpy(f.data() + data + 4, &wrong, 4);
  EXPECT_EQ(err(f), "bad.pcd:@" + std::to_string(data + 4) + ": data: uncompressed size 999 != POINTS 12 x 16 B = 192");
  f = good;
  for (std::size_t i = data + 8; i < f.size(); ++i) f[i] = static_cast<char>(0xff);  // back references before the start
  EXPECT_NE(err(f).find("data: corrupt LZF payload"), std::string::npos) << err(f);
}

TEST(PcdFile, ReadNamesTheFile) {
  const ::imdial::testing::TempDir tmp;  // per process: concurrent test runs must not share paths
  const auto dir = tmp / "pcd_file";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(write_pcd(dir / "c.pcd", small_cloud(true, true), PcdEncoding::kBinaryCompressed).ok());
  auto r = read_pcd(dir / "c.pcd");
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_EQ(r->valid_count(), 11u);
  ASSERT_TRUE(write_file_atomically(dir / "e.pcd", "").ok());
  EXPECT_EQ(read_pcd(dir / "e.pcd").error().str(), (dir / "e.pcd").string() + ": header: empty file");
}

TEST(PcdReal, MosdSceneHasLabelsAndColours) {
  // The repo's copy of the mOSD scene (data/sample/README.md), so the test runs on a fresh clone.
  const std::filesystem::path f = std::filesystem::path(IMDIAL_SOURCE_DIR) / "data/sample/scenes/learn0.pcd";
  auto r = read_pcd(f);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_EQ(r->width, 640);
  EXPECT_EQ(r->height, 480);
  EXPECT_TRUE(r->has_labels());
  EXPECT_TRUE(r->has_colors());
  EXPECT_GT(r->valid_count(), 150000u);
}

TEST(DepthPng, CloudFromDepthUsesIntrinsics) {
  std::vector<std::uint16_t> d(640 * 480, 0);
  d[240 * 640 + 320] = 1000;  // the principal point at 1 m
  d[0] = 500;
  OrganizedCloud c = cloud_from_depth(d, 640, 480, kD435Intrinsics, kD435DepthScale);
  EXPECT_EQ(c.valid_count(), 2u);
  EXPECT_NEAR(c.points[240 * 640 + 320].z(), 1.0, 1e-6);
  EXPECT_NEAR(c.points[240 * 640 + 320].x(), 0.0, 1e-6);
  EXPECT_NEAR(c.points[0].x(), -320 * 0.5 / 615, 1e-6);
  EXPECT_NEAR(c.points[0].y(), -240 * 0.5 / 615, 1e-6);
  auto k = estimate_intrinsics(c);
  EXPECT_FALSE(k.has_value());  // two points are too few
}

}  // namespace
}  // namespace imdial::grasp
