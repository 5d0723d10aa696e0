#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "fixtures.h"
#include "imdial/formats/json_read.h"
#include "imdial/runtime/dialogue.h"

namespace imdial::runtime {
namespace {

const Box kA{0, 0, 100, 100}, kB{200, 0, 300, 100}, kC{400, 0, 500, 100};
const Box kA2{1, 0, 100, 100};  // a near-duplicate of A (IoU 0.99)

// V, A-int and the methods' choices are set so that prograsp (lambda 0.9) -> C, aint-only -> B,
// literal -> A:   s = 0.9 * aint + 0.1 * vg:  A -5.41, B -0.75, C -0.568.
double vg_of(const Box& b) { return b == kB ? -3.0 : b == kC ? -1.0 : -0.1; }
double aint_of(const Box& b) { return b == kB ? -0.5 : b == kC ? -0.52 : -6.0; }

struct Fixture {
  Record record;
  Scene scene;
  testing::ScriptedBackend backend;
  std::unique_ptr<User> user = make_oracle_user({});
  Fixture() {
    record.id = "d-1";
    record.utterance = "I am thirsty";
    record.regions = {{kA, "a", std::nullopt}, {kB, "b", std::nullopt}, {kC, "c", std::nullopt}};
    record.candidates = {0, 1, 2};
    record.target = 2;
    record.rounds.push_back({0, "Is it a?", "No, c.", {2}});
    scene.id = record.id;
    backend.answer = [](const ModuleCall& c) {
      ModuleResult r;
      switch (c.kind) {
        case CallKind::kPropose:
          if (c.dialogue.turns.empty()) r.boxes = {kA, kB, kC};
          else r.boxes = {kA2};
          for (const Box& b : r.boxes) r.scores.push_back(vg_of(b));
          break;
        case CallKind::kScore:
          for (const Box& b : c.boxes) r.scores.push_back(vg_of(b));
          break;
        case CallKind::kAsk:
          for (const Box& b : c.boxes) r.questions.push_back("about " + to_string(b) + "?");
          break;
        case CallKind::kInterpret:
          for (const Box& b : c.boxes) r.scores.push_back(aint_of(b));
          break;
      }
      return r;
    };
  }
  Trace run(DialogueOptions o) {
    auto t = run_dialogue(record, scene, backend, user.get(), o);
    EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().str());
    return t.ok() ? *t : Trace{};
  }
};

DialogueOptions with(Method m, int rounds = 1) {
  DialogueOptions o;
  o.method = m;
  o.rounds = rounds;
  return o;
}

TEST(Dialogue, PragmaticInferenceIsTheLogLinearMixture) {
  Fixture f;
  Trace t = f.run(with(Method::kPrograsp));
  ASSERT_EQ(t.rounds.size(), 1u);
  EXPECT_EQ(*t.box, kC);
  const auto& r = t.rounds[0];
  // posterior = softmax(0.9 * aint + 0.1 * vg), which equals the reference's normalised product form.
  std::vector<double> prod;
  double z = 0;
  for (const Box& b : r.candidates) z += std::pow(std::exp(aint_of(b)), 0.9) * std::pow(std::exp(vg_of(b)), 0.1);
  for (std::size_t i = 0; i < r.candidates.size(); ++i)
    EXPECT_NEAR(r.posterior[i], std::pow(std::exp(aint_of(r.candidates[i])), 0.9) * std::pow(std::exp(vg_of(r.candidates[i])), 0.1) / z, 1e-12);
}

TEST(Dialogue, MethodsReproduceTheAblations) {
  {
    Fixture f;
    EXPECT_EQ(*f.run(with(Method::kLiteral)).box, kA);  // lambda = 0: VG only
  }
  {
    Fixture f;
    EXPECT_EQ(*f.run(with(Method::kAintOnly)).box, kB);  // lambda = 1: A-int only
  }
  {
    Fixture f;
    DialogueOptions o = with(Method::kLiteral);
    o.lambda = 0.9;  // ignored: literal forces 0
    Trace t = f.run(o);
    EXPECT_EQ(t.options.effective_lambda(), 0);
    EXPECT_EQ(*t.box, kA);
  }
  {
    Fixture f;  // SilentGrasp: VG on l alone, no user, the proposal VG scores best given l
    auto t = run_dialogue(f.record, f.scene, f.backend, nullptr, with(Method::kSilent, 3));
    ASSERT_TRUE(t.ok());
    EXPECT_TRUE(t->rounds.empty());
    EXPECT_EQ(*t->box, kA);
    ASSERT_EQ(f.backend.seen.size(), 2u);  // propose, then the proposals rescored (the reference)
    EXPECT_TRUE(f.backend.seen[0][0].dialogue.turns.empty());
    EXPECT_EQ(f.backend.seen[1][0].kind, CallKind::kScore);
    EXPECT_TRUE(f.backend.seen[1][0].dialogue.turns.empty());
    EXPECT_EQ(t->proposal_vg_from, "score");
  }
  {
    Fixture f;  // GDH: VG fed the recorded dialogue
    f.backend.propose_scores = true;  // a backend whose propose scores are VG's: no rescoring trip
    auto t = run_dialogue(f.record, f.scene, f.backend, nullptr, with(Method::kGdh));
    ASSERT_TRUE(t.ok());
    ASSERT_EQ(f.backend.seen.size(), 1u);
    EXPECT_EQ(t->proposal_vg_from, "propose");
    const Dialogue& d = f.backend.seen[0][0].dialogue;
    ASSERT_EQ(d.turns.size(), 1u);
    EXPECT_EQ(d.turns[0].question, "Is it a?");
    EXPECT_EQ(d.turns[0].answer, "No, c.");
    Record none = f.record;
    none.rounds.clear();
    EXPECT_FALSE(run_dialogue(none, f.scene, f.backend, nullptr, with(Method::kGdh)).ok());
  }
}

// A module whose propose score is one beam score shared by all its boxes: picking by the propose
// scores silently takes the first box; the reference rescores each box with VG given l
// (target=cand_bbox) and takes the argmax, and so does imdial unless the backend declares per-box
// propose scores (runtime/PROTOCOL.md, "propose_vg_scores").
// The paper's Random baseline (Table 3): r_hat uniform over R each round, seeded per record; the
// dialogue itself (questions, answers, R) is prograsp's.
TEST(Dialogue, RandomPickIsUniformOverRAndAsksWhatPrograspAsks) {
  std::map<int, int> picks;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    Fixture f, g, h;
    DialogueOptions o = with(Method::kRandomPick, 2);
    o.seed = seed;
    Trace r = f.run(o), again = h.run(o);
    EXPECT_EQ(format_trace(r), format_trace(again));  // reproducible
    DialogueOptions p = o;
    p.method = Method::kPrograsp;
    Trace q = g.run(p);
    ASSERT_EQ(r.rounds.size(), q.rounds.size());
    for (std::size_t k = 0; k < r.rounds.size(); ++k) {
      EXPECT_EQ(r.rounds[k].asked, q.rounds[k].asked);
      EXPECT_EQ(r.rounds[k].question, q.rounds[k].question);
      EXPECT_EQ(r.rounds[k].candidates, q.rounds[k].candidates);
    }
    ++picks[r.rounds[0].best];
    EXPECT_EQ(*r.box, r.rounds.back().candidates[r.rounds.back().best]);
  }
  EXPECT_EQ(picks.size(), 3u);  // every candidate of round 1 gets picked
  for (const auto& [c, n] : picks) EXPECT_GE(n, 8) << "candidate " << c;  // about 20 of 60 each
  EXPECT_EQ(*parse_method("random-pick"), Method::kRandomPick);
}

