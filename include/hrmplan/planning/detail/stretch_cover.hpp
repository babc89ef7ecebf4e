#pragma once
/// \file
/// Where the backbone can be while the tip moves over a stretch of the path (internal), and how
/// far its links can turn there: what the cheap, certain bounds of a step's joints, speed gain
/// and self clearance (motion_checks.hpp, motion_joints.hpp) are made of.
///
/// Every backbone point slides forwards along the path as the tip advances, so over tip arcs
/// [x0, x1] point j stays between its arcs at x0 and at x1, and between two tip positions it
/// moves by at most its arc change. Two facts follow:
/// - A chord between two path points is the integral of the segment directions in between, a
///   positive combination of them; so the angle between two such chords (or a chord and a
///   tangent there) is at most the largest angle between those directions, their spread, as
///   long as it is at most 90 degrees (a cap of that radius is convex: it holds the cone of the
///   directions once it holds them).
/// - A link whose ends move by m in all turns by at most asin(m / L): between two backbone
///   samples every angle made of links is within the turn of its links of its value at either
///   sample (certify_stretch()).

#include "hrmplan/planning/follow_the_leader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace hrmplan::detail {

/// The backbone with the tip at s, as positions() places it (the points pose() gives): every
/// point's arc from path[0], position and segment (base first), and every link's unit direction.
template <int Dim>
struct BackboneSample {
  using Point = typename FollowTheLeader<double, Dim>::Point;
  double s = 0;
  std::vector<double> arc;
  std::vector<Point> p;
  std::vector<int> seg;
  std::vector<Point> u;  ///< u[j]: unit direction of link j (point j to j + 1)
};

/// The backbone samples a BackboneSampleScope shares (one per thread and dimension).
template <int Dim>
struct BackboneSampleStore {
  static constexpr int kMax = 64;  ///< samples kept per scope at most (further ones are not kept)
  const FollowTheLeader<double, Dim>* motion = nullptr;  ///< the scope's motion (null: none)
  std::vector<BackboneSample<Dim>> samples;              ///< [0, used): the scope's samples
  int used = 0;
  std::vector<PathPosition<double>> positions;           ///< sample_backbone()'s scratch
  /// spread_chord() values of the scope's motion: segments i0 .. i1 -> value.
  struct Spread {
    int i0, i1;
    double value;
  };
  static constexpr int kMaxSpreads = 64;
  std::vector<Spread> spreads;
};

template <int Dim>
BackboneSampleStore<Dim>& backbone_sample_store() {
  thread_local BackboneSampleStore<Dim> store;
  return store;
}

/// While alive, sample_backbone() on `m` (this very object) answers a tip arc it sampled before
/// (the same bits of s) with the sample it placed then, bit for bit, instead of placing the
/// backbone again: the joint, speed-gain and self-clearance bounds of one step share their
/// samples. `m` must not change while the scope lives. A scope opened while another is alive on
/// the same thread does nothing (the outer one keeps sharing; samples of another motion are
/// then simply not shared).
template <int Dim>
class BackboneSampleScope {
 public:
  explicit BackboneSampleScope(const FollowTheLeader<double, Dim>& m) : store_(backbone_sample_store<Dim>()) {
    active_ = store_.motion == nullptr;
    if (active_) {
      store_.motion = &m;
      store_.used = 0;
      store_.spreads.clear();
    }
  }
  ~BackboneSampleScope() {
    if (active_) {
      store_.motion = nullptr;
      store_.used = 0;
      store_.spreads.clear();
    }
  }
  BackboneSampleScope(const BackboneSampleScope&) = delete;
  BackboneSampleScope& operator=(const BackboneSampleScope&) = delete;

 private:
  BackboneSampleStore<Dim>& store_;
  bool active_ = false;
};

