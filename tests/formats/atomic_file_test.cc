#include "imdial/formats/atomic_file.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace imdial {
namespace {

std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, CommitReplacesTheTarget) {
  testing::TempDir dir;
  testing::spit(dir / "out", "old");
  ASSERT_TRUE(write_file_atomically(dir / "out", "new contents").ok());
  EXPECT_EQ(testing::slurp(dir / "out"), "new contents");
  EXPECT_EQ(files_in(dir.path()), 1u);
}

TEST(AtomicFile, UncommittedWriteLeavesTheOldFileAndNoTemporary) {
  testing::TempDir dir;
  testing::spit(dir / "out", "old");
  {
    AtomicFile f;
    ASSERT_TRUE(f.open(dir / "out").ok());
    f.stream() << "half a fi";
    EXPECT_EQ(files_in(dir.path()), 2u);  // target + temporary
  }
  EXPECT_EQ(testing::slurp(dir / "out"), "old");
  EXPECT_EQ(files_in(dir.path()), 1u);
}

// Writing back early changes nothing visible: the target is still the old file until commit, an
// abort still leaves it, and a commit has every byte.
TEST(AtomicFile, StartingWritebackEarlyKeepsTheFileAtomic) {
  testing::TempDir dir;
  testing::spit(dir / "out", "old");
  std::string want;
  {
    AtomicFile f;
    ASSERT_TRUE(f.open(dir / "out").ok());
    f.stream() << std::string(5000, 'a');
    f.start_writeback(0);
    f.stream() << std::string(3, 'b');
    f.start_writeback(1u << 20);  // below the threshold: nothing to do
    EXPECT_EQ(testing::slurp(dir / "out"), "old");
  }
  EXPECT_EQ(testing::slurp(dir / "out"), "old");
  EXPECT_EQ(files_in(dir.path()), 1u);
  AtomicFile f;
  ASSERT_TRUE(f.open(dir / "out").ok());
  for (int k = 0; k < 50; ++k) {
    const std::string piece(1000 + k, static_cast<char>('a' + k % 26));
    f.stream() << piece;
    want += piece;
    f.start_writeback(k % 3 == 0 ? 0 : 4096);
  }
  ASSERT_TRUE(f.commit().ok());
  EXPECT_EQ(testing::slurp(dir / "out"), want);
  EXPECT_EQ(files_in(dir.path()), 1u);
}

TEST(AtomicFile, MissingFolderIsAnErrorNamingTheFile) {
  testing::TempDir dir;
  Status s = write_file_atomically(dir / "nope" / "out", "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, (dir / "nope" / "out").string());
  EXPECT_NE(s.error().message.find("does not exist"), std::string::npos);
}

}  // namespace
}  // namespace imdial
