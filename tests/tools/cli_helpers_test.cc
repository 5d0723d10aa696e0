// tools/cli.h without the binary: help texts take their defaults from the bound values, a help
// that marks a default other than the option's cannot be built, and the number lists the
// single-box commands read.
#include "cli.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace imdial::tools {
namespace {

TEST(WithDefault, ShowsTheValueAsItIs) {
  EXPECT_EQ(with_default("port (default {}; 0 = any free port)", 8080), "port (default 8080; 0 = any free port)");
  EXPECT_EQ(with_default("(default {})", std::size_t{1} << 20), "(default 1048576)");
  EXPECT_EQ(with_default("(default {})", 0.9), "(default 0.9)");
  EXPECT_EQ(with_default("(default {})", 0.0042), "(default 0.0042)");
  EXPECT_EQ(with_default("(default {})", 120.0), "(default 120)");
  EXPECT_EQ(with_default("(default {:.2f}, Kinova Gen3 lite)", 0.1), "(default 0.10, Kinova Gen3 lite)");
  EXPECT_EQ(with_default("(default {})", std::string("127.0.0.1")), "(default 127.0.0.1)");
  EXPECT_EQ(with_default("(default {})", std::vector<double>{0.5, 0.9}), "(default 0.5,0.9)");
  EXPECT_EQ(with_default("(default D435 {})", std::array{615.0, 615.0, 320.0, 240.0}), "(default D435 615,615,320,240)");
  EXPECT_EQ(with_default("(default {})", Size{640, 480}), "(default 640x480)");
}

TEST(WithDefault, NeedsExactlyOnePlaceholder) {
  EXPECT_THROW((void)with_default("port (default 8080)", 8080), std::logic_error);
  EXPECT_THROW((void)with_default("{} or {}", 1), std::logic_error);
  EXPECT_THROW((void)with_default("(default {:x})", 1), std::logic_error);
}

TEST(AddOptionWithDefault, TheHelpShowsTheBoundVariable) {
  CommandApp app("x", "test");
  int port = 8080;
  auto* o = add_option_with_default(app, "--port", port, "port (default {})");
  EXPECT_EQ(o->get_description(), "port (default 8080)");
}

Result<int> parse_small(std::string_view name) {
  if (name == "one") return 1;
  if (name == "two") return 2;
  return make_error("unknown");
}

TEST(ChoicesHelp, AcceptsTheMarkedDefaultOnly) {
  EXPECT_EQ(choices_help("round (default) or floor", "round"), "round (default) or floor");
  EXPECT_EQ(choices_help("dialogue end: paper (IoU > 0.5, default) or reference", "paper"),
            "dialogue end: paper (IoU > 0.5, default) or reference");
  EXPECT_EQ(choices_help("ofa-tsv (default: the reference layouts) or jsonl", "ofa-tsv"),
            "ofa-tsv (default: the reference layouts) or jsonl");
  EXPECT_EQ(choices_help("single, clutter (default), stacked or round", "clutter"), "single, clutter (default), stacked or round");
  EXPECT_EQ(choices_help("one | two (default)", 2, parse_small), "one | two (default)");
  // The struct's default changed but the help did not: building the help fails.
  EXPECT_THROW((void)choices_help("round (default) or floor", "floor"), std::logic_error);
  EXPECT_THROW((void)choices_help("one (default) | two", 2, parse_small), std::logic_error);
  EXPECT_THROW((void)choices_help("one (default) | two", 3, parse_small), std::logic_error);
  // No mark, or two.
  EXPECT_THROW((void)choices_help("round or floor", "round"), std::logic_error);
  EXPECT_THROW((void)choices_help("round (default) or floor (default)", "round"), std::logic_error);
}

TEST(ChoiceList, MarksTheDefaultAndRefusesOneNotListed) {
  constexpr std::array<std::string_view, 3> names = {"oracle", "dataset", "terminal"};
  EXPECT_EQ(choice_list(names, " | ", "oracle"), "oracle (default) | dataset | terminal");
  EXPECT_EQ(choice_list(names, ", ", "dataset"), "oracle, dataset (default), terminal");
  EXPECT_THROW((void)choice_list(names, " | ", "robot"), std::logic_error);
}

TEST(DataDir, TheEnvironmentWinsWhenSet) {
  ASSERT_EQ(setenv("IMDIAL_DATA_DIR", "elsewhere/data", 1), 0);
  EXPECT_EQ(data_dir(), std::filesystem::path("elsewhere/data"));
  ASSERT_EQ(setenv("IMDIAL_DATA_DIR", "", 1), 0);
  const auto built_in = data_dir();
  unsetenv("IMDIAL_DATA_DIR");
  EXPECT_EQ(data_dir(), built_in);
  EXPECT_TRUE(std::filesystem::exists(built_in / "labelstudio" / "imdial.xml")) << built_in;
}

}  // namespace
}  // namespace imdial::tools
