#include "imdial/eval/predictions.h"

#include <cmath>
#include <fstream>
#include <istream>

#include "imdial/formats/input_file.h"
#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/formats/limits.h"
#include "imdial/formats/lines.h"

namespace imdial::eval {
namespace {

simdjson::dom::parser& thread_parser() {
  thread_local simdjson::dom::parser parser;
  return parser;
}

}  // namespace

Result<Prediction> parse_prediction(std::string_view line, std::string_view file, std::int64_t line_number) {
  simdjson::dom::element doc;
  if (auto err = thread_parser().parse(line.data(), line.size()).get(doc))
    return at_line(make_error(describe_json_error(err)), file, line_number);
  FieldReader r;
  Prediction p;
  p.file = std::string(file);
  p.line = line_number;
  JsonObject o = r.object(doc, "");
  p.id = o.string("id");
  if (o.valid() && p.id.empty()) r.fail("id", "empty");
  if (auto m = o.opt_string("method")) {
    if (o.valid() && m->empty()) r.fail("method", "empty");
    p.method = *m;
  }
  if (auto e = o.get("box"); !e) {
    if (o.valid()) r.fail("box", "missing (use null for no prediction)");
  } else {
    p.box = r.nullable_box(*e, "box");
  }
  if (auto e = o.get("rounds")) {
    JsonArray rounds = r.array(*e, "rounds");
    if (rounds.valid()) {
      p.rounds.reserve(rounds.size());
      std::size_t i = 0;
      for (simdjson::dom::element re : rounds.raw()) {
        // Field paths are built only to name a problem: this loop runs millions of times.
        const std::size_t k = i++;
        auto path = [&](std::string_view key) { return index_path("rounds", k) + "." + std::string(key); };
        simdjson::dom::object ro_raw;
        if (re.get(ro_raw) != simdjson::SUCCESS) {
          r.object(re, index_path("rounds", k));  // names the type
          break;
        }
        JsonObject ro(r, ro_raw, {}, true);
        PredictedRound round;
        if (auto b = ro.get("box"); !b) {
          r.fail(path("box"), "missing (use null for no prediction)");
        } else if (Box fb; box_from_json(*b, fb)) {
          round.box = fb;
        } else if (!b->is_null()) {
          round.box = r.nullable_box(*b, path("box"));
        }
        if (auto c = ro.get("candidates")) {
          simdjson::dom::array cands;
          if (c->get(cands) != simdjson::SUCCESS) {
            r.array(*c, path("candidates"));
          } else {
            round.candidates.reserve(cands.size());
            std::size_t j = 0;
            for (simdjson::dom::element ce : cands) {
              Box b;
              if (!box_from_json(ce, b)) b = r.box(ce, index_path(path("candidates"), j));
              ++j;
              if (r.failed()) break;
              round.candidates.push_back(b);
            }
          }
        }
        for (auto [key, out] : {std::pair{"question", &round.question}, std::pair{"answer", &round.answer}}) {
          auto t = ro.get(key);
          if (!t) continue;
          std::string_view text;
          if (t->get(text) == simdjson::SUCCESS) out->assign(text);
          else r.string(*t, path(key));
        }
        if (r.failed()) break;
        p.rounds.push_back(std::move(round));
      }
    }
  }
  if (auto e = o.get("settings")) {
    JsonObject s = r.object(*e, "settings");
    if (s.valid()) p.settings_json = simdjson::minify(*e);
  }
  if (r.failed()) {
    Error err = r.error();
    if (!p.id.empty()) err.message += " (id '" + p.id + "')";
    return at_line(std::move(err), file, line_number);
  }
  return p;
}

std::string format_prediction(const Prediction& p, std::string_view extra_json) {
  JsonWriter w;
  w.begin_object().key("id").value(p.id);
  if (!p.method.empty()) w.key("method").value(p.method);
  w.key("box");
  if (p.box) w.value(*p.box);
  else w.null();
  if (!p.rounds.empty()) {
    w.key("rounds").begin_array();
    for (const PredictedRound& r : p.rounds) {
      w.begin_object().key("box");
      if (r.box) w.value(*r.box);
      else w.null();
      w.key("candidates").begin_array();
      for (const Box& c : r.candidates) w.value(c);
      w.end_array();
      if (!r.question.empty()) w.key("question").value(r.question);
      if (!r.answer.empty()) w.key("answer").value(r.answer);
      w.end_object();
    }
    w.end_array();
  }
  if (!p.settings_json.empty()) w.key("settings").raw(p.settings_json);
  w.end_object();
  std::string out = w.take();
  if (!extra_json.empty()) {
    out.pop_back();  // the closing '}'
    out += ',';
    out += extra_json;
    out += '}';
  }
  return out;
}

std::optional<Result<Prediction>> parse_prediction_line(std::string_view line, bool overlong, std::string_view file,
                                                        std::int64_t line_number) {
  if (overlong)
    return Result<Prediction>(at_line(
        make_error("line longer than the limit of " + std::to_string(limits::kMaxRecordBytes) + " bytes"), file, line_number));
  if (is_blank_line(line)) return std::nullopt;
  return parse_prediction(line, file, line_number);
}

LoadedPredictions read_predictions(std::istream& in, std::string_view name, std::string_view default_method) {
  LoadedPredictions out;
  LineReader lines(in, limits::kMaxRecordBytes);
  std::string_view line;
  bool overlong = false;
  while (lines.next(line, overlong)) {
    auto p = parse_prediction_line(line, overlong, name, lines.line_number());
    if (!p) continue;
    if (!*p) {
      out.errors.push_back(std::move(p->error()));
      continue;
    }
    if ((*p)->method.empty()) (*p)->method = std::string(default_method);
    out.predictions.push_back(std::move(*p).value());
  }
  if (lines.bad()) out.errors.push_back(at_line(make_error("read error"), name, lines.line_number()));
  return out;
}

LoadedPredictions read_predictions_file(const std::filesystem::path& path, std::string_view default_method) {
  std::ifstream in;
  if (auto s = open_input(path, "a predictions file (JSON Lines)", in); !s) {
    LoadedPredictions out;
    out.errors.push_back(s.error());
    return out;
  }
  std::string method = default_method.empty() ? method_from_path(path) : std::string(default_method);
  return read_predictions(in, path.string(), method);
}

std::string method_from_path(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  auto dot = name.find('.', 1);
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name;
}

}  // namespace imdial::eval
