// The paper's tables from traces (eval/README.md, "The paper's tables"): the sample pipeline
// (ingest, split with 'tea box' unseen, train-baseline, run each method, replay), then each
// table's command from the README, its layout checked and its numbers against the json report.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <simdjson.h>

#include "support/test_support.h"

namespace imdial {
namespace {

namespace fs = std::filesystem;
using testing::run_imdial;
using testing::slurp;

class PaperTables : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<testing::TempDir>();
    const fs::path sample = fs::path(IMDIAL_SOURCE_DIR) / "data" / "sample";
    auto must = [](const std::vector<std::string>& args) {
      auto r = run_imdial(args);
      ASSERT_EQ(r.exit_code, 0) << args[0] << ": " << r.err;
    };
    must({"ingest", "labelstudio", (sample / "labelstudio-export.json").string(), "--images",
          (sample / "images").string(), "--clouds", (sample / "scenes").string(), "-o", at("sample.imdial.jsonl")});
    testing::spit(at("unseen.txt"), "tea box\n");
    must({"split", at("sample.imdial.jsonl"), "-o", at("splits"), "--seed", "7", "--val", "0.2",
          "--unseen-categories", at("unseen.txt")});
    must({"train-baseline", at("splits/train.imdial.jsonl"), "-o", at("baseline.json")});
    testing::spit(at("splits/eval.imdial.jsonl"),
                  slurp(at("splits/val.imdial.jsonl")) + slurp(at("splits/test-unseen.imdial.jsonl")));
    for (std::string m : {"random-pick", "silent", "aint-only", "literal", "prograsp"}) {
      must({"run", at("splits/eval.imdial.jsonl"), "--modules", "baseline:" + at("baseline.json"), "--user", "oracle",
            "--method", m, "-o", at("traces-" + m + ".jsonl")});
      must({"replay", at("traces-" + m + ".jsonl"), "--dataset", at("splits/eval.imdial.jsonl"), "-o",
            at("grasps-" + m + ".jsonl")});
    }
    // GDH needs the dialogue history: val only, as in the paper; Table 2 is on val too.
    for (std::string m : {"gdh", "prograsp"})
      must({"run", at("splits/val.imdial.jsonl"), "--modules", "baseline:" + at("baseline.json"), "--user", "oracle",
            "--method", m, "-o", at("traces-" + m + "-val.jsonl")});
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string at(const std::string& name) { return (*dir_ / name).string(); }

