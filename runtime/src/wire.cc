#include "wire.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace imdial::runtime::wire {

using simdjson::dom::element;

static void write_boxes(JsonWriter& w, const std::vector<Box>& boxes) {
  w.begin_array();
  for (const Box& b : boxes) w.value(b);
  w.end_array();
}

void write_dialogue(JsonWriter& w, const Dialogue& d) {
  w.begin_object().key("utterance").value(d.utterance).key("turns").begin_array();
  for (const Turn& t : d.turns) w.begin_object().key("question").value(t.question).key("answer").value(t.answer).end_object();
  w.end_array().end_object();
}

void write_calls(JsonWriter& w, const std::vector<ModuleCall>& calls) {
  w.begin_array();
  for (const ModuleCall& c : calls) {
    w.begin_object().key("method").value(to_string(c.kind));
    if (c.kind != CallKind::kInterpret) write_dialogue(w.key("dialogue"), c.dialogue);
    if (c.kind != CallKind::kPropose) write_boxes(w.key("boxes"), c.boxes);
    if (c.kind == CallKind::kInterpret) {
      if (c.question_from)
        w.key("question_from").begin_object().key("call").value(c.question_from->call).key("box").value(c.question_from->box).end_object();
      else
        w.key("question").value(c.question);
      w.key("answer").value(c.answer);
    }
    w.end_object();
  }
  w.end_array();
}

void write_scene_members(JsonWriter& w, const Scene& s) {
  w.key("record").value(s.id).key("image").value(s.image).key("width").value(s.size.width).key("height").value(s.size.height);
  w.key("regions").begin_array();
  for (const SceneRegion& r : s.regions) {
    w.begin_object().key("box").value(r.box).key("category").value(r.category).end_object();
  }
  w.end_array();
}

void write_results(JsonWriter& w, const std::vector<ModuleResult>& results, const std::vector<ModuleCall>& calls) {
  w.begin_array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const ModuleResult& r = results[i];
    const CallKind kind = i < calls.size() ? calls[i].kind : CallKind::kScore;
    w.begin_object();
    if (kind == CallKind::kPropose) write_boxes(w.key("boxes"), r.boxes);
    if (kind == CallKind::kAsk) {
      w.key("questions").begin_array();
      for (const auto& q : r.questions) w.value(q);
      w.end_array();
    } else {
      w.key("scores").begin_array();
      for (double s : r.scores) {
        if (std::isfinite(s)) w.value(s);
        else w.null();  // -inf: the module gives the box no chance
      }
      w.end_array();
    }
    w.end_object();
  }
  w.end_array();
}

static std::vector<Box> read_boxes(FieldReader& r, JsonObject& o, std::string_view key) {
  std::vector<Box> out;
  JsonArray a = o.array(key);
  if (!a.valid()) return out;
  std::size_t i = 0;
  for (element e : a.raw()) out.push_back(r.box(e, index_path(a.path(), i++)));
  return out;
}

static Dialogue read_dialogue(JsonObject& parent) {
  Dialogue d;
  JsonObject o = parent.object("dialogue");
  if (!o.valid()) return d;
  d.utterance = o.string("utterance");
  o.array("turns").for_each_object([&](JsonObject& t) {
    Turn turn;
    turn.question = t.string("question");
    turn.answer = t.string("answer");
    t.no_other_keys();
    d.turns.push_back(std::move(turn));
  });
  o.no_other_keys();
  return d;
}

std::vector<ModuleCall> read_calls(FieldReader& r, element e, const std::string& path) {
  std::vector<ModuleCall> calls;
  r.array(e, path).for_each_object([&](JsonObject& o) {
    ModuleCall call;
    std::string method = o.string("method");
    if (r.failed()) return;
    auto kind = parse_call_kind(method);
    if (!kind) return r.fail(o.path_of("method"), kind.error().message);
    call.kind = *kind;
    if (call.kind != CallKind::kInterpret) call.dialogue = read_dialogue(o);
    if (call.kind != CallKind::kPropose) call.boxes = read_boxes(r, o, "boxes");
    if (call.kind == CallKind::kInterpret) {
      if (auto ref = o.get("question_from")) {
        JsonObject q = r.object(*ref, o.path_of("question_from"));
        auto index = [](std::int64_t v) { return v < 0 || v > (1 << 30) ? -1 : static_cast<int>(v); };  // out of range: -1
        call.question_from = QuestionRef{index(q.integer("call")), index(q.integer("box"))};
        q.no_other_keys();
      } else {
        call.question = o.string("question");
      }
      call.answer = o.string("answer");
    }
    o.no_other_keys();
    calls.push_back(std::move(call));
  });
  if (!r.failed())
    if (auto s = check_calls(calls); !s) r.fail(path + s.error().field.substr(std::string_view("calls").size()), s.error().message);
  return calls;
}

Scene read_scene(FieldReader& r, JsonObject& o) {
  Scene s;
  s.id = o.opt_string("record").value_or("");
  s.image = o.opt_string("image").value_or("");
  s.size.width = static_cast<int>(o.opt_integer("width").value_or(0));
  s.size.height = static_cast<int>(o.opt_integer("height").value_or(0));
  if (auto regions = o.get("regions")) {
    r.array(*regions, o.path_of("regions")).for_each_object([&](JsonObject& ro) {
      SceneRegion region;
      region.box = ro.box("box");
      region.category = ro.opt_string("category").value_or("");
      ro.no_other_keys();
      s.regions.push_back(std::move(region));
    });
  }
  return s;
}

