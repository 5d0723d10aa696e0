#include "imdial/formats/atomic_file.h"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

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

// -o through a symlink replaces the file it names (existing or not yet), and the link stays.
TEST(AtomicFile, ASymlinkIsFollowedAndStaysALink) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "real");
  testing::spit(dir / "real" / "a.txt", "old");
  std::filesystem::create_symlink("real/a.txt", dir / "link.txt");
  ASSERT_TRUE(write_file_atomically(dir / "link.txt", "new").ok());
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.txt"));
  EXPECT_EQ(testing::slurp(dir / "real" / "a.txt"), "new");
  std::filesystem::create_symlink("real/b.txt", dir / "dangling.txt");
  ASSERT_TRUE(write_file_atomically(dir / "dangling.txt", "made").ok());
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "dangling.txt"));
  EXPECT_EQ(testing::slurp(dir / "real" / "b.txt"), "made");
  EXPECT_EQ(files_in(dir / "real"), 2u);  // no temporary left beside them
}

// A device or a pipe cannot be replaced by a rename: it is written straight into and stays what
// it is (-o /dev/null, -o /dev/stdout, a FIFO another program reads). Shown on a FIFO in a
// temporary folder (a broken build must not get to replace the machine's /dev/null): the reader
// opens it first, without blocking, so the bytes wait in the pipe and a wrong rename reads as "".
TEST(AtomicFile, ADeviceOrAPipeIsWrittenIntoNotReplaced) {
  testing::TempDir dir;
  const auto fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(write_file_atomically(fifo, "through the pipe").ok());
  char buf[64];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  EXPECT_EQ(std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0), "through the pipe");
  EXPECT_EQ(std::filesystem::symlink_status(fifo).type(), std::filesystem::file_type::fifo);
  EXPECT_EQ(files_in(dir.path()), 1u);
}

// A file where the folder should be is named as such.
TEST(AtomicFile, AFileAsTheFolderIsNamed) {
  testing::TempDir dir;
  testing::spit(dir / "d.jsonl", "x");
  auto s = write_file_atomically(dir / "d.jsonl" / "out", "y");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().str(), (dir / "d.jsonl" / "out").string() + ": cannot write: " + (dir / "d.jsonl").string() + " is a file, not a folder");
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