  // `imdial eval ARGS --format F`; exit 0 expected.
  static std::string eval(std::vector<std::string> args, const std::string& format) {
    args.insert(args.begin(), "eval");
    args.push_back("--format");
    args.push_back(format);
    auto r = run_imdial(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  }

  static std::unique_ptr<testing::TempDir> dir_;
};
std::unique_ptr<testing::TempDir> PaperTables::dir_;

// The group's Acc@tau (or grasp success) from the json report, as the LaTeX integer percentage.
std::string json_pct(const std::string& json, const std::string& method, const std::string& split,
                     const std::string& ambiguity, double tau, bool grasp = false) {
  simdjson::dom::parser parser;
  simdjson::dom::element doc = parser.parse(json);
  for (simdjson::dom::element g : doc["groups"].get_array()) {
    if (std::string_view(g["method"]) != method || std::string_view(g["split"]) != split ||
        std::string_view(g["category"]) != "all" || std::string_view(g["ambiguity"]) != ambiguity)
      continue;
    if (grasp) return std::to_string(std::lround(100 * double(g["grasp"]["rate"])));
    for (simdjson::dom::element a : g["acc"].get_array())
      if (double(a["tau"]) == tau) return std::to_string(std::lround(100 * double(a["rate"])));
  }
  ADD_FAILURE() << "no group " << method << " " << split << " " << ambiguity;
  return "?";
}

// A cell with the paper's bold/underline marks stripped.
std::string plain(std::string cell) {
  for (std::string mark : {"\\textbf{", "\\underline{", "}"})
    for (auto p = cell.find(mark); p != std::string::npos; p = cell.find(mark)) cell.erase(p, mark.size());
  return cell;
}

// The cells of the LaTeX row that starts with `name & `.
std::vector<std::string> latex_row(const std::string& tex, const std::string& name, std::size_t from = 0) {
  const auto at = tex.find("    " + name + " & ", from);
  if (at == std::string::npos) return {};
  const std::string line = tex.substr(at + 4, tex.find(" \\\\", at) - at - 4);
  std::vector<std::string> cells;
  for (std::size_t b = 0;;) {
    const auto e = line.find(" & ", b);
    cells.push_back(plain(line.substr(b, e == std::string::npos ? std::string::npos : e - b)));
    if (e == std::string::npos) return cells;
    b = e + 3;
  }
}

TEST_F(PaperTables, Table1AccBySplitWithGdhRows) {
  const std::vector<std::string> args = {
      at("traces-silent.jsonl"),     at("traces-aint-only.jsonl"), at("traces-literal.jsonl"),
      at("traces-gdh-val.jsonl"),        at("traces-prograsp.jsonl"),  "--labels",
      "SilentGrasp,A-int-only,LiteralGrasp,SilentGrasp+GDH,PROGrasp", "--dataset", at("splits/eval.imdial.jsonl")};
  const std::string tex = eval(args, "latex");
  std::vector<std::string> json_args = args;
  json_args.insert(json_args.end(), {"--by", "split"});
  const std::string json = eval(json_args, "json");
  EXPECT_NE(tex.find("\\begin{tabular}{lccccc}"), std::string::npos) << tex;  // Method, GDH, 2 splits x 2 taus
  EXPECT_NE(tex.find("& \\multicolumn{2}{c}{Validation} & \\multicolumn{2}{c}{Test-Unseen}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\cmidrule(lr){3-4}\\cmidrule(lr){5-6}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("Method & GDH & Acc$@0.5$ & Acc$@0.9$ & Acc$@0.5$ & Acc$@0.9$ \\\\"), std::string::npos) << tex;
  for (std::string m : {"SilentGrasp", "A-int-only", "LiteralGrasp", "PROGrasp"}) {
    const auto cells = latex_row(tex, m);
    ASSERT_EQ(cells.size(), 6u) << m << "\n" << tex;
    EXPECT_EQ(cells[1], "");  // no GDH mark
    EXPECT_EQ(cells[2], json_pct(json, m, "val", "all", 0.5) + "\\%") << m;
    EXPECT_EQ(cells[5], json_pct(json, m, "test-unseen", "all", 0.9) + "\\%") << m;
  }
  // The GDH row: the base name, a check mark, after a rule; val only, '-' on the test split.
  const auto rule = tex.find("\\midrule\n    SilentGrasp & $\\checkmark$");
  ASSERT_NE(rule, std::string::npos) << tex;
  const auto gdh = latex_row(tex, "SilentGrasp", rule);
  ASSERT_EQ(gdh.size(), 6u);
  EXPECT_EQ(gdh[2], json_pct(json, "SilentGrasp+GDH", "val", "all", 0.5) + "\\%");
  EXPECT_EQ(gdh[4], "-");
  EXPECT_EQ(gdh[5], "-");
}

TEST_F(PaperTables, Table2ThreeThresholdsOnVal) {
  const std::vector<std::string> args = {at("traces-prograsp-val.jsonl"), "--labels", "PROGrasp", "--dataset",
                                         at("splits/val.imdial.jsonl"), "--thresholds", "0.1,0.5,0.9"};
  const std::string tex = eval(args, "latex");
  const std::string json = eval(args, "json");
  EXPECT_NE(tex.find("\\begin{tabular}{lccc}"), std::string::npos) << tex;
  // The paper's Table 2: its own caption and label, and no split header.
  EXPECT_NE(tex.find("\\caption{\\textnormal{\\textbf{Comparison with the Multimodal Foundation Model.}}}"), std::string::npos)
      << tex;
  const std::string table2 = tex.substr(0, tex.find("\\label{tab:mfm}"));
  ASSERT_NE(table2.size(), tex.size()) << tex;
  EXPECT_EQ(table2.find("\\multicolumn"), std::string::npos) << tex;  // one split: no split header
  EXPECT_NE(tex.find("    Method & Acc$@0.1$ & Acc$@0.5$ & Acc$@0.9$ \\\\"), std::string::npos) << tex;
  const auto cells = latex_row(tex, "PROGrasp");
  ASSERT_EQ(cells.size(), 4u) << tex;
  EXPECT_EQ(cells[1], json_pct(json, "PROGrasp", "all", "all", 0.1) + "\\%");  // val is all there is
  EXPECT_EQ(cells[3], json_pct(json, "PROGrasp", "all", "all", 0.9) + "\\%");
}

TEST_F(PaperTables, Table3InteractionsWithTheRandomBaseline) {
  const std::vector<std::string> args = {
      at("traces-random-pick.jsonl"), at("traces-aint-only.jsonl"), at("traces-literal.jsonl"),
      at("traces-prograsp.jsonl"),    "--labels", "Random,A-int,LiteralGrasp,PROGrasp",
      "--dataset", at("splits/eval.imdial.jsonl")};
  const std::string tex = eval(args, "latex");
  std::vector<std::string> json_args = args;
  json_args.insert(json_args.end(), {"--by", "split"});
  const std::string json = eval(json_args, "json");
  const auto t3 = tex.find("Avg. \\# of Interactions $\\downarrow$");
  ASSERT_NE(t3, std::string::npos) << tex;
  EXPECT_NE(tex.find("    Method & Validation & Test-Unseen \\\\", t3), std::string::npos) << tex;
  simdjson::dom::parser parser;
  simdjson::dom::element doc = parser.parse(json);
  for (std::string m : {"Random", "A-int", "LiteralGrasp", "PROGrasp"}) {
    const auto cells = latex_row(tex, m, t3);
    ASSERT_EQ(cells.size(), 3u) << m << "\n" << tex;
    for (std::size_t s = 0; s < 2; ++s) {
      double mean = NAN;
      for (simdjson::dom::element g : doc["groups"].get_array())
        if (std::string_view(g["method"]) == m && std::string_view(g["split"]) == (s == 0 ? "val" : "test-unseen"))
          mean = double(g["interactions"]["mean"]);
      char expected[16];
      std::snprintf(expected, sizeof expected, "%.2f", mean);
      EXPECT_EQ(cells[1 + s], expected) << m;
    }
  }
}

TEST_F(PaperTables, Table4AmbiguityWithGraspSuccess) {
  const std::vector<std::string> args = {
      at("traces-silent.jsonl"), at("traces-literal.jsonl"), at("traces-prograsp.jsonl"),
      "--labels", "SilentGrasp,LiteralGrasp,PROGrasp", "--grasps",
      at("grasps-silent.jsonl") + "," + at("grasps-literal.jsonl") + "," + at("grasps-prograsp.jsonl"),
      "--by", "ambiguity", "--dataset", at("splits/eval.imdial.jsonl")};
  const std::string tex = eval(args, "latex");
  const std::string json = eval(args, "json");
  const auto t4 = tex.find("\\multirow{2}{*}{} & Ambiguous & Non-Ambiguous & Total \\\\");
  ASSERT_NE(t4, std::string::npos) << tex;
  EXPECT_NE(tex.find("Method & \\multicolumn{3}{c}{Object Discovery / Success Rate}", t4), std::string::npos);
  for (std::string m : {"SilentGrasp", "LiteralGrasp", "PROGrasp"}) {
    const auto cells = latex_row(tex, m, t4);
    ASSERT_EQ(cells.size(), 4u) << m << "\n" << tex;
    EXPECT_EQ(cells[1], json_pct(json, m, "all", "ambiguous", 0.5) + " / " + json_pct(json, m, "all", "ambiguous", 0.5, true));
    EXPECT_EQ(cells[2], json_pct(json, m, "all", "non-ambiguous", 0.5) + " / " +
                            json_pct(json, m, "all", "non-ambiguous", 0.5, true));
    EXPECT_EQ(cells[3], json_pct(json, m, "all", "all", 0.5) + " / " + json_pct(json, m, "all", "all", 0.5, true));
  }
  // Both groups together are every dialogue; a grasp success is an object discovery.
  simdjson::dom::parser parser;
  simdjson::dom::element doc = parser.parse(json);
  std::int64_t n_all = 0, n_groups = 0, some_ambiguous = 0;
  for (simdjson::dom::element g : doc["groups"].get_array()) {
    const std::int64_t n = g["n"];
    (std::string_view(g["ambiguity"]) == "all" ? n_all : n_groups) += n;
    if (std::string_view(g["ambiguity"]) == "ambiguous") some_ambiguous += n;
    EXPECT_LE(std::int64_t(g["grasp"]["k"]), std::int64_t(g["acc"].at(0)["k"]));
  }
  EXPECT_EQ(n_all, n_groups);
  EXPECT_GT(some_ambiguous, 0);
  // The text report has the grasp table too.
  EXPECT_NE(eval(args, "text").find("Grasp success"), std::string::npos);
}

TEST_F(PaperTables, Table4UnknownGraspIdIsExit2WithFileAndLine) {
  testing::spit(at("bad-grasps.jsonl"), "{\"id\":\"no-such-dialogue\",\"failure\":\"none\"}\n");
  auto r = run_imdial({"eval", at("traces-prograsp.jsonl"), "--grasps", at("bad-grasps.jsonl"), "--by", "ambiguity",
                       "--dataset", at("splits/eval.imdial.jsonl")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(at("bad-grasps.jsonl") + ":1: id: 'no-such-dialogue' is not a record of the dataset"),
            std::string::npos)
      << r.err;
}

TEST_F(PaperTables, Figure4Sweep) {
  auto r = run_imdial({"sweep", at("splits/val.imdial.jsonl"), "--modules", "baseline:" + at("baseline.json"),
                       "--lambda", "0,1", "--rounds", "1,2", "--tau", "0.5", "--jobs", "2", "-o", at("sweep")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(at("sweep/sweep.png")));
  const auto rows = testing::lines_of(slurp(at("sweep/sweep.csv")));
  ASSERT_EQ(rows.size(), 1u + 4u) << slurp(at("sweep/sweep.csv"));  // header + 2 lambdas x 2 T
  EXPECT_EQ(rows[0], "lambda,rounds,accuracy,upper_bound,hits,n");
  // Each grid point's accuracy is imdial eval's Acc@0.5 of that point's traces.
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::string lambda = rows[i].substr(0, rows[i].find(','));
    const std::string rounds = rows[i].substr(lambda.size() + 1, rows[i].find(',', lambda.size() + 1) - lambda.size() - 1);
    const std::string json = eval({at("sweep/traces-T" + rounds + "-lambda" + lambda + ".jsonl"), "--dataset",
                                   at("splits/val.imdial.jsonl")},
                                  "json");
    simdjson::dom::parser parser;
    simdjson::dom::element doc = parser.parse(json);
    simdjson::dom::element acc = doc["groups"].at(0)["acc"].at(0);
    const std::string hits_n = "," + std::to_string(std::int64_t(acc["k"])) + "," + std::to_string(std::int64_t(acc["n"]));
    EXPECT_TRUE(rows[i].ends_with(hits_n)) << rows[i] << " vs eval " << hits_n;
  }
}

}  // namespace
}  // namespace imdial
