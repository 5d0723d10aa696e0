#include <gtest/gtest.h>

#include <sstream>

#include "fixtures.h"
#include "support/test_support.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/protocol.h"

namespace imdial::runtime {
namespace {

using testing::make_temp_dir;

const std::string kHello = R"({"hello":"imdial-modules","protocol":1,"modules":["vg","qgen","aint"]})";

std::string fake(const std::string& hello, const std::string& then) { return "read l; echo '" + hello + "'; read l; " + then; }

Scene scene_of(const Record& r) { return make_scene(r, "/nonexistent/data.jsonl"); }

std::vector<ModuleCall> every_kind(const Record& r) {
  std::vector<ModuleCall> calls(4);
  calls[0].kind = CallKind::kPropose;
  calls[0].dialogue = {r.utterance, {}};
  calls[1].kind = CallKind::kScore;
  calls[1].dialogue = {r.utterance, {{r.rounds[0].question, r.rounds[0].answer}}};
  calls[2].kind = CallKind::kAsk;
  calls[3].kind = CallKind::kInterpret;
  calls[3].question = r.rounds[0].question;
  calls[3].answer = r.rounds[0].answer;
  for (const auto& reg : r.regions) {
    calls[1].boxes.push_back(reg.box);
    calls[2].boxes.push_back(reg.box);
    calls[3].boxes.push_back(reg.box);
  }
  return calls;
}

TEST(Protocol, ModuleServerChildAnswersExactlyAsTheInProcessBaseline) {
  auto dir = make_temp_dir();
  auto t = testing::train_synthetic(dir, 100, 10);
  auto val = read_imdial_file(t.val);
  ASSERT_TRUE(val.ok());
  auto local = open_backend("baseline:" + t.model.string());
  ASSERT_TRUE(local.ok()) << local.error().str();
  auto child = open_backend("process:" + std::string(IMDIAL_BINARY) + " module-server --backend baseline:" + t.model.string());
  ASSERT_TRUE(child.ok()) << child.error().str();
  for (const Record& r : val.records) {
    const auto calls = every_kind(r);
    auto a = (*local)->call(scene_of(r), calls);
    auto b = (*child)->call(scene_of(r), calls);
    ASSERT_TRUE(a.ok() && b.ok()) << (b.ok() ? "" : b.error().str());
    for (std::size_t i = 0; i < calls.size(); ++i) {
      EXPECT_EQ((*a)[i].boxes, (*b)[i].boxes);
      EXPECT_EQ((*a)[i].scores, (*b)[i].scores);  // exact: numbers round-trip through the JSON
      EXPECT_EQ((*a)[i].questions, (*b)[i].questions);
    }
  }
  EXPECT_EQ((*child)->trips(), val.records.size());
  EXPECT_TRUE((*child)->close().ok());
  // Whole dialogues agree too.
  auto child2 = open_backend("process:" + std::string(IMDIAL_BINARY) + " module-server --backend baseline:" + t.model.string());
  ASSERT_TRUE(child2.ok());
  auto user = make_oracle_user({});
  DialogueOptions o;
  o.strategy = Strategy::kInfogain;
  for (const Record& r : val.records) {
    auto x = run_dialogue(r, scene_of(r), **local, user.get(), o);
    auto y = run_dialogue(r, scene_of(r), **child2, user.get(), o);
    ASSERT_TRUE(x.ok() && y.ok());
    EXPECT_EQ(format_trace(*x), format_trace(*y));
    EXPECT_EQ(y->trips, 2u * o.rounds + 1);  // the server resolves question refs: ask + probes in one trip
  }
}

TEST(Protocol, QuestionRefsAreServedOnlyWhereTheHandshakeListsThem) {
  auto backend = make_baseline_backend(*train_baseline(make_synthetic_dataset({})));
  const std::string ask = R"({"method":"ask","dialogue":{"utterance":"u","turns":[]},"boxes":[[0,0,1,1],[2,2,3,3]]})";
  std::istringstream in(
      "{\"hello\":\"imdial-modules\",\"protocol\":1}\n"
      R"({"id":1,"record":"r","calls":[)" + ask + R"(,{"method":"interpret","boxes":[[0,0,1,1]],"question_from":{"call":0,"box":1},"answer":"yes"}]})" "\n"
      R"({"id":2,"record":"r","calls":[)" + ask + R"(,{"method":"interpret","boxes":[[0,0,1,1]],"question_from":{"call":0,"box":2},"answer":"yes"}]})" "\n");
  std::ostringstream out;
  ASSERT_TRUE(serve_modules(*backend, in, out).ok());
  const auto l = imdial::testing::lines_of(out.str());
  ASSERT_EQ(l.size(), 3u) << out.str();
  EXPECT_NE(l[0].find("\"features\":[\"question_from\",\"propose_vg_scores\"]"), std::string::npos) << l[0];
  EXPECT_EQ(l[1].rfind("{\"id\":1,\"results\":[{\"questions\":[", 0), 0u) << l[1];
  EXPECT_NE(l[2].find("calls[1].question_from: box 2 is not one of the 2 boxes of call 0"), std::string::npos) << l[2];

  // A child whose handshake has no such feature is never sent a question ref.
  auto plain = open_backend("process:read l; echo '" + kHello + "'; cat");
  ASSERT_TRUE(plain.ok()) << plain.error().str();
  EXPECT_FALSE((*plain)->resolves_question_refs());
  ModuleCall a, p;
  a.kind = CallKind::kAsk;
  a.boxes = {{0, 0, 1, 1}};
  p.kind = CallKind::kInterpret;
  p.boxes = a.boxes;
  p.question_from = QuestionRef{0, 0};
  auto refused = (*plain)->call(Scene{}, {a, p});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().str().find("does not serve question_from"), std::string::npos) << refused.error().str();
  EXPECT_TRUE((*plain)->close().ok());
}

struct Failure {
  std::string script;
  std::vector<std::string> expect;  // substrings of the error
  FaultKind fault = FaultKind::kNone;
  std::string field = {};  // the fault's field
};

Result<std::vector<ModuleResult>> one_score_call(ModuleBackend& b) {
  Scene s;
  s.id = "val-7";
  ModuleCall c;
  c.kind = CallKind::kScore;
  c.boxes = {{0, 0, 1, 1}, {2, 2, 3, 3}};
  return b.call(s, {c});
}

TEST(Protocol, BrokenChildrenFailTheRequestWithAClearError) {
  const std::vector<Failure> cases = {
      {fake(kHello, "exit 3"), {"request 1", "val-7", "exited with status 3"}, FaultKind::kExited},
      {fake(kHello, "echo 'this is not json'"), {"request 1", "val-7", "garbage", "this is not json"}, FaultKind::kNotJson},
      {fake(kHello, R"(echo '{"id":1,"error":"CUDA out of memory"}')"), {"request 1", "CUDA out of memory"}, FaultKind::kModuleError},
      {fake(kHello, R"(echo '{"id":null,"error":"calls[0].boxes: unknown key"}')"),
       {"request 1", "the module refused the request: calls[0].boxes: unknown key"}, FaultKind::kModuleError},
      {fake(kHello, R"(echo '{"id":2,"results":[]}')"), {"request 1", "answer is for request 2"}, FaultKind::kWrongId, "id"},
      {fake(kHello, R"(echo '{"results":[]}')"), {"request 1", "bad answer: id: missing"}, FaultKind::kMalformed, "id"},
      {fake(kHello, R"(echo '{"id":1,"results":[{"scores":[-1]}]}')"), {"request 1", "1 scores for 2 boxes"}, FaultKind::kMalformed,
       "results[0]"},
      {fake(kHello, R"(echo '{"id":1,"results":[{"scores":[0.5,-1]}]}')"), {"request 1", "log-probability"}, FaultKind::kMalformed,
       "results[0]"},
      {fake(kHello, R"(echo '{"id":1,"results":[{"score":[-1,-1]}]}')"), {"request 1", "results[0].scores: missing"},
       FaultKind::kMalformed, "results[0].scores"},
  };
  for (const Failure& f : cases) {
    auto b = make_process_backend(f.script, 10);
    ASSERT_TRUE(b->start(10).ok()) << f.script;
    auto r = one_score_call(*b);
    ASSERT_FALSE(r.ok()) << f.script;
    const std::string msg = r.error().str();
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    for (const auto& e : f.expect) EXPECT_NE(msg.find(e), std::string::npos) << msg;
    EXPECT_EQ(b->last_fault().kind, f.fault) << msg;
    EXPECT_EQ(b->last_fault().field, f.field) << msg;
    EXPECT_TRUE(b->close().ok());
  }
}

TEST(Protocol, NumbersJsonCannotCarryAreNamedWithTheirPlace) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"id":1,"results":[{"scores":[-1,NaN]}]})", "results[0].scores[1] is NaN"},
      {R"({"id":1,"results":[{"scores":[-Infinity,-1]}]})", "results[0].scores[0] is -Infinity"},
      {R"({"id":1,"results":[{"scores":[Infinity,-1]}]})", "results[0].scores[0] is Infinity"},
      {R"({"id":1,"results":[{"scores":[-1,-nan]}]})", "results[0].scores[1] is -nan"},
      {R"({"id":1,"results":[{"scores":[-1e999,-1]}]})", "results[0].scores[0] is -1e999"},
      {R"({"id":1,"results":[{"scores":[-1,inf]},"NaN"]})", "results[0].scores[1] is inf"},  // not the string
      {R"({"id":1,"results":[{"scores":[-1,NaN]}])", "the answer holds NaN"},  // not JSON either way: no place
  };
  for (const auto& [answer, expect] : cases) {
    auto b = make_process_backend(fake(kHello, "echo '" + answer + "'"), 10);
    ASSERT_TRUE(b->start(10).ok());
    auto r = one_score_call(*b);
    ASSERT_FALSE(r.ok()) << answer;
    EXPECT_NE(r.error().str().find("request 1 (record val-7): " + expect + ", which JSON cannot carry"), std::string::npos)
        << r.error().str();
    EXPECT_EQ(b->last_fault().kind, FaultKind::kNonFinite) << answer;
    EXPECT_TRUE(b->last_fault().in_step());
  }
}

