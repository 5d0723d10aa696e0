#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "imdial/runtime/users.h"

namespace imdial::runtime {
namespace {

Record two_objects() {
  Record r;
  r.id = "val-3";
  r.utterance = "I am thirsty";
  r.regions = {{{0, 0, 100, 100}, "coke can", std::nullopt}, {{200, 0, 300, 100}, "water bottle", std::nullopt}};
  r.candidates = {0, 1};
  r.target = 1;
  r.rounds.push_back(Round{0, "Do you want the coke can?", "No, the water, the cold one.", {1}});
  return r;
}

bool contains(std::span<const std::string_view> list, const std::string& s) {
  for (auto t : list)
    if (t == s) return true;
  return false;
}

TEST(Oracle, AffirmsAtIouHalfDeniesOtherwiseAndHintsTheCategory) {
  const Record r = two_objects();
  auto plain = make_oracle_user({});
  auto a = plain->answer(r, 1, {205, 0, 300, 100}, "q");  // IoU 0.95 with r*
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(contains(oracle_affirmations(), *a)) << *a;
  auto d = plain->answer(r, 1, {0, 0, 100, 100}, "q");
  EXPECT_TRUE(contains(oracle_denials(), *d)) << *d;
  // Around IoU 0.5 (the reference test: IoU >= 0.5 with 1e-6 in the denominator).
  EXPECT_TRUE(contains(oracle_affirmations(), *plain->answer(r, 1, {200, 0, 300, 51}, "q")));  // 0.51
  EXPECT_TRUE(contains(oracle_denials(), *plain->answer(r, 1, {200, 0, 300, 49}, "q")));       // 0.49
  OracleOptions hint;
  hint.hint = true;
  auto h = make_oracle_user(hint)->answer(r, 1, {0, 0, 100, 100}, "q");
  EXPECT_NE(h->find("water bottle"), std::string::npos) << *h;
}

TEST(StableHash, KeepsTheValuesSeedsWereDerivedWith) {
  // Computed by the hash before it moved onto formats' fnv1a_64: the oracle's templates and the
  // random strategy's draws of every recorded run depend on these.
  EXPECT_EQ(stable_hash(""), 0x14650fb0739d0383ULL);
  EXPECT_EQ(stable_hash("foobar"), 0x88fad7c0a8ff07f2ULL);
  EXPECT_EQ(stable_hash("val-3#1", 7), 0xc0bd21af99b9f47fULL);
  EXPECT_EQ(stable_hash("syn-val-3", 7), 0x7ad5c1258409c2b0ULL);
}

TEST(Oracle, SeededAndVaried) {
  const Record r = two_objects();
  auto u = make_oracle_user({});
  std::set<std::string> seen;
  for (int round = 1; round <= 40; ++round) {
    auto a = u->answer(r, round, {0, 0, 100, 100}, "q");
    EXPECT_EQ(*a, *make_oracle_user({})->answer(r, round, {0, 0, 100, 100}, "q"));  // deterministic
    seen.insert(*a);
  }
  EXPECT_GE(seen.size(), 3u);  // varied templates
}

TEST(DatasetUser, RecordedAnswerForTheRecordedRegionElseOracle) {
  const Record r = two_objects();
  auto u = make_dataset_user({});
  EXPECT_EQ(*u->answer(r, 1, {1, 0, 100, 100}, "q"), "No, the water, the cold one.");
  // Another region, or a round the record has no answer for: the oracle.
  EXPECT_TRUE(contains(oracle_affirmations(), *u->answer(r, 1, {200, 0, 300, 100}, "q")));
  EXPECT_TRUE(contains(oracle_denials(), *u->answer(r, 2, {0, 0, 100, 100}, "q")));
}

TEST(TerminalUser, PromptsAndReadsALineSkippingEmptyOnes) {
  const Record r = two_objects();
  std::istringstream in("\n  \nyes it is\r\n");
  std::ostringstream out;
  auto u = make_terminal_user(in, out);
  auto a = u->answer(r, 1, {0, 0, 100, 100}, "Do you want the coke can?");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a, "yes it is");
  EXPECT_NE(out.str().find("Do you want the coke can?"), std::string::npos);
  EXPECT_NE(out.str().find("I am thirsty"), std::string::npos);
  auto eof = u->answer(r, 2, {0, 0, 100, 100}, "again?");
  ASSERT_FALSE(eof.ok());
  EXPECT_NE(eof.error().str().find("val-3"), std::string::npos);
}

}  // namespace
}  // namespace imdial::runtime
