// The pieces of imdial export's text: the prompt normaliser and prompt sets (export_prompts.h),
// Python number printing and csv quoting (export_tsv.h), against the reference's behaviour.
#include "imdial/converters/export_prompts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "imdial/converters/export_tsv.h"
#include "export_fixtures.h"
#include "support/test_support.h"

namespace imdial::converters {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using testing::spit;
using testing::TempDir;

using export_fixtures::kPrompts;
using export_fixtures::reference_prompts;

// ------------------------------------------------------------------------------------------------
// Normaliser and prompt set

TEST(ExportPrompts, NormaliserFollowsOfaPreCaption) {
  const PromptNormalisation n = reference_prompts().normalisation;
  EXPECT_EQ(normalise_prompt_text("I Am THIRSTY", n), "i am thirsty");
  EXPECT_EQ(normalise_prompt_text(",.!?*#:;~Hello", n), "hello");
  EXPECT_EQ(normalise_prompt_text("~ - well-known/odd", n), "well known odd");  // strip, then '-' '/' -> ' '
  EXPECT_EQ(normalise_prompt_text("a   b \t\n c", n), "a b c");
  EXPECT_EQ(normalise_prompt_text("a\tb", n), "a\tb");  // \s{2,}: one tab is not a run
  EXPECT_EQ(normalise_prompt_text("  spaced out  \n\n", n), "spaced out");
  EXPECT_EQ(normalise_prompt_text("a <PERSON> b", n), "a person b");
  std::string many;
  for (int i = 0; i < 100; ++i) many += "w" + std::to_string(i) + " ";
  const std::string cut = normalise_prompt_text(many, n);
  EXPECT_EQ(std::count(cut.begin(), cut.end(), ' '), 79);  // 80 words
  EXPECT_EQ(cut.substr(cut.rfind(' ') + 1), "w79");
}

TEST(ExportPrompts, ReferenceSetComposesTheReferencePrompts) {
  const PromptSet p = reference_prompts();
  EXPECT_EQ(p.name, "reference");
  const std::vector<std::string> h = {"I am Thirsty", "Coke?", "Yes"};
  EXPECT_EQ(vg_source(p, h),
            " which regions does the dialogue \" initial instruction is \"i am thirsty\" questioner asks \"coke?\" "
            "answerer says \"yes\" \" describe?");
  EXPECT_EQ(qgen_source(p, std::span(h).first(1), "<bin_1> <bin_2> <bin_3> <bin_4>"),
            " given the dialogue history \" initial instruction is \"I am Thirsty\" \", what can I ask about the "
            "region? <bin_1> <bin_2> <bin_3> <bin_4>");
  EXPECT_EQ(aint_source(p, "Coke?", "<bin_1> <bin_2> <bin_3> <bin_4>"),
            " does the question \" Coke?? \" describe the region? region: <bin_1> <bin_2> <bin_3> <bin_4>");
}

TEST(ExportPrompts, PromptSetIsDataAndStrict) {
  std::string text = slurp(kPrompts);
  // A changed wording is picked up without rebuilding.
  std::string changed = text;
  changed.replace(changed.find("which regions"), 13, "where are the regions");
  auto p = parse_prompt_set(changed, "mine.json");
  ASSERT_TRUE(p.ok()) << p.error().str();
  EXPECT_NE(vg_source(*p, std::vector<std::string>{"x"}).find("where are the regions"), std::string::npos);
  // A template without its placeholder is an error naming the file and the field.
  std::string broken = text;
  broken.replace(broken.rfind("{question}"), 10, "{q}");  // the template, not the "about" text
  auto b = parse_prompt_set(broken, "mine.json");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().file, "mine.json");
  EXPECT_EQ(b.error().field, "aint.template");
  std::string extra = text;
  extra.insert(extra.rfind('}'), ", \"surprise\": 1");
  auto e = parse_prompt_set(extra, "mine.json");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().str().find("surprise"), std::string::npos);
}

// ------------------------------------------------------------------------------------------------
// Numbers and quoting

std::string py(double v) {
  std::string s;
  append_python_number(s, v);
  return s;
}
std::string pyf(double v) {
  std::string s;
  append_python_float(s, v);
  return s;
}

TEST(ExportTsv, PythonNumberPrinting) {
  EXPECT_EQ(py(130), "130");  // taken to be a JSON int
  EXPECT_EQ(py(-0.0), "0");
  EXPECT_EQ(py(240.25), "240.25");
  EXPECT_EQ(py(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(pyf(130), "130.0");
  EXPECT_EQ(pyf(0.0001), "0.0001");
  EXPECT_EQ(pyf(0.00001), "1e-05");
  EXPECT_EQ(pyf(0.00001234), "1.234e-05");
  EXPECT_EQ(pyf(1e16), "1e+16");
  EXPECT_EQ(pyf(1234567890123456.0), "1234567890123456.0");
  EXPECT_EQ(pyf(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(pyf(123.456), "123.456");
}

TEST(ExportTsv, BoxNumberStyles) {
  std::vector<Box> b = {{330, 150, 470, 330}, {500.5, 240.25, 600, 330}};
  EXPECT_EQ(format_box_numbers(b, NumberStyle::kShortest), "330,150,470,330,500.5,240.25,600,330");
  EXPECT_EQ(format_box_numbers(b, NumberStyle::kPython), "330,150,470,330,500.5,240.25,600,330");
  EXPECT_EQ(format_box_numbers(b, NumberStyle::kNumpy), "330.0,150.0,470.0,330.0,500.5,240.25,600.0,330.0");
  EXPECT_EQ(format_box_numbers(std::span(b).first(1), NumberStyle::kNumpy), "330,150,470,330");
}

TEST(ExportTsv, CsvQuoteMinimal) {
  auto q = [](std::string_view f) {
    std::string s;
    append_csv_field(s, f);
    return s;
  };
  EXPECT_EQ(q("plain text, with comma"), "plain text, with comma");
  EXPECT_EQ(q("the \"notebook\""), "\"the \"\"notebook\"\"\"");
  EXPECT_EQ(q("a\tb"), "\"a\tb\"");
  EXPECT_EQ(q("a\nb"), "\"a\nb\"");
  EXPECT_EQ(q("a\rb"), "\"a\rb\"");
}

}  // namespace
}  // namespace imdial::converters
