// The driver of imdial module-check: each check's calls, sent through the one process client
// (process.cc), and the findings of module_check.cc on what comes back.
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <system_error>

#include "imdial/formats/image.h"
#include "imdial/runtime/baseline.h"
#include "imdial/runtime/module_check.h"

namespace imdial::runtime {
namespace {

// A folder of its own under the system's temporary folder, removed with the object.
class ScratchDir {
 public:
  Status create() {
    std::string pattern = (std::filesystem::temp_directory_path() / "imdial-module-check-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) return make_error("cannot create a temporary folder for the scene's image", "--image");
    path_ = pattern;
    return {};
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The module process under check. A call that fails adds its finding; after a fault that leaves
// the conversation out of step the process is replaced by a fresh one, so that the next check
// is not answered with this one's late reply.
class Session {
 public:
  Session(std::string command, const ModuleCheckOptions& options, Scene scene)
      : command_(std::move(command)), options_(options), scene_(std::move(scene)) {}

  Status start() {
    backend_ = make_process_backend(command_, options_.timeout_seconds);
    return backend_->start(options_.start_timeout_seconds);
  }
  ProcessBackend& backend() { return *backend_; }
  // Why no more calls can be made (a restart failed), or empty.
  const std::string& unavailable() const { return unavailable_; }

  std::optional<std::vector<ModuleResult>> call(const std::string& check, const std::vector<ModuleCall>& calls,
                                                std::vector<CheckFinding>& findings) {
    auto results = backend_->call(scene_, calls);
    if (results) return std::move(*results);
    const Fault fault = backend_->last_fault();
    CheckFinding finding = fault_finding(check, results.error(), fault);
    if (!fault.in_step()) {
      (void)backend_->close();
      if (auto s = start(); s) {
        finding.message += " (the module process was restarted for the next checks)";
      } else {
        unavailable_ = "the module process could not be restarted: " + s.error().message;
        (void)backend_->close();
      }
    }
    findings.push_back(std::move(finding));
    return std::nullopt;
  }

 private:
  std::string command_;
  const ModuleCheckOptions& options_;
  Scene scene_;
  std::unique_ptr<ProcessBackend> backend_;
  std::string unavailable_;
};

Status check_options(const ModuleCheckOptions& o) {
  if (o.modules.rfind("process:", 0) != 0 || o.modules.size() == std::string_view("process:").size())
    return make_error("module-check checks a module process: expected process:CMD, got '" + o.modules + "'", "--modules");
  if (!(o.timeout_seconds > 0) || !std::isfinite(o.timeout_seconds)) return make_error("must be a number of seconds > 0", "--timeout");
  if (!(o.start_timeout_seconds > 0) || !std::isfinite(o.start_timeout_seconds))
    return make_error("must be a number of seconds > 0", "--start-timeout");
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance)) return make_error("must be a number >= 0", "--tolerance");
  return {};
}

// The check's finding, unless a list of results fails a check first (that failure, its message
// naming the result).
std::optional<CheckFinding> first_failure(std::initializer_list<std::pair<std::string, CheckFinding>> checks) {
  for (const auto& [name, f] : checks)
    if (f.status == CheckStatus::kFailed) return CheckFinding{"", CheckStatus::kFailed, name + ": " + f.message, {}};
  return std::nullopt;
}

}  // namespace

Result<ModuleCheckReport> check_module_process(const ModuleCheckOptions& o) {
  if (auto s = check_options(o); !s) return s.error();
  const std::string command = o.modules.substr(std::string_view("process:").size());
  ScratchDir scratch;
  CheckScene cs;
  if (o.image.empty()) {
    if (auto s = scratch.create(); !s) return s.error();
    cs = module_check_scene();
    cs.scene.image = (scratch.path() / "module-check.png").string();
    if (auto s = draw_synthetic_scene(cs.scene, cs.scene.image); !s) return s.error();
  } else {
    auto info = read_image_info(o.image);
    if (!info) return info.error();
    cs = module_check_scene(info->size);
    cs.scene.image = std::filesystem::absolute(o.image).string();
  }
  const Size size = cs.scene.size;
  std::vector<Box> boxes;
  for (const SceneRegion& r : cs.scene.regions) boxes.push_back(r.box);
  const std::vector<Box> two(boxes.begin(), boxes.begin() + 2);
  const Turn& turn = cs.answered.turns.front();

  ModuleCheckReport report;
  report.modules = o.modules;
  auto& out = report.findings;
  Session session(command, o, cs.scene);
  if (auto s = session.start(); !s) {
    const Fault fault = session.backend().last_fault();
    if (fault.kind == FaultKind::kCannotStart) {
      Error e = s.error();
      e.message += " (the command cannot be started)";
      return e;
    }
    out.push_back(fault_finding("handshake", s.error(), fault));
    out.push_back({"calls", CheckStatus::kSkipped, "none checked without a handshake", {}});
    return report;
  }
  const Handshake handshake = session.backend().handshake();
  out.push_back(check_handshake(handshake));

  std::vector<std::string> passed;
  auto record = [&](CheckFinding f) {
    if (f.status != CheckStatus::kFailed) passed.push_back(f.check);
    out.push_back(std::move(f));
  };
  // False, with a skip finding, when a check it builds on did not pass or no call can be made.
  auto ready = [&](const std::string& check, std::initializer_list<std::string_view> needs) {
    if (!session.unavailable().empty()) {
      out.push_back({check, CheckStatus::kSkipped, session.unavailable(), {}});
      return false;
    }
    std::string missing;
    for (std::string_view n : needs)
      if (std::find(passed.begin(), passed.end(), n) == passed.end()) missing += (missing.empty() ? "" : " and ") + std::string(n);
    if (missing.empty()) return true;
    out.push_back({check, CheckStatus::kSkipped, "needs " + missing + " to pass first", {}});
    return false;
  };

  std::optional<ModuleResult> proposed, scored, interpreted;
  if (ready("propose", {}))
    if (auto r = session.call("propose", {propose_call(cs.initial)}, out)) {
      proposed = (*r)[0];
      record(check_proposals("propose", *proposed, size));
    }
  if (ready("score", {}))
    if (auto r = session.call("score", {score_call(cs.answered, boxes)}, out)) {
      scored = (*r)[0];
      record(check_scores("score", scored->scores, boxes.size()));
    }
  if (ready("ask", {}))
    if (auto r = session.call("ask", {ask_call(cs.initial, two)}, out)) record(check_questions("ask", (*r)[0], two.size()));
  if (ready("interpret", {}))
    if (auto r = session.call("interpret", {interpret_call(boxes, turn.question, turn.answer)}, out)) {
      interpreted = (*r)[0];
      record(check_scores("interpret", interpreted->scores, boxes.size()));
    }

  // A batch as the runtime sends one after an answer: this round's scores and the next proposals.
  if (ready("batch", {"propose", "score", "interpret"})) {
    const std::vector<ModuleCall> calls = {score_call(cs.answered, boxes), interpret_call(boxes, turn.question, turn.answer),
                                           propose_call(cs.answered)};
    if (auto r = session.call("batch", calls, out)) {
      const auto& res = *r;
      auto f = first_failure({{"results[0] (score)", check_scores("batch", res[0].scores, boxes.size())},
                              {"results[1] (interpret)", check_scores("batch", res[1].scores, boxes.size())},
                              {"results[2] (propose)", check_proposals("batch", res[2], size)}});
      const auto score_mismatch = first_mismatch(scored->scores, res[0].scores, o.tolerance);
      const auto interpret_mismatch = first_mismatch(interpreted->scores, res[1].scores, o.tolerance);
      auto differ = [&](const char* which, const ScoreMismatch& m) {
        return std::string(which) + " differs from the same call sent alone: " + describe_mismatch(m, "alone", "in the batch", o.tolerance) +
               "; are a batch's calls answered in order?";
      };
      if (f) record({"batch", CheckStatus::kFailed, f->message, {}});
      else if (score_mismatch) record({"batch", CheckStatus::kFailed, differ("results[0] (score)", *score_mismatch), {}});
      else if (interpret_mismatch) record({"batch", CheckStatus::kFailed, differ("results[1] (interpret)", *interpret_mismatch), {}});
      else
        record({"batch", CheckStatus::kOk,
                "score, interpret and propose in one request: answered in order, the same scores as the calls sent alone",
                {}});
    }
  }

  if (!handshake.has_feature(kFeatureQuestionFrom)) {
    out.push_back({"question_from", CheckStatus::kSkipped,
                   "not in the handshake's features: every interpret call carries its question (infogain then takes "
                   "3T + 1 round trips instead of 2T + 1)",
                   {}});
  } else if (ready("question_from", {"ask", "interpret"})) {
    ModuleCall by_reference = interpret_call(boxes, "", "Yes.");
    by_reference.question_from = QuestionRef{0, 1};
    if (auto r = session.call("question_from", {ask_call(cs.answered, two), by_reference}, out)) {
      const std::vector<ModuleResult> res = std::move(*r);
      if (auto f = first_failure({{"results[0] (ask)", check_questions("question_from", res[0], two.size())},
                                  {"results[1] (interpret)", check_scores("question_from", res[1].scores, boxes.size())}})) {
        record({"question_from", CheckStatus::kFailed, f->message, {}});
      } else if (auto w = session.call("question_from", {interpret_call(boxes, res[0].questions[1], "Yes.")}, out)) {
        if (auto m = first_mismatch((*w)[0].scores, res[1].scores, o.tolerance))
          record({"question_from", CheckStatus::kFailed,
                  "an interpret call with question_from {call 0, box 1} scores differently from the same call with "
                  "that question written out: " + describe_mismatch(*m, "written out", "by reference", o.tolerance),
                  {}});
        else
          record({"question_from", CheckStatus::kOk,
                  "an interpret call took its question from ask call 0 of its batch: the same scores as with the question "
                  "written out",
                  {}});
      }
    }
  }

  if (proposed && proposed->boxes.empty()) {
    out.push_back({"propose-scores", CheckStatus::kSkipped, "propose gave no boxes to score", {}});
  } else if (ready("propose-scores", {"propose", "score"})) {
    if (auto r = session.call("propose-scores", {score_call(cs.initial, proposed->boxes)}, out)) {
      const CheckFinding shape = check_scores("propose-scores", (*r)[0].scores, proposed->boxes.size());
      if (shape.status == CheckStatus::kFailed) record(shape);
      else record(check_propose_scores(*proposed, (*r)[0].scores, o.tolerance, handshake.has_feature(kFeatureProposeVgScores)));
    }
  }

  if (session.unavailable().empty()) {
    (void)session.backend().close();
    const auto& ending = session.backend().ending();
    if (ending && ending->clean) record({"shutdown", CheckStatus::kOk, "the module process " + ending->description, {}});
    else
      record({"shutdown", CheckStatus::kFailed,
              "the module process " + (ending ? ending->description : std::string("did not end")) +
                  " (PROTOCOL.md: it exits with status 0 on {\"shutdown\":true} or at the end of its input)",
              {}});
  } else {
    out.push_back({"shutdown", CheckStatus::kSkipped, session.unavailable(), {}});
  }
  return report;
}

}  // namespace imdial::runtime
