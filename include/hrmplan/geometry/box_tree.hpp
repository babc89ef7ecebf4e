#pragma once
/// \file
/// A static bounding-box hierarchy (BVH) over the axis-aligned boxes of many planar parts
/// (polygon edges, wall pieces, circles): the broad phase that makes the cost of a query grow
/// with what lies near the query, not with the size of the scene.
///
/// Built once in O(N log N) (median split along the longer side of the centres' box, up to
/// kLeaf parts per leaf); immutable afterwards, so one tree may be queried from many threads.
/// The tree only prunes: every query calls back with part indices, and the caller computes
/// the exact values with the same functions as a linear scan would, so results equal the
/// scan's exactly whenever the pruning bounds are true lower bounds (the callers' tests
/// compare against brute force on random scenes).

#include "hrmplan/geometry/distance2d.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <type_traits>
#include <vector>

namespace hrmplan {

/// An axis-aligned box [lo, hi] (empty when lo > hi).
struct Box2 {
  Vec2<double> lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2<double> hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void add(const Vec2<double>& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void add(const Box2& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  /// True when the closed boxes share a point.
  bool overlaps(const Box2& b) const {
    return !(hi.x() < b.lo.x() || b.hi.x() < lo.x() || hi.y() < b.lo.y() || b.hi.y() < lo.y());
  }
  /// Euclidean distance between the boxes (0 when they overlap): a lower bound of any distance
  /// between their contents.
  double gap(const Box2& b) const {
    const double dx = std::max({0.0, lo.x() - b.hi.x(), b.lo.x() - hi.x()});
    const double dy = std::max({0.0, lo.y() - b.hi.y(), b.lo.y() - hi.y()});
    return std::sqrt(dx * dx + dy * dy);
  }
};

/// The box of segment [a, b].
inline Box2 segment_box(const Vec2<double>& a, const Vec2<double>& b) {
  Box2 x;
  x.lo = a.cwiseMin(b);
  x.hi = a.cwiseMax(b);
  return x;
}

/// A BVH over N boxes; parts are referred to by their index in the input.
class BoxTree {
public:
  static constexpr int kLeaf = 4;  ///< parts per leaf at most

  BoxTree() = default;
  /// O(N log N). Boxes may be degenerate (a point, a horizontal segment) but not empty or NaN.
  explicit BoxTree(std::vector<Box2> boxes) : boxes_(std::move(boxes)) {
    order_.resize(boxes_.size());
    std::iota(order_.begin(), order_.end(), 0);
    if (!boxes_.empty()) {
      nodes_.reserve(2 * boxes_.size() / kLeaf + 2);
      nodes_.emplace_back();
      build_into(0, 0, int(boxes_.size()));
    }
  }

  std::size_t size() const { return boxes_.size(); }
  bool empty() const { return boxes_.empty(); }
  const Box2& box(int part) const { return boxes_[std::size_t(part)]; }
  /// The box of all parts (empty for an empty tree).
  Box2 bounds() const { return nodes_.empty() ? Box2{} : nodes_[0].box; }

  /// Calls visit(part) for every part whose box overlaps `q` (closed boxes). `visit` may return
  /// void, or bool: false stops the query.
  template <class Visit>
  void overlapping(const Box2& q, Visit&& visit) const {
    descend([&](const Box2& b) { return b.overlaps(q); },
            [&](int part) { return !boxes_[std::size_t(part)].overlaps(q) || call(visit, part); });
  }

  /// Calls visit(part) for all parts of every leaf whose box (and its ancestors' boxes) passes
  /// `enter(box)`, depth first: parts are not tested one by one.
  /// The general pruned traversal: enter must return true for every box that holds a part the
  /// caller needs (e.g. "may lie within the best distance so far"; it may read state that visit
  /// lowers). visit may return void or bool (false stops).
  template <class Enter, class Visit>
  void descend(Enter&& enter, Visit&& visit) const {
    if (nodes_.empty()) return;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[std::size_t(stack[--top])];
      if (!enter(n.box)) continue;
      if (n.count > 0) {
        for (int k = n.first; k < n.first + n.count; ++k)
          if (!call(visit, order_[std::size_t(k)])) return;
      } else {
        stack[top++] = n.first + 1;  // right child second
        stack[top++] = n.first;
      }
    }
  }

  /// Branch and bound for the smallest value: bound(box) is a lower bound of value(part) over
  /// the parts in the box, value(part) the exact value. Nodes are visited nearer first and
  /// skipped when their bound is at least the best value so far (or `cutoff`). Returns the
  /// smallest value below `cutoff` (or `cutoff`) and sets *which to its part (-1 if none).
  /// Ties keep the part that comes first in the input order, like a linear scan with `<`. For
  /// the scan's result exactly, bound() must never exceed the value() computed for a part in the box.
  template <class Bound, class Value>
  double nearest(Bound&& bound, Value&& value, double cutoff = std::numeric_limits<double>::infinity(),
                 int* which = nullptr) const {
    double best = cutoff;
    int best_part = -1;
    if (nodes_.empty()) {
      if (which) *which = -1;
      return best;
    }
    struct Item {
      int node;
      double lb;
    };
    Item stack[128];
    int top = 0;
    stack[top++] = {0, bound(nodes_[0].box)};
    while (top > 0) {
      const Item it = stack[--top];
      // Equal bounds are entered once something was found: a tie with a smaller index may be there.
      if (it.lb > best || (best_part < 0 && it.lb >= best)) continue;
      const Node& n = nodes_[std::size_t(it.node)];
      if (n.count > 0) {
        for (int k = n.first; k < n.first + n.count; ++k) {
          const int part = order_[std::size_t(k)];
          const double v = value(part);
          if (v < best || (best_part >= 0 && v == best && part < best_part)) {
            best = v;
            best_part = part;
          }
        }
      } else {
        const double l0 = bound(nodes_[std::size_t(n.first)].box), l1 = bound(nodes_[std::size_t(n.first + 1)].box);
        // The nearer child is popped first.
        if (l0 <= l1) {
          stack[top++] = {n.first + 1, l1};
          stack[top++] = {n.first, l0};
        } else {
          stack[top++] = {n.first, l0};
          stack[top++] = {n.first + 1, l1};
        }
      }
    }
    if (which) *which = best_part;
    return best;
  }

  /// Calls pair(i, j) (i < j) once for every two parts whose boxes overlap: O(N log N + pairs).
  template <class Pair>
  void overlapping_pairs(Pair&& pair) const {
    if (nodes_.empty()) return;
    struct Job {
      int a, b;
    };
    std::vector<Job> jobs{{0, 0}};
    while (!jobs.empty()) {
      const Job j = jobs.back();
      jobs.pop_back();
      const Node& A = nodes_[std::size_t(j.a)];
      const Node& B = nodes_[std::size_t(j.b)];
      if (j.a == j.b) {
        if (A.count > 0) {
          for (int p = A.first; p < A.first + A.count; ++p)
            for (int q = p + 1; q < A.first + A.count; ++q) emit(pair, order_[std::size_t(p)], order_[std::size_t(q)]);
        } else {
          jobs.push_back({A.first, A.first});
          jobs.push_back({A.first + 1, A.first + 1});
          jobs.push_back({A.first, A.first + 1});
        }
        continue;
      }
      if (!A.box.overlaps(B.box)) continue;
      if (A.count > 0 && B.count > 0) {
        for (int p = A.first; p < A.first + A.count; ++p)
          for (int q = B.first; q < B.first + B.count; ++q) emit(pair, order_[std::size_t(p)], order_[std::size_t(q)]);
      } else if (B.count > 0 || (A.count == 0 && A.size >= B.size)) {
        jobs.push_back({A.first, j.b});
        jobs.push_back({A.first + 1, j.b});
      } else {
        jobs.push_back({j.a, B.first});
        jobs.push_back({j.a, B.first + 1});
      }
    }
  }

private:
  struct Node {
    Box2 box;
    int first = 0;  // leaf: first index into order_; inner: index of the left child (right = first + 1)
    int count = 0;  // leaf: number of parts; inner: 0
    int size = 0;   // parts below
  };

  template <class Visit>
  static bool call(Visit& visit, int part) {
    if constexpr (std::is_same_v<decltype(visit(part)), bool>)
      return visit(part);
    else {
      visit(part);
      return true;
    }
  }

  template <class Pair>
  void emit(Pair& pair, int p, int q) const {
    if (!boxes_[std::size_t(p)].overlaps(boxes_[std::size_t(q)])) return;
    if (p < q)
      pair(p, q);
    else
      pair(q, p);
  }

  // Builds order_[begin, end) into the pre-allocated node `at`; children are stored next to each
  // other (an inner node needs one index). Median splits keep the depth <= log2(N) + 1, well
  // within the fixed traversal stacks for any N that fits in memory.
  void build_into(int at, int begin, int end) {
    Box2 box, centres;
    for (int k = begin; k < end; ++k) {
      const Box2& b = boxes_[std::size_t(order_[std::size_t(k)])];
      box.add(b);
      centres.add(Vec2<double>(0.5 * (b.lo + b.hi)));
    }
    nodes_[std::size_t(at)].box = box;
    nodes_[std::size_t(at)].size = end - begin;
    if (end - begin <= kLeaf) {
      nodes_[std::size_t(at)].first = begin;
      nodes_[std::size_t(at)].count = end - begin;
      return;
    }
    const int axis = (centres.hi.x() - centres.lo.x()) >= (centres.hi.y() - centres.lo.y()) ? 0 : 1;
    const int mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
      const double ca = boxes_[std::size_t(a)].lo[axis] + boxes_[std::size_t(a)].hi[axis];
      const double cb = boxes_[std::size_t(b)].lo[axis] + boxes_[std::size_t(b)].hi[axis];
      return ca < cb || (ca == cb && a < b);
    });
    const int left = int(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[std::size_t(at)].first = left;
    build_into(left, begin, mid);
    build_into(left + 1, mid, end);
  }

  std::vector<Box2> boxes_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace hrmplan
