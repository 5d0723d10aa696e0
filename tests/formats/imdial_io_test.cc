#include "imdial/formats/imdial_io.h"

#include <gtest/gtest.h>

#include <sstream>

#include "imdial/formats/json_read.h"
#include "imdial/formats/limits.h"
#include "support/test_support.h"

namespace imdial {
namespace {

Record full_record() {
  Record r;
  r.id = "ls-17-40";
  r.split = Split::kTrain;
  r.image = {"images/scene 1.png", 640, 480, std::string(64, 'a')};
  r.cloud = CloudRef{"clouds/scene1.png", CloudFormat::kDepth16Png, Intrinsics{615.5, 615.25, 320, 240.5}, 0.001};
  r.regions = {{{60, 180, 140, 330}, "mug", std::array<int, 4>{94, 374, 218, 686}},
               {{200.25, 210.5, 260, 330}, "", std::array<int, 4>{313, 437, 406, 686}},
               {{10, 10, 50, 50}, "tea box", std::array<int, 4>{16, 21, 78, 104}}};
  r.utterance = "I want a \"hot\" drink\tnow — ☕";
  r.candidates = {0, 1};
  r.rounds = {{1, "Do you want the cup?", "No, the mug.", {0}}, {0, "This one?", "Yes", {0}}};
  r.target = 0;
  r.quant = QuantInfo{1000, "round"};
  r.source = {{"tool", std::string("labelstudio")}, {"task", std::int64_t{17}}, {"ground_truth", false}};
  return r;
}

TEST(ImdialIo, RoundTripIsByteIdenticalWithEveryField) {
  const Record r = full_record();
  const std::string line = format_imdial_record(r);
  auto back = parse_imdial_record(line);
  ASSERT_TRUE(back.ok()) << back.error().str();
  EXPECT_EQ(*back, r);
  EXPECT_EQ(format_imdial_record(*back), line);
}

TEST(ImdialIo, MinimalRecordHasNoOptionalFields) {
  Record r;
  r.id = "t-0";
  r.split = Split::kTestSeen;
  r.image = {"a.png", 640, 480, ""};
  r.regions = {{{1, 2, 3, 4}, "", std::nullopt}};
  r.candidates = {0};
  r.utterance = "I am thirsty";
  const std::string line = format_imdial_record(r);
  EXPECT_EQ(line,
            R"({"imdial":1,"id":"t-0","split":"test-seen","image":{"file":"a.png","width":640,"height":480},)"
            R"("regions":[{"box":[1,2,3,4]}],"utterance":"I am thirsty","candidates":[0],"rounds":[],"target":0})");
  EXPECT_EQ(*parse_imdial_record(line), r);
}

TEST(ImdialIo, NonCanonicalInputReadsAndWritesCanonically) {
  const std::string messy =
      R"( { "target": 0, "rounds": [], "candidates": [0], "utterance": "hi", "regions": [{"box": [1.0, 2, 3e0, 4]}],)"
      R"( "image": {"height": 480, "width": 640, "file": "a.png"}, "split": "val", "id": "x", "imdial": 1 } )";
  auto r = parse_imdial_record(messy);
  ASSERT_TRUE(r.ok()) << r.error().str();
  const std::string canon = format_imdial_record(*r);
  EXPECT_EQ(canon.substr(0, 30), R"({"imdial":1,"id":"x","split":")");
  EXPECT_EQ(format_imdial_record(*parse_imdial_record(canon)), canon);
}

TEST(ImdialIo, ReportsEveryBadRecordWithFileLineAndField) {
  const Record good = full_record();
  Record second = good;
  second.id = "second";
  std::string text = format_imdial_record(good) + "\n";
  text += "{\"imdial\":1,\"id\":\"b\"}\n";                        // line 2: missing split
  text += "\n";                                                  // line 3: blank, skipped
  text += format_imdial_record(second) + "\r\n";                 // line 4: CRLF is fine
  text += "{not json\n";                                         // line 5
  text += format_imdial_record(good) + "\n";                     // line 6: duplicate id
  std::istringstream in(text);
  LoadedDataset d = read_imdial(in, "d.jsonl");
  ASSERT_EQ(d.records.size(), 2u);
  EXPECT_EQ(d.lines, (std::vector<std::int64_t>{1, 4}));
  ASSERT_EQ(d.errors.size(), 3u);
  EXPECT_EQ(d.errors[0].str(), "d.jsonl:2: split: missing");
  EXPECT_EQ(d.errors[1].file, "d.jsonl");
  EXPECT_EQ(d.errors[1].line, 5);
  EXPECT_EQ(d.errors[2].str(), "d.jsonl:6: id: duplicate record id 'ls-17-40'");
}

TEST(ImdialIo, ReferencesAreCheckedUnlessTurnedOff) {
  Record r = full_record();
  r.rounds[1].candidates = {0, 7};
  const std::string line = format_imdial_record(r);
  auto strict = parse_imdial_record(line, {}, "f", 9);
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().str(), "f:9: rounds[1].candidates[1]: region index 7 out of range (3 regions)");
  ReadOptions lenient;
  lenient.check_references = false;
  EXPECT_TRUE(parse_imdial_record(line, lenient).ok());
}

TEST(ImdialIo, VersionMarkerIsRequiredAndChecked) {
  std::string line = format_imdial_record(full_record());
  std::string v2 = line;
  v2.replace(v2.find("\"imdial\":1"), 10, "\"imdial\":2");
  EXPECT_EQ(parse_imdial_record(v2).error().str(), "imdial: unsupported IM-Dial version 2 (this build reads 1)");
  std::string none = "{" + line.substr(line.find("\"id\""));
  EXPECT_EQ(parse_imdial_record(none).error().field, "imdial");
}

TEST(ImdialIo, UnknownFieldsAreRejectedSoNothingIsLostSilently) {
  std::string line = format_imdial_record(full_record());
  line.insert(1, "\"extra\":1,");
  EXPECT_EQ(parse_imdial_record(line).error().str(), "extra: unknown field");
}

// A key given twice is no record: simdjson would take the first, Python's json the last.
TEST(ImdialIo, AKeyGivenTwiceIsAnError) {
  const std::string line = format_imdial_record(full_record());
  std::string twice = line;
  twice.insert(1, "\"id\":\"other\",");
  EXPECT_EQ(parse_imdial_record(twice).error().str(), "id: given twice in one object");
  std::string nested = line;
  const auto at = nested.find("\"width\":");
  ASSERT_NE(at, std::string::npos);
  nested.insert(at, "\"width\":1,");
  EXPECT_EQ(parse_imdial_record(nested).error().str(), "image.width: given twice in one object");
  Record with_source = full_record();
  with_source.source = {{"task", std::int64_t{40}}};
  std::string in_source = format_imdial_record(with_source);
  const auto task = in_source.find("\"task\":40");
  ASSERT_NE(task, std::string::npos);
  in_source.insert(task, "\"task\":41,");
  EXPECT_EQ(parse_imdial_record(in_source).error().str(), "source.task: given twice in one object");
  EXPECT_TRUE(parse_imdial_record(line).ok());
}

TEST(ImdialIo, AByteOrderMarkIsNamed) {
  const std::string line = "\xEF\xBB\xBF" + format_imdial_record(full_record());
  EXPECT_EQ(parse_imdial_record(line).error().str(),
            "the line starts with a UTF-8 byte-order mark (JSON Lines has none: save the file as UTF-8 without BOM)");
}

TEST(ImdialIo, StreamingReaderAndFileRoundTrip) {
  testing::TempDir dir;
  std::vector<Record> recs;
  for (int i = 0; i < 50; ++i) {
    Record r = full_record();
    r.id = "r" + std::to_string(i);
    recs.push_back(r);
  }
  ASSERT_TRUE(write_imdial_file(dir / "d.imdial.jsonl", recs).ok());
  const std::string bytes = testing::slurp(dir / "d.imdial.jsonl");
  LoadedDataset back = read_imdial_file(dir / "d.imdial.jsonl");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back.records, recs);
  ASSERT_TRUE(write_imdial_file(dir / "again.imdial.jsonl", back.records).ok());
  EXPECT_EQ(testing::slurp(dir / "again.imdial.jsonl"), bytes);
  EXPECT_EQ(read_imdial_file(dir / "missing.jsonl").errors.at(0).message, "no such file");
}