TEST(Protocol, TheHandshakeAndTheChildsEndingAreKept) {
  const std::string hello =
      R"({"hello":"imdial-modules","protocol":1,"modules":["vg","qgen","aint"],"name":"ofa","features":["question_from","x"]})";
  auto b = make_process_backend("read l; echo '" + hello + "'; cat >/dev/null", 10);
  ASSERT_TRUE(b->start(10).ok()) << b->last_fault().field;
  EXPECT_EQ(b->handshake().name, "ofa");
  EXPECT_EQ(b->handshake().features, (std::vector<std::string>{"question_from", "x"}));
  EXPECT_TRUE(b->handshake().has_feature(kFeatureQuestionFrom));
  EXPECT_FALSE(b->handshake().has_feature(kFeatureProposeVgScores));
  EXPECT_TRUE(b->resolves_question_refs());
  EXPECT_FALSE(b->ending());
  ASSERT_TRUE(b->close().ok());
  ASSERT_TRUE(b->ending());
  EXPECT_TRUE(b->ending()->clean);
  EXPECT_EQ(b->ending()->description, "exited with status 0 after the shutdown request");

  auto stubborn = make_process_backend("read l; echo '" + hello + "'; exec sleep 30", 10);
  ASSERT_TRUE(stubborn->start(10).ok());
  ASSERT_TRUE(stubborn->close().ok());
  ASSERT_TRUE(stubborn->ending());
  EXPECT_FALSE(stubborn->ending()->clean);
  EXPECT_EQ(stubborn->ending()->description, "was still running 2 s after the shutdown request; stopped with SIGTERM");

  auto missing = make_process_backend("exec /nonexistent/module-server", 10);
  EXPECT_FALSE(missing->start(10).ok());
  EXPECT_EQ(missing->last_fault().kind, FaultKind::kCannotStart);
  auto refused = make_process_backend(R"(read l; echo '{"hello":"imdial-modules","protocol":2,"modules":["vg","qgen","aint"]}'; cat)", 10);
  EXPECT_FALSE(refused->start(10).ok());
  EXPECT_EQ(refused->last_fault().kind, FaultKind::kHandshake);
  EXPECT_EQ(refused->last_fault().field, "protocol");
}