TEST(Dialogue, SilentAndGdhRescoreSharedBeamScoresAsTheReference) {
  for (Method m : {Method::kSilent, Method::kGdh}) {
    Fixture f;
    f.backend.answer = [](const ModuleCall& c) {
      ModuleResult r;
      if (c.kind == CallKind::kPropose) {
        r.boxes = {kA, kB, kC};
        r.scores = {-1.0, -1.0, -1.0};  // one beam score for the whole output
      } else if (c.kind == CallKind::kScore) {
        for (const Box& b : c.boxes) r.scores.push_back(b == kC ? -0.2 : -2.0);
      }
      return r;
    };
    auto t = run_dialogue(f.record, f.scene, f.backend, nullptr, with(m));
    ASSERT_TRUE(t.ok()) << t.error().str();
    EXPECT_EQ(*t->box, kC) << to_string(m);
    EXPECT_EQ(t->proposal_vg, (std::vector<double>{-2.0, -2.0, -0.2}));
    ASSERT_EQ(f.backend.seen.size(), 2u);
    EXPECT_EQ(f.backend.seen[1][0].boxes, (std::vector<Box>{kA, kB, kC}));
    EXPECT_EQ(f.backend.seen[1][0].dialogue.turns.size(), f.backend.seen[0][0].dialogue.turns.size());
    Fixture g;  // declared per-box: the propose scores decide (here: the first of a tie)
    g.backend.answer = f.backend.answer;
    g.backend.propose_scores = true;
    auto u = run_dialogue(g.record, g.scene, g.backend, nullptr, with(m));
    ASSERT_TRUE(u.ok());
    EXPECT_EQ(*u->box, kA);
    EXPECT_EQ(g.backend.seen.size(), 1u);
  }
  Fixture one;  // a single proposal needs no rescoring
  one.backend.answer = [](const ModuleCall& c) {
    ModuleResult r;
    if (c.kind == CallKind::kPropose) r.boxes = {kB}, r.scores = {-1.0};
    return r;
  };
  auto t = run_dialogue(one.record, one.scene, one.backend, nullptr, with(Method::kSilent));
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(*t->box, kB);
  EXPECT_EQ(one.backend.seen.size(), 1u);
}

