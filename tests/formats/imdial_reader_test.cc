// The one IM-Dial reader (formats/imdial_reader.h): file order and line-ordered errors on any
// number of threads and blocks, duplicate ids, the errors a consumer sees, projection, stopping,
// and the messages for files that cannot be read.
#include "imdial/formats/imdial_reader.h"

#include <gtest/gtest.h>

#include <sstream>

#include "support/test_support.h"

namespace imdial {
namespace {

std::string record_line(const std::string& id) {
  Record r;
  r.id = id;
  r.split = Split::kVal;
  r.image = {"a.png", 640, 480, ""};
  r.regions = {{{1, 2, 3, 4}, "cup", std::nullopt}};
  r.candidates = {0};
  r.utterance = "I am thirsty";
  return format_imdial_record(r);
}

// 300 lines: records, a bad line every 7th, a blank line every 11th, a repeated id every 13th.
std::string mixed_file() {
  std::string text;
  for (int i = 0; i < 300; ++i) {
    if (i % 7 == 3) text += "{\"imdial\":1,\"id\":\"bad\"}\n";
    else if (i % 11 == 5) text += "   \n";
    else if (i % 13 == 6) text += record_line("r" + std::to_string(i - 1)) + "\n";
    else text += record_line("r" + std::to_string(i)) + "\n";
  }
  return text;
}

struct Seen {
  std::vector<std::pair<std::string, std::int64_t>> records;
  std::vector<std::string> errors;
  bool operator==(const Seen&) const = default;
};

Seen read_with(const std::string& text, unsigned threads, std::size_t block_bytes) {
  std::istringstream in(text);
  ImdialReader reader({}, threads, block_bytes);
  Seen seen;
  const Status s = reader.read(in, "d.jsonl", [&](Record&& r, std::int64_t line) { seen.records.emplace_back(r.id, line); });
  EXPECT_TRUE(s.ok());
  for (const Error& e : reader.errors()) seen.errors.push_back(e.str());
  return seen;
}

TEST(ImdialReader, ThreadsAndBlocksChangeNothing) {
  const std::string text = mixed_file();
  const Seen one = read_with(text, 1, 1u << 20);
  ASSERT_FALSE(one.records.empty());
  ASSERT_FALSE(one.errors.empty());
  for (unsigned threads : {1u, 2u, 5u})
    for (std::size_t block : {std::size_t{200}, std::size_t{4096}, std::size_t{1} << 20})
      EXPECT_EQ(read_with(text, threads, block), one) << threads << " threads, blocks of " << block << " bytes";
}

TEST(ImdialReader, ErrorsComeInLineOrderWithDuplicateIds) {
  const std::string text = record_line("a") + "\n" + "not json\n" + record_line("a") + "\n" + record_line("b") + "\n" +
                           "{\"imdial\":2}\n";
  const Seen seen = read_with(text, 3, 64);
  EXPECT_EQ(seen.records, (std::vector<std::pair<std::string, std::int64_t>>{{"a", 1}, {"b", 4}}));
  ASSERT_EQ(seen.errors.size(), 3u);
  EXPECT_EQ(seen.errors[0].rfind("d.jsonl:2: ", 0), 0u) << seen.errors[0];
  EXPECT_EQ(seen.errors[1], "d.jsonl:3: id: duplicate record id 'a'");
  EXPECT_EQ(seen.errors[2], "d.jsonl:5: imdial: unsupported IM-Dial version 2 (this build reads 1)");
}

TEST(ImdialReader, UniqueIdsCanBeLeftToTheValidators) {
  const std::string text = record_line("a") + "\n" + record_line("a") + "\n";
  std::istringstream in(text);
  ReadOptions o;
  o.check_unique_ids = false;
  ImdialReader reader(o);
  int n = 0;
  ASSERT_TRUE(reader.read(in, "d.jsonl", [&](Record&&, std::int64_t) { ++n; }).ok());
  EXPECT_EQ(n, 2);
  EXPECT_TRUE(reader.errors().empty());
}

TEST(ImdialReader, AConsumerSeesTheErrorsOfEarlierLinesOnly) {
  // Record 1, a bad line, record 3: when record 1 is consumed no error is known yet, when record 3
  // is, one is; in one block and in many, on several threads.
  const std::string text = record_line("a") + "\n" + "[1]\n" + record_line("b") + "\n";
  for (std::size_t block : {std::size_t{16}, std::size_t{1} << 20}) {
    std::istringstream in(text);
    ImdialReader reader({}, 2, block);
    std::vector<std::size_t> errors_before;
    ASSERT_TRUE(reader.read(in, "d.jsonl", [&](Record&&, std::int64_t) { errors_before.push_back(reader.errors().size()); }).ok());
    EXPECT_EQ(errors_before, (std::vector<std::size_t>{0, 1})) << block;
  }
}

TEST(ImdialReader, ProjectionRunsBeforeTheConsumer) {
  std::istringstream in(record_line("a") + "\n" + record_line("bb") + "\n");
  ImdialReader reader({}, 2, 16);
  std::vector<std::size_t> sizes;
  ASSERT_TRUE(reader.read(in, "d.jsonl", [](Record&& r) { return r.id.size(); },
                          [&](std::size_t n, std::int64_t) { sizes.push_back(n); })
                  .ok());
  EXPECT_EQ(sizes, (std::vector<std::size_t>{1, 2}));
}

TEST(ImdialReader, AConsumerReturningFalseStopsTheReading) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += record_line("r" + std::to_string(i)) + "\n";
  text += "bad\n";
  std::istringstream in(text);
  ImdialReader reader({}, 2, 256);
  int n = 0;
  ASSERT_TRUE(reader.read(in, "d.jsonl", [&](Record&&, std::int64_t) { return ++n < 10; }).ok());
  EXPECT_EQ(n, 10);
  EXPECT_TRUE(reader.errors().empty());  // the bad last line was never reported
}

TEST(ImdialReader, FilesThatCannotBeReadAreOneErrorEach) {
  testing::TempDir dir;
  ImdialReader reader;
  auto never = [](Record&&, std::int64_t) { ADD_FAILURE() << "no record expected"; };
  EXPECT_EQ(reader.read(dir / "none.jsonl", never).error().str(), (dir / "none.jsonl").string() + ": no such file");
  EXPECT_EQ(reader.read(dir.path(), never).error().str(), dir.path().string() + ": is a folder, not an IM-Dial file");
  EXPECT_TRUE(reader.errors().empty());
  // The convenience form puts it after the bad lines.
  testing::spit(dir / "d.jsonl", "x\n");
  LoadedDataset d = read_imdial_file(dir / "d.jsonl");
  ASSERT_EQ(d.errors.size(), 1u);
  EXPECT_EQ(d.errors[0].line, 1);
  EXPECT_EQ(read_imdial_file(dir.path()).errors.at(0).message, "is a folder, not an IM-Dial file");
}

}  // namespace
}  // namespace imdial
