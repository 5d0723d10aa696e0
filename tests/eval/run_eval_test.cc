// run_eval reads the files itself (threaded, scores while reading, keeps no predictions): its
// report must be the in-memory evaluate() of the same files, and its errors those of the readers.
#include <gtest/gtest.h>

#include <random>

#include "fixtures.h"
#include "imdial/eval/evaluate.h"

namespace imdial::eval {
namespace {

using testing::make_record;
using testing::TempDir;
using testing::write_text;

constexpr std::array<Split, 3> kSplits = {Split::kVal, Split::kTestSeen, Split::kTestUnseen};

TEST(RunEval, FromFilesEqualsEvaluateInMemory) {
  TempDir dir;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-30, 30);
  std::vector<Record> recs;
  for (int i = 0; i < 30000; ++i) {
    const double x = 50 + i % 400, y = 40 + i % 300;
    recs.push_back(make_record("r" + std::to_string(i), kSplits[i % 3], {x, y, x + 80, y + 60},
                               i % 7 == 0 ? "bottle" : "cup", {{x + 100, y, x + 150, y + 40}}));
  }
  ASSERT_TRUE(write_imdial_file(dir / "d.imdial.jsonl", recs).ok());
  // Method "a" from the file name (lines carry none), method "b" named in its lines, written in
  // shuffled order so the id index is used; a few ids left out (missing).
  std::string a, b;
  std::vector<int> order(recs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  auto line = [&](int i, const std::string& method) {
    const Box& t = recs[static_cast<std::size_t>(i)].regions[0].box;
    const double d = jitter(rng);
    Prediction p;
    p.id = recs[static_cast<std::size_t>(i)].id;
    p.method = method;
    p.box = Box{t.x1 + d, t.y1, t.x2 + d, t.y2};
    PredictedRound r1;
    r1.box = Box{t.x1 + 2 * d, t.y1, t.x2 + 2 * d, t.y2};
    r1.candidates = {*r1.box, recs[static_cast<std::size_t>(i)].regions[1].box};
    r1.question = "the cup?";
    PredictedRound r2 = r1;
    r2.box = p.box;
    p.rounds = {r1, r2};
    return format_prediction(p) + "\n";
  };
  for (int i = 0; i < 30000; ++i)
    if (i % 101 != 0) a += line(i, "");
  for (int i : order) b += line(i, "b");
  write_text(dir / "a.pred.jsonl", a);
  write_text(dir / "b.pred.jsonl", b);

  EvalOptions o;
  o.dataset = dir / "d.imdial.jsonl";
  o.predictions = {dir / "a.pred.jsonl", dir / "b.pred.jsonl"};
  o.by = {"split", "category"};
  o.bootstrap = 200;
  EvalResult from_files = run_eval(o);
  ASSERT_TRUE(from_files.errors.empty()) << from_files.errors[0].str();
  ASSERT_TRUE(from_files.report);

  std::vector<Prediction> preds;
  for (const auto& f : o.predictions) {
    LoadedPredictions l = read_predictions_file(f);
    ASSERT_TRUE(l.errors.empty());
    preds.insert(preds.end(), l.predictions.begin(), l.predictions.end());
  }
  EvalResult in_memory = evaluate(read_imdial_file(o.dataset).records, preds, o);
  ASSERT_TRUE(in_memory.report);
  EXPECT_EQ(render_report(*from_files.report, ReportFormat::kJson), render_report(*in_memory.report, ReportFormat::kJson));
  EXPECT_EQ(from_files.report->methods, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(from_files.report->missing.size(), 298u);  // every 101st of 30000 records, for "a"
}

TEST(RunEval, DatasetErrorsComeInLineOrderLikeTheReader) {
  TempDir dir;
  std::vector<Record> recs;
  for (int i = 0; i < 5; ++i) recs.push_back(make_record("r" + std::to_string(i), Split::kVal, {0, 0, 10, 10}));
  std::string text;
  for (const Record& r : recs) text += format_imdial_record(r) + "\n";
  text += format_imdial_record(recs[1]) + "\n";  // line 6: a duplicate id
  text += "{\"imdial\":1,\"id\":\"bad\"}\n";        // line 7: malformed
  text += format_imdial_record(recs[2]) + "\n";  // line 8: a duplicate again
  write_text(dir / "d.imdial.jsonl", text);
  write_text(dir / "p.jsonl", "{\"id\":\"r0\",\"box\":[0,0,10,10]}\n");
  EvalOptions o;
  o.dataset = dir / "d.imdial.jsonl";
  o.predictions = {dir / "p.jsonl"};
  EvalResult r = run_eval(o);
  EXPECT_FALSE(r.report);
  const LoadedDataset reader = read_imdial_file(o.dataset);
  ASSERT_EQ(r.errors.size(), 3u);
  ASSERT_EQ(reader.errors.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(r.errors[i].str(), reader.errors[i].str());
  EXPECT_EQ(r.errors[0].line, 6);
  EXPECT_NE(r.errors[0].str().find("duplicate record id 'r1'"), std::string::npos) << r.errors[0].str();
  EXPECT_EQ(r.errors[1].line, 7);
  EXPECT_EQ(r.errors[2].line, 8);
}

TEST(RunEval, AnOverlongPredictionLineIsOneErrorAndTheRestIsRead) {
  TempDir dir;
  ASSERT_TRUE(write_imdial_file(dir / "d.imdial.jsonl", {make_record("r0", Split::kVal, {0, 0, 10, 10}),
                                                         make_record("r1", Split::kVal, {0, 0, 10, 10})})
                  .ok());
  // Line 2 is longer than the 16 MiB line limit (a valid JSON string, just too long).
  write_text(dir / "p.jsonl", "{\"id\":\"r0\",\"box\":[0,0,10,10]}\n{\"id\":\"r1\",\"note\":\"" +
                                  std::string((16u << 20) + 10, 'x') + "\"}\n{\"id\":\"r1\",\"box\":[0,0,10,10]}\n");
  EvalOptions o;
  o.dataset = dir / "d.imdial.jsonl";
  o.predictions = {dir / "p.jsonl"};
  EvalResult strict = run_eval(o);
  ASSERT_EQ(strict.errors.size(), 1u);
  EXPECT_EQ(strict.errors[0].str(), (dir / "p.jsonl").string() + ":2: line longer than the limit of 16777216 bytes");
  o.lenient = true;
  EvalResult lenient = run_eval(o);
  ASSERT_TRUE(lenient.report);
  EXPECT_TRUE(lenient.report->missing.empty());  // line 3 was still read: both records predicted
  EXPECT_EQ(lenient.report->errors.size(), 1u);
}

TEST(RunEval, MissingFilesAreOneErrorEach) {
  TempDir dir;
  EvalOptions o;
  o.dataset = dir / "none.imdial.jsonl";
  o.predictions = {dir / "p.jsonl"};
  EvalResult r = run_eval(o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].str().find("none.imdial.jsonl: no such file"), std::string::npos) << r.errors[0].str();
  ASSERT_TRUE(write_imdial_file(o.dataset, {make_record("r0", Split::kVal, {0, 0, 10, 10})}).ok());
  r = run_eval(o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].str().find("p.jsonl: no such file"), std::string::npos) << r.errors[0].str();
}

}  // namespace
}  // namespace imdial::eval
