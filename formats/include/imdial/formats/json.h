// The one JSON writer of imdial. Output is canonical: keys in the order the caller writes them,
// numbers in the shortest form that reads back to the same double (integral values without ".0"),
// strings as UTF-8 with only the escapes JSON requires. Reading goes through json_read.h (simdjson).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/box.h"

namespace imdial {

// Appends the JSON string literal for `text` (with quotes) to `out`.
void append_json_string(std::string& out, std::string_view text);
// Appends the shortest round-trip form of a finite double (-0 is written as 0).
void append_json_number(std::string& out, double value);

class JsonWriter {
 public:
  // Separators: compact ("," and ":") for JSON Lines; `python` mimics Python's json.dump
  // defaults (", " and ": "), used where a file is meant to look like the reference's.
  enum class Style { kCompact, kPython };
  explicit JsonWriter(Style style = Style::kCompact) : style_(style) {}
  // Appends to `buffer` (e.g. one reused for many documents); take() hands it back.
  JsonWriter(std::string buffer, Style style) : style_(style), out_(std::move(buffer)) {}

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);
  JsonWriter& value(std::string_view text);
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(const std::string& text) { return value(std::string_view(text)); }
  JsonWriter& value(double number);
  JsonWriter& value(int number) { return value(static_cast<std::int64_t>(number)); }
  JsonWriter& value(std::int64_t number);
  JsonWriter& value(bool flag);
  // A box as [x1, y1, x2, y2], the one Box writer (json_read.h's box_from_json reads it back). The
  // corners must be finite.
  JsonWriter& value(const Box& box);
  JsonWriter& null();
  // A value that is already valid JSON text.
  JsonWriter& raw(std::string_view json);

  const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }
  void clear() {
    out_.clear();
    first_.clear();
    after_key_ = false;
  }

 private:
  void separate();
  Style style_;
  std::string out_;
  std::vector<bool> first_;  // per open container: nothing written yet
  bool after_key_ = false;
};

}  // namespace imdial