TEST(Dialogue, CandidatesAccumulateMergedByIouOrAppendedAsTheReference) {
  Fixture f;
  DialogueOptions m = with(Method::kPrograsp, 3);
  m.merge_iou = 0.9;
  Trace merged = f.run(m);
  ASSERT_EQ(merged.rounds.size(), 3u);
  EXPECT_EQ(merged.rounds[2].candidates.size(), 3u);  // A2 merged into A
  EXPECT_EQ(merged.rounds[1].proposed, std::vector<int>{0});
  Fixture g;
  DialogueOptions o = with(Method::kPrograsp, 3);  // the default: no merging, as the reference
  EXPECT_FALSE(o.merge_iou.has_value());
  Trace appended = g.run(o);
  EXPECT_EQ(appended.rounds[1].candidates.size(), 4u);
  EXPECT_EQ(appended.rounds[2].candidates.size(), 5u);  // duplicates kept
  EXPECT_EQ(appended.rounds[2].candidates[4], kA2);
}

// Issue 18's case: merging can lose the tighter box. Target [100,100,200,200]; round 1 proposes
// [106,106,200,200] (IoU 0.8836 with the target), round 2 [101,101,200,200] (IoU 0.9801 with the
// target, 0.9015 with the first). Merged at 0.9, R keeps only the first: the final box misses
// Acc@0.9 and so does the T = 2 upper bound. Appended (the default, as the reference), both hit.
TEST(Dialogue, MergingCanLoseTheTighterBoxSoTheDefaultAppends) {
  const Box target{100, 100, 200, 200}, loose{106, 106, 200, 200}, tight{101, 101, 200, 200};
  ASSERT_GE(iou(tight, loose), 0.9);
  Record record;
  record.id = "merge-1";
  record.utterance = "I want to drink";
  record.regions = {{target, "cup", std::nullopt}};
  record.candidates = {0};
  record.target = 0;
  Scene scene;
  scene.id = record.id;
  auto run = [&](std::optional<double> merge_iou) {
    testing::ScriptedBackend backend;
    backend.answer = [&](const ModuleCall& c) {
      ModuleResult r;
      switch (c.kind) {
        case CallKind::kPropose:
          r.boxes = {c.dialogue.turns.empty() ? loose : tight};
          r.scores = {-0.5};
          break;
        case CallKind::kScore:
          for (std::size_t i = 0; i < c.boxes.size(); ++i) r.scores.push_back(-0.5);
          break;
        case CallKind::kAsk:
          for (std::size_t i = 0; i < c.boxes.size(); ++i) r.questions.push_back("this one?");
          break;
        case CallKind::kInterpret:  // the answers favour the tight box
          for (const Box& b : c.boxes) r.scores.push_back(b == tight ? -0.1 : -2.0);
          break;
      }
      return r;
    };
    auto user = make_oracle_user({});
    DialogueOptions o = with(Method::kPrograsp, 2);
    o.merge_iou = merge_iou;
    auto t = run_dialogue(record, scene, backend, user.get(), o);
    EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().str());
    return t.ok() ? *t : Trace{};
  };
  const Trace merged = run(0.9);
  ASSERT_EQ(merged.rounds.size(), 2u);
  EXPECT_EQ(merged.rounds[1].candidates, std::vector<Box>{loose});
  EXPECT_FALSE(eval::accuracy_hit(merged.box, target, 0.9));
  EXPECT_FALSE(eval::upper_bound_hit(merged.rounds[1].candidates, target, 0.9));
  const Trace appended = run(DialogueOptions{}.merge_iou);
  ASSERT_EQ(appended.rounds.size(), 2u);
  EXPECT_EQ(appended.rounds[1].candidates, (std::vector<Box>{loose, tight}));
  EXPECT_EQ(*appended.box, tight);
  EXPECT_TRUE(eval::accuracy_hit(appended.box, target, 0.9));
  EXPECT_TRUE(eval::upper_bound_hit(appended.rounds[1].candidates, target, 0.9));
}

