#include "imdial/formats/json.h"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "imdial/formats/json_read.h"

namespace imdial {
namespace {

// `json` parsed into `parser`'s document.
simdjson::dom::element parse_into(simdjson::dom::parser& parser, std::string_view json) {
  simdjson::dom::element doc;
  EXPECT_FALSE(parser.parse(json).get(doc)) << json;
  return doc;
}

TEST(JsonWriter, CanonicalNumbers) {
  std::string s;
  append_json_number(s, 130.0);
  s += ' ';
  append_json_number(s, 0.1);
  s += ' ';
  append_json_number(s, -0.0);
  s += ' ';
  append_json_number(s, 130.00000000000003);
  s += ' ';
  append_json_number(s, 1e21);
  EXPECT_EQ(s, "130 0.1 0 130.00000000000003 1e+21");
}

TEST(JsonWriter, EscapesOnlyWhatJsonRequires) {
  std::string s;
  append_json_string(s, "a\"b\\c\nd\te\x01 caf\xc3\xa9");
  EXPECT_EQ(s, "\"a\\\"b\\\\c\\nd\\te\\u0001 caf\xc3\xa9\"");
}

TEST(JsonWriter, NestedContainersAndStyles) {
  JsonWriter w;
  w.begin_object().key("a").begin_array().value(1).value(2.5).end_array().key("b").begin_object().end_object();
  w.key("c").value(true).key("d").null().end_object();
  EXPECT_EQ(w.str(), R"({"a":[1,2.5],"b":{},"c":true,"d":null})");
  JsonWriter p(JsonWriter::Style::kPython);
  p.begin_array().begin_object().key("x").value("y").key("n").value(3).end_object().end_array();
  EXPECT_EQ(p.str(), R"([{"x": "y", "n": 3}])");
}

TEST(FieldReader, ReportsFirstProblemWithItsPath) {
  simdjson::dom::parser parser;
  simdjson::dom::element doc;
  ASSERT_FALSE(parser.parse(std::string_view(R"({"a":{"b":[1,"x"]},"c":3})")).get(doc));
  FieldReader r;
  JsonObject o = r.object(doc, "");
  JsonObject a = o.object("a");
  auto v = a.array("b").indices();
  EXPECT_TRUE(v.empty());
  ASSERT_TRUE(r.failed());
  EXPECT_EQ(r.error().field, "a.b[1]");
  EXPECT_EQ(r.error().message, "expected an integer, got a string");
  EXPECT_EQ(o.integer("c"), 0);  // no-op after the first failure
  EXPECT_EQ(r.error().field, "a.b[1]");
}

TEST(FieldReader, UnknownAndMissingKeys) {
  simdjson::dom::parser parser;
  const simdjson::dom::element doc = parse_into(parser, R"({"a":1,"zz":2})");
  {
    FieldReader r;
    JsonObject o = r.object(doc, "");
    EXPECT_EQ(o.integer("a"), 1);
    o.no_other_keys();
    ASSERT_TRUE(r.failed());
    EXPECT_EQ(r.error().field, "zz");
    EXPECT_EQ(r.error().message, "unknown field");
  }
  {
    FieldReader r;
    JsonObject o = r.object(doc, "");
    (void)o.string("name");
    ASSERT_TRUE(r.failed());
    EXPECT_EQ(r.error().str(), "name: missing");
  }
}

TEST(FieldReader, IntegersAcceptIntegralFloatsOnly) {
  simdjson::dom::parser parser;
  const simdjson::dom::element doc = parse_into(parser, R"({"a":3.0,"b":3.5})");
  FieldReader r;
  JsonObject o = r.object(doc, "");
  EXPECT_EQ(o.integer("a"), 3);
  (void)o.integer("b");
  ASSERT_TRUE(r.failed());
  EXPECT_EQ(r.error().str(), "b: expected an integer, got a fractional or out-of-range number");
}

// The one Box codec: what every reader of boxes says about a bad one, and the writer reading back.
std::string box_error(std::string_view json) {
  simdjson::dom::parser parser;
  const simdjson::dom::element doc = parse_into(parser, json);
  FieldReader r;
  JsonObject o = r.object(doc, "");
  (void)o.box("box");
  return r.failed() ? r.error().str() : "";
}

TEST(BoxJson, OneRuleAndOneMessageForEveryBadBox) {
  EXPECT_EQ(box_error(R"({"box":[1,2,3,4]})"), "");
  EXPECT_EQ(box_error(R"({"box":[1,2,3]})"), "box: expected 4 numbers [x1, y1, x2, y2], got 3");
  EXPECT_EQ(box_error(R"({"box":[1,2,3,4,5]})"), "box: expected 4 numbers [x1, y1, x2, y2], got 5");
  EXPECT_EQ(box_error(R"({"box":[1,"2",3,4]})"), "box[1]: expected a number, got a string");
  EXPECT_EQ(box_error(R"({"box":{"x1":1}})"), "box: expected an array, got an object");
  EXPECT_EQ(box_error(R"({"box":null})"), "box: expected an array, got null");
  EXPECT_EQ(box_error(R"({})"), "box: missing");
  // An inverted box is data, not a reading error (validators report it, eval scores it a miss).
  EXPECT_EQ(box_error(R"({"box":[30,40,10,20]})"), "");
  // Numbers out of a double's range never reach the box: the JSON parser refuses them.
  simdjson::dom::parser parser;
  simdjson::dom::element doc;
  EXPECT_TRUE(parser.parse(std::string_view(R"({"box":[1e999,0,1,1]})")).get(doc));
}

TEST(BoxJson, NullIsNoBoxWhereAllowed) {
  simdjson::dom::parser parser;
  const simdjson::dom::element doc = parse_into(parser, R"([null,[0.5,1,639.25,480]])");
  FieldReader r;
  std::vector<std::optional<Box>> got;
  for (auto e : doc.get_array()) got.push_back(r.nullable_box(e, "b"));
  ASSERT_FALSE(r.failed());
  EXPECT_EQ(got, (std::vector<std::optional<Box>>{std::nullopt, Box{0.5, 1, 639.25, 480}}));
}

TEST(BoxJson, WriterAndReaderAgree) {
  const Box b{0.1, 2, 639.999999, 1e-7};
  JsonWriter w;
  w.value(b);
  EXPECT_EQ(w.str(), "[0.1,2,639.999999,1e-07]");
  simdjson::dom::parser parser;
  Box back;
  ASSERT_TRUE(box_from_json(parse_into(parser, w.str()), back));
  EXPECT_EQ(back, b);
  JsonWriter python(JsonWriter::Style::kPython);
  python.value(b);
  EXPECT_EQ(python.str(), "[0.1, 2, 639.999999, 1e-07]");
}

TEST(JsonDocument, MalformedJsonGivesByteOffset) {
  JsonDocument d;
  const std::string text = "[1, 2,\n  , 3]";
  Status s = d.parse(text, "x.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, "x.json");
  EXPECT_EQ(s.error().offset, 9);
  EXPECT_EQ(s.error().str().substr(0, 9), "x.json:@9");
  EXPECT_NE(s.error().message.find("line 2, column 3"), std::string::npos) << s.error().message;
}

TEST(JsonDocument, TrailingGarbageAndTruncation) {
  JsonDocument d;
  Status s = d.parse("{\"a\": 1} x", "t.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().offset, 9);
  Status t = d.parse("{\"a\": [1, 2", "t.json");
  ASSERT_FALSE(t.ok());
  EXPECT_GE(t.error().offset, 0);
  EXPECT_TRUE(d.parse("{\"a\": [1, 2]}", "ok.json").ok());
}

TEST(Error, OneLineRendering) {
  Error e = make_error("bad\nthing", "rounds[0].ask");
  e.file = "d.jsonl";
  e.line = 3;
  EXPECT_EQ(e.str(), "d.jsonl:3: rounds[0].ask: bad thing");
}

}  // namespace
}  // namespace imdial
