// The DSE planner's joint-angle and self-overlap checks on the follow-the-leader motion
// (planning/detail/motion_checks.hpp).
#include "hrmplan/planning/detail/motion_checks.hpp"

#include "hrmplan/planning/detail/stretch_cover.hpp"

#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/geometry/distance3d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hrmplan::detail {

namespace {

using V2 = Eigen::Vector2d;

/// The trailing end T of the link leading at x and the trailing end U of the link behind it;
/// false when U would lie before path[0]. chord_behind_point gives each point with its arc (no
/// second search over the nodes, no exception on the undefined stretch).
bool trailing_points(const FollowTheLeaderd& m, double x, V2& P, V2& T, V2& U) {
  double t = 0, u = 0;
  if (!m.chord_behind_point(x, t, T) || !m.chord_behind_point(t, u, U)) return false;
  P = m.point_at(x);
  return true;
}

/// Cosine of the trailing joint at x (both links have length L): the joint's |angle| grows as
/// it falls, so maximising |angle| is minimising this (no atan2 in the search). 2 when undefined.
double trailing_joint_cos(const FollowTheLeaderd& m, double x) {
  V2 P, T, U;
  if (!trailing_points(m, x, P, T, U)) return 2.0;
  const double L = m.link_length();
  return (T - U).dot(P - T) / (L * L);
}

}  // namespace

double trailing_joint(const FollowTheLeaderd& m, double x) {
  V2 P, T, U;
  if (!trailing_points(m, x, P, T, U)) return std::numeric_limits<double>::quiet_NaN();
  return relative_angle<double>(T - U, P - T);
}

namespace {

/// Smallest cosine over every joint of the backbone with the tip at arc x (all links have length
/// L): the most bent joint. 2 when the backbone is undefined there.
double min_joint_cos(const FollowTheLeaderd& m, double x) {
  const double L2 = m.link_length() * m.link_length();
  FollowTheLeaderd::Points bb;
  try {
    bb = m.backbone(x - m.start_arc());
  } catch (const InvalidArgument&) {
    return 2.0;
  }
  double best = 2.0;
  for (Eigen::Index k = 1; k + 1 < bb.rows(); ++k)
    best = std::min(best, (bb.row(k) - bb.row(k - 1)).dot(bb.row(k + 1) - bb.row(k)) / L2);
  return best;
}

/// Minimum of f over the two sample intervals around best_x (golden section, 24 steps).
template <class F>
double refine_min(F&& f, double x0, double x1, double dx, double best_x, double best) {
  double a = std::max(x0, best_x - dx), b = std::min(x1, best_x + dx);
  const double g = 0.6180339887498949;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 24; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return std::min({best, fc, fd});
}

/// The largest angle over tip arcs [x0, x1] from `cos_at(x)` (the cosine of the most bent joint
/// there, 2 when undefined): `samples` uniform samples, then, when the largest sampled angle is
/// at least `refine_above`, the golden-section refinement around it. 0 when nothing is defined.
template <class CosAt>
double max_joint_angle(CosAt&& cos_at, double x0, double x1, int samples, double refine_above) {
  samples = std::max(samples, 2);
  double best = 2.0, best_x = x0;
  const double dx = (x1 - x0) / (samples - 1);
  for (int i = 0; i < samples; ++i) {
    const double x = i == samples - 1 ? x1 : x0 + i * dx;
    const double c = cos_at(x);
    if (c < best) {
      best = c;
      best_x = x;
    }
  }
  if (best > 1.5) return 0.0;  // no joint defined on the stretch
  if (dx > 0 && std::acos(std::clamp(best, -1.0, 1.0)) >= refine_above)
    best = refine_min(cos_at, x0, x1, dx, best_x, best);
  return std::acos(std::clamp(best, -1.0, 1.0));
}

}  // namespace

double max_backbone_joint(const FollowTheLeaderd& m, double x0, double x1, int samples, double refine_above) {
  return max_joint_angle([&](double x) { return min_joint_cos(m, x); }, x0, x1, samples, refine_above);
}

