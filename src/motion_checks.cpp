// The DSE planner's joint-angle and self-overlap checks on the follow-the-leader motion
// (planning/detail/motion_checks.hpp).
#include "hrmplan/planning/detail/motion_checks.hpp"

#include "hrmplan/geometry/distance2d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hrmplan::detail {

namespace {

using V2 = Eigen::Vector2d;

/// The trailing end T of the link leading at x and the trailing end U of the link behind it;
/// false when U would lie before path[0].
bool trailing_points(const FollowTheLeaderd& m, double x, V2& P, V2& T, V2& U) {
  try {
    const double t = m.chord_behind(x);
    const double u = m.chord_behind(t);
    P = m.point_at(x);
    T = m.point_at(t);
    U = m.point_at(u);
    return true;
  } catch (const InvalidArgument&) {
    return false;
  }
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

double max_trailing_joint(const FollowTheLeaderd& m, double x0, double x1, int samples, double refine_above) {
  samples = std::max(samples, 2);
  double best = 2.0, best_x = x0;
  const double dx = (x1 - x0) / (samples - 1);
  for (int i = 0; i < samples; ++i) {
    const double x = i == samples - 1 ? x1 : x0 + i * dx;
    const double c = trailing_joint_cos(m, x);
    if (c < best) {
      best = c;
      best_x = x;
    }
  }
  if (best > 1.5) return 0.0;  // no joint defined on the stretch
  if (dx > 0 && std::acos(std::clamp(best, -1.0, 1.0)) >= refine_above) {
    // Golden-section search for the minimum cosine in the two sample intervals around the best.
    double a = std::max(x0, best_x - dx), b = std::min(x1, best_x + dx);
    const double g = 0.6180339887498949;
    auto f = [&](double x) { return trailing_joint_cos(m, x); };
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
    best = std::min({best, fc, fd});
  }
  return std::acos(std::clamp(best, -1.0, 1.0));
}

namespace {

/// Smallest distance minus 2 half_width between non-neighbour links of backbone points bb. When
/// `pairs` is given it receives, for every non-neighbour pair (a, b > a + 1) in order, a lower
/// bound of that pair's value (exact, or from the links' midpoints where the pair was skipped).
double pair_clearance(const std::vector<V2>& bb, double link_length, double half_width,
                      std::vector<double>* pairs = nullptr) {
  const int links = int(bb.size()) - 1;
  double best = std::numeric_limits<double>::infinity();
  if (pairs) pairs->clear();
  const double reach = link_length + 2 * half_width;  // two links farther apart than this cannot meet
  for (int a = 0; a < links; ++a) {
    const V2 ma = 0.5 * (bb[size_t(a)] + bb[size_t(a) + 1]);
    for (int b = a + 2; b < links; ++b) {
      const V2 mb = 0.5 * (bb[size_t(b)] + bb[size_t(b) + 1]);
      const double far = (ma - mb).norm() - reach;  // a lower bound of the pair's value
      if (far >= best) {
        if (pairs) pairs->push_back(far);
        continue;
      }
      const double d = segment_segment<double>(bb[size_t(a)], bb[size_t(a) + 1], bb[size_t(b)], bb[size_t(b) + 1]).distance -
                       2 * half_width;
      if (pairs) pairs->push_back(d);
      best = std::min(best, d);
    }
  }
  return best;
}

/// A tip position's backbone arcs and self clearance (NaN clearance when undefined there).
struct SelfSample {
  double x = 0, value = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd arcs;
  std::vector<double> pairs;  // per-pair lower bounds (pair_clearance order)
};

SelfSample self_sample(const FollowTheLeaderd& m, double x, double half_width) {
  SelfSample out;
  out.x = x;
  try {
    out.arcs = m.backbone_arcs(x);
  } catch (const InvalidArgument&) {
    return out;
  }
  std::vector<V2> bb(size_t(out.arcs.size()));
  for (Eigen::Index k = 0; k < out.arcs.size(); ++k) bb[size_t(k)] = m.point_at(out.arcs[k]);
  out.value = pair_clearance(bb, m.link_length(), half_width, &out.pairs);
  return out;
}

}  // namespace

double self_clearance(const FollowTheLeaderd& m, double x, double half_width) {
  const int links = m.links();
  // backbone() walks back segment by segment from the tip: no arc lookups per point.
  const double s = std::clamp(x - m.start_arc(), 0.0, m.length());
  FollowTheLeaderd::Points pts;
  try {
    pts = m.backbone(s);
  } catch (const InvalidArgument&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::vector<V2> bb(size_t(links) + 1);
  for (int k = 0; k <= links; ++k) bb[size_t(k)] = pts.row(k).transpose();
  return pair_clearance(bb, m.link_length(), half_width);
}

double certified_self_clearance(const FollowTheLeaderd& m, double x0, double x1, double half_width, double threshold,
                                int samples, int max_depth) {
  samples = std::max(samples, 1);
  double best = std::numeric_limits<double>::infinity();
  std::vector<SelfSample> pts;
  pts.reserve(size_t(samples) + 1);
  for (int k = 0; k <= samples; ++k) {
    pts.push_back(self_sample(m, x0 + (x1 - x0) * k / samples, half_width));
    const double v = pts.back().value;
    if (v == v) {
      if (v <= threshold) return v;
      best = std::min(best, v);
    }
  }
  if (!(best < std::numeric_limits<double>::infinity())) return best;  // no pairs, or nothing defined
  // Depth-first over the intervals: prove each, or halve it.
  struct Interval {
    SelfSample a, b;
    int depth;
  };
  std::vector<Interval> todo;
  for (int k = samples; k > 0; --k) todo.push_back({pts[size_t(k) - 1], pts[size_t(k)], 0});
  while (!todo.empty()) {
    Interval iv = std::move(todo.back());
    todo.pop_back();
    if (!(iv.a.value == iv.a.value) || !(iv.b.value == iv.b.value)) continue;  // undefined at an end
    // Per pair: the larger end value minus how far each of its two links can move (the larger
    // arc change of a link's two end points).
    const Eigen::Index links = iv.a.arcs.size() - 1;
    Eigen::VectorXd moved(links);
    for (Eigen::Index k = 0; k < links; ++k)
      moved[k] = std::max(std::abs(iv.b.arcs[k] - iv.a.arcs[k]), std::abs(iv.b.arcs[k + 1] - iv.a.arcs[k + 1]));
    double bound = std::numeric_limits<double>::infinity();
    size_t p = 0;
    for (Eigen::Index a = 0; a < links; ++a)
      for (Eigen::Index b = a + 2; b < links; ++b, ++p)
        bound = std::min(bound, std::max(iv.a.pairs[p], iv.b.pairs[p]) - moved[a] - moved[b]);
    if (bound > threshold) continue;
    if (iv.depth >= max_depth) return bound;
    SelfSample mid = self_sample(m, 0.5 * (iv.a.x + iv.b.x), half_width);
    if (mid.value == mid.value) {
      if (mid.value <= threshold) return mid.value;
      best = std::min(best, mid.value);
    }
    todo.push_back({mid, std::move(iv.b), iv.depth + 1});
    todo.push_back({std::move(iv.a), std::move(mid), iv.depth + 1});
  }
  return best;
}

}  // namespace hrmplan::detail