TEST(Protocol, TimeoutIsReportedAndTheChildIsStopped) {
  auto b = make_process_backend(fake(kHello, "exec sleep 30"), 0.3);
  ASSERT_TRUE(b->start(10).ok());
  auto r = one_score_call(*b);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().str().find("timeout"), std::string::npos) << r.error().str();
  EXPECT_EQ(b->last_fault().kind, FaultKind::kTimeout);
  EXPECT_TRUE(b->close().ok());
  // Stopped, not waited for: a child that ran its 30 s out would have exited with status 0.
  ASSERT_TRUE(b->ending().has_value());
  EXPECT_FALSE(b->ending()->clean);
  EXPECT_NE(b->ending()->description.find("stopped with SIGTERM"), std::string::npos) << b->ending()->description;
}

TEST(Protocol, HandshakeChecksVersionModulesAndScoreKind) {
  auto v2 = open_backend(R"(process:read l; echo '{"hello":"imdial-modules","protocol":2,"modules":["vg","qgen","aint"]}'; cat)");
  ASSERT_FALSE(v2.ok());
  EXPECT_NE(v2.error().str().find("protocol 2"), std::string::npos) << v2.error().str();
  auto missing = open_backend(R"(process:read l; echo '{"hello":"imdial-modules","protocol":1,"modules":["vg"]}'; cat)");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().str().find("qgen"), std::string::npos);
  auto dead = open_backend("process:exit 0");
  ASSERT_FALSE(dead.ok());
  EXPECT_NE(dead.error().str().find("handshake"), std::string::npos) << dead.error().str();
}

