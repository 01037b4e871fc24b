#pragma once
// Sums over particles that come out the same bits on any number of ranks (internal to the solver):
// the global storage order is split into fixed blocks of kBlock particles, each block summed in
// index order, and the block partials added up a fixed binary tree over the global blocks. The
// ranks' ranges are cut on block boundaries (Partition.h), so a rank sums the whole subtrees within
// its range and only the nodes where the cuts fall travel (O(log blocks) values a rank, not one a
// block); a serial run evaluates the same tree. An MPI sum of doubles would round in whatever order
// the library picks.
//
// The tree: node (level l, index m) covers blocks [m 2^l, min((m + 1) 2^l, blocks)); its value is
// its left child's plus its right child's, or the left child's alone where the right one lies past
// the last block. A contiguous range of blocks is held as its canonical decomposition, the fewest
// such nodes that tile it (PartialTree): blocks pushed in order onto a stack whose top combines with
// its sibling as soon as both are there. Two adjacent ranges combine the same way (merge), into
// the decomposition of their union with the same node values whatever the grouping, so the root's
// bits do not depend on how many ranks there are nor on the order an MPI reduction merges them.
#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "sphimpact/distributed/Domain.h"

namespace sphimpact::distributed {

constexpr std::size_t kBlock = 64;  // particles per block: rank cuts and partial sums
constexpr int kMaxSums = 8;        // sums a reduction carries at once

inline std::size_t block_count(std::size_t n) { return (n + kBlock - 1) / kBlock; }

/// A contiguous range of blocks as the nodes of the fixed tree that tile it, in one flat buffer of
/// doubles (an MPI reduction moves it whole): [K, blocks, nodes, then per node level, index and its
/// K values]. Level and index are whole numbers below 2^53: exact in a double.
class PartialTree {
 public:
  static constexpr std::size_t kHeader = 3;

  /// An empty range of a tree over `blocks` blocks carrying K sums.
  void reset(int K, std::size_t blocks) {
    if (K < 1 || K > kMaxSums) throw std::invalid_argument("PartialTree: 1 to 8 sums at a time");
    buffer_.assign(buffer_doubles(static_cast<std::size_t>(K), blocks), 0.0);
    buffer_[0] = static_cast<double>(K);
    buffer_[1] = static_cast<double>(blocks);
  }
  /// The buffer's length for K sums over `blocks` blocks (the same on every rank).
  static std::size_t buffer_doubles(std::size_t K, std::size_t blocks) { return capacity(K, root_level(blocks)); }
  /// Block b's K partials, b the block after the last one pushed (or the range's first).
  void push_block(std::size_t b, const double* values) { push(buffer_.data(), 0, b, values); }
  /// The K totals: the root's values (zeros for no blocks). Every block must have been pushed
  /// (or merged in).
  void total(double* out) const {
    const double* buf = buffer_.data();
    const std::size_t K = width(buf) - 2, blocks = static_cast<std::size_t>(buf[1]), nodes = node_count(buf);
    if (blocks == 0 && nodes == 0) {
      std::fill(out, out + K, 0.0);
      return;
    }
    const double* root = node(buf, 0);
    if (nodes != 1 || root[0] != static_cast<double>(root_level(blocks)) || root[1] != 0.0)
      throw std::logic_error("PartialTree: the block partials did not combine into the tree's root");
    std::copy(root + 2, root + 2 + K, out);
  }
  double* data() { return buffer_.data(); }
  std::size_t size() const { return buffer_.size(); }

  /// inout := in (+) inout, where one of the two is the decomposition of the range just below the
  /// other's (either may be empty), both buffers of the same tree. Which of the two comes first is
  /// read from their nodes, so it serves as a non-commutative MPI operation whichever operand order
  /// the library uses.
  static void merge(const double* in, double* inout) {
    thread_local std::vector<double> first, second;
    const std::size_t w = width(inout);
    first.assign(in, in + kHeader + node_count(in) * w);
    second.assign(inout, inout + kHeader + node_count(inout) * w);
    const double* lo = first.data();
    const double* hi = second.data();
    if (node_count(lo) > 0 && node_count(hi) > 0 && start(lo) > start(hi)) std::swap(lo, hi);
    std::copy(lo, lo + kHeader + node_count(lo) * w, inout);  // the lower range's nodes, then push the upper's
    for (std::size_t k = 0; k < node_count(hi); ++k) {
      const double* nd = node(hi, k);
      push(inout, static_cast<int>(nd[0]), static_cast<std::size_t>(nd[1]), nd + 2);
    }
  }

