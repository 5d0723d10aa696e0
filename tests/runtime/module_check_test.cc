// imdial module-check's checks (pure functions of what a module answered) and its driver against
// the real module server.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.h"
#include "imdial/runtime/module_check.h"

namespace imdial::runtime {
namespace {

ModuleResult proposal(std::vector<Box> boxes, std::vector<double> scores) {
  ModuleResult r;
  r.boxes = std::move(boxes);
  r.scores = std::move(scores);
  return r;
}

TEST(ModuleCheck, ScoresAreOnePerBoxAndLogProbabilities) {
  EXPECT_EQ(check_scores("score", {-0.5, -INFINITY, 0}, 3).status, CheckStatus::kOk);  // null (-inf) and 0 are fine
  const auto count = check_scores("score", {-0.5, -1}, 3);
  EXPECT_EQ(count.status, CheckStatus::kFailed);
  EXPECT_EQ(count.message, "2 scores for 3 boxes");
  const auto nan = check_scores("interpret", {-0.5, NAN, -1}, 3);
  EXPECT_EQ(nan.status, CheckStatus::kFailed);
  EXPECT_EQ(nan.message, "scores[1] is NaN, not a log-probability");
  const auto above = check_scores("score", {0.25, INFINITY}, 2);
  EXPECT_EQ(above.status, CheckStatus::kFailed);
  EXPECT_EQ(above.message, "scores[0] = 0.25 is above 0, not a log-probability (and 1 more)");
}

TEST(ModuleCheck, ProposalsAreProperBoxesInsideTheImage) {
  const Size size{640, 480};
  EXPECT_EQ(check_proposals("propose", proposal({{0, 0, 640, 480}, {10, 20, 30, 40}}, {-1, -2}), size).status, CheckStatus::kOk);
  const auto inverted = check_proposals("propose", proposal({{10, 20, 30, 40}, {300, 20, 100, 40}}, {-1, -2}), size);
  EXPECT_EQ(inverted.status, CheckStatus::kFailed);
  EXPECT_EQ(inverted.message, "boxes[1] [300,20,100,40] is inverted (x1 > x2)");
  const auto flat = check_proposals("propose", proposal({{10, 40, 30, 40}}, {-1}), size);
  EXPECT_EQ(flat.message, "boxes[0] [10,40,30,40] is empty (y1 = y2)");
  const auto outside = check_proposals("propose", proposal({{10, 20, 641, 40}}, {-1}), size);
  EXPECT_EQ(outside.status, CheckStatus::kFailed);
  EXPECT_EQ(outside.message, "boxes[0] [10,20,641,40] reaches outside the 640x480 image");
  const auto negative = check_proposals("propose", proposal({{-1, 20, 30, 40}}, {-1}), size);
  EXPECT_EQ(negative.message, "boxes[0] [-1,20,30,40] reaches outside the 640x480 image");
  const auto nan = check_proposals("propose", proposal({{10, 20, 30, 40}}, {NAN}), size);
  EXPECT_EQ(nan.message, "scores[0] is NaN, not a log-probability");
  const auto none = check_proposals("propose", proposal({}, {}), size);
  EXPECT_EQ(none.status, CheckStatus::kWarning);
  EXPECT_EQ(none.message, "no boxes: the dialogue would get no candidates");
}

TEST(ModuleCheck, QuestionsAreOnePerBoxAndNotEmpty) {
  ModuleResult r;
  r.questions = {"Do you want the coke?", " "};
  EXPECT_EQ(check_questions("ask", r, 3).message, "2 questions for 3 boxes");
  const auto empty = check_questions("ask", r, 2);
  EXPECT_EQ(empty.status, CheckStatus::kFailed);
  EXPECT_EQ(empty.message, "questions[1] is empty");
  r.questions[1] = "Is it the mug?";
  EXPECT_EQ(check_questions("ask", r, 2).status, CheckStatus::kOk);
}

TEST(ModuleCheck, ScoresAgreeWithinTheTolerance) {
  EXPECT_FALSE(first_mismatch({-1, -INFINITY}, {-1.005, -INFINITY}, 0.01));
  auto m = first_mismatch({-1, -2}, {-1, -2.5}, 0.01);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->index, 1u);
  EXPECT_EQ(describe_mismatch(*m, "alone", "in the batch", 0.01),
            "box 1: alone -2, in the batch -2.5 (differ by 0.5), beyond --tolerance 0.01");
  EXPECT_TRUE(first_mismatch({-1}, {-INFINITY}, 0.01));
  auto shorter = first_mismatch({-1, -2}, {-1}, 0.01);
  ASSERT_TRUE(shorter);
  EXPECT_EQ(describe_mismatch(*shorter, "a", "b", 0.01), "box 1: a -2, b nothing, beyond --tolerance 0.01");
}

TEST(ModuleCheck, ProposeScoresThatAreNotScoresWarnUnlessDeclared) {
  const auto proposed = proposal({{0, 0, 10, 10}, {20, 20, 30, 30}}, {-0.5, -0.5});
  EXPECT_EQ(check_propose_scores(proposed, {-0.5, -0.505}, 0.01, false).status, CheckStatus::kOk);
  const auto informational = check_propose_scores(proposed, {-0.5, -2}, 0.01, false);
  EXPECT_EQ(informational.status, CheckStatus::kWarning);
  EXPECT_NE(informational.message.find("box 1: propose says -0.5, score says -2"), std::string::npos) << informational.message;
  EXPECT_NE(informational.message.find("does not declare propose_vg_scores"), std::string::npos) << informational.message;
  const auto declared = check_propose_scores(proposed, {-0.5, -2}, 0.01, true);
  EXPECT_EQ(declared.status, CheckStatus::kFailed);
  EXPECT_NE(declared.message.find("the handshake declares propose_vg_scores"), std::string::npos) << declared.message;
}

TEST(ModuleCheck, HandshakeNamesWhatItDeclaresAndWarnsOfUnknownFeatures) {
  Handshake h;
  h.protocol = 1;
  h.modules = {"vg", "qgen", "aint"};
  h.name = "ofa";
  h.features = {"question_from"};
  const auto known = check_handshake(h);
  EXPECT_EQ(known.status, CheckStatus::kOk);
  EXPECT_EQ(known.message, "protocol 1, modules vg qgen aint, score mean-logprob, name 'ofa', features: question_from");
  h.features.push_back("question-from");
  const auto typo = check_handshake(h);
  EXPECT_EQ(typo.status, CheckStatus::kWarning);
  EXPECT_NE(typo.message.find("unknown to this runtime, so never used: 'question-from'"), std::string::npos) << typo.message;
}

TEST(ModuleCheck, TheReportAsTextAndJson) {
  ModuleCheckReport r;
  r.modules = "process:serve.py";
  r.findings = {{"handshake", CheckStatus::kOk, "protocol 1", {}},
                {"score", CheckStatus::kFailed, "request 2 (record module-check): no answer within 1 s (timeout)", "timeout"},
                {"batch", CheckStatus::kSkipped, "needs score to pass first", {}}};
  EXPECT_EQ(format_finding(r.findings[1]), "FAIL  score: request 2 (record module-check): no answer within 1 s (timeout)");
  EXPECT_EQ(format_finding(r.findings[2]), "skip  batch: needs score to pass first");
  EXPECT_FALSE(r.conforms());
  EXPECT_EQ(format_summary(r), "process:serve.py does not conform to protocol 1: 1 of 3 checks failed (score); 1 check ok, "
                               "0 warnings, 1 skipped");
  EXPECT_EQ(format_report_json(r),
            R"j({"modules":"process:serve.py","protocol":1,"conforms":false,"counts":{"ok":1,"warning":0,"failed":1,"skipped":1},)j"
            R"j("checks":[{"check":"handshake","status":"ok","message":"protocol 1"},)j"
            R"j({"check":"score","status":"failed","message":"request 2 (record module-check): no answer within 1 s (timeout)","fault":"timeout"},)j"
            R"j({"check":"batch","status":"skipped","message":"needs score to pass first"}]})j");
}

TEST(ModuleCheck, TheSceneIsScaledToTheImage) {
  const auto a = module_check_scene();
  const auto b = module_check_scene({1280, 960});
  ASSERT_EQ(a.scene.regions.size(), b.scene.regions.size());
  EXPECT_GE(a.scene.regions.size(), 3u);
  for (std::size_t i = 0; i < a.scene.regions.size(); ++i) EXPECT_EQ(b.scene.regions[i].box.x2, 2 * a.scene.regions[i].box.x2);
  EXPECT_TRUE(a.initial.turns.empty());
  EXPECT_EQ(a.answered.turns.size(), 1u);
}

TEST(ModuleCheck, TheRealModuleServerConforms) {
  auto dir = testing::make_temp_dir();
  auto t = testing::train_synthetic(dir, 100, 5);
  ModuleCheckOptions o;
  o.modules = "process:'" + std::string(IMDIAL_BINARY) + "' module-server --backend baseline:" + t.model.string();
  auto report = check_module_process(o);
  ASSERT_TRUE(report.ok()) << report.error().str();
  std::vector<std::string> checks;
  for (const auto& f : report->findings) {
    checks.push_back(f.check);
    EXPECT_EQ(f.status, CheckStatus::kOk) << format_finding(f);
  }
  EXPECT_EQ(checks, (std::vector<std::string>{"handshake", "propose", "score", "ask", "interpret", "batch", "question_from",
                                              "propose-scores", "shutdown"}));
  EXPECT_TRUE(report->conforms());
  EXPECT_EQ(format_summary(*report), o.modules + " conforms to protocol 1: 9 checks ok, 0 warnings, 0 skipped");
}

TEST(ModuleCheck, AHandshakeThatNeverComesIsATimeoutAfterTheStartTimeout) {
  ModuleCheckOptions o;
  o.modules = "process:exec sleep 30";
  o.start_timeout_seconds = 0.5;
  auto report = check_module_process(o);
  ASSERT_TRUE(report.ok()) << report.error().str();
  ASSERT_EQ(report->findings.size(), 2u);
  EXPECT_EQ(format_finding(report->findings[0]), "FAIL  handshake: the handshake: no answer within 0.5 s (timeout)");
  EXPECT_EQ(report->findings[0].fault, "timeout");
  EXPECT_EQ(report->findings[1].status, CheckStatus::kSkipped);
  EXPECT_FALSE(report->conforms());
}

TEST(ModuleCheck, UsageErrorsAreErrorsNotReports) {
  for (const auto& [spec, message] : std::vector<std::pair<std::string, std::string>>{
           {"baseline:model.json", "--modules: module-check checks a module process: expected process:CMD, got 'baseline:model.json'"},
           {"process:", "--modules: module-check checks a module process: expected process:CMD, got 'process:'"},
           {"process:exec /nonexistent/module-server",
            "process:exec /nonexistent/module-server: the handshake: the module process exited with status 127 without "
            "answering (the command cannot be started)"}}) {
    ModuleCheckOptions o;
    o.modules = spec;
    auto report = check_module_process(o);
    ASSERT_FALSE(report.ok()) << spec;
    EXPECT_EQ(report.error().str(), message);
  }
  ModuleCheckOptions o;
  o.modules = "process:cat";
  o.timeout_seconds = 0;
  ASSERT_FALSE(check_module_process(o).ok());
  EXPECT_EQ(check_module_process(o).error().str(), "--timeout: must be a number of seconds > 0");
}

}  // namespace
}  // namespace imdial::runtime