TEST(Protocol, SummedLogProbabilitiesAreLengthNormalised) {
  const std::string hello = R"({"hello":"imdial-modules","protocol":1,"modules":["vg","qgen","aint"],"score":"sum-logprob"})";
  auto b = open_backend("process:" + fake(hello, R"(echo '{"id":1,"results":[{"scores":[-6,-3],"lengths":[3,5]}]}'; cat >/dev/null)"));
  ASSERT_TRUE(b.ok()) << b.error().str();
  auto r = one_score_call(**b);
  ASSERT_TRUE(r.ok()) << r.error().str();
  EXPECT_EQ((*r)[0].scores, (std::vector<double>{-2, -0.6}));
}

TEST(Protocol, ServerAnswersBadRequestsWithErrorsAndCarriesOn) {
  auto backend = make_baseline_backend(*train_baseline(make_synthetic_dataset({})));
  std::istringstream in(
      "{\"hello\":\"imdial-modules\",\"protocol\":1}\n"
      "not json\n"
      "{\"calls\":[]}\n"
      "{\"id\":5,\"calls\":[{\"method\":\"guess\"}]}\n"
      "{\"id\":6,\"record\":\"r\",\"calls\":[{\"method\":\"ask\",\"dialogue\":{\"utterance\":\"u\",\"turns\":[]},\"boxes\":[[0,0,1,1]]}]}\n"
      "{\"shutdown\":true}\n"
      "{\"id\":7,\"calls\":[]}\n");
  std::ostringstream out;
  ASSERT_TRUE(serve_modules(*backend, in, out).ok());
  std::istringstream lines(out.str());
  std::vector<std::string> l;
  for (std::string s; std::getline(lines, s);) l.push_back(s);
  ASSERT_EQ(l.size(), 6u) << out.str();
  EXPECT_NE(l[0].find("\"protocol\":1"), std::string::npos);
  EXPECT_NE(l[1].find("\"id\":null,\"error\""), std::string::npos);
  EXPECT_NE(l[2].find("integer id"), std::string::npos);
  EXPECT_NE(l[3].find("\"id\":5"), std::string::npos);
  EXPECT_NE(l[3].find("calls[0].method"), std::string::npos);
  EXPECT_EQ(l[4].rfind("{\"id\":6,\"results\":[{\"questions\":[\"", 0), 0u) << l[4];
  EXPECT_NE(l[4].find("object"), std::string::npos);  // no scene regions: the box has no category
  EXPECT_EQ(l[5], "{\"bye\":true}");  // and request 7 is never read
}

}  // namespace
}  // namespace imdial::runtime