/// Fills `b` for tip arc s (in [0, length()]); false where the backbone is undefined. Inside a
/// BackboneSampleScope of `m`, a sample of the same s comes from the scope's store.
template <int Dim>
bool sample_backbone(const FollowTheLeader<double, Dim>& m, double s, BackboneSample<Dim>& b) {
  BackboneSampleStore<Dim>& st = backbone_sample_store<Dim>();
  const bool shared = st.motion == &m;
  if (shared) {
    std::uint64_t key = 0;
    std::memcpy(&key, &s, sizeof key);
    for (int k = 0; k < st.used; ++k) {
      std::uint64_t have = 0;
      std::memcpy(&have, &st.samples[size_t(k)].s, sizeof have);
      if (have == key) {
        b = st.samples[size_t(k)];
        return true;
      }
    }
  }
  std::vector<PathPosition<double>>& pos = st.positions;
  try {
    m.positions(s, pos);
  } catch (const InvalidArgument&) {
    return false;
  }
  const size_t n = pos.size();
  b.s = s;
  b.arc.resize(n);
  b.p.resize(n);
  b.seg.resize(n);
  b.u.resize(n - 1);
  for (size_t j = 0; j < n; ++j) {
    const int i = pos[j].segment;
    b.arc[j] = m.node_arc(i) + pos[j].u * (m.node_arc(i + 1) - m.node_arc(i));
    b.p[j] = m.point(pos[j]);
    b.seg[j] = i;
  }
  for (size_t j = 0; j + 1 < n; ++j) b.u[j] = (b.p[j + 1] - b.p[j]).normalized();
  if (shared && st.used < BackboneSampleStore<Dim>::kMax) {
    if (st.used == int(st.samples.size())) st.samples.emplace_back();
    st.samples[size_t(st.used++)] = b;
  }
  return true;
}

/// The segments point j of the backbone can lie on while the tip moves over [x0, x1]: segment
/// indices first[j] .. last[j] (base j = 0, tip j = links), from its positions at both ends,
/// widened to a neighbouring segment when the point is within 1e-6 link_length (plus 1e-9 of
/// its segment) of the node between them: rounding of the arc arithmetic, and the node
/// conventions of positions() (a point within 1e-9 of a segment's end counts on the next one)
/// and of the left tangent (within 1e-9 L after a node, the segment arriving there). `base_arc`
/// is the base's arc at x0.
struct StretchCover {
  std::vector<int> first, last;
  double base_arc = 0;
};

/// Fills `c` for tip arcs [x0, x1] (from path[0], clamped to the tip's travel). False where the
/// backbone is undefined at x0 (a point before path[0]), or x0 > x1 or either is not finite.
/// Its two backbones are sample_backbone()'s (shared inside a BackboneSampleScope).
template <int Dim>
bool stretch_cover(const FollowTheLeader<double, Dim>& m, double x0, double x1, StretchCover& c) {
  if (!(x0 <= x1) || !std::isfinite(x0) || !std::isfinite(x1)) return false;
  const double s0 = std::clamp(x0 - m.start_arc(), 0.0, m.length());
  const double s1 = std::clamp(x1 - m.start_arc(), 0.0, m.length());
  thread_local BackboneSample<Dim> p0, p1;
  if (!sample_backbone(m, s0, p0) || !sample_backbone(m, s1, p1)) return false;
  const int n = m.links() + 1;
  const double widen = 1e-6 * m.link_length();
  c.first.resize(size_t(n));
  c.last.resize(size_t(n));
  for (int j = 0; j < n; ++j) {
    const size_t e = size_t(j);
    const int b_seg = p1.seg[e];
    const double len_b = m.node_arc(b_seg + 1) - m.node_arc(b_seg);
    c.first[e] = std::min(p0.seg[e], m.segment_at_hint(p0.arc[e] - widen, p0.seg[e]));
    c.last[e] = std::max(b_seg, m.segment_at_hint(p1.arc[e] + widen + 1e-9 * len_b, b_seg));
  }
  c.base_arc = p0.arc[0];
  return true;
}

/// The smallest cosine between any two of the unit directions of segments i0 .. i1 and the
/// unit vectors `extra`: the cosine of their spread. 1 for a single direction.
template <int Dim>
double spread_cos(const FollowTheLeader<double, Dim>& m, int i0, int i1,
                  const std::vector<typename FollowTheLeader<double, Dim>::Point>& extra = {}) {
  using P = typename FollowTheLeader<double, Dim>::Point;
  double c = 1.0;
  for (int a = i0; a <= i1; ++a) {
    const P da = m.direction(a);
    for (int b = a + 1; b <= i1; ++b) c = std::min(c, da.dot(m.direction(b)));
    for (const P& e : extra) c = std::min(c, da.dot(e));
  }
  for (size_t a = 0; a < extra.size(); ++a)
    for (size_t b = a + 1; b < extra.size(); ++b) c = std::min(c, extra[a].dot(extra[b]));
  return c;
}

