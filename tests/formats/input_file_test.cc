// The one input-opening helper: every way a path can fail to be a readable file gives its one line.
#include "imdial/formats/input_file.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace imdial {
namespace {

TEST(InputFile, ReadsBytes) {
  testing::TempDir dir;
  testing::spit(dir / "b", std::string("a\0b", 3));
  auto r = read_input(dir / "b", "a file");
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_EQ(*r, std::string("a\0b", 3));
}

TEST(InputFile, NamesAMissingFile) {
  testing::TempDir dir;
  auto r = read_input(dir / "missing", "a PCD file");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().str(), (dir / "missing").string() + ": no such file");
}

TEST(InputFile, NamesAFolderAndWhatWasExpected) {
  testing::TempDir dir;
  auto r = read_input(dir.path(), "a PCD file");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().str(), dir.path().string() + ": is a folder, not a PCD file");
  std::ifstream in;
  auto s = open_input(dir.path(), "an IM-Dial file", in);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().str(), dir.path().string() + ": is a folder, not an IM-Dial file");
  EXPECT_FALSE(in.is_open());
}

TEST(InputFile, EmptyIsAnErrorOnlyWhenAsked) {
  testing::TempDir dir;
  testing::spit(dir / "e", "");
  EXPECT_TRUE(read_input(dir / "e", "a prompt file").ok());
  auto r = read_input(dir / "e", "a prompt file", /*allow_empty=*/false);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().str(), (dir / "e").string() + ": empty file, not a prompt file");
}

}  // namespace
}  // namespace imdial
