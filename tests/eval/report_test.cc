// The report round-trips through its formats: json and csv parse back to the same numbers; text,
// md and latex carry the counts and the paper's table layout.
#include <gtest/gtest.h>

#include <simdjson.h>

#include <cmath>
#include <map>
#include <sstream>

#include "fixtures.h"
#include "imdial/eval/evaluate.h"

namespace imdial::eval {
namespace {

using testing::make_prediction;
using testing::make_record;

// Two methods over val and test-seen with rounds, bootstrap on, comparisons, a missing prediction.
Report sample_report() {
  const Box t{100, 100, 200, 200}, off{150, 150, 250, 250}, far{400, 300, 450, 350};
  std::vector<Record> recs;
  std::vector<Prediction> preds;
  for (int i = 0; i < 12; ++i) {
    const Split s = i < 6 ? Split::kVal : Split::kTestSeen;
    const std::string id = "r" + std::to_string(i);
    recs.push_back(make_record(id, s, t, i % 2 ? "cup" : "bowl"));
    Prediction a = make_prediction(id, i % 3 ? t : off, "PROGrasp");
    a.rounds = {{i % 4 ? far : t, {far}, "", ""}, {t, {far, t}, "", ""}};
    preds.push_back(a);
    if (i != 5) preds.push_back(make_prediction(id, i % 2 ? t : far, "Literal_Grasp"));
  }
  EvalOptions o;
  o.thresholds = {0.1, 0.5, 0.9};
  o.by = {"split", "category"};
  o.bootstrap = 300;
  EvalResult r = evaluate(recs, preds, o);
  EXPECT_TRUE(r.report.has_value());
  return *r.report;
}

double jd(simdjson::dom::element e) {
  if (e.is_null()) return std::nan("");
  return double(e);
}

void expect_same(double a, double b, const std::string& what) {
  if (std::isnan(a)) EXPECT_TRUE(std::isnan(b)) << what;
  else EXPECT_EQ(a, b) << what;  // shortest round-trip numbers: exact
}

TEST(ReportJson, ParsesBackToTheSameNumbers) {
  const Report rep = sample_report();
  const std::string text = render_report(rep, ReportFormat::kJson);
  simdjson::dom::parser parser;
  simdjson::dom::element doc = parser.parse(text);
  simdjson::dom::array groups = doc["groups"];
  ASSERT_EQ(groups.size(), rep.rows.size());
  std::size_t gi = 0;
  for (simdjson::dom::element g : groups) {
    const GroupRow& row = rep.rows[gi++];
    EXPECT_EQ(std::string_view(g["method"]), row.method);
    EXPECT_EQ(std::string_view(g["split"]), row.split);
    EXPECT_EQ(std::string_view(g["category"]), row.category);
    EXPECT_EQ(int64_t(g["n"]), row.n);
    EXPECT_EQ(int64_t(g["missing"]), row.missing);
    std::size_t i = 0;
    for (simdjson::dom::element a : simdjson::dom::array(g["acc"])) {
      const Count& c = row.acc[i++];
      EXPECT_EQ(int64_t(a["k"]), c.k);
      EXPECT_EQ(int64_t(a["n"]), c.n);
      expect_same(jd(a["rate"]), c.rate(), "rate");
      expect_same(jd(a["wilson"].at(0)), c.wilson.low, "wilson low");
      expect_same(jd(a["wilson"].at(1)), c.wilson.high, "wilson high");
      ASSERT_TRUE(c.bootstrap.has_value());
      expect_same(jd(a["bootstrap"].at(0)), c.bootstrap->low, "boot low");
    }
    std::size_t u = 0;
    for (simdjson::dom::element a : simdjson::dom::array(g["upper_bound"])) {
      const Count& c = row.upper[u / 3][u % 3];
      ++u;
      EXPECT_EQ(int64_t(a["k"]), c.k);
      EXPECT_EQ(int64_t(a["rounds"]), static_cast<int64_t>((u - 1) / 3 + 1));
    }
    EXPECT_EQ(u, row.upper.size() * 3);
    if (row.efficiency) {
      expect_same(jd(g["interactions"]["mean"]), row.efficiency->mean, "mean");
      expect_same(jd(g["interactions"]["bootstrap"].at(1)), row.efficiency->bootstrap->high, "ce boot");
    } else {
      EXPECT_TRUE(g["interactions"].error());
    }
  }
  simdjson::dom::array cmps = doc["comparisons"];
  ASSERT_EQ(cmps.size(), rep.comparisons.size());
  std::size_t ci = 0;
  for (simdjson::dom::element c : cmps) {
    const Comparison& cmp = rep.comparisons[ci++];
    EXPECT_EQ(int64_t(c["a_only"]), cmp.a_only);
    EXPECT_EQ(int64_t(c["b_only"]), cmp.b_only);
    expect_same(jd(c["mcnemar_p"]), cmp.mcnemar_p, "mcnemar");
    expect_same(jd(c["bootstrap_p"]), cmp.bootstrap->p_value, "boot p");
  }
  EXPECT_EQ(simdjson::dom::array(doc["missing"]).size(), rep.missing.size());
}

// A minimal RFC 4180 reader for the test.
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field), field.clear();
    } else if (c == '\n') {
      rows.back().push_back(field), field.clear();
      rows.emplace_back();
    } else {
      field += c;
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

TEST(ReportCsv, ParsesBackToTheSameNumbers) {
  const Report rep = sample_report();
  const auto rows = parse_csv(render_report(rep, ReportFormat::kCsv));
  ASSERT_GT(rows.size(), 1u);
  const auto& h = rows[0];
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  for (const auto& r : rows) ASSERT_EQ(r.size(), h.size());
  std::size_t acc_rows = 0, cmp_rows = 0, missing_rows = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& r = rows[i];
    if (r[col("kind")] == "group" && r[col("metric")] == "acc") {
      ++acc_rows;
      const GroupRow* g = rep.find(r[col("method")], r[col("split")], r[col("category")]);
      ASSERT_NE(g, nullptr);
      const double tau = std::stod(r[col("tau")]);
      const std::size_t ti = static_cast<std::size_t>(std::find(rep.thresholds.begin(), rep.thresholds.end(), tau) -
                                                      rep.thresholds.begin());
      ASSERT_LT(ti, rep.thresholds.size());
      EXPECT_EQ(std::stoll(r[col("k")]), g->acc[ti].k);
      EXPECT_EQ(std::stoll(r[col("n")]), g->acc[ti].n);
      EXPECT_EQ(std::stod(r[col("value")]), g->acc[ti].rate());
      EXPECT_EQ(std::stod(r[col("low")]), g->acc[ti].wilson.low);
      EXPECT_EQ(std::stod(r[col("boot_high")]), g->acc[ti].bootstrap->high);
    } else if (r[col("kind")] == "compare") {
      const Comparison& c = rep.comparisons[cmp_rows++];
      EXPECT_EQ(r[col("method")], c.method_a);
      EXPECT_EQ(std::stoll(r[col("a_only")]), c.a_only);
      EXPECT_EQ(std::stod(r[col("p_value")]), c.mcnemar_p);
      EXPECT_EQ(std::stod(r[col("value")]), c.difference);
    } else if (r[col("kind")] == "missing") {
      EXPECT_EQ(r[col("id")], rep.missing[missing_rows++].id);
    }
  }
  EXPECT_EQ(acc_rows, rep.rows.size() * rep.thresholds.size());
  EXPECT_EQ(cmp_rows, rep.comparisons.size());
  EXPECT_EQ(missing_rows, rep.missing.size());
  EXPECT_EQ(missing_rows, 1u);
}

