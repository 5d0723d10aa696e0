// Arbitrary bytes through both sides of the module protocol (runtime/PROTOCOL.md):
//  * server: the input is the stream of request lines that serve_modules reads (over a cheap
//    backend that answers every call well-formed). Every reply is one line holding a JSON
//    object: a handshake, {"bye":true}, an error with a one-line message, or the results of a
//    batch, which the client's reader (wire::read_results) accepts for the calls the backend got
//    and reads back to what the backend answered. There is one reply per non-empty line up to
//    a shutdown.
//  * client: the first line is a request whose calls are read as the server reads them
//    (wire::read_calls); the second is a child's reply to it, whose "results" the client reads
//    with wire::read_results (mean-logprob and sum-logprob). An error renders as one line; a
//    result set has one well-formed result per call (check_result) and writes back
//    (wire::write_results) to JSON that reads back to the same results. A reply that is not
//    JSON goes through wire::find_non_finite: any token it names is in the reply.
#include <simdjson.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/runtime/protocol.h"
#include "wire.h"

namespace {

using namespace imdial;
using namespace imdial::runtime;

bool same_results(const std::vector<ModuleResult>& a, const std::vector<ModuleResult>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].boxes != b[i].boxes || a[i].questions != b[i].questions || a[i].scores.size() != b[i].scores.size())
      return false;
    for (std::size_t k = 0; k < a[i].scores.size(); ++k)
      if (!(a[i].scores[k] == b[i].scores[k])) return false;  // -inf == -inf; NaN never gets here
  }
  return true;
}

// Writes `results` as a response's results and reads them back for `calls`.
void check_round_trip(const std::vector<ModuleResult>& results, const std::vector<ModuleCall>& calls) {
  JsonWriter w;
  w.begin_object().key("results");
  wire::write_results(w, results, calls);
  w.end_object();
  simdjson::dom::parser parser;
  simdjson::dom::element root;
  if (parser.parse(w.str()).get(root)) std::abort();
  FieldReader r;
  JsonObject o = r.object(root, "");
  std::vector<ModuleResult> back = wire::read_results(r, o.required("results"), calls, "results", false);
  if (r.failed() || !same_results(results, back)) std::abort();
}

// Answers every call with the shape check_result wants, and remembers the batches.
class EchoBackend : public ModuleBackend {
 public:
  Result<std::vector<ModuleResult>> call(const Scene& scene, const std::vector<ModuleCall>& calls) override {
    std::vector<ModuleResult> out;
    for (const ModuleCall& c : calls) {
      ModuleResult res;
      switch (c.kind) {
        case CallKind::kPropose:
          res.boxes = {Box{1, 2, 30, 40}, Box{0.5, 0.25, 8, 9}};
          res.scores = {-0.25, -INFINITY};
          break;
        case CallKind::kAsk:
          for (std::size_t i = 0; i < c.boxes.size(); ++i) res.questions.push_back("Is it " + scene.id + "?");
          break;
        case CallKind::kScore:
        case CallKind::kInterpret: res.scores.assign(c.boxes.size(), -1.5); break;
      }
      out.push_back(std::move(res));
    }
    batches.push_back({calls, out});
    return out;
  }
  std::deque<std::pair<std::vector<ModuleCall>, std::vector<ModuleResult>>> batches;
};

void one_line(std::string_view s) {
  if (s.find('\n') != std::string_view::npos) std::abort();
}

void server_side(const std::string& input) {
  EchoBackend backend;
  std::istringstream in(input);
  std::ostringstream out;
  if (!serve_modules(backend, in, out).ok()) std::abort();  // only a failing `out` may fail
  std::size_t lines = 0;
  {
    std::istringstream again(input);
    for (std::string line; std::getline(again, line);) lines += !line.empty();
  }
  const std::string text = out.str();
  if (!text.empty() && text.back() != '\n') std::abort();
  std::istringstream replies(text);
  std::size_t n = 0;
  bool bye = false;
  simdjson::dom::parser parser;
  for (std::string line; std::getline(replies, line);) {
    ++n;
    if (bye) std::abort();  // nothing after the shutdown answer
    simdjson::dom::element root;
    if (parser.parse(line).get(root)) std::abort();
    FieldReader r;
    JsonObject o = r.object(root, "");
    if (r.failed()) std::abort();
    if (o.has("bye")) {
      bye = true;
    } else if (o.has("hello")) {
      if (o.string("hello") != kProtocolName || r.failed()) std::abort();
    } else if (auto e = o.get("error")) {
      std::string_view message;
      if (e->get(message) || message.empty()) std::abort();
      one_line(message);
    } else {
      if (backend.batches.empty()) std::abort();
      auto [calls, answered] = std::move(backend.batches.front());
      backend.batches.pop_front();
      auto got = wire::read_results(r, o.required("results"), calls, "results", false);
      if (r.failed() || !same_results(got, answered)) std::abort();
    }
  }
  if (!backend.batches.empty()) std::abort();  // every batch answered was sent
  if (n > lines || (!bye && n != lines)) std::abort();
}

void client_side(std::string_view input) {
  const std::size_t nl = input.find('\n');
  if (nl == std::string_view::npos) return;
  const std::string request(input.substr(0, nl));
  std::string_view rest = input.substr(nl + 1);
  const std::string reply(rest.substr(0, rest.find('\n')));

  simdjson::dom::parser request_parser;
  simdjson::dom::element req;
  if (request_parser.parse(request).get(req)) return;
  FieldReader rr;
  JsonObject ro = rr.object(req, "");
  std::vector<ModuleCall> calls;
  if (auto c = ro.get("calls")) calls = wire::read_calls(rr, *c, "calls");
  if (rr.failed()) {
    one_line(rr.error().str());
    return;
  }

  simdjson::dom::parser parser;
  simdjson::dom::element root;
  if (parser.parse(reply).get(root)) {
    // What the client says of a reply that is not JSON: a token of the reply, and a path.
    if (auto bad = wire::find_non_finite(reply)) {
      if (bad->token.empty() || reply.find(bad->token) == std::string::npos) std::abort();
      one_line(bad->path);
    }
    return;
  }
  for (bool sum_scores : {false, true}) {
    FieldReader r;
    JsonObject o = r.object(root, "");
    std::vector<ModuleResult> results;
    if (auto res = o.get("results"); res && !r.failed()) results = wire::read_results(r, *res, calls, "results", sum_scores);
    else o.required("results");
    if (r.failed()) {
      one_line(r.error().str());
      continue;
    }
    if (results.size() != calls.size()) std::abort();
    for (std::size_t i = 0; i < calls.size(); ++i)
      if (!check_result(calls[i], results[i], "results").ok()) std::abort();
    check_round_trip(results, calls);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  server_side(input);
  client_side(input);
  return 0;
}
