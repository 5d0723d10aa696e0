#include "imdial/formats/json_read.h"

#include "imdial/formats/limits.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imdial {

using simdjson::dom::element;
using simdjson::dom::element_type;

std::string_view json_type_name(element e) {
  switch (e.type()) {
    case element_type::ARRAY: return "an array";
    case element_type::OBJECT: return "an object";
    case element_type::INT64:
    case element_type::UINT64:
    case element_type::DOUBLE: return "a number";
    case element_type::STRING: return "a string";
    case element_type::BOOL: return "a boolean";
    case element_type::NULL_VALUE: return "null";
  }
  return "a value";
}

std::string join_path(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  std::string out = path;
  out += '.';
  out += key;
  return out;
}

std::string index_path(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

void FieldReader::fail(std::string path, std::string message) {
  if (error_) return;
  error_ = make_error(std::move(message), std::move(path));
}

JsonObject FieldReader::object(element e, std::string path) {
  simdjson::dom::object o;
  if (!failed() && e.get(o) != simdjson::SUCCESS) {
    fail(path, std::string("expected an object, got ") + std::string(json_type_name(e)));
  }
  return JsonObject(*this, o, std::move(path), !failed());
}

JsonArray FieldReader::array(element e, std::string path) {
  simdjson::dom::array a;
  if (!failed() && e.get(a) != simdjson::SUCCESS) {
    fail(path, std::string("expected an array, got ") + std::string(json_type_name(e)));
  }
  return JsonArray(*this, a, std::move(path), !failed());
}

std::string FieldReader::string(element e, const std::string& path) {
  std::string_view s;
  if (failed()) return {};
  if (e.get(s) != simdjson::SUCCESS) {
    fail(path, std::string("expected a string, got ") + std::string(json_type_name(e)));
    return {};
  }
  return std::string(s);
}

double FieldReader::number(element e, const std::string& path) {
  if (failed()) return 0;
  double d = 0;
  if (!e.is_number() || e.get(d) != simdjson::SUCCESS) {
    fail(path, std::string("expected a number, got ") + std::string(json_type_name(e)));
    return 0;
  }
  return d;
}

std::int64_t FieldReader::integer(element e, const std::string& path) {
  if (failed()) return 0;
  std::int64_t i = 0;
  if (e.get(i) == simdjson::SUCCESS) return i;
  double d = 0;
  // 3.0 is accepted as 3 (some writers print integral numbers as floats).
  if (e.is_double() && e.get(d) == simdjson::SUCCESS && std::floor(d) == d &&
      std::fabs(d) < 9.0e15) {
    return static_cast<std::int64_t>(d);
  }
  fail(path, std::string("expected an integer, got ") +
                 (e.is_number() ? "a fractional or out-of-range number" : std::string(json_type_name(e))));
  return 0;
}

bool FieldReader::boolean(element e, const std::string& path) {
  if (failed()) return false;
  bool b = false;
  if (e.get(b) != simdjson::SUCCESS) {
    fail(path, std::string("expected true or false, got ") + std::string(json_type_name(e)));
  }
  return b;
}

bool box_from_json(element e, Box& out) {
  simdjson::dom::array a;
  if (e.get(a) != simdjson::SUCCESS || a.size() != 4) return false;
  double v[4];
  int i = 0;
  for (element x : a) {
    if (!x.is_number() || x.get(v[i]) != simdjson::SUCCESS || !std::isfinite(v[i])) return false;
    ++i;
  }
  out = {v[0], v[1], v[2], v[3]};
  return true;
}

Box FieldReader::box(element e, const std::string& path) {
  if (failed()) return {};
  if (Box b; box_from_json(e, b)) return b;
  JsonArray a = array(e, path);
  if (!a.valid()) return {};
  if (a.size() != 4) {
    fail(path, "expected 4 numbers [x1, y1, x2, y2], got " + std::to_string(a.size()));
    return {};
  }
  a.numbers();  // names a coordinate that is not a number
  // Otherwise box_from_json refused four numbers, so one is not finite.
  if (!failed()) fail(path, "coordinates must be finite numbers");
  return {};
}

std::optional<Box> FieldReader::nullable_box(element e, const std::string& path) {
  if (e.is_null()) return std::nullopt;
  Box b = box(e, path);
  if (failed()) return std::nullopt;
  return b;
}

// The common, well-typed case without building a field path; false sends the caller to the
// FieldReader function that names the path and the problem.
namespace {
bool fast_string(element e, std::string& out) {
  std::string_view s;
  if (e.get(s) != simdjson::SUCCESS) return false;
  out.assign(s.data(), s.size());
  return true;
}
bool fast_number(element e, double& out) { return e.is_number() && e.get(out) == simdjson::SUCCESS; }
bool fast_integer(element e, std::int64_t& out) { return e.get(out) == simdjson::SUCCESS; }
}  // namespace

bool JsonObject::has(std::string_view key) {
  if (!valid()) return false;
  element e;
  return o_.at_key(key).get(e) == simdjson::SUCCESS;
}

void JsonObject::remember(std::string_view key) {
  if (known_count_ < known_inline_.size()) known_inline_[known_count_] = key;
  else known_more_.push_back(key);
  ++known_count_;
}

std::size_t JsonObject::known_index(std::string_view key) const {
  const std::size_t inline_count = std::min(known_count_, known_inline_.size());
  for (std::size_t i = 0; i < inline_count; ++i)
    if (known_inline_[i] == key) return i;
  const auto it = std::find(known_more_.begin(), known_more_.end(), key);
  return it == known_more_.end() ? kUnknown : known_inline_.size() + static_cast<std::size_t>(it - known_more_.begin());
}

bool JsonObject::known(std::string_view key) const { return known_index(key) != kUnknown; }

std::optional<element> JsonObject::get(std::string_view key) {
  remember(key);
  if (!valid()) return std::nullopt;
  element e;
  if (o_.at_key(key).get(e) != simdjson::SUCCESS) return std::nullopt;
  return e;
}

element JsonObject::required(std::string_view key) {
  auto e = get(key);
  if (!e) {
    if (valid()) r_->fail(path_of(key), "missing");
    return element();
  }
  return *e;
}

std::string JsonObject::string(std::string_view key) {
  element e = required(key);
  if (!valid()) return {};
  if (std::string s; fast_string(e, s)) return s;
  return r_->string(e, path_of(key));
}

std::optional<std::string> JsonObject::opt_string(std::string_view key) {
  auto e = get(key);
  if (!e) return std::nullopt;
  if (std::string s; valid() && fast_string(*e, s)) return s;
  std::string s = r_->string(*e, path_of(key));
  if (!valid()) return std::nullopt;
  return s;
}

double JsonObject::number(std::string_view key) {
  element e = required(key);
  if (!valid()) return 0;
  if (double d; fast_number(e, d)) return d;
  return r_->number(e, path_of(key));
}

std::optional<double> JsonObject::opt_number(std::string_view key) {
  auto e = get(key);
  if (!e) return std::nullopt;
  if (double d; valid() && fast_number(*e, d)) return d;
  double d = r_->number(*e, path_of(key));
  if (!valid()) return std::nullopt;
  return d;
}

std::int64_t JsonObject::integer(std::string_view key) {
  element e = required(key);
  if (!valid()) return 0;
  if (std::int64_t i; fast_integer(e, i)) return i;
  return r_->integer(e, path_of(key));
}

std::optional<std::int64_t> JsonObject::opt_integer(std::string_view key) {
  auto e = get(key);
  if (!e) return std::nullopt;
  if (std::int64_t i; valid() && fast_integer(*e, i)) return i;
  auto i = r_->integer(*e, path_of(key));
  if (!valid()) return std::nullopt;
  return i;
}

int JsonObject::index(std::string_view key) {
  auto i = integer(key);
  if (valid() && (i < 0 || i > std::numeric_limits<int>::max())) {
    r_->fail(path_of(key), "expected a non-negative index, got " + std::to_string(i));
  }
  return static_cast<int>(i);
}

Box JsonObject::box(std::string_view key) {
  element e = required(key);
  if (!valid()) return {};
  if (Box b; box_from_json(e, b)) return b;
  return r_->box(e, path_of(key));
}

JsonObject JsonObject::object(std::string_view key) {
  element e = required(key);
  if (!valid()) return JsonObject(*r_, {}, path_of(key), false);
  return r_->object(e, path_of(key));
}

JsonArray JsonObject::array(std::string_view key) {
  element e = required(key);
  if (!valid()) return JsonArray(*r_, {}, path_of(key), false);
  return r_->array(e, path_of(key));
}

void JsonObject::no_other_keys() {
  if (!valid()) return;
  // A key given twice: simdjson finds the first, another reader the last, so neither is taken.
  // Each field is found among the known keys anyway; its index marks it seen.
  std::uint64_t seen = 0;
  std::vector<bool> seen_more;
  for (auto field : o_) {
    const std::size_t k = known_index(field.key);
    if (k == kUnknown) {
      r_->fail(path_of(field.key), "unknown field");
      return;
    }
    bool twice = false;
    if (k < 64) {
      twice = (seen >> k) & 1u;
      seen |= std::uint64_t{1} << k;
    } else {
      if (seen_more.size() <= k - 64) seen_more.resize(k - 63);
      twice = seen_more[k - 64];
      seen_more[k - 64] = true;
    }
    if (twice) {
      r_->fail(path_of(field.key), "given twice in one object");
      return;
    }
  }
}

std::vector<int> JsonArray::indices() {
  std::vector<int> out;
  if (!valid()) return out;
  out.reserve(a_.size());
  std::size_t i = 0;
  for (element e : a_) {
    std::int64_t v = 0;
    if (!fast_integer(e, v)) v = r_->integer(e, index_path(path_, i));
    if (r_->failed()) return {};
    if (v < 0 || v > std::numeric_limits<int>::max()) {
      r_->fail(index_path(path_, i), "expected a non-negative index, got " + std::to_string(v));
      return {};
    }
    out.push_back(static_cast<int>(v));
    ++i;
  }
  return out;
}

std::vector<double> JsonArray::numbers() {
  std::vector<double> out;
  if (!valid()) return out;
  out.reserve(a_.size());
  std::size_t i = 0;
  for (element e : a_) {
    double d = 0;
    if (!fast_number(e, d)) d = r_->number(e, index_path(path_, i));
    ++i;
    if (r_->failed()) return {};
    out.push_back(d);
  }
  return out;
}

std::vector<std::string> JsonArray::strings() {
  std::vector<std::string> out;
  if (!valid()) return out;
  out.reserve(a_.size());
  std::size_t i = 0;
  for (element e : a_) {
    std::string v;
    if (!fast_string(e, v)) v = r_->string(e, index_path(path_, i));
    ++i;
    if (r_->failed()) return {};
    out.push_back(std::move(v));
  }
  return out;
}

TextPosition position_of(std::string_view text, std::size_t offset) {
  TextPosition p;
  offset = std::min(offset, text.size());
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

std::string describe_json_error(simdjson::error_code code) {
  switch (code) {
    case simdjson::TAPE_ERROR: return "malformed JSON (unexpected character or structure)";
    case simdjson::DEPTH_ERROR: return "JSON nested too deeply";
    case simdjson::STRING_ERROR: return "malformed JSON string";
    case simdjson::T_ATOM_ERROR:
    case simdjson::F_ATOM_ERROR:
    case simdjson::N_ATOM_ERROR: return "malformed JSON literal (true, false or null expected)";
    case simdjson::NUMBER_ERROR: return "malformed JSON number";
    case simdjson::UTF8_ERROR: return "invalid UTF-8";
    case simdjson::UNCLOSED_STRING: return "unterminated JSON string";
    case simdjson::EMPTY: return "empty input (no JSON value)";
    case simdjson::UNESCAPED_CHARS: return "control character inside a JSON string";
    case simdjson::CAPACITY: return "JSON document too large";
    default: return std::string("malformed JSON (") + simdjson::error_message(code) + ")";
  }
}

}  // namespace imdial

namespace imdial {
namespace {

namespace od = simdjson::ondemand;

// Reads every value so that on-demand parsing reaches (and reports) the first bad byte.
simdjson::error_code walk(od::value v, int depth) {
  if (depth >= static_cast<int>(limits::kMaxJsonDepth)) return simdjson::DEPTH_ERROR;
  od::json_type t;
  if (auto err = v.type().get(t)) return err;
  switch (t) {
    case od::json_type::object: {
      od::object o;
      if (auto err = v.get_object().get(o)) return err;
      for (auto field : o) {
        std::string_view key;
        if (auto err = field.unescaped_key().get(key)) return err;
        od::value fv;
        if (auto err = field.value().get(fv)) return err;
        if (auto err = walk(fv, depth + 1)) return err;
      }
      return simdjson::SUCCESS;
    }
    case od::json_type::array: {
      od::array a;
      if (auto err = v.get_array().get(a)) return err;
      for (auto item : a) {
        od::value iv;
        if (auto err = item.get(iv)) return err;
        if (auto err = walk(iv, depth + 1)) return err;
      }
      return simdjson::SUCCESS;
    }
    case od::json_type::number: {
      double d;
      return v.get_double().get(d);
    }
    case od::json_type::string: {
      std::string_view s;
      return v.get_string().get(s);
    }
    case od::json_type::boolean: {
      bool b;
      return v.get_bool().get(b);
    }
    case od::json_type::null: {
      bool is_null = false;
      if (auto err = v.is_null().get(is_null)) return err;
      return is_null ? simdjson::SUCCESS : simdjson::N_ATOM_ERROR;
    }
  }
  return simdjson::SUCCESS;
}

}  // namespace

std::optional<std::size_t> json_error_offset(std::string_view text) {
  simdjson::padded_string padded(text);
  od::parser parser;
  od::document doc;
  if (parser.iterate(padded).get(doc)) return std::nullopt;
  auto location = [&]() -> std::optional<std::size_t> {
    const char* p = nullptr;
    if (doc.current_location().get(p) != simdjson::SUCCESS || p == nullptr) return text.size();
    return static_cast<std::size_t>(p - padded.data());
  };
  od::value root;
  // Scalars at the root are not values in on-demand; treat a scalar document as located at 0.
  bool scalar = false;
  if (doc.is_scalar().get(scalar) == simdjson::SUCCESS && scalar) return std::nullopt;
  if (doc.get_value().get(root)) return location();
  if (walk(root, 0)) return location();
  // Trailing content after the root value.
  const char* p = nullptr;
  if (doc.current_location().get(p) == simdjson::SUCCESS && p != nullptr) {
    std::size_t off = static_cast<std::size_t>(p - padded.data());
    while (off < text.size() && (text[off] == 0x20 || text[off] == 0x0a || text[off] == 0x0d || text[off] == 0x09)) ++off;
    if (off < text.size()) return off;
  }
  return std::nullopt;
}

Status JsonDocument::parse(std::string_view text, std::string_view file_name) {
  if (text.size() > limits::kMaxJsonFileBytes) {
    Error e = make_error("file of " + std::to_string(text.size()) + " bytes, more than the limit of " +
                         std::to_string(limits::kMaxJsonFileBytes) + " for a whole-file JSON input");
    e.file = std::string(file_name);
    return e;
  }
  // The depth limit refuses deeply nested values instead of recursing into them.
  if (auto err = parser_.allocate(std::max<std::size_t>(text.size(), 64), limits::kMaxJsonDepth)) {
    Error e = make_error(describe_json_error(err));
    e.file = std::string(file_name);
    return e;
  }
  auto err = parser_.parse(text.data(), text.size()).get(root_);
  if (!err) return {};
  Error e = make_error(describe_json_error(err));
  e.file = std::string(file_name);
  if (auto off = json_error_offset(text)) {
    e.offset = static_cast<std::int64_t>(*off);
    TextPosition pos = position_of(text, *off);
    e.message += " at line " + std::to_string(pos.line) + ", column " + std::to_string(pos.column);
  }
  return e;
}

}  // namespace imdial