TEST(ImdialIo, MapFileWritesNothingWhenAnyRecordFails) {
  testing::TempDir dir;
  std::vector<Record> recs(3, full_record());
  for (int i = 0; i < 3; ++i) recs[i].id = "r" + std::to_string(i);
  ASSERT_TRUE(write_imdial_file(dir / "in.jsonl", recs).ok());
  std::size_t n = 0;
  auto errors = map_imdial_file(dir / "in.jsonl", dir / "out.jsonl", [](Record& r) -> Status {
    if (r.id == "r1") return make_error("refused", "id");
    r.utterance = "changed";
    return {};
  }, &n);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].str(), (dir / "in.jsonl").string() + ":2: id: refused");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.jsonl"));
  errors = map_imdial_file(dir / "in.jsonl", dir / "out.jsonl", [](Record& r) -> Status {
    r.utterance = "changed";
    return {};
  }, &n);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(read_imdial_file(dir / "out.jsonl").records.at(2).utterance, "changed");
}

TEST(ImdialIo, FieldChecks) {
  const std::string base = format_imdial_record(full_record());
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    auto r = parse_imdial_record(s);
    return r.ok() ? std::string("ok") : r.error().str();
  };
  EXPECT_EQ(with("\"split\":\"train\"", "\"split\":\"dev\""),
            "split: unknown split 'dev' (expected train, val, test-seen, test-unseen, test-cluttered or unassigned)");
  EXPECT_EQ(with("[60,180,140,330]", "[60,180,140]"), "regions[0].box: expected 4 numbers [x1, y1, x2, y2], got 3");
  EXPECT_EQ(with("\"width\":640", "\"width\":0"), "image.width: must be positive, got 0");
  EXPECT_EQ(with("\"format\":\"depth16-png\"", "\"format\":\"ply\""),
            "cloud.format: unknown cloud format 'ply' (expected pcd or depth16-png)");
  EXPECT_EQ(with("\"target\":0", "\"target\":-1"), "target: expected a non-negative index, got -1");
  EXPECT_EQ(with("\"ask\":1", "\"ask\":\"1\""), "rounds[0].ask: expected an integer, got a string");
  EXPECT_EQ(with(std::string(64, 'a'), "ABC"), "image.sha256: expected 64 lower-case hex digits");
  EXPECT_EQ(with("\"bins\":[94,374,218,686]", "\"bins\":[94,374,218,1686]"), "regions[0].bins: bin 1686 >= quant.bins");
  EXPECT_EQ(with(",\"quant\":{\"bins\":1000,\"mode\":\"round\"}", ""), "quant: missing (regions carry bins)");
  EXPECT_EQ(with("\"task\":17", "\"task\":[17]"), "source.task: expected a string, an integer or a boolean, got an array");
}

}  // namespace
}  // namespace imdial