// Angles between unit vectors are handled as chord distances |a - b| = 2 sin(angle / 2): a
// metric (the triangle inequality holds), monotone in the angle, exact to rounding and free of
// trigonometry; cos(angle) = 1 - |a - b|^2 / 2.

/// The spread of the unit directions of segments i0 .. i1 as a chord distance: their largest
/// |d_a - d_b|, or +inf above sqrt(2) (90 degrees: a cone no cap of that radius holds). A link
/// both of whose ends stay on those segments keeps its direction within that cone, so its
/// direction moves by at most the spread.
/// Inside a BackboneSampleScope of `m` a range's value is computed once (the joint and
/// speed-gain bounds ask for the same ranges).
template <int Dim>
double spread_chord(const FollowTheLeader<double, Dim>& m, int i0, int i1) {
  BackboneSampleStore<Dim>& st = backbone_sample_store<Dim>();
  const bool shared = st.motion == &m;
  if (shared)
    for (const auto& e : st.spreads)
      if (e.i0 == i0 && e.i1 == i1) return e.value;
  double worst = 0;
  for (int a = i0; a <= i1; ++a)
    for (int b = a + 1; b <= i1; ++b) worst = std::max(worst, (m.direction(a) - m.direction(b)).squaredNorm());
  const double v = worst <= 2.0 ? std::sqrt(worst) : std::numeric_limits<double>::infinity();
  if (shared && int(st.spreads.size()) < BackboneSampleStore<Dim>::kMaxSpreads) st.spreads.push_back({i0, i1, v});
  return v;
}

/// How far the unit direction of a link can move, summed over the two parts of an interval at
/// any split, while its ends move by `moved` in all along the path: the chord C moves by at most
/// `moved` and its length by at most the spacing tolerance's (chords are between
/// `shortest` and `longest`), so |C/|C| - C'/|C'|| <= (|C - C'| + ||C| - |C'||) / |C| on each
/// part.
inline double link_shift(double moved, double shortest, double longest) {
  return (moved + 2 * (longest - shortest)) / shortest;
}

/// The largest of interval bounds over tip arcs [s0, s1] (in [0, length()]): the stretch is cut
/// into `pieces` equal intervals between backbone samples, each bounded by `interval(a, b)` (the
/// samples at its ends); an interval whose bound is not below `below` is halved, up to
/// `max_samples` samples in all. Returns the largest bound when every interval ends below
/// `below`, else +inf (also where the backbone is undefined at a sample, or an interval's bound
/// is NaN: no halving can help).
template <int Dim, class IntervalBound>
double certify_stretch(const FollowTheLeader<double, Dim>& m, double s0, double s1, int pieces, double below,
                       int max_samples, IntervalBound&& interval) {
  constexpr double none = std::numeric_limits<double>::infinity();
  thread_local std::vector<BackboneSample<Dim>> pool;
  thread_local std::vector<std::pair<int, int>> todo;
  int used = 0;
  auto add = [&](double s) {
    if (used == int(pool.size())) pool.emplace_back();
    return sample_backbone(m, s, pool[size_t(used)]) ? used++ : -1;
  };
  pieces = std::max(pieces, 1);
  todo.clear();
  int prev = add(s0);
  if (prev < 0) return none;
  for (int i = 1; i <= pieces; ++i) {
    const int cur = add(i == pieces ? s1 : s0 + (s1 - s0) * i / pieces);
    if (cur < 0) return none;
    todo.emplace_back(prev, cur);
    prev = cur;
  }
  std::reverse(todo.begin(), todo.end());  // first interval on top
  double worst = 0;
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    const double v = interval(pool[size_t(a)], pool[size_t(b)]);
    if (v != v) return none;
    if (v < below) {
      worst = std::max(worst, v);
      continue;
    }
    if (used >= max_samples) return none;
    const int mid = add(0.5 * (pool[size_t(a)].s + pool[size_t(b)].s));
    if (mid < 0) return none;
    todo.emplace_back(mid, b);
    todo.emplace_back(a, mid);
  }
  return worst;
}

}  // namespace hrmplan::detail
