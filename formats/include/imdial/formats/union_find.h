// Disjoint sets over the indices 0..n-1 (union-find with path halving). Used to tie the boxes of
// one object together in the Label Studio ingest, and the voxels of one cluster in the grasp
// module (grasp/src/og.cc).
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

namespace imdial {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n = 0) { reset(n); }

  // n singletons again (the storage is kept).
  void reset(std::size_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), std::uint32_t{0});
  }
  std::size_t size() const { return parent_.size(); }

  // The representative of x's set.
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Joins the sets of a and b; b's representative represents the union. False when they were
  // one set already.
  bool unite(std::uint32_t a, std::uint32_t b) {
    const std::uint32_t x = find(a), y = find(b);
    if (x == y) return false;
    parent_[x] = y;
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace imdial
