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
  double best = std::numeric_limits<double>::infinity();
  const double reach = m.link_length() + 2 * half_width;  // two links farther apart than this cannot meet
  for (int a = 0; a < links; ++a) {
    const V2 ma = 0.5 * (bb[size_t(a)] + bb[size_t(a) + 1]);
    for (int b = a + 2; b < links; ++b) {
      const V2 mb = 0.5 * (bb[size_t(b)] + bb[size_t(b) + 1]);
      if ((ma - mb).norm() - reach >= best) continue;
      const double d = segment_segment<double>(bb[size_t(a)], bb[size_t(a) + 1], bb[size_t(b)], bb[size_t(b) + 1]).distance -
                       2 * half_width;
      best = std::min(best, d);
    }
  }
  return best;
}

}  // namespace hrmplan::detail
