// formats/category_list.h: the list --categories reads (names, synonyms, plurals) and its errors.
#include "imdial/formats/category_list.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace imdial {
namespace {

TEST(CategoryList, NamesSynonymsPluralsAndItsErrors) {
  auto list = CategoryList::parse("# comment\ncoke can: can of coke, Coca-Cola can\nmug\nglass: tumbler  # drinking glass\n", "c.txt");
  ASSERT_TRUE(list.ok()) << list.error().str();
  EXPECT_EQ(list->names(), (std::vector<std::string>{"coke can", "mug", "glass"}));
  EXPECT_EQ(list->canonical("Coke_Cans"), "coke can");
  EXPECT_EQ(list->canonical("cans of coke"), std::nullopt);  // only the last word's plural
  EXPECT_EQ(list->canonical("coca cola can"), "coke can");
  EXPECT_EQ(list->canonical("MUGS"), "mug");
  EXPECT_EQ(list->canonical("glasses"), "glass");
  EXPECT_EQ(list->canonical("tumblers"), "glass");
  EXPECT_EQ(list->canonical("cup"), std::nullopt);
  EXPECT_EQ(CategoryList::parse("mug\ncup: Mug\n", "c.txt").error().str(), "c.txt:2: 'Mug' already stands for 'mug'");
  EXPECT_EQ(CategoryList::parse("mug: , cup\n", "c.txt").error().str(), "c.txt:1: an empty synonym of 'mug'");
  EXPECT_EQ(CategoryList::parse(": cup\n", "c.txt").error().str(), "c.txt:1: a line without a category name");
  EXPECT_EQ(CategoryList::parse("# nothing\n", "c.txt").error().str(), "c.txt: no categories");
}


// A written name or synonym always wins over a plural or singular guess, whichever line comes
// first: "glass" guesses "glasses", but a later name "glasses" keeps its own.
TEST(CategoryList, WrittenNamesBeatGuessesWhateverTheLineOrder) {
  for (const char* text : {"glass: tumbler\nglasses: spectacles\n", "glasses: spectacles\nglass: tumbler\n"}) {
    auto list = CategoryList::parse(text, "c.txt");
    ASSERT_TRUE(list.ok()) << text << ": " << list.error().str();
    EXPECT_EQ(list->canonical("glasses"), "glasses") << text;
    EXPECT_EQ(list->canonical("Glass"), "glass") << text;
    EXPECT_EQ(list->canonical("tumblers"), "glass") << text;
    EXPECT_EQ(list->canonical("spectacles"), "glasses") << text;
  }
}

// A list saved by a Windows editor (a byte-order mark, CRLF line ends) reads as the same list.
TEST(CategoryList, AByteOrderMarkAndCrlfAreNotPartOfTheNames) {
  testing::TempDir dir;
  testing::spit(dir / "c.txt", "\xEF\xBB\xBF" "coke can: can of coke\r\nmug\r\n");
  auto list = CategoryList::load(dir / "c.txt");
  ASSERT_TRUE(list.ok()) << list.error().str();
  EXPECT_EQ(list->names(), (std::vector<std::string>{"coke can", "mug"}));
  EXPECT_EQ(list->canonical("Coke cans"), "coke can");
}

}  // namespace
}  // namespace imdial