TEST(ReportText, CountsBesidePercentages) {
  const Report rep = sample_report();
  for (ReportFormat f : {ReportFormat::kText, ReportFormat::kMarkdown}) {
    const std::string text = render_report(rep, f);
    const GroupRow* g = rep.find("PROGrasp", "val");
    const std::string cell = std::to_string(g->acc[1].k) + "/" + std::to_string(g->acc[1].n) + " ";
    EXPECT_NE(text.find(cell), std::string::npos) << text;
    EXPECT_NE(text.find("McNemar exact p"), std::string::npos);
    EXPECT_NE(text.find("Missing predictions (1"), std::string::npos);
    const auto missing = text.find("Missing predictions");
    ASSERT_NE(missing, std::string::npos);
    EXPECT_NE(text.find("r5", missing), std::string::npos);
  }
  EXPECT_NE(render_report(rep, ReportFormat::kMarkdown).find("|---"), std::string::npos);
}

// Every format says how it scored (eval/README.md, "Settings"), and text and md list what each
// method ran with.
TEST(ReportSettings, EveryFormatSaysTheScoring) {
  Report rep = sample_report();
  rep.method_settings[0] = R"({"rounds":3,"merge_iou":null})";
  const std::string f32 = "IoU in float32 (the reference's arithmetic)";
  for (ReportFormat f : {ReportFormat::kText, ReportFormat::kMarkdown, ReportFormat::kLatex}) {
    const std::string text = render_report(rep, f);
    EXPECT_NE(text.find("scoring: hit: IoU >= tau with overlap (reference code); " + f32), std::string::npos) << text;
  }
  EXPECT_NE(render_report(rep, ReportFormat::kText).find(rep.methods[0] + R"( settings: {"rounds":3,"merge_iou":null})"),
            std::string::npos);
  EXPECT_NE(render_report(rep, ReportFormat::kJson).find(R"("iou":"float32")"), std::string::npos);
  EXPECT_NE(render_report(rep, ReportFormat::kCsv).find("setting,,,,,,iou,,,,,float32"), std::string::npos)
      << render_report(rep, ReportFormat::kCsv).substr(0, 400);
  rep.iou = IouArithmetic::kDouble;
  EXPECT_NE(render_report(rep, ReportFormat::kText).find("IoU in double (--iou double)"), std::string::npos);
  EXPECT_NE(render_report(rep, ReportFormat::kJson).find(R"("iou":"double")"), std::string::npos);
}

