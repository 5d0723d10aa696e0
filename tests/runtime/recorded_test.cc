#include <gtest/gtest.h>

#include "fixtures.h"
#include "imdial/formats/input_file.h"
#include "imdial/runtime/dialogue.h"
#include "imdial/runtime/run.h"

namespace imdial::runtime {
namespace {

using testing::make_temp_dir;

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

TEST(Recorded, ARecordedRunReplaysToIdenticalTraces) {
  auto dir = make_temp_dir();
  auto t = testing::train_synthetic(dir, 100, 20);
  for (Strategy s : {Strategy::kRandom, Strategy::kTop, Strategy::kInfogain}) {
    RunOptions o;
    o.dataset = t.val;
    o.modules = "baseline:" + t.model.string();
    o.output = dir / "live.jsonl";
    o.record = dir / "trips.jsonl";
    o.dialogue.strategy = s;
    o.dialogue.rounds = 2;
    auto live = run(o);
    ASSERT_TRUE(live.ok()) << live.error().str();
    RunOptions replay = o;
    replay.modules = "recorded:" + o.record.string();
    replay.record.clear();
    replay.output = dir / "replayed.jsonl";
    auto again = run(replay);
    ASSERT_TRUE(again.ok()) << again.error().str();
    EXPECT_EQ(again->trips, live->trips);
    const std::string a = *read_input(o.output, "a file"), b = *read_input(replay.output, "a file");
    EXPECT_EQ(replace_all(a, o.modules, replay.modules), b);
    EXPECT_EQ(std::count(b.begin(), b.end(), '\n'), 20);
  }
}

// A SilentGrasp run against a backend without per-box propose scores makes a rescoring trip of
// one score call; its recording replays with the same trips (the replay infers the feature).
TEST(Recorded, SilentRescoringReplaysAndPerBoxRunsStayOneTrip) {
  auto dir = make_temp_dir();
  Record rec;
  rec.id = "s-1";
  rec.utterance = "I am thirsty";
  rec.regions = {{Box{0, 0, 10, 10}, "a", std::nullopt}, {Box{20, 0, 30, 10}, "b", std::nullopt}};
  rec.candidates = {0, 1};
  rec.target = 1;
  Scene scene;
  scene.id = rec.id;
  for (bool per_box : {false, true}) {
    auto scripted = std::make_unique<testing::ScriptedBackend>();
    scripted->propose_scores = per_box;
    scripted->answer = [&](const ModuleCall& c) {
      ModuleResult r;
      if (c.kind == CallKind::kPropose) r.boxes = {rec.regions[0].box, rec.regions[1].box}, r.scores = {-1.0, -1.0};
      if (c.kind == CallKind::kScore) r.scores = {-3.0, -0.5};
      return r;
    };
    RecordingBackend recording(std::move(scripted));
    DialogueOptions o;
    o.method = Method::kSilent;
    auto live = run_dialogue(rec, scene, recording, nullptr, o);
    ASSERT_TRUE(live.ok()) << live.error().str();
    EXPECT_EQ(live->trips, per_box ? 1u : 2u);
    const auto file = dir / (per_box ? "per-box.jsonl" : "rescored.jsonl");
    ASSERT_TRUE(recording.save(file).ok());
    auto replay = open_backend("recorded:" + file.string());
    ASSERT_TRUE(replay.ok()) << replay.error().str();
    EXPECT_EQ((*replay)->propose_scores_are_vg_scores(), per_box);
    auto again = run_dialogue(rec, scene, **replay, nullptr, o);
    ASSERT_TRUE(again.ok()) << again.error().str();
    EXPECT_EQ(format_trace(*again), format_trace(*live));
  }
}

TEST(Recorded, ADifferentRunIsReportedNotAnswered) {
  auto dir = make_temp_dir();
  auto t = testing::train_synthetic(dir, 60, 5);
  RunOptions o;
  o.dataset = t.val;
  o.modules = "baseline:" + t.model.string();
  o.output = dir / "live.jsonl";
  o.record = dir / "trips.jsonl";
  o.dialogue.rounds = 1;
  ASSERT_TRUE(run(o).ok());
  RunOptions more = o;
  more.modules = "recorded:" + o.record.string();
  more.record.clear();
  more.dialogue.rounds = 2;  // round 1 now also proposes for round 2
  auto r = run(more);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().str().find("syn-val-0"), std::string::npos) << r.error().str();
  EXPECT_NE(r.error().str().find("differs from the recorded"), std::string::npos) << r.error().str();
}

TEST(Recorded, MalformedRecordingsNameFileAndLine) {
  auto dir = make_temp_dir();
  ASSERT_TRUE(write_file_atomically(dir / "bad.jsonl", "{\"record\":\"a\",\"trip\":0,\"calls\":[],\"results\":[]}\n{\"record\":\"a\"}\n").ok());
  auto b = open_backend("recorded:" + (dir / "bad.jsonl").string());
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().str().find("bad.jsonl:2"), std::string::npos) << b.error().str();
  EXPECT_NE(b.error().str().find("trip"), std::string::npos) << b.error().str();
}

}  // namespace
}  // namespace imdial::runtime