double max_trailing_joint(const FollowTheLeaderd& m, double x0, double x1, int samples, double refine_above) {
  return max_joint_angle([&](double x) { return trailing_joint_cos(m, x); }, x0, x1, samples, refine_above);
}

namespace {

/// Smallest distance minus 2 half_width between non-neighbour links of backbone points bb. When
/// `pairs` is given it receives, for every non-neighbour pair (a, b > a + 1) in order, a lower
/// bound of that pair's value (exact, or from the links' midpoints where the pair was skipped).
inline double link_link_distance(const V2& a0, const V2& a1, const V2& b0, const V2& b1) {
  return segment_segment<double>(a0, a1, b0, b1).distance;
}
inline double link_link_distance(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                                 const Eigen::Vector3d& b1) {
  return segment_segment3<double>(a0, a1, b0, b1).distance;
}

template <class V>
double pair_clearance(const V* bb, int links, double link_length, double half_width, double* pairs = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  const double reach = link_length + 2 * half_width;  // two links farther apart than this cannot meet
  size_t p = 0;
  for (int a = 0; a < links; ++a) {
    const V ma = 0.5 * (bb[size_t(a)] + bb[size_t(a) + 1]);
    for (int b = a + 2; b < links; ++b) {
      const V mb = 0.5 * (bb[size_t(b)] + bb[size_t(b) + 1]);
      const double far = (ma - mb).norm() - reach;  // a lower bound of the pair's value
      if (far >= best) {
        if (pairs) pairs[p++] = far;
        continue;
      }
      const double d = link_link_distance(bb[size_t(a)], bb[size_t(a) + 1], bb[size_t(b)], bb[size_t(b) + 1]) -
                       2 * half_width;
      if (pairs) pairs[p++] = d;
      best = std::min(best, d);
    }
  }
  return best;
}

/// The samples of one certified_self_clearance() call in flat arrays (sample k: arcs at
/// k (links+1), pair bounds at k pairs), reused between calls of a thread so that a sample
/// allocates nothing once the arrays have grown.
template <int Dim>
struct SelfSamples {
  using Motion = FollowTheLeader<double, Dim>;
  using V = typename Motion::Point;
  int links = 0;
  size_t pairs = 0;
  std::vector<double> x, value, arcs, bounds;
  std::vector<V> bb;  // scratch backbone points

  void reset(int n_links) {
    links = n_links;
    pairs = n_links >= 3 ? size_t(n_links - 1) * size_t(n_links - 2) / 2 : 0;
    x.clear();
    value.clear();
    arcs.clear();
    bounds.clear();
    bb.resize(size_t(n_links) + 1);
  }
  const double* arcs_of(size_t k) const { return arcs.data() + k * size_t(links + 1); }
  const double* bounds_of(size_t k) const { return bounds.data() + k * pairs; }

  /// Adds the sample at tip arc t: its backbone arcs (bitwise FollowTheLeader::backbone_arcs)
  /// and self clearance (NaN when undefined there); returns its index.
  size_t add(const Motion& m, double t, double half_width) {
    const size_t k = x.size();
    x.push_back(t);
    value.push_back(std::numeric_limits<double>::quiet_NaN());
    arcs.resize(arcs.size() + size_t(links) + 1);
    bounds.resize(bounds.size() + pairs);
    double* a = arcs.data() + k * size_t(links + 1);
    a[links] = t;
    if (!std::isfinite(t)) return k;  // backbone_arcs throws there
    bb[size_t(links)] = m.point_at(t);
    for (int j = links - 1; j >= 0; --j)
      if (!m.chord_behind_point(a[j + 1], a[j], bb[size_t(j)])) return k;
    value[k] = pair_clearance(bb.data(), links, m.link_length(), half_width, bounds.data() + k * pairs);
    return k;
  }
};

}  // namespace

