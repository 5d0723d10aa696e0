// The export splitter (converters/src/labelstudio_stream.cc) against a byte-at-a-time reference,
// on random arrays whose strings are full of quotes, backslash runs and brackets, cut into
// chunks of every size: the 64-byte block scanner must find exactly the same elements.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "../../converters/src/labelstudio_stream.h"
#include "support/test_support.h"

namespace imdial::converters::ls {
namespace {

struct Span {
  std::uint64_t offset;
  std::string text;
  bool operator==(const Span&) const = default;
};

// The obvious scanner: one byte at a time, a backslash escapes the next byte.
std::vector<Span> reference_split(const std::string& doc) {
  std::vector<Span> out;
  std::size_t i = doc.find('[') + 1;
  while (true) {
    i = doc.find_first_of("{]", i);
    if (doc[i] == ']') return out;
    int depth = 0;
    bool in_string = false, escaped = false;
    std::size_t j = i;
    for (;; ++j) {
      const char c = doc[j];
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = !in_string;
      else if (in_string) continue;
      else if (c == '{' || c == '[') ++depth;
      else if ((c == '}' || c == ']') && --depth == 0) break;
    }
    out.push_back({i, doc.substr(i, j + 1 - i)});
    i = j + 1;
  }
}

std::string random_string(std::mt19937& rng) {
  static const std::vector<std::string> pieces = {"a", "b", " ", "\\\"", "\\\\", "\\n", "\\u00e9", "{", "}", "[",
                                                  "]", ",", ":", "\xc3\xa9", "\\\\\\\"", "\\/"};
  std::string s = "\"";
  const int n = std::uniform_int_distribution<int>(0, 90)(rng);
  for (int k = 0; k < n; ++k) s += pieces[rng() % pieces.size()];
  return s + "\"";
}

std::string random_value(std::mt19937& rng, int depth) {
  const int kind = std::uniform_int_distribution<int>(0, depth > 3 ? 2 : 4)(rng);
  if (kind == 0) return random_string(rng);
  if (kind == 1) return std::to_string(rng() % 100000);
  if (kind == 2) return "true";
  const int n = std::uniform_int_distribution<int>(0, 5)(rng);
  std::string s = kind == 3 ? "[" : "{";
  for (int k = 0; k < n; ++k) {
    if (k) s += rng() % 2 ? "," : " ,\n ";
    if (kind == 4) s += random_string(rng) + ":";
    s += random_value(rng, depth + 1);
  }
  return s + (kind == 3 ? "]" : "}");
}

std::string random_export(std::mt19937& rng, int tasks) {
  std::string doc = "[\n";
  for (int t = 0; t < tasks; ++t) {
    if (t) doc += ",\n";
    doc += "{\"id\":" + std::to_string(t);
    const int fields = std::uniform_int_distribution<int>(0, 6)(rng);
    for (int f = 0; f < fields; ++f) doc += "," + random_string(rng) + ":" + random_value(rng, 0);
    doc += "}";
  }
  return doc + "\n]\n";
}

std::vector<Span> spans_of(const std::vector<TaskText>& tasks) {
  std::vector<Span> out;
  for (const TaskText& t : tasks) out.push_back({t.offset, std::string(t.text)});
  return out;
}

TEST(LabelStudioSplit, BlockScannerFindsTheSameElementsAsTheReference) {
  std::mt19937 rng(20261216);
  testing::TempDir tmp;
  for (int round = 0; round < 40; ++round) {
    const std::string doc = random_export(rng, 1 + round % 17);
    const std::vector<Span> want = reference_split(doc);
    for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{63}, std::size_t{64}, std::size_t{65},
                              std::size_t{200}, std::size_t{1} << 20}) {
      std::vector<TaskText> got;
      auto st = for_each_task_chunk_in_text(doc, "doc.json", [&](TaskChunk& c) {
        got.insert(got.end(), c.tasks.begin(), c.tasks.end());
        return true;
      }, chunk);
      ASSERT_TRUE(st) << st.error().str();
      ASSERT_EQ(spans_of(got), want) << "text, round " << round << ", chunk " << chunk << "\n" << doc;

      const auto file = tmp / "doc.json";
      testing::spit(file, doc);
      std::vector<Span> from_file;
      bool all_padded = true;
      st = for_each_task_chunk_in_file(file, [&](TaskChunk& c) {
        for (const TaskText& t : c.tasks) {
          from_file.push_back({t.offset, std::string(t.text)});
          all_padded = all_padded && t.padded;
        }
        TaskChunk other;  // taken, as the ingester does: the reader must carry on with a fresh buffer
        std::swap(other, c);
        return true;
      }, nullptr, chunk);
      ASSERT_TRUE(st) << st.error().str();
      ASSERT_EQ(from_file, want) << "file, round " << round << ", chunk " << chunk;
      EXPECT_TRUE(all_padded);
    }
  }
}

TEST(LabelStudioSplit, AnElementCutByTheEndOfFileIsNamedWithItsOffset) {
  testing::TempDir tmp;
  const std::string doc = "[{\"id\":1},{\"id\":\"a\\\\\\\"}]";  // the last string never closes
  testing::spit(tmp / "cut.json", doc);
  std::size_t seen = 0;
  auto st = for_each_task_chunk_in_file(tmp / "cut.json", [&](TaskChunk& c) {
    seen += c.tasks.size();
    return true;
  }, nullptr, 5);
  ASSERT_FALSE(st);
  EXPECT_EQ(seen, 1u);  // the whole task before the cut was handed out first
  EXPECT_NE(st.error().str().find("unexpected end of file inside task 1"), std::string::npos) << st.error().str();
}

}  // namespace
}  // namespace imdial::converters::ls
