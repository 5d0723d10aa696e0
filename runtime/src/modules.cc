#include "imdial/runtime/modules.h"

#include <cmath>

#include "imdial/runtime/baseline.h"
#include "imdial/runtime/protocol.h"

namespace imdial::runtime {

ModuleCall propose_call(const Dialogue& dialogue) {
  ModuleCall c;
  c.kind = CallKind::kPropose;
  c.dialogue = dialogue;
  return c;
}

ModuleCall score_call(const Dialogue& dialogue, std::vector<Box> boxes) {
  ModuleCall c = propose_call(dialogue);
  c.kind = CallKind::kScore;
  c.boxes = std::move(boxes);
  return c;
}

ModuleCall ask_call(const Dialogue& dialogue, std::vector<Box> boxes) {
  ModuleCall c = score_call(dialogue, std::move(boxes));
  c.kind = CallKind::kAsk;
  return c;
}

ModuleCall interpret_call(std::vector<Box> boxes, std::string question, std::string answer) {
  ModuleCall c;
  c.kind = CallKind::kInterpret;
  c.boxes = std::move(boxes);
  c.question = std::move(question);
  c.answer = std::move(answer);
  return c;
}

Result<std::unique_ptr<ModuleBackend>> open_recorded_backend(const std::filesystem::path& file);  // recorded.cc

std::string_view to_string(CallKind kind) {
  switch (kind) {
    case CallKind::kPropose: return "propose";
    case CallKind::kScore: return "score";
    case CallKind::kAsk: return "ask";
    case CallKind::kInterpret: return "interpret";
  }
  return "?";
}

Result<CallKind> parse_call_kind(std::string_view text) {
  for (CallKind k : {CallKind::kPropose, CallKind::kScore, CallKind::kAsk, CallKind::kInterpret})
    if (to_string(k) == text) return k;
  return make_error("unknown method '" + std::string(text) + "' (propose, score, ask, interpret)");
}

Status check_result(const ModuleCall& call, const ModuleResult& result, std::string_view where) {
  const std::string w(where);
  const std::string m(to_string(call.kind));
  switch (call.kind) {
    case CallKind::kPropose:
      if (result.scores.size() != result.boxes.size())
        return make_error(m + ": " + std::to_string(result.boxes.size()) + " boxes but " +
                              std::to_string(result.scores.size()) + " scores",
                          w);
      break;
    case CallKind::kScore:
    case CallKind::kInterpret:
      if (result.scores.size() != call.boxes.size())
        return make_error(m + ": " + std::to_string(result.scores.size()) + " scores for " +
                              std::to_string(call.boxes.size()) + " boxes",
                          w);
      break;
    case CallKind::kAsk:
      if (result.questions.size() != call.boxes.size())
        return make_error(m + ": " + std::to_string(result.questions.size()) + " questions for " +
                              std::to_string(call.boxes.size()) + " boxes",
                          w);
      break;
  }
  for (double s : result.scores)
    if (s > 1e-9 || std::isnan(s)) return make_error(m + ": a score must be a log-probability (<= 0), got " + std::to_string(s), w);
  return {};
}

Status check_calls(const std::vector<ModuleCall>& calls, bool refs_served) {
  for (std::size_t i = 0; i < calls.size(); ++i) {
    const auto& ref = calls[i].question_from;
    if (!ref) continue;
    const std::string field = "calls[" + std::to_string(i) + "].question_from";
    if (!refs_served)
      return make_error("the backend does not serve question_from (its handshake lists no such feature)", field);
    if (calls[i].kind != CallKind::kInterpret) return make_error("only an interpret call takes its question from an ask call", field);
    if (ref->call < 0 || static_cast<std::size_t>(ref->call) >= i)
      return make_error("call " + std::to_string(ref->call) + " is not an earlier call of this batch", field);
    const ModuleCall& ask = calls[static_cast<std::size_t>(ref->call)];
    if (ask.kind != CallKind::kAsk)
      return make_error("call " + std::to_string(ref->call) + " is " + std::string(to_string(ask.kind)) + ", not ask", field);
    if (ref->box < 0 || static_cast<std::size_t>(ref->box) >= ask.boxes.size())
      return make_error("box " + std::to_string(ref->box) + " is not one of the " + std::to_string(ask.boxes.size()) +
                            " boxes of call " + std::to_string(ref->call),
                        field);
  }
  return {};
}

const std::string& question_of(const std::vector<ModuleCall>& calls, std::size_t i, const std::vector<ModuleResult>& done) {
  const ModuleCall& c = calls[i];
  if (!c.question_from) return c.question;
  return done[static_cast<std::size_t>(c.question_from->call)].questions[static_cast<std::size_t>(c.question_from->box)];
}

bool backend_reads_images(std::string_view spec) { return spec.starts_with("process:"); }

Result<std::unique_ptr<ModuleBackend>> open_backend(std::string_view spec, const BackendOptions& options) {
  const auto colon = spec.find(':');
  const std::string kind(spec.substr(0, colon));
  const std::string arg = colon == std::string_view::npos ? std::string() : std::string(spec.substr(colon + 1));
  if (colon == std::string_view::npos || arg.empty())
    return make_error("expected process:CMD, recorded:FILE or baseline:MODEL, got '" + std::string(spec) + "'", "--modules");
  if (kind == "process") return open_process_backend(arg, options.timeout_seconds);
  if (kind == "recorded") return open_recorded_backend(arg);
  if (kind == "baseline") {
    auto model = load_baseline_model(arg);
    if (!model) return model.error();
    return make_baseline_backend(std::move(*model));
  }
  return make_error("unknown backend '" + kind + "' (process, recorded, baseline)", "--modules");
}

}  // namespace imdial::runtime