namespace {

template <int Dim>
double self_clearance_impl(const FollowTheLeader<double, Dim>& m, double x, double half_width) {
  using Motion = FollowTheLeader<double, Dim>;
  const int links = m.links();
  // backbone() walks back segment by segment from the tip: no arc lookups per point.
  const double s = std::clamp(x - m.start_arc(), 0.0, m.length());
  typename Motion::Points pts;
  try {
    pts = m.backbone(s);
  } catch (const InvalidArgument&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::vector<typename Motion::Point> bb(size_t(links) + 1);
  for (int k = 0; k <= links; ++k) bb[size_t(k)] = pts.row(k).transpose();
  return pair_clearance(bb.data(), links, m.link_length(), half_width);
}

template <int Dim>
double certified_self_clearance_impl(const FollowTheLeader<double, Dim>& m, double x0, double x1, double half_width,
                                     double threshold, int samples, int max_depth) {
  samples = std::max(samples, 1);
  double best = std::numeric_limits<double>::infinity();
  thread_local SelfSamples<Dim> pts;
  pts.reset(m.links());
  for (int k = 0; k <= samples; ++k) {
    const size_t idx = pts.add(m, x0 + (x1 - x0) * k / samples, half_width);
    const double v = pts.value[idx];
    if (v == v) {
      if (v <= threshold) return v;
      best = std::min(best, v);
    }
  }
  if (!(best < std::numeric_limits<double>::infinity())) return best;  // no pairs, or nothing defined
  // Depth-first over the intervals (sample indices): prove each, or halve it.
  struct Interval {
    size_t a, b;
    int depth;
  };
  thread_local std::vector<Interval> todo;
  thread_local std::vector<double> moved;
  todo.clear();
  for (int k = samples; k > 0; --k) todo.push_back({size_t(k) - 1, size_t(k), 0});
  const int links = pts.links;
  moved.resize(size_t(std::max(links, 0)));
  while (!todo.empty()) {
    const Interval iv = todo.back();
    todo.pop_back();
    if (!(pts.value[iv.a] == pts.value[iv.a]) || !(pts.value[iv.b] == pts.value[iv.b])) continue;  // undefined at an end
    // Per pair: the larger end value minus how far each of its two links can move (the larger
    // arc change of a link's two end points).
    const double* aa = pts.arcs_of(iv.a);
    const double* ab = pts.arcs_of(iv.b);
    for (int k = 0; k < links; ++k)
      moved[size_t(k)] = std::max(std::abs(ab[k] - aa[k]), std::abs(ab[k + 1] - aa[k + 1]));
    const double* pa = pts.bounds_of(iv.a);
    const double* pb = pts.bounds_of(iv.b);
    double bound = std::numeric_limits<double>::infinity();
    size_t p = 0;
    for (int a = 0; a < links; ++a)
      for (int b = a + 2; b < links; ++b, ++p)
        bound = std::min(bound, std::max(pa[p], pb[p]) - moved[size_t(a)] - moved[size_t(b)]);
    if (bound > threshold) continue;
    if (iv.depth >= max_depth) return bound;
    const size_t mid = pts.add(m, 0.5 * (pts.x[iv.a] + pts.x[iv.b]), half_width);
    const double mv = pts.value[mid];
    if (mv == mv) {
      if (mv <= threshold) return mv;
      best = std::min(best, mv);
    }
    todo.push_back({mid, iv.b, iv.depth + 1});
    todo.push_back({iv.a, mid, iv.depth + 1});
  }
  return best;
}

/// Unit tangent at arc a approached from below: a point within 1e-9 L after a node (or on it)
/// takes the segment that arrives there.
template <int Dim>
typename FollowTheLeader<double, Dim>::Point left_tangent(const FollowTheLeader<double, Dim>& m, double a) {
  int seg = m.segment_at(a);
  if (seg > 0 && a - m.node_arc(seg) <= 1e-9 * m.link_length()) --seg;
  return m.direction(seg);
}

template <int Dim>
double speed_gain_impl(const FollowTheLeader<double, Dim>& m, double x, int* point) {
  using V = typename FollowTheLeader<double, Dim>::Point;
  const int links = m.links();
  double a_next = x;
  V p_next = m.point_at(x);
  V t_next = left_tangent(m, x);
  double gain = 1.0, best = 1.0;
  int best_j = links;
  for (int j = links - 1; j >= 0; --j) {
    double a = 0;
    V p;
    if (!m.chord_behind_point(a_next, a, p)) return std::numeric_limits<double>::quiet_NaN();
    const V t = left_tangent(m, a);
    const V c = p_next - p;
    const double den = c.dot(t), num = c.dot(t_next);
    if (!(den > 0)) {
      gain = std::numeric_limits<double>::infinity();
    } else {
      gain *= std::max(num, 0.0) / den;
    }
    if (gain > best) {
      best = gain;
      best_j = j;
    }
    a_next = a;
    p_next = p;
    t_next = t;
  }
  if (point) *point = best_j;
  return best;
}

template <int Dim>
double max_speed_gain_impl(const FollowTheLeader<double, Dim>& m, double x0, double x1, int samples, double* at_x,
                           int* at_point) {
  samples = std::max(samples, 2);
  double best = 1.0, best_x = x1;
  int best_j = m.links();
  auto consider = [&](double x) {
    int j = 0;
    const double g = speed_gain_impl(m, x, &j);
    if (g > best) {  // NaN never wins
      best = g;
      best_x = x;
      best_j = j;
    }
  };
  for (int i = 0; i < samples; ++i) consider(i == samples - 1 ? x1 : x0 + (x1 - x0) * i / (samples - 1));
  // Node arrivals: a point is on node k when the tip is `links - j` chords ahead of it. Arc gaps
  // between neighbouring points are between L and L sqrt(2) (deflections <= 90 degrees).
  const double L = m.link_length();
  const double reach = m.links() * L * 1.5;
  const int k0 = std::max(1, m.segment_at(std::max(0.0, x0 - reach)));
  const int k1 = std::min(m.nodes() - 2, m.segment_at(x1));
  for (int k = k0; k <= k1; ++k) {
    double a = m.node_arc(k);
    for (int j = 0; j < m.links() && a <= x1 && std::isfinite(a); ++j) {
      a = m.chord_ahead(a);
      if (a >= x0 && a <= x1) consider(a);
    }
  }
  if (at_x) *at_x = best_x;
  if (at_point) *at_point = best_j;
  return best;
}

template <int Dim>
double self_clearance_bound_impl(const FollowTheLeader<double, Dim>& m, double x0, double x1, double half_width) {
  using P = typename FollowTheLeader<double, Dim>::Point;
  const int links = m.links();
  if (links < 3) return std::numeric_limits<double>::infinity();
  StretchCover c;
  if (!stretch_cover(m, x0, x1, c)) return -std::numeric_limits<double>::infinity();
  // Chords are a link long except where the spacing tolerance lets a node be taken (each at
  // most 1e-6 L shorter; before path[0] up to (links + 1) 1e-6 L).
  const double chord = m.link_length() * (1 - 2e-6 * (links + 1));
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a + 2 < links; ++a)
    for (int b = a + 2; b < links; ++b) {
      const int i0 = c.first[size_t(a)], i1 = c.last[size_t(b) + 1];
      P w = P::Zero();
      for (int i = i0; i <= i1; ++i) w += m.direction(i);
      if (!(w.norm() > 0)) return -std::numeric_limits<double>::infinity();
      w.normalize();
      double cw = 1.0;
      for (int i = i0; i <= i1; ++i) cw = std::min(cw, w.dot(m.direction(i)));
      if (!(cw > 0)) return -std::numeric_limits<double>::infinity();
      best = std::min(best, cw * (b - a - 1) * chord - 2 * half_width);
    }
  return best;
}

template <int Dim>
double speed_gain_bound_impl(const FollowTheLeader<double, Dim>& m, double x0, double x1, double below) {
  using P = typename FollowTheLeader<double, Dim>::Point;
  constexpr double none = std::numeric_limits<double>::infinity();
  if (!(x0 <= x1) || !std::isfinite(x0) || !std::isfinite(x1)) return none;
  const int links = m.links();
  const double L = m.link_length();
  // Links are between `shortest` and `longest` (the spacing tolerance; before path[0] up to
  // (links + 1) 1e-6 L short); `slack` covers the rounding of the arcs, `widen` the left
  // tangent's node rule. Angles as chord distances of unit vectors (detail/stretch_cover.hpp).
  const double shortest = L * (1 - 2e-6 * (links + 1)), longest = L * (1 + 2e-6);
  const double slack = 1e-9 * L, widen = 1e-6 * L;
  const auto interval = [&](const BackboneSample<Dim>& a, const BackboneSample<Dim>& b) {
    double g = 1.0;
    for (int j = 0; j < links; ++j) {
      const size_t e = size_t(j);
      // How far link j's direction moves: the tent of its ends' motion, or the spread of the
      // segments they stay on (from either sample); the smaller wins.
      const double shift = link_shift(b.arc[e] - a.arc[e] + b.arc[e + 1] - a.arc[e + 1] + 2 * slack, shortest, longest);
      const double spread = spread_chord(m, m.segment_at_hint(a.arc[e] - widen, a.seg[e]),
                                       m.segment_at_hint(b.arc[e + 1] + widen, b.seg[e + 1]));
      double d = 0;  // bound of |u_j - t_j|, t_j the tangent at the trailing end
      const int i1 = m.segment_at_hint(b.arc[e] + widen, b.seg[e]);
      for (int i = m.segment_at_hint(a.arc[e] - widen, a.seg[e]); i <= i1; ++i) {
        const P t = m.direction(i);
        const double ta = (t - a.u[e]).norm(), tb = (t - b.u[e]).norm();
        d = std::max(d, std::min(0.5 * (ta + tb + shift), std::min(ta, tb) + spread));
      }
      const double cs = 1 - 0.5 * d * d;  // cos of the angle between the chord and t_j, at least
      if (!(cs > 0)) return none;
      g /= cs;
    }
    return g;
  };
  const double s0 = std::clamp(x0 - m.start_arc(), 0.0, m.length());
  const double s1 = std::clamp(x1 - m.start_arc(), 0.0, m.length());
  return certify_stretch(m, s0, s1, int(std::ceil(2 * (s1 - s0) / L)), below, 24, interval);
}

}  // namespace

