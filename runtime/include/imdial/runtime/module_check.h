// imdial module-check: drives a module process through the handshake and every call of
// runtime/PROTOCOL.md on a small built-in scene, and says check by check what conforms and what
// does not, before a long run finds out (runtime/README.md "Checking a module server").
//
// The checks are pure functions of what the module answered, returning findings as values; the
// driver (check_module_process) sends the calls through the one process client (protocol.h) and
// restarts the child after a fault that leaves the conversation out of step (a timeout, an exit,
// an answer that is not JSON or is for another request), so one fault does not hide the rest.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/formats/box.h"
#include "imdial/formats/error.h"
#include "imdial/runtime/modules.h"
#include "imdial/runtime/protocol.h"

namespace imdial::runtime {

struct ModuleCheckOptions {
  std::string modules;            // "process:CMD"
  double timeout_seconds = 10;    // per call request: a reply later than this is a timeout failure
  // For the handshake answer, which a module may send only once its models are loaded: the
  // runtime's own default, so that a module `imdial run` accepts is not failed for loading slowly.
  double start_timeout_seconds = BackendOptions{}.timeout_seconds;
  double tolerance = 0.01;        // largest |a - b| of two scores of one box that should agree (natural log)
  // An image to send instead of the drawn one: its size is read from the file and the scene's
  // boxes are scaled to it. Empty: the scene is drawn into a temporary folder (removed after).
  std::filesystem::path image;
};

enum class CheckStatus { kOk, kWarning, kFailed, kSkipped };
std::string_view to_string(CheckStatus status);  // "ok", "warn", "FAIL", "skip"

struct CheckFinding {
  std::string check;  // "handshake", "propose", "score", ...
  CheckStatus status = CheckStatus::kOk;
  std::string message;  // one line
  std::string fault;    // the process client's fault kind (to_string(FaultKind)) when the call failed
};

struct ModuleCheckReport {
  std::string modules;
  std::vector<CheckFinding> findings;
  std::size_t count(CheckStatus status) const;
  bool conforms() const { return count(CheckStatus::kFailed) == 0; }
};

// The scene every check sends: four labelled regions on a table (coke can, water bottle, juice
// box, banana) in an image of `size` (boxes laid out for 640x480 and scaled), the utterance "I am
// thirsty" alone and after one question and answer. scene.image is left empty.
struct CheckScene {
  Scene scene;
  Dialogue initial;   // the utterance alone
  Dialogue answered;  // the utterance, the question and the answer
};
CheckScene module_check_scene(Size size = {640, 480});

// ---- Pure checks: what one answer says about the module ----------------------------------------
// The handshake as read (the client has already refused a wrong name, version, module list or
// score kind): ok naming what it declares; a warning for features this runtime does not know.
CheckFinding check_handshake(const Handshake& handshake);
// propose's boxes: inside the image, x1 < x2 and y1 < y2; its scores as check_scores. No box at
// all is a warning (the dialogue would get no candidates).
CheckFinding check_proposals(std::string check, const ModuleResult& result, Size image);
// One score per box, each a log-probability: finite or minus infinity (null), <= 0.
CheckFinding check_scores(std::string check, const std::vector<double>& scores, std::size_t boxes);
// One question per box, none empty.
CheckFinding check_questions(std::string check, const ModuleResult& result, std::size_t boxes);

// The first position where `b` differs from `a` by more than `tolerance` (minus infinity equals
// only itself), or where one list has a score the other lacks.
struct ScoreMismatch {
  std::size_t index = 0;
  std::optional<double> a, b;
};
std::optional<ScoreMismatch> first_mismatch(const std::vector<double>& a, const std::vector<double>& b, double tolerance);
// "box 2: alone -0.41, in the batch -2.3 (differ by 1.89), beyond --tolerance 0.01" for
// a_name "alone", b_name "in the batch".
std::string describe_mismatch(const ScoreMismatch& mismatch, std::string_view a_name, std::string_view b_name, double tolerance);

// propose's own scores against score's for the same boxes under the same dialogue. A mismatch
// fails a module whose handshake lists kFeatureProposeVgScores and is a warning otherwise
// (informational, until issue 18 point 3 makes the declaration mean something: PROTOCOL.md).
CheckFinding check_propose_scores(const ModuleResult& proposed, const std::vector<double>& scored, double tolerance,
                                  bool declared);

// A failed call or start as a finding: the client's error message, its fault kind.
CheckFinding fault_finding(std::string check, const Error& error, const Fault& fault);

// ---- The driver --------------------------------------------------------------------------------
// Every check against the process of `options.modules`, in order: handshake, propose, score, ask,
// interpret, batch, question_from, propose-scores, shutdown. An Error (not a report) for what is
// a usage or input error: a spec that is not process:CMD, a bad option value, an --image that
// cannot be read, a command the shell cannot start.
Result<ModuleCheckReport> check_module_process(const ModuleCheckOptions& options);

// "FAIL  score: request 3 (record module-check): ..." (status padded to one width).
std::string format_finding(const CheckFinding& finding);
// One line: whether the module conforms, and the counts.
std::string format_summary(const ModuleCheckReport& report);
// The report as one JSON object: modules, protocol, conforms, counts {ok, warning, failed,
// skipped}, checks [{check, status (one of the counts' names), message, fault (when a call failed)}].
std::string format_report_json(const ModuleCheckReport& report);

}  // namespace imdial::runtime
