// End-to-end: `imdial module-check` against the real module server and against small Python
// servers that each break one thing (tests/data/module-check/).
#include <gtest/gtest.h>

#include <algorithm>

#include "fixtures.h"
#include "imdial/runtime/module_check.h"
#include "support/test_support.h"

namespace imdial::runtime {
namespace {

using imdial::testing::lines_of;
using imdial::testing::run_imdial;
using imdial::testing::RunResult;
using imdial::testing::shell_quote;

const std::string kServers = std::string(IMDIAL_TEST_DATA) + "/module-check/";

// --modules for a Python server of tests/data/module-check/ ("exec": the client's signals reach
// Python itself, not the shell; -B: no __pycache__ in the source tree).
std::string python_server(const std::string& script) {
  return "process:exec " + shell_quote(IMDIAL_PYTHON) + " -B " + shell_quote(kServers + script);
}

RunResult check(const std::string& modules, std::vector<std::string> more = {}) {
  std::vector<std::string> args = {"module-check", "--modules", modules};
  args.insert(args.end(), more.begin(), more.end());
  return run_imdial(args);
}

// The line of check `name`, or "".
std::string line_of(const RunResult& r, const std::string& name) {
  for (const std::string& l : lines_of(r.out))
    if (l.size() > 6 && l.compare(6, name.size() + 2, name + ": ") == 0) return l;
  return "";
}

TEST(ModuleCheckCli, TheRealModuleServerConformsAndExitsZero) {
  auto dir = testing::make_temp_dir();
  auto t = testing::train_synthetic(dir, 100, 5);
  const std::string modules = "process:" + shell_quote(IMDIAL_BINARY) + " module-server --backend baseline:" + t.model.string();
  const auto r = check(modules);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 10u) << r.out;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) EXPECT_EQ(lines[i].rfind("ok    ", 0), 0u) << lines[i];
  EXPECT_EQ(lines.back(), modules + " conforms to protocol 1: 9 checks ok, 0 warnings, 0 skipped");
  const auto json = check(modules, {"--format", "json"});
  EXPECT_EQ(json.exit_code, 0);
  EXPECT_NE(json.out.find("\"conforms\":true,\"counts\":{\"ok\":9,\"warning\":0,\"failed\":0,\"skipped\":0}"), std::string::npos)
      << json.out;
}