TEST(Dialogue, ModulesSeeTheRightDialogueAndTripsAreBatched) {
  Fixture f;
  Trace t = f.run(with(Method::kPrograsp, 3));
  EXPECT_EQ(t.trips, 7u);  // 2T + 1
  const auto& s = f.backend.seen;
  ASSERT_EQ(s.size(), 7u);
  EXPECT_EQ(s[0].size(), 1u);                              // propose(l)
  EXPECT_EQ(s[1][0].kind, CallKind::kAsk);                 // ask(D_0)
  EXPECT_TRUE(s[1][0].dialogue.turns.empty());
  ASSERT_EQ(s[2].size(), 3u);                              // score + interpret + next propose
  EXPECT_EQ(s[2][0].kind, CallKind::kScore);
  EXPECT_EQ(s[2][0].dialogue.turns.size(), 1u);            // scored with D_<=1
  EXPECT_EQ(s[2][1].kind, CallKind::kInterpret);
  EXPECT_EQ(s[2][1].question, t.rounds[0].question);
  EXPECT_EQ(s[2][1].answer, t.rounds[0].answer);
  EXPECT_EQ(s[2][2].kind, CallKind::kPropose);
  EXPECT_EQ(s[6].size(), 2u);                              // last round: no proposal
  // infogain asks about every candidate and probes a yes and a no to each: 3T + 1 trips, or 2T + 1
  // with a backend that resolves question refs (ask and probes in one trip), with the same choices.
  Fixture g, h;
  DialogueOptions o = with(Method::kPrograsp, 3);
  o.strategy = Strategy::kInfogain;
  Trace apart = g.run(o);
  EXPECT_EQ(apart.trips, 10u);
  h.backend.question_refs = true;
  Trace chained = h.run(o);
  EXPECT_EQ(chained.trips, 7u);
  ASSERT_EQ(h.backend.seen.size(), 7u);
  const auto& probe = h.backend.seen[1];  // round 1: ask(R) then 2 probes per candidate
  ASSERT_EQ(probe.size(), 1 + 2 * 3u);
  EXPECT_EQ(probe[0].kind, CallKind::kAsk);
  EXPECT_EQ(probe[0].boxes.size(), 3u);
  EXPECT_EQ(probe[3].question_from, (QuestionRef{0, 1}));
  EXPECT_EQ(probe[3].answer, o.probe_yes);
  EXPECT_EQ(probe[4].answer, o.probe_no);
  apart.trips = chained.trips;
  EXPECT_EQ(format_trace(apart), format_trace(chained));
}

TEST(Dialogue, BadQuestionRefsAreRefusedNamingTheCall) {
  ModuleCall ask, probe;
  ask.kind = CallKind::kAsk;
  ask.boxes = {kA, kB};
  probe.kind = CallKind::kInterpret;
  probe.boxes = {kA, kB};
  probe.question_from = QuestionRef{0, 2};
  auto s = check_calls({ask, probe});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().str(), "calls[1].question_from: box 2 is not one of the 2 boxes of call 0");
  probe.question_from = QuestionRef{1, 0};
  EXPECT_EQ(check_calls({ask, probe}).error().str(), "calls[1].question_from: call 1 is not an earlier call of this batch");
  probe.question_from = QuestionRef{0, 0};
  EXPECT_EQ(check_calls({probe, probe}).error().str(), "calls[0].question_from: call 0 is not an earlier call of this batch");
  ModuleCall score = ask;
  score.kind = CallKind::kScore;
  EXPECT_EQ(check_calls({score, probe}).error().str(), "calls[1].question_from: call 0 is score, not ask");
  EXPECT_TRUE(check_calls({ask, probe}).ok());
}

TEST(Dialogue, RandomIsSeededAndUniformTopAsksTheBestUnaskedCandidate) {
  std::set<int> asked;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    Fixture f, g;
    DialogueOptions o = with(Method::kPrograsp, 2);
    o.seed = seed;
    Trace a = f.run(o), b = g.run(o);
    EXPECT_EQ(format_trace(a), format_trace(b));
    asked.insert(a.rounds[0].asked);
  }
  EXPECT_EQ(asked.size(), 3u);
  Fixture f;
  DialogueOptions o = with(Method::kPrograsp, 2);
  o.strategy = Strategy::kTop;
  o.merge_iou = 0.9;  // A2 merges into A
  Trace t = f.run(o);
  EXPECT_EQ(t.rounds[0].asked, 0);  // A has the best VG score
  EXPECT_EQ(t.rounds[1].asked, 2);  // A was asked; C is next
  Fixture g;
  o.merge_iou.reset();  // the default: A2 is a candidate of its own, with A's VG score, not asked yet
  Trace u = g.run(o);
  EXPECT_EQ(u.rounds[0].asked, 0);
  EXPECT_EQ(u.rounds[1].asked, 3);
}

