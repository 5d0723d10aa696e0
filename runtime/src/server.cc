// The server side of runtime/PROTOCOL.md: any backend behind stdin/stdout.
#include <istream>
#include <ostream>

#include "imdial/formats/json.h"
#include "imdial/formats/json_read.h"
#include "imdial/runtime/protocol.h"
#include "wire.h"

namespace imdial::runtime {

Status serve_modules(ModuleBackend& backend, std::istream& in, std::ostream& out, const ServerInfo& info) {
  simdjson::dom::parser parser;
  std::string line;
  std::int64_t n = 0;
  auto send = [&](const std::string& text) -> Status {
    out << text << '\n' << std::flush;
    if (!out) return make_error("cannot write the answer to request line " + std::to_string(n));
    return {};
  };
  auto error_reply = [&](std::optional<std::int64_t> id, const std::string& message) {
    JsonWriter w;
    w.begin_object().key("id");
    if (id) w.value(*id);
    else w.null();
    w.key("error").value(message).end_object();
    return send(w.str());
  };
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    simdjson::dom::element root;
    if (auto err = parser.parse(line).get(root)) {
      if (auto s = error_reply(std::nullopt, "line " + std::to_string(n) + ": not JSON: " + describe_json_error(err)); !s) return s;
      continue;
    }
    FieldReader r;
    JsonObject o = r.object(root, "");
    if (!o.valid()) {
      if (auto s = error_reply(std::nullopt, "line " + std::to_string(n) + ": a request is a JSON object"); !s) return s;
      continue;
    }
    if (o.has("hello")) {
      const std::int64_t version = o.opt_integer("protocol").value_or(0);
      JsonWriter w;
      w.begin_object().key("hello").value(kProtocolName).key("protocol").value(kProtocolVersion);
      w.key("modules").begin_array().value("vg").value("qgen").value("aint").end_array();
      w.key("score").value("mean-logprob").key("name").value(info.name);
      w.key("features").begin_array();
      if (backend.resolves_question_refs()) w.value(kFeatureQuestionFrom);
      if (backend.propose_scores_are_vg_scores()) w.value(kFeatureProposeVgScores);
      w.end_array().end_object();
      if (version != kProtocolVersion) {
        if (auto s = error_reply(std::nullopt, "protocol " + std::to_string(version) + " not supported (this server speaks " +
                                                   std::to_string(kProtocolVersion) + ")");
            !s)
          return s;
        continue;
      }
      if (auto s = send(w.str()); !s) return s;
      continue;
    }
    if (o.has("shutdown")) {
      return send("{\"bye\":true}");
    }
    const auto id = o.opt_integer("id");
    if (r.failed() || !id) {
      if (auto s = error_reply(std::nullopt, "line " + std::to_string(n) + ": a request needs an integer id"); !s) return s;
      continue;
    }
    Scene scene = wire::read_scene(r, o);
    std::vector<ModuleCall> calls;
    if (auto c = o.get("calls")) calls = wire::read_calls(r, *c, "calls");
    else o.required("calls");
    o.no_other_keys();
    if (r.failed()) {
      if (auto s = error_reply(id, r.error().str()); !s) return s;
      continue;
    }
    if (auto s = check_calls(calls, backend.resolves_question_refs()); !s && !r.failed())
      r.fail(s.error().field, s.error().message);
    if (r.failed()) {
      if (auto s = error_reply(id, r.error().str()); !s) return s;
      continue;
    }
    auto results = backend.call(scene, calls);
    if (!results) {
      if (auto s = error_reply(id, results.error().str()); !s) return s;
      continue;
    }
    JsonWriter w;
    w.begin_object().key("id").value(*id).key("results");
    wire::write_results(w, *results, calls);
    w.end_object();
    if (auto s = send(w.str()); !s) return s;
  }
  return {};
}

}  // namespace imdial::runtime