std::vector<ModuleResult> read_results(FieldReader& r, element e, const std::vector<ModuleCall>& calls,
                                       const std::string& path, bool sum_scores) {
  std::vector<ModuleResult> out;
  JsonArray a = r.array(e, path);
  if (!a.valid()) return out;
  if (a.size() != calls.size()) {
    r.fail(path, std::to_string(a.size()) + " results for " + std::to_string(calls.size()) + " calls");
    return out;
  }
  std::size_t i = 0;
  for (element re : a.raw()) {
    const ModuleCall& call = calls[i];
    JsonObject o = r.object(re, index_path(path, i++));
    ModuleResult res;
    if (call.kind == CallKind::kPropose) res.boxes = read_boxes(r, o, "boxes");
    if (call.kind == CallKind::kAsk) {
      res.questions = o.array("questions").strings();
    } else {
      JsonArray s = o.array("scores");
      std::size_t j = 0;
      if (s.valid())
        for (element v : s.raw()) {
          if (v.is_null()) res.scores.push_back(-INFINITY);
          else res.scores.push_back(r.number(v, index_path(s.path(), j)));
          ++j;
        }
      if (!sum_scores) o.get("lengths");  // allowed, unused
      if (sum_scores) {
        auto lengths = o.array("lengths").numbers();
        if (!r.failed() && lengths.size() != res.scores.size())
          r.fail(o.path_of("lengths"), "one token count per score is needed with \"score\": \"sum-logprob\"");
        for (std::size_t k = 0; !r.failed() && k < lengths.size(); ++k) {
          if (!(lengths[k] >= 1)) r.fail(index_path(o.path_of("lengths"), k), "a token count must be >= 1");
          else res.scores[k] /= lengths[k];
        }
      }
    }
    o.no_other_keys();
    if (r.failed()) break;
    if (auto st = check_result(call, res, index_path(path, i - 1)); !st) {
      r.fail(st.error().field, st.error().message);
      break;
    }
    out.push_back(std::move(res));
  }
  return out;
}

}  // namespace imdial::runtime::wire

namespace imdial::runtime::wire {
namespace {

bool is_word_char(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_number_char(char c) { return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-'; }

bool is_non_finite_word(std::string_view word) {
  std::string lower(word);
  for (char& c : lower) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return lower == "nan" || lower == "inf" || lower == "infinity";
}

// Where the first string that starts with a NUL byte (the stand-in for a token) is.
bool find_stand_in(element e, const std::string& path, std::string& out) {
  simdjson::dom::array array;
  simdjson::dom::object object;
  std::string_view text;
  if (e.get(array) == simdjson::SUCCESS) {
    std::size_t i = 0;
    for (element item : array)
      if (find_stand_in(item, index_path(path, i++), out)) return true;
  } else if (e.get(object) == simdjson::SUCCESS) {
    for (auto field : object)
      if (find_stand_in(field.value, join_path(path, field.key), out)) return true;
  } else if (e.get(text) == simdjson::SUCCESS && !text.empty() && text[0] == '\0') {
    out = path;
    return true;
  }
  return false;
}

}  // namespace

std::optional<NonFinite> find_non_finite(std::string_view text) {
  std::optional<NonFinite> found;
  std::string stood_in;  // the text with every such token replaced by the string "\u0000"
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '"') {  // a string, copied as it is
      std::size_t j = i + 1;
      while (j < text.size() && text[j] != '"') j += text[j] == '\\' ? 2 : 1;
      j = std::min(j + 1, text.size());
      stood_in.append(text.substr(i, j - i));
      i = j;
      continue;
    }
    std::size_t j = i;
    bool non_finite = false;
    if (is_word_char(c) || (c == '-' && i + 1 < text.size() && is_word_char(text[i + 1]))) {
      j = c == '-' ? i + 1 : i;
      while (j < text.size() && is_word_char(text[j])) ++j;
      non_finite = is_non_finite_word(text.substr(c == '-' ? i + 1 : i, j - (c == '-' ? i + 1 : i)));
    } else if ((c >= '0' && c <= '9') || c == '-') {
      while (j < text.size() && is_number_char(text[j])) ++j;
      const std::string number(text.substr(i, j - i));
      char* end = nullptr;
      const double v = std::strtod(number.c_str(), &end);
      non_finite = end == number.c_str() + number.size() && std::isinf(v);
    } else {
      j = i + 1;
    }
    if (non_finite && !found) found = NonFinite{std::string(text.substr(i, j - i)), {}};
    if (non_finite) stood_in += "\"\\u0000\"";
    else stood_in.append(text.substr(i, j - i));
    i = j;
  }
  if (!found) return found;
  simdjson::dom::parser parser;
  element root;
  if (!parser.parse(stood_in).get(root)) find_stand_in(root, "", found->path);
  return found;
}

}  // namespace imdial::runtime::wire