TEST(ModuleCheckCli, TheSmallPythonServerConforms) {
  const auto r = check(python_server("conforming.py"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("conforms to protocol 1: 9 checks ok, 0 warnings, 0 skipped"), std::string::npos) << r.out;
}

TEST(ModuleCheckCli, AnImageOfAnotherSizeGetsTheSceneScaledToIt) {
  auto dir = testing::make_temp_dir();
  const auto image = dir / "scene-1280x960.png";
  ASSERT_TRUE(draw_synthetic_scene(module_check_scene({1280, 960}).scene, image).ok());
  const auto r = check(python_server("conforming.py"), {"--image", image.string()});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(line_of(r, "propose").rfind("ok    propose: 2 boxes inside the 1280x960 image", 0), 0u) << r.out;
}

struct BrokenServer {
  std::string script;  // and its arguments
  std::string check;   // the one check that fails
  std::string finding;  // the whole line after "FAIL  CHECK: ", or its start when it ends in "..."
  std::vector<std::string> options = {};
};

TEST(ModuleCheckCli, EachBrokenServerFailsItsOneCheckWithExitOne) {
  const std::vector<BrokenServer> cases = {
      {"not_json.py", "score",
       "request 2 (record module-check): the module process answered garbage (malformed JSON (unexpected character or "
       "structure)): scoring 4 boxes with vg.pt (the module process was restarted for the next checks)"},
      {"wrong_id.py", "interpret",
       "request 4 (record module-check): the answer is for request 104 (the module process was restarted for the next checks)"},
      {"score_count.py", "score", "request 2 (record module-check): bad answer: results[0]: score: 3 scores for 4 boxes"},
      {"missing_field.py", "score", "request 2 (record module-check): bad answer: results[0].scores: missing"},
      {"nan_score.py", "interpret",
       "request 4 (record module-check): results[0].scores[1] is NaN, which JSON cannot carry (a score of null means minus "
       "infinity; Python's json.dumps writes NaN and Infinity unless allow_nan=False)"},
      {"malformed_box.py", "propose",
       "request 1 (record module-check): bad answer: results[0].boxes[1]: expected 4 numbers [x1, y1, x2, y2], got 3"},
      {"inverted_box.py", "propose", "boxes[0] [140.8,168,64,336] is inverted (x1 > x2)"},
      {"hangs_on_ask.py", "ask",
       "request 3 (record module-check): no answer within 1 s (timeout) (the module process was restarted for the next checks)",
       {"--timeout", "1"}},
      {"batch_out_of_order.py", "batch",
       "results[0] (score) differs from the same call sent alone: box 0: alone -1.65, in the batch -0.2 (differ by 1.45), "
       "beyond --tolerance 0.01; are a batch's calls answered in order?"},
      {"question_from_wrong_box.py", "question_from",
       "an interpret call with question_from {call 0, box 1} scores differently from the same call with that question "
       "written out: box 0: written out -0.5, by reference -0.4 (differ by 0.1), beyond --tolerance 0.01"},
      {"propose_scores_differ.py --declare", "propose-scores",
       "propose's scores are not score's for the same 2 boxes: box 0: propose says -0.02, score says -1.15 (differ by "
       "1.13), beyond --tolerance 0.01; the handshake declares propose_vg_scores"},
      {"protocol_2.py", "handshake", "the module speaks protocol 2, this runtime 1"},
      {"ignores_shutdown.py", "shutdown", "the module process was still running 2 s after the shutdown request; stopped with SIGTERM..."},
  };
  for (const BrokenServer& c : cases) {
    const auto space = c.script.find(' ');
    std::string modules = python_server(c.script.substr(0, space));
    if (space != std::string::npos) modules += c.script.substr(space);
    const auto r = check(modules, c.options);
    EXPECT_EQ(r.exit_code, 1) << c.script << ":\n" << r.out << r.err;
    const std::string line = line_of(r, c.check);
    const std::string expected = "FAIL  " + c.check + ": " + c.finding;
    if (expected.ends_with("...")) EXPECT_EQ(line.rfind(expected.substr(0, expected.size() - 3), 0), 0u) << c.script << ":\n" << r.out;
    else EXPECT_EQ(line, expected) << c.script << ":\n" << r.out;
    // Only that check fails; the others still ran (or were skipped because they build on it).
    EXPECT_NE(r.out.find(" checks failed (" + c.check + "); "), std::string::npos) << c.script << ":\n" << r.out;
    EXPECT_NE(r.out.find("does not conform to protocol 1: 1 of "), std::string::npos) << c.script << ":\n" << r.out;
  }
}

TEST(ModuleCheckCli, ProposeScoresThatAreNotScoresOnlyWarnWhenNotDeclared) {
  const auto r = check(python_server("propose_scores_differ.py"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(line_of(r, "propose-scores"),
            "warn  propose-scores: propose's scores are not score's for the same 2 boxes: box 0: propose says -0.02, score "
            "says -1.15 (differ by 1.13), beyond --tolerance 0.01 (informational: the handshake does not declare "
            "propose_vg_scores; imdial run rescores the proposals of --method silent and gdh with score calls, but "
            "--strategy top and infogain rank new candidates by them)");
  EXPECT_NE(r.out.find("conforms to protocol 1: 8 checks ok, 1 warning, 0 skipped"), std::string::npos) << r.out;
}

TEST(ModuleCheckCli, UsageErrorsAreOneLineAndExitTwo) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"module-check", "--modules", "baseline:model.json"},
           {"module-check", "--modules", "process:"},
           {"module-check", "--modules", "process:/nonexistent/module-server"},
           {"module-check", "--modules", "process:cat", "--timeout", "0"},
           {"module-check", "--modules", "process:cat", "--image", "/nonexistent/scene.png"},
           {"module-check"}}) {
    const auto r = run_imdial(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.out << r.err;
    EXPECT_EQ(r.out, "") << args.back();
    // One line from imdial (the shell may add its own "not found" line before it).
    const auto err = lines_of(r.err);
    ASSERT_FALSE(err.empty()) << args.back();
    EXPECT_EQ(std::count_if(err.begin(), err.end(), [](const std::string& l) { return l.rfind("imdial", 0) == 0; }), 1) << r.err;
  }
  const auto not_found = run_imdial({"module-check", "--modules", "process:/nonexistent/module-server"});
  EXPECT_NE(not_found.err.find("imdial: process:/nonexistent/module-server: the handshake: the module process exited with "
                               "status 127 without answering (the command cannot be started)"),
            std::string::npos)
      << not_found.err;
}

}  // namespace
}  // namespace imdial::runtime
