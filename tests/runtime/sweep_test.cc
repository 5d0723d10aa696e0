#include <gtest/gtest.h>

#include "fixtures.h"
#include "imdial/formats/input_file.h"
#include "imdial/formats/image.h"
#include "imdial/runtime/run.h"
#include "imdial/runtime/sweep.h"

namespace imdial::runtime {
namespace {

TEST(Sweep, GridParsing) {
  auto g = parse_grid("0:1:0.25");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(*g, (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  EXPECT_EQ(parse_grid("0:1:0.1")->size(), 11u);
  EXPECT_EQ(*parse_grid("0.9,1"), (std::vector<double>{0.9, 1}));
  EXPECT_FALSE(parse_grid("0:1:0").ok());
  EXPECT_FALSE(parse_grid("a,b").ok());
}

TEST(Sweep, ParallelGridMatchesSingleRunsAndWritesCsvAndPlot) {
  auto dir = testing::make_temp_dir();
  auto t = testing::train_synthetic(dir, 80, 20);
  SweepOptions o;
  o.dataset = t.val;
  o.modules = "baseline:" + t.model.string();
  o.lambdas = {0, 0.9, 1};
  o.rounds = {1, 2};
  o.jobs = 2;
  o.tau = 0.5;
  o.output_dir = dir / "sweep";
  auto rows = sweep(o);
  ASSERT_TRUE(rows.ok()) << rows.error().str();
  ASSERT_EQ(rows->size(), 6u);
  auto csv = read_input(dir / "sweep" / "sweep.csv", "a file");
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(std::count(csv->begin(), csv->end(), '\n'), 7);  // header + 6 rows
  EXPECT_TRUE(read_image_info(dir / "sweep" / "sweep.png").ok());
  // lambda = 0 at T = 2 is LiteralGrasp: the same hits as `imdial run --method literal`.
  RunOptions r;
  r.dataset = t.val;
  r.modules = o.modules;
  r.output = dir / "literal.jsonl";
  r.dialogue.method = Method::kLiteral;
  r.dialogue.rounds = 2;
  auto lit = run(r);
  ASSERT_TRUE(lit.ok());
  for (const auto& row : *rows) {
    if (row.rounds == 2 && row.lambda == 0) {
      EXPECT_EQ(row.hits, static_cast<std::int64_t>(lit->hits));
    }
  }
}

}  // namespace
}  // namespace imdial::runtime
