#include <gtest/gtest.h>

#include <atomic>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "imdial/formats/line_blocks.h"
#include "imdial/formats/lines.h"

namespace imdial {
namespace {

struct Read {
  std::vector<std::string> lines;
  std::vector<std::int64_t> numbers;
  std::vector<bool> overlong;
};

Read read_all(const std::string& text, std::size_t max_line) {
  std::istringstream in(text);
  LineReader reader(in, max_line);
  Read r;
  std::string_view line;
  bool overlong = false;
  while (reader.next(line, overlong)) {
    r.lines.emplace_back(line);
    r.numbers.push_back(reader.line_number());
    r.overlong.push_back(overlong);
  }
  EXPECT_FALSE(reader.bad());
  return r;
}

TEST(LineReader, SplitsOnNewlinesAndStripsOneCarriageReturn) {
  Read r = read_all("a\r\nbb\n\n  \nlast", 100);
  EXPECT_EQ(r.lines, (std::vector<std::string>{"a", "bb", "", "  ", "last"}));
  EXPECT_EQ(r.numbers, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  EXPECT_TRUE(read_all("", 100).lines.empty());
  EXPECT_EQ(read_all("x\n", 100).lines, std::vector<std::string>{"x"});  // no phantom last line
  EXPECT_EQ(read_all("x\r\r\n", 100).lines, std::vector<std::string>{"x\r"});
  EXPECT_TRUE(is_blank_line(" \t"));
  EXPECT_FALSE(is_blank_line(" x"));
}

TEST(LineReader, OverlongLinesAreReportedWithoutTheirTextAndReadingGoesOn) {
  Read r = read_all("short\n" + std::string(50, 'x') + "\nnext\n" + std::string(11, 'y'), 10);
  ASSERT_EQ(r.lines.size(), 4u);
  EXPECT_EQ(r.overlong, (std::vector<bool>{false, true, false, true}));
  EXPECT_EQ(r.lines[1], "");
  EXPECT_EQ(r.lines[2], "next");
  EXPECT_EQ(r.numbers[3], 4);
  EXPECT_FALSE(read_all(std::string(10, 'z'), 10).overlong[0]);  // exactly the limit is fine
}

TEST(LineReader, LinesAcrossItsOneMebibyteReadsComeBackWhole) {
  std::string text;
  std::vector<std::string> expected;
  for (int i = 0; i < 40; ++i) {
    expected.push_back(std::string(100000 + i * 997, static_cast<char>('a' + i % 26)));
    text += expected.back() + "\n";
  }
  Read r = read_all(text, 1 << 20);
  EXPECT_EQ(r.lines, expected);
  // A 3 MiB line against a 1 MiB limit: dropped, and the next line is intact.
  Read big = read_all(std::string(3 << 20, 'q') + "\nafter\n", 1 << 20);
  EXPECT_EQ(big.overlong, (std::vector<bool>{true, false}));
  EXPECT_EQ(big.lines[1], "after");
}

// Each block's lines as "number:text"; consumed in order, so the joined output must equal a
// sequential read whatever the thread count and block size.
std::vector<std::string> via_blocks(const std::string& text, unsigned threads, std::size_t block_bytes) {
  std::istringstream in(text);
  std::vector<std::string> out;
  std::atomic<int> blocks{0};
  const bool ok = for_each_line_block(
      in, 64, threads,
      [&](const LineBlock& b) {
        ++blocks;
        std::vector<std::string> v;
        for (const auto& l : b.lines)
          v.push_back(std::to_string(l.number) + ":" + (l.overlong ? "<long>" : std::string(b.view(l))));
        return v;
      },
      [&](std::vector<std::string>&& v) { out.insert(out.end(), v.begin(), v.end()); }, block_bytes);
  EXPECT_TRUE(ok);
  if (block_bytes < text.size() / 4) {
    EXPECT_GT(blocks.load(), 3);
  }
  return out;
}

TEST(LineBlocks, ResultsComeInFileOrderOnAnyNumberOfThreads) {
  std::string text;
  std::vector<std::string> expected;
  for (int i = 1; i <= 20000; ++i) {
    std::string line = (i % 997 == 0) ? std::string(100, 'L') : "line " + std::to_string(i);
    text += line + (i % 3 == 0 ? "\r\n" : "\n");
    expected.push_back(std::to_string(i) + ":" + (line.size() > 64 ? "<long>" : line));
  }
  EXPECT_EQ(via_blocks(text, 1, 4096), expected);
  EXPECT_EQ(via_blocks(text, 2, 4096), expected);
  EXPECT_EQ(via_blocks(text, 8, 1000), expected);
  EXPECT_EQ(via_blocks(text, 3, 1 << 20), expected);  // one block
  EXPECT_TRUE(via_blocks("", 4, 100).empty());
}

TEST(LineBlocks, AWorkersExceptionReachesTheCallerOnce) {
  std::string text;
  for (int i = 0; i < 5000; ++i) text += "line " + std::to_string(i) + "\n";
  for (unsigned threads : {1u, 2u, 4u}) {
    std::istringstream in(text);
    int consumed = 0;
    auto run = [&] {
      for_each_line_block(
          in, 64, threads,
          [](const LineBlock& b) {
            for (const auto& l : b.lines)
              if (l.number == 2500) throw std::bad_alloc();  // as out of memory would
            return b.lines.size();
          },
          [&](std::size_t) { ++consumed; }, 1000);
    };
    EXPECT_THROW(run(), std::bad_alloc) << threads << " threads";
    EXPECT_GT(consumed, 0);  // the blocks before the failing one were consumed, in order
  }
}

}  // namespace
}  // namespace imdial
