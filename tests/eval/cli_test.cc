// End to end: the real binary, its stdout, stderr and exit code.
#include <gtest/gtest.h>

#include <simdjson.h>
#include <sys/wait.h>

#include <cstdlib>

#include "fixtures.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/atomic_file.h"

namespace imdial::eval {
namespace {

using testing::make_record;
using testing::TempDir;
using testing::write_text;

struct Outcome {
  int code;
  std::string out, err;
};

Outcome run(const TempDir& dir, const std::string& args) {
  const std::string cmd = std::string(IMDIAL_BINARY) + " " + args + " >" + (dir / "stdout").string() + " 2>" +
                          (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  Outcome r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, {}, {}};
  if (auto o = read_input(dir / "stdout", "a file")) r.out = *o;
  if (auto e = read_input(dir / "stderr", "a file")) r.err = *e;
  return r;
}

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const Box t{100, 100, 200, 200};
    std::vector<Record> recs;
    for (int i = 0; i < 4; ++i) recs.push_back(make_record("val-" + std::to_string(i), Split::kVal, t));
    ASSERT_TRUE(write_imdial_file(dir / "val.imdial.jsonl", recs).ok());
    dataset = (dir / "val.imdial.jsonl").string();
  }
  TempDir dir;
  std::string dataset;
};

TEST_F(EvalCli, ReportsCountsAndExitsOneForMissing) {
  write_text(dir / "runs/prograsp.jsonl",
             "{\"id\":\"val-0\",\"box\":[100,100,200,200]}\n{\"id\":\"val-1\",\"box\":[100,100,200,150]}\n"
             "{\"id\":\"val-2\",\"box\":null}\n");
  Outcome r = run(dir, "eval " + (dir / "runs/prograsp.jsonl").string() + " --dataset " + dataset);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("1/4 25.0% [4.6, 69.9]"), std::string::npos) << r.out;  // Acc@0.5 (0.4999999 misses)
  EXPECT_NE(r.out.find("val-3"), std::string::npos) << r.out;                    // the missing one is listed
  EXPECT_NE(r.err.find("1 missing predictions"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("prograsp"), std::string::npos);  // method from the file name
}

TEST_F(EvalCli, JsonOutputToAFile) {
  std::string preds;
  for (int i = 0; i < 4; ++i) preds += "{\"id\":\"val-" + std::to_string(i) + "\",\"method\":\"x\",\"box\":[100,100,200,200]}\n";
  write_text(dir / "p.jsonl", preds);
  Outcome r = run(dir, "eval " + (dir / "p.jsonl").string() + " --dataset " + dataset +
                       " --format json --thresholds 0.5,0.9,1 --bootstrap 100 -o " + (dir / "report.json").string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  auto text = read_input(dir / "report.json", "a file");
  ASSERT_TRUE(text.ok());
  simdjson::dom::parser parser;
  simdjson::dom::element doc = parser.parse(*text);
  simdjson::dom::element g = doc["groups"].at(0);
  EXPECT_EQ(int64_t(g["acc"].at(0)["k"]), 4);
  // tau 1: identical boxes have IoU exactly 1 in the reference's float32 (the default).
  EXPECT_EQ(int64_t(g["acc"].at(2)["k"]), 4);
  EXPECT_EQ(std::string_view(doc["iou"]), "float32");
  EXPECT_EQ(std::string_view(g["method"]), "x");
  // --iou double: 1 - 1e-8, a miss at tau 1; the report says which arithmetic it used.
  Outcome d = run(dir, "eval " + (dir / "p.jsonl").string() + " --dataset " + dataset +
                       " --format json --thresholds 0.5,0.9,1 --iou double -o " + (dir / "double.json").string());
  EXPECT_EQ(d.code, 0) << d.err;
  auto dtext = read_input(dir / "double.json", "a file");
  ASSERT_TRUE(dtext.ok());
  simdjson::dom::parser dparser;
  simdjson::dom::element ddoc = dparser.parse(*dtext);
  EXPECT_EQ(int64_t(ddoc["groups"].at(0)["acc"].at(2)["k"]), 0);
  EXPECT_EQ(std::string_view(ddoc["iou"]), "double");
  // A bad value: one line naming the option and the choices, exit 2.
  Outcome bad = run(dir, "eval " + (dir / "p.jsonl").string() + " --dataset " + dataset + " --iou half");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--iou"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("float32"), std::string::npos) << bad.err;
}

TEST_F(EvalCli, MalformedLinesExitTwoWithFileLineField) {
  write_text(dir / "bad.jsonl", "{\"id\":\"val-0\",\"box\":[1,2,3,4]}\n{\"id\":\"val-1\",\"box\":[1,2,3]}\n{\"id\":\"nope\",\"box\":null}\n");
  Outcome r = run(dir, "eval " + (dir / "bad.jsonl").string() + " --dataset " + dataset);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find((dir / "bad.jsonl").string() + ":2: box: expected 4 numbers [x1, y1, x2, y2], got 3 (id 'val-1')"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(":3: id: 'nope' is not a record of the dataset"), std::string::npos) << r.err;
}

TEST_F(EvalCli, LenientCountsMalformedAsMissing) {
  write_text(dir / "bad.jsonl", "{\"id\":\"val-0\",\"box\":[100,100,200,200]}\n{\"id\":\"val-1\",\"box\":[1,2,3]}\n");
  Outcome r = run(dir, "eval " + (dir / "bad.jsonl").string() + " --dataset " + dataset + " --lenient --format md");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("Malformed lines (1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 1/4 "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find(":2: box:"), std::string::npos) << r.err;
}

TEST_F(EvalCli, LabelsNameEachFileSoRunsOfOneMethodCompare) {
  // Two runs whose lines both say "prograsp" (e.g. two strategies): without labels the second run's
  // ids are duplicates; with labels they are two methods, compared pairwise.
  std::string a, b;
  for (int i = 0; i < 4; ++i) {
    const std::string id = "\"id\":\"val-" + std::to_string(i) + "\",\"method\":\"prograsp\"";
    a += "{" + id + ",\"box\":[100,100,200,200]}\n";
    b += "{" + id + ",\"box\":" + (i < 2 ? "[100,100,200,200]" : "[0,0,10,10]") + "}\n";
  }
  write_text(dir / "top.jsonl", a);
  write_text(dir / "random.jsonl", b);
  const std::string files = (dir / "top.jsonl").string() + " " + (dir / "random.jsonl").string();
  Outcome dup = run(dir, "eval " + files + " --dataset " + dataset);
  EXPECT_EQ(dup.code, 2);
  EXPECT_NE(dup.err.find("second prediction for 'val-0' of method 'prograsp'"), std::string::npos) << dup.err;
  Outcome r = run(dir, "eval " + files + " --dataset " + dataset + " --labels top,random --format md");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| top "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| random "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("top vs random"), std::string::npos) << r.out;
  Outcome wrong = run(dir, "eval " + files + " --dataset " + dataset + " --labels top");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("--labels: 1 labels for 2 predictions files (one each)"), std::string::npos) << wrong.err;
}

TEST_F(EvalCli, UsageErrors) {
  Outcome r = run(dir, "eval --dataset " + dataset);
  EXPECT_EQ(r.code, 2);
  r = run(dir, "eval x.jsonl --dataset " + dataset + " --format yaml");
  EXPECT_EQ(r.code, 2);
  r = run(dir, "eval " + (dir / "none.jsonl").string() + " --dataset " + dataset);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.jsonl: no such file\n"), std::string::npos) << r.err;
  r = run(dir, "eval --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--bootstrap"), std::string::npos);
}

}  // namespace
}  // namespace imdial::eval