TEST(ReportLatex, PaperTable1AndTable3Layout) {
  const Report rep = sample_report();
  const std::string tex = render_report(rep, ReportFormat::kLatex);
  EXPECT_NE(tex.find("\\begin{tabular}{lcccccc}"), std::string::npos) << tex;  // 2 splits x 3 taus
  EXPECT_NE(tex.find("\\multicolumn{3}{c}{Validation} & \\multicolumn{3}{c}{Test-Seen}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\cmidrule(lr){2-4}\\cmidrule(lr){5-7}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("Method & Acc$@0.1$ & Acc$@0.5$ & Acc$@0.9$ & Acc$@0.1$"), std::string::npos) << tex;
  EXPECT_NE(tex.find("Literal\\_Grasp & "), std::string::npos) << tex;  // escaped
  // Percentages as the paper prints them, best bold.
  const GroupRow* g = rep.find("PROGrasp", "val");
  const std::string pct = std::to_string(static_cast<int>(std::lround(100 * g->acc[0].rate()))) + "\\%";
  EXPECT_NE(tex.find(pct), std::string::npos);
  EXPECT_NE(tex.find("\\textbf{"), std::string::npos);
  // Table 3: only PROGrasp has rounds.
  const auto t3 = tex.find("Avg. \\# of Interactions");
  ASSERT_NE(t3, std::string::npos);
  EXPECT_NE(tex.find("PROGrasp & ", t3), std::string::npos);
  EXPECT_EQ(tex.find("Literal\\_Grasp & ", t3), std::string::npos);
  char mean[16];
  std::snprintf(mean, sizeof mean, "%.2f", rep.find("PROGrasp", "test-seen")->efficiency->mean);
  EXPECT_NE(tex.find(mean, t3), std::string::npos);
}

TEST(ReportLatex, NotEvaluatedSplitIsADash) {
  const Box t{0, 0, 10, 10};
  std::vector<Record> recs = {make_record("v", Split::kVal, t), make_record("s", Split::kTestSeen, t)};
  std::vector<Prediction> preds = {make_prediction("v", t, "gdh"), make_prediction("v", t, "ours"),
                                   make_prediction("s", t, "ours")};
  EvalOptions o;
  o.by = {"split"};
  EvalResult r = evaluate(recs, preds, o);
  ASSERT_TRUE(r.report);
  const std::string tex = render_report(*r.report, ReportFormat::kLatex);
  EXPECT_NE(tex.find("gdh & \\textbf{100\\%} & \\textbf{100\\%} & - & -"), std::string::npos) << tex;
}

}  // namespace
}  // namespace imdial::eval
