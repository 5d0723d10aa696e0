// The three learned modules of PROGrasp as the runtime sees them, and how to open a backend.
//
// A backend answers a batch of module calls in ONE round trip (ModuleBackend::call). Four kinds:
//   propose   VG:    (image, dialogue)               -> boxes, with log P_V per box
//   score     VG:    (image, dialogue, boxes[])      -> log P_V(box | image, dialogue) per box
//   ask       Q-gen: (image, dialogue, boxes[])      -> one question per box
//   interpret A-int: (image, boxes[], question, answer) -> log P_A(answer | image, box, question) per box
// Every score is a natural-log, LENGTH-NORMALISED sequence score: the mean token log-probability of
// the target sequence (VG: the box's 4 bin tokens + EOS; A-int: the answer's BPE tokens + EOS), which
// is what fairseq's SequenceScorer returns and what the reference notebook exponentiates. A module
// that computes summed log-likelihoods passes them through the process protocol with
// "score": "sum-logprob" and per-score token counts; the runtime divides (runtime/PROTOCOL.md).
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"

namespace imdial::runtime {

struct SceneRegion {
  Box box;
  std::string category;  // empty = unknown
};

// What modules know about the scene of one dialogue.
struct Scene {
  std::string id;     // the record id (labels requests, errors and recordings)
  std::string image;  // path of the image file, as the runtime can open it
  Size size;
  // The scene's annotated regions. Only annotation-based modules (the baseline) use them; models
  // that look at pixels ignore them.
  std::vector<SceneRegion> regions;
};

struct Turn {
  std::string question;
  std::string answer;
};

// D = {l, (q_1, a_1), ...}.
struct Dialogue {
  std::string utterance;
  std::vector<Turn> turns;
  friend bool operator==(const Dialogue&, const Dialogue&) = default;
};

enum class CallKind { kPropose, kScore, kAsk, kInterpret };
std::string_view to_string(CallKind kind);
Result<CallKind> parse_call_kind(std::string_view text);

// "The question that ask call `call` of this batch generated for its box `box`": lets an interpret
// call depend on an ask call in the same round trip, so that infogain asks about every candidate
// and probes every answer in one trip (runtime/PROTOCOL.md, feature "question_from").
struct QuestionRef {
  int call = 0;
  int box = 0;
  friend bool operator==(const QuestionRef&, const QuestionRef&) = default;
};

struct ModuleCall {
  CallKind kind = CallKind::kPropose;
  Dialogue dialogue;      // propose, score, ask
  std::vector<Box> boxes;  // score, ask, interpret
  std::string question;    // interpret (unless question_from)
  std::string answer;      // interpret
  std::optional<QuestionRef> question_from;  // interpret: the question comes from an earlier ask call
};

// The calls of each kind, as Algorithm 1, the baselines and the module checker make them.
ModuleCall propose_call(const Dialogue& dialogue);
ModuleCall score_call(const Dialogue& dialogue, std::vector<Box> boxes);
ModuleCall ask_call(const Dialogue& dialogue, std::vector<Box> boxes);
ModuleCall interpret_call(std::vector<Box> boxes, std::string question, std::string answer);

struct ModuleResult {
  std::vector<Box> boxes;              // propose
  std::vector<double> scores;          // propose (one per box), score and interpret (one per call box)
  std::vector<std::string> questions;  // ask (one per call box)
};

// The shape a result must have for its call (one score per box, ...). `where` prefixes the message.
Status check_result(const ModuleCall& call, const ModuleResult& result, std::string_view where);
// A batch's references: every question_from is on an interpret call and names an earlier ask call
// and one of its boxes. The field names the call ("calls[3].question_from"). With
// `refs_served` false (a backend that does not resolve them), any question_from is an error.
Status check_calls(const std::vector<ModuleCall>& calls, bool refs_served = true);
// The question interpret call `i` asks, given the results of calls [0, i) (check_calls holds).
const std::string& question_of(const std::vector<ModuleCall>& calls, std::size_t i, const std::vector<ModuleResult>& done);

class ModuleBackend {
 public:
  virtual ~ModuleBackend() = default;
  // One round trip: answers every call, in order. Errors name the record (scene.id).
  virtual Result<std::vector<ModuleResult>> call(const Scene& scene, const std::vector<ModuleCall>& calls) = 0;
  // True when the backend answers interpret calls whose question_from names an ask call of the same
  // batch. The runtime sends such calls only to backends that say so.
  virtual bool resolves_question_refs() const { return false; }
  // True when each propose score is the VG score of its box given the dialogue, i.e. what a score
  // call with that box would return (the handshake feature "propose_vg_scores", runtime/PROTOCOL.md).
  // Otherwise SilentGrasp and GDH rescore the proposals with a score call, as the reference does.
  virtual bool propose_scores_are_vg_scores() const { return false; }
  // Ends the backend (a child process is shut down cleanly). Idempotent.
  virtual Status close() { return {}; }
  // Round trips so far.
  std::size_t trips() const { return trips_; }

 protected:
  std::size_t trips_ = 0;
};

struct BackendOptions {
  double timeout_seconds = 120;  // process: per request (and for the handshake)
};

// SPEC: "process:CMD" (CMD run by /bin/sh, speaking runtime/PROTOCOL.md), "recorded:FILE" (replay),
// "baseline:MODEL.json" (the built-in model of `imdial train-baseline`).
Result<std::unique_ptr<ModuleBackend>> open_backend(std::string_view spec, const BackendOptions& options = {});
// True when the modules of `spec` open the scene's image (a process module is given its path;
// the recorded and baseline ones never look at pixels): run and sweep then check every record's
// image before the first call, so a missing one is an error up front, not mid-dialogue.
bool backend_reads_images(std::string_view spec);

// Wraps a backend and keeps every trip; save() writes them (atomically) as a file that
// `recorded:FILE` replays exactly.
class RecordingBackend : public ModuleBackend {
 public:
  explicit RecordingBackend(std::unique_ptr<ModuleBackend> inner) : inner_(std::move(inner)) {}
  Result<std::vector<ModuleResult>> call(const Scene& scene, const std::vector<ModuleCall>& calls) override;
  Status close() override { return inner_->close(); }
  bool resolves_question_refs() const override { return inner_->resolves_question_refs(); }
  bool propose_scores_are_vg_scores() const override { return inner_->propose_scores_are_vg_scores(); }
  // The recording (JSON Lines, one trip per line), and the same written atomically to `file`.
  std::string text() const;
  Status save(const std::filesystem::path& file) const;

 private:
  std::unique_ptr<ModuleBackend> inner_;
  std::vector<std::string> lines_;
  std::vector<std::pair<std::string, std::size_t>> counters_;  // trips per record id
};

}  // namespace imdial::runtime
