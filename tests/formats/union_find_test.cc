#include "imdial/formats/union_find.h"

#include <gtest/gtest.h>

#include <vector>

namespace imdial {
namespace {

// The sets as sorted lists of members, in order of their smallest member.
std::vector<std::vector<std::uint32_t>> sets_of(UnionFind& u) {
  std::vector<std::vector<std::uint32_t>> out;
  std::vector<int> slot(u.size(), -1);
  for (std::uint32_t i = 0; i < u.size(); ++i) {
    int& s = slot[u.find(i)];
    if (s < 0) {
      s = static_cast<int>(out.size());
      out.emplace_back();
    }
    out[static_cast<std::size_t>(s)].push_back(i);
  }
  return out;
}

TEST(UnionFind, JoinsTransitivelyAndKeepsOthersApart) {
  UnionFind u(7);
  EXPECT_TRUE(u.unite(0, 3));
  EXPECT_TRUE(u.unite(5, 3));
  EXPECT_TRUE(u.unite(1, 6));
  EXPECT_FALSE(u.unite(0, 5));  // one set already, through 3
  EXPECT_EQ(sets_of(u), (std::vector<std::vector<std::uint32_t>>{{0, 3, 5}, {1, 6}, {2}, {4}}));
  EXPECT_EQ(u.find(0), u.find(5));
  EXPECT_NE(u.find(0), u.find(1));
}

TEST(UnionFind, TheSecondSetsRepresentativeRepresentsTheUnion) {
  UnionFind u(4);
  u.unite(0, 1);
  EXPECT_EQ(u.find(0), 1u);
  u.unite(1, 2);
  EXPECT_EQ(u.find(0), 2u);
  u.unite(3, 0);
  EXPECT_EQ(u.find(3), 2u);
}

TEST(UnionFind, LongChainsEndInOneSetAndResetStartsAgain) {
  const std::uint32_t n = 100000;
  UnionFind u(n);
  for (std::uint32_t i = 1; i < n; ++i) u.unite(i - 1, i);  // a chain: path halving keeps find short
  const std::uint32_t root = u.find(0);
  for (std::uint32_t i = 0; i < n; ++i) ASSERT_EQ(u.find(i), root) << i;
  u.reset(3);
  EXPECT_EQ(u.size(), 3u);
  EXPECT_EQ(sets_of(u), (std::vector<std::vector<std::uint32_t>>{{0}, {1}, {2}}));
}

}  // namespace
}  // namespace imdial