double self_clearance(const FollowTheLeaderd& m, double x, double half_width) { return self_clearance_impl(m, x, half_width); }
double self_clearance(const FollowTheLeader3d& m, double x, double half_width) { return self_clearance_impl(m, x, half_width); }

double certified_self_clearance(const FollowTheLeaderd& m, double x0, double x1, double half_width, double threshold,
                                int samples, int max_depth) {
  return certified_self_clearance_impl(m, x0, x1, half_width, threshold, samples, max_depth);
}
double certified_self_clearance(const FollowTheLeader3d& m, double x0, double x1, double half_width, double threshold,
                                int samples, int max_depth) {
  return certified_self_clearance_impl(m, x0, x1, half_width, threshold, samples, max_depth);
}

double speed_gain(const FollowTheLeaderd& m, double x, int* point) { return speed_gain_impl(m, x, point); }
double speed_gain(const FollowTheLeader3d& m, double x, int* point) { return speed_gain_impl(m, x, point); }

double max_speed_gain(const FollowTheLeaderd& m, double x0, double x1, int samples, double* at_x, int* at_point) {
  return max_speed_gain_impl(m, x0, x1, samples, at_x, at_point);
}
double max_speed_gain(const FollowTheLeader3d& m, double x0, double x1, int samples, double* at_x, int* at_point) {
  return max_speed_gain_impl(m, x0, x1, samples, at_x, at_point);
}

double self_clearance_bound(const FollowTheLeaderd& m, double x0, double x1, double half_width) {
  return self_clearance_bound_impl(m, x0, x1, half_width);
}
double self_clearance_bound(const FollowTheLeader3d& m, double x0, double x1, double half_width) {
  return self_clearance_bound_impl(m, x0, x1, half_width);
}

double speed_gain_bound(const FollowTheLeaderd& m, double x0, double x1, double below) {
  return speed_gain_bound_impl(m, x0, x1, below);
}
double speed_gain_bound(const FollowTheLeader3d& m, double x0, double x1, double below) {
  return speed_gain_bound_impl(m, x0, x1, below);
}

}  // namespace hrmplan::detail