TEST(Dialogue, InfogainPrefersTheInformativeQuestion) {
  // Two candidates with equal VG; A-int cannot tell yes from no for questions about P,
  // and separates the candidates for questions about Q: infogain asks about Q.
  const Box P{0, 0, 10, 10}, Q{100, 0, 110, 10};
  testing::ScriptedBackend backend;
  backend.answer = [&](const ModuleCall& c) {
    ModuleResult r;
    if (c.kind == CallKind::kPropose) r.boxes = {P, Q}, r.scores = {-0.7, -0.7};
    if (c.kind == CallKind::kScore) r.scores.assign(c.boxes.size(), -0.7);
    if (c.kind == CallKind::kAsk)
      for (const Box& b : c.boxes) r.questions.push_back(b == P ? "p?" : "q?");
    if (c.kind == CallKind::kInterpret)
      for (const Box& b : c.boxes) {
        if (c.question == "p?") r.scores.push_back(-0.7);
        else r.scores.push_back((b == Q) == (c.answer[0] != 'n' && c.answer[0] != 'N') ? -0.01 : -5);
      }
    return r;
  };
  Record rec;
  rec.id = "ig";
  rec.regions = {{P, "p", std::nullopt}, {Q, "q", std::nullopt}};
  rec.target = 0;
  Scene scene;
  scene.id = "ig";
  auto user = make_oracle_user({});
  DialogueOptions o = with(Method::kPrograsp);
  o.strategy = Strategy::kInfogain;
  auto t = run_dialogue(rec, scene, backend, user.get(), o);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->rounds[0].asked, 1);
  EXPECT_EQ(t->rounds[0].question, "q?");
  EXPECT_NEAR(t->rounds[0].expected_entropy[0], std::log(2.0), 1e-9);  // uninformative: stays uniform
  EXPECT_LT(t->rounds[0].expected_entropy[1], 0.1);
  // The actual answer: the oracle denies Q (target is P), A-int moves the posterior to P.
  EXPECT_EQ(*t->box, P);
  EXPECT_EQ(t->first_hit_round, 1);
}

TEST(Dialogue, StopAtEndsTheDialogueOnceConfident) {
  Fixture f;
  DialogueOptions o = with(Method::kAintOnly, 3);
  o.stop_at = 0.3;
  Trace t = f.run(o);
  EXPECT_EQ(t.rounds.size(), 1u);
  EXPECT_EQ(t.trips, 3u);
  Fixture g;
  o.stop_at = 0.999;
  EXPECT_EQ(g.run(o).rounds.size(), 3u);
}

TEST(Dialogue, TraceLineIsAPredictionLine) {
  Fixture f;
  Trace t = f.run(with(Method::kPrograsp, 2));
  const std::string line = format_trace(t, {{"modules", "baseline:m.json"}});
  simdjson::dom::parser p;
  simdjson::dom::element e;
  ASSERT_FALSE(p.parse(line).get(e));
  EXPECT_EQ(std::string_view(e["id"].get_string().value()), "d-1");
  EXPECT_EQ(std::string_view(e["method"].get_string().value()), "prograsp");
  EXPECT_EQ(e["box"].get_array().value().size(), 4u);
  auto rounds = e["rounds"].get_array().value();
  ASSERT_EQ(rounds.size(), 2u);
  for (auto r : rounds) {
    EXPECT_EQ(r["box"].get_array().value().size(), 4u);
    EXPECT_EQ(r["candidates"].get_array().value().size(), r["posterior"].get_array().value().size());
    EXPECT_TRUE(r["question"].is_string());
    EXPECT_TRUE(r["answer"].is_string());
    EXPECT_TRUE(r["asked_box"].is_array());
  }
  EXPECT_EQ(e["settings"]["lambda"].get_double().value(), 0.9);
  EXPECT_EQ(std::string_view(e["settings"]["modules"].get_string().value()), "baseline:m.json");
  EXPECT_EQ(e["target"].get_array().value().size(), 4u);
  EXPECT_EQ(e["first_hit_round"].get_int64().value(), 1);  // C is the target and chosen in round 1
}

}  // namespace
}  // namespace imdial::runtime
