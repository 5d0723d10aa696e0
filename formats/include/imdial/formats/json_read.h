// Reading JSON values field by field with paths for error messages, over simdjson's DOM.
// Include only from .cc files: simdjson.h is heavy.
//
// Usage: the first problem is kept and later calls become no-ops, so parsing code reads linearly:
//   FieldReader r(path_prefix);
//   JsonObject o = r.object(element, "");
//   std::string id = o.string("id");
//   ...
//   o.no_other_keys();
//   if (r.failed()) return r.error();
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <simdjson.h>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"

namespace imdial {

class JsonObject;
class JsonArray;

class FieldReader {
 public:
  bool failed() const { return error_.has_value(); }
  const Error& error() const { return *error_; }
  void fail(std::string path, std::string message);

  JsonObject object(simdjson::dom::element e, std::string path);
  JsonArray array(simdjson::dom::element e, std::string path);
  std::string string(simdjson::dom::element e, const std::string& path);
  double number(simdjson::dom::element e, const std::string& path);
  std::int64_t integer(simdjson::dom::element e, const std::string& path);
  bool boolean(simdjson::dom::element e, const std::string& path);
  // The one Box reader (see box_from_json): fails naming `path` and what is wrong.
  Box box(simdjson::dom::element e, const std::string& path);
  // The same, with null read as "no box".
  std::optional<Box> nullable_box(simdjson::dom::element e, const std::string& path);

 private:
  std::optional<Error> error_;
};

// A box in JSON is [x1, y1, x2, y2]: exactly four finite numbers (formats/IMDIAL.md, "Boxes").
// Every reader of boxes goes through box_from_json / FieldReader::box, and every writer through
// JsonWriter::value(const Box&). The corner order is not checked here: an inverted box is data,
// which validators report (box-order) and eval scores as a miss.
// box_from_json is the common case without a message; on false, FieldReader::box names the problem.
bool box_from_json(simdjson::dom::element e, Box& out);

// Describes a JSON value's type for messages ("a string", "an object", ...).
std::string_view json_type_name(simdjson::dom::element e);
// "path.key" or "key" when path is empty.
std::string join_path(const std::string& path, std::string_view key);
std::string index_path(const std::string& path, std::size_t i);

class JsonObject {
 public:
  JsonObject(FieldReader& r, simdjson::dom::object o, std::string path, bool valid)
      : r_(&r), o_(o), path_(std::move(path)), valid_(valid) {}

  bool has(std::string_view key);
  std::optional<simdjson::dom::element> get(std::string_view key);  // marks key as known
  simdjson::dom::element required(std::string_view key);            // fails when missing

  std::string string(std::string_view key);
  std::optional<std::string> opt_string(std::string_view key);
  double number(std::string_view key);
  std::optional<double> opt_number(std::string_view key);
  std::int64_t integer(std::string_view key);
  std::optional<std::int64_t> opt_integer(std::string_view key);
  int index(std::string_view key);  // a non-negative int
  Box box(std::string_view key);    // required; see box_from_json
  JsonObject object(std::string_view key);
  JsonArray array(std::string_view key);

  // Fails on the first key that was never asked for (strict schemas).
  void no_other_keys();
  // Fails at this object's own path (a rule about the object as a whole).
  void fail(std::string message) { r_->fail(path_, std::move(message)); }
  const std::string& path() const { return path_; }
  std::string path_of(std::string_view key) const { return join_path(path_, key); }
  simdjson::dom::object raw() const { return o_; }
  bool valid() const { return valid_ && !r_->failed(); }

 private:
  FieldReader* r_;
  simdjson::dom::object o_;
  std::string path_;
  bool valid_;
  // Keys asked for, for no_other_keys(); inline because nearly every object has few keys and
  // readers build millions of these.
  void remember(std::string_view key);
  bool known(std::string_view key) const;
  static constexpr std::size_t kUnknown = static_cast<std::size_t>(-1);
  std::size_t known_index(std::string_view key) const;  // kUnknown when not asked for
  std::array<std::string_view, 12> known_inline_;
  std::size_t known_count_ = 0;
  std::vector<std::string_view> known_more_;
};

class JsonArray {
 public:
  JsonArray(FieldReader& r, simdjson::dom::array a, std::string path, bool valid)
      : r_(&r), a_(a), path_(std::move(path)), valid_(valid) {}
  std::size_t size() const { return valid_ ? a_.size() : 0; }
  simdjson::dom::array raw() const { return a_; }
  bool valid() const { return valid_ && !r_->failed(); }
  const std::string& path() const { return path_; }

  std::vector<int> indices();               // non-negative ints
  std::vector<double> numbers();
  std::vector<std::string> strings();
  // f(JsonObject&) for each element in order (one that is not an object fails naming its path);
  // stops at the first failure.
  template <class F>
  void for_each_object(F f) {
    if (!valid()) return;
    std::size_t i = 0;
    for (simdjson::dom::element e : a_) {
      JsonObject o = r_->object(e, index_path(path_, i++));
      f(o);
      if (r_->failed()) return;
    }
  }

 private:
  FieldReader* r_;
  simdjson::dom::array a_;
  std::string path_;
  bool valid_;
};

// Line and column (1-based) of a byte offset in a text, for messages about whole-file JSON.
struct TextPosition {
  std::int64_t line = 1;
  std::int64_t column = 1;
};
TextPosition position_of(std::string_view text, std::size_t offset);

// simdjson's message for an error code, shortened to one lower-case phrase.
std::string describe_json_error(simdjson::error_code code);

}  // namespace imdial

namespace imdial {

// A whole JSON document parsed with simdjson's DOM. On failure the error carries the byte offset
// of the first malformed byte (found by re-walking the text with simdjson's on-demand parser),
// plus its line and column in the message.
class JsonDocument {
 public:
  Status parse(std::string_view text, std::string_view file_name);
  simdjson::dom::element root() const { return root_; }

 private:
  simdjson::dom::parser parser_;
  simdjson::dom::element root_;
};

// Byte offset of the first syntax error in `text`, when one can be located.
std::optional<std::size_t> json_error_offset(std::string_view text);

// A whole-file JSON document (a config, a model, a prompt set) read field by field: read(r, root)
// fills a T from the root object; the syntax error, or the reader's first failure, comes back
// with `file_name` set.
template <class T, class Read>
Result<T> read_json_document(std::string_view json, std::string_view file_name, Read read) {
  JsonDocument doc;
  if (auto s = doc.parse(json, file_name); !s) return s.error();
  FieldReader r;
  JsonObject root = r.object(doc.root(), "");
  T value;
  read(r, root, value);
  if (!r.failed()) return value;
  Error e = r.error();
  e.file = std::string(file_name);
  return e;
}

}  // namespace imdial