 private:
  // The root's level: the least l with 2^l >= blocks.
  static std::size_t root_level(std::size_t blocks) {
    std::size_t l = 0;
    while ((std::size_t{1} << l) < blocks) ++l;
    return l;
  }
  // A range's decomposition has at most two nodes a level; a push holds one more for a moment.
  static std::size_t capacity(std::size_t K, std::size_t root) { return kHeader + (2 * root + 4) * (2 + K); }
  static std::size_t node_count(const double* buf) { return static_cast<std::size_t>(buf[2]); }
  static std::size_t width(const double* buf) { return 2 + static_cast<std::size_t>(buf[0]); }
  static const double* node(const double* buf, std::size_t k) { return buf + kHeader + k * width(buf); }
  static double* node(double* buf, std::size_t k) { return buf + kHeader + k * width(buf); }
  static std::size_t start(const double* buf) {  // the first block of the buffer's first node
    return static_cast<std::size_t>(node(buf, 0)[1]) << static_cast<int>(node(buf, 0)[0]);
  }

  // Push node (level, index) after the buffer's last node, then combine: while the top two are
  // siblings they become their parent (left + right), and a top node whose right sibling lies past
  // the last block becomes its parent as it is (below the root's level).
  static void push(double* buf, int level, std::size_t index, const double* values) {
    const std::size_t K = static_cast<std::size_t>(buf[0]), blocks = static_cast<std::size_t>(buf[1]);
    const std::size_t root = root_level(blocks);
    std::size_t n = node_count(buf);
    if (kHeader + (n + 1) * (2 + K) > capacity(K, root))
      throw std::logic_error("PartialTree: more nodes than a range's decomposition has");
    double* top = node(buf, n);
    top[0] = level;
    top[1] = static_cast<double>(index);
    std::copy(values, values + K, top + 2);
    ++n;
    for (;;) {
      top = node(buf, n - 1);
      const std::size_t l = static_cast<std::size_t>(top[0]), m = static_cast<std::size_t>(top[1]);
      if (l >= root) break;
      if (m % 2 == 0) {
        if (((m + 1) << l) < blocks) break;  // its right sibling is still to come
        top[0] = static_cast<double>(l + 1);  // no right sibling: the parent has this value
        top[1] = static_cast<double>(m / 2);
        continue;
      }
      if (n < 2) break;
      double* below = node(buf, n - 2);
      if (below[0] != top[0] || below[1] != static_cast<double>(m - 1)) break;
      for (std::size_t j = 0; j < K; ++j) below[2 + j] += top[2 + j];
      below[0] = static_cast<double>(l + 1);
      below[1] = static_cast<double>(m / 2);
      --n;
    }
    buf[2] = static_cast<double>(n);
  }

  std::vector<double> buffer_;  // the header holds K and the blocks
};

/// K sums over particles [0, n) of term(i, out) (which adds particle i's K values to out[0..K)),
/// in blocks up the fixed tree; this rank's blocks only when d is given, then the ranks' subtrees
/// combined (collective). The buffers persist, so a per-step sum allocates nothing after its first.
class BlockReduction {
 public:
  template <class Term>
  void sum(Domain* d, std::size_t n, int K, const Term& term, double* total) {
    const std::size_t blocks = block_count(n);
    const std::size_t b0 = d ? d->begin() / kBlock : 0, b1 = d ? block_count(d->end()) : blocks;
    tree_.reset(K, blocks);
    double part[kMaxSums];
    for (std::size_t b = b0; b < b1; ++b) {
      std::fill(part, part + K, 0.0);
      const std::size_t i1 = std::min(n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < i1; ++i) term(i, part);
      tree_.push_block(b, part);
    }
    if (d) d->combine_partial_trees(tree_.data(), tree_.size());
    tree_.total(total);
  }

 private:
  PartialTree tree_;
};

}  // namespace sphimpact::distributed
