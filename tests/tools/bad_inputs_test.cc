// tests/data/bad/: one malformed input per case, each with NAME.expected holding the command
// (first line, "# imdial ARGS" with {input}, {out} and {data} = tests/data) and the exact stderr it
// must print. Every case must exit 2, print exactly the expected lines and write no output file
// (nor anything under tests/data). The input is a file NAME.EXT or a folder NAME.d (a folder
// where a file is expected).
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "support/test_support.h"

namespace imdial {
namespace {

namespace fs = std::filesystem;
const fs::path kBad = fs::path(IMDIAL_TEST_DATA) / "bad";

struct BadCase {
  std::string name;
  fs::path input;
  fs::path expected;
};
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

std::vector<BadCase> cases() {
  std::vector<BadCase> out;
  for (const auto& e : fs::directory_iterator(kBad)) {
    if (e.path().extension() != ".expected") continue;
    BadCase c;
    c.name = e.path().stem().string();
    c.expected = e.path();
    // A build without the annotator has no `imdial annotate` to feed bad input to.
    if (!IMDIAL_TEST_WITH_ANNOTATOR && testing::slurp(c.expected).rfind("# imdial annotate ", 0) == 0) continue;
    for (const auto& f : fs::directory_iterator(kBad)) {
      const std::string fname = f.path().filename().string();
      if (fname.rfind(c.name + ".", 0) == 0 && f.path().extension() != ".expected") c.input = f.path();
    }
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const BadCase& a, const BadCase& b) { return a.name < b.name; });
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, GivesItsOneLineErrorsAndExitTwo) {
  const BadCase& c = GetParam();
  ASSERT_FALSE(c.input.empty()) << "no input file for " << c.name;
  const auto lines = testing::lines_of(testing::slurp(c.expected));
  ASSERT_GE(lines.size(), 2u) << c.expected;
  ASSERT_EQ(lines[0].rfind("# imdial ", 0), 0u) << "first line must be '# imdial ARGS'";
  testing::TempDir dir;
  const std::string out = (dir / "out").string();
  std::vector<std::string> args;
  std::istringstream words(lines[0].substr(9));
  for (std::string w; words >> w;)
    args.push_back(replace_all(replace_all(replace_all(w, "{input}", c.input.string()), "{out}", out), "{data}",
                               kBad.parent_path().string()));
  const auto before = testing::snapshot(kBad.parent_path());
  auto r = testing::run_imdial(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  std::string expected;
  for (std::size_t i = 1; i < lines.size(); ++i)
    expected += replace_all(replace_all(lines[i], "{input}", c.input.string()), "{data}", kBad.parent_path().string()) + "\n";
  EXPECT_EQ(r.err, expected);
  EXPECT_FALSE(fs::exists(out)) << "an output was written for bad input";
  EXPECT_EQ(testing::snapshot(kBad.parent_path()), before) << "the command wrote under tests/data";
}

INSTANTIATE_TEST_SUITE_P(TestsDataBad, BadInput, ::testing::ValuesIn(cases()), [](const auto& info) {
  std::string n = info.param.name;
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
});

TEST(BadInputTable, IsNotEmpty) { EXPECT_GE(cases().size(), 60u); }

}  // namespace
}  // namespace imdial