namespace imdial {
namespace {

TEST(ImdialLimits, OverlongRecordIsRefusedAndReadingGoesOn) {
  Record r = full_record();
  std::string text = std::string(limits::kMaxRecordBytes + 10, ' ') + "\n" + format_imdial_record(r) + "\n";
  std::istringstream in(text);
  LoadedDataset d = read_imdial(in, "big.jsonl");
  ASSERT_EQ(d.errors.size(), 1u);
  EXPECT_EQ(d.errors[0].str(), "big.jsonl:1: record longer than the limit of 16777216 bytes");
  EXPECT_EQ(d.records.size(), 1u);
  EXPECT_EQ(d.lines.at(0), 2);
}

TEST(ImdialLimits, DeepNestingIsRefusedNotRecursed) {
  std::string deep = R"({"imdial":1,"id":"x","source":)" + std::string(100000, '[') + std::string(100000, ']') + "}";
  auto r = parse_imdial_record(deep);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().str().substr(0, 22), "JSON nested too deeply");
  JsonDocument doc;
  Status s = doc.parse(std::string(5000, '[') + std::string(5000, ']'), "deep.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message.substr(0, 22), "JSON nested too deeply");
}

TEST(ImdialLimits, TooManyRegionsAndTooLongTexts) {
  Record r = full_record();
  r.regions.assign(limits::kMaxRegions + 1, r.regions[0]);
  EXPECT_EQ(parse_imdial_record(format_imdial_record(r)).error().str(), "regions: 4097 regions, more than the limit of 4096");
  Record t = full_record();
  t.rounds[1].answer = std::string(limits::kMaxTextBytes + 1, 'a');
  EXPECT_EQ(parse_imdial_record(format_imdial_record(t)).error().str(),
            "rounds[1].answer: text of 65537 bytes, more than the limit of 65536");
  Record i = full_record();
  i.image.width = 40000;
  EXPECT_EQ(parse_imdial_record(format_imdial_record(i)).error().field, "image");
}

}  // namespace
}  // namespace imdial
