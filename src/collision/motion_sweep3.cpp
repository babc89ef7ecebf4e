// The swept set of a 3-D follow-the-leader motion and its scene clearance (motion_sweep3.hpp).
#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/core/error.hpp"

#include "detail/collision3.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace hrmplan {

using detail::raise;

namespace {

using V = Eigen::Vector3d;
using Interval = std::pair<double, double>;
constexpr double kStraight = 1e-12;  // rad, as CornerVolume3
constexpr double kSnap = 1e-9;       // t this close to 0 or 1 is taken as the corner's end

std::vector<Interval> merge(std::vector<Interval> v, double tol) {
  std::sort(v.begin(), v.end());
  std::vector<Interval> out;
  for (const Interval& i : v) {
    if (!out.empty() && i.first <= out.back().second + tol)
      out.back().second = std::max(out.back().second, i.second);
    else
      out.push_back(i);
  }
  return out;
}

double angle_between(const V& a, const V& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// A frame whose x axis is the unit vector `x` (the normal is any perpendicular).
CornerFrame3 frame_along(const V& origin, const V& x) {
  CornerFrame3 f;
  f.origin = origin;
  f.x = x;
  const V t = std::abs(x.x()) < 0.9 ? V::UnitX() : V::UnitY();
  f.normal = x.cross(t).normalized();
  f.y = f.normal.cross(x).normalized();
  return f;
}

// 2-D convex hull (counter-clockwise, no repeats) of a few points.
std::vector<Eigen::Vector2d> hull2(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const auto& o, const auto& a, const auto& b) { return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x(); };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

}  // namespace

struct MotionSweep3::Impl {
  double L = 1, d = 0, error = 0, guard = 0;
  SweptVolumeOptions opt;
  MotionSweep3Stats stats;
  std::vector<CornerVolume3> corners;               // own the corner and lobe pieces
  std::vector<std::unique_ptr<detail::Body3>> own;  // segments and hulls
  std::vector<const detail::Body3*> pieces;
  std::vector<Sweep3PieceKind> kinds;
  std::vector<int> nodes;

  void add(std::unique_ptr<detail::Body3> b, Sweep3PieceKind k) {
    error = std::max(error, b->error());
    pieces.push_back(b.get());
    kinds.push_back(k);
    nodes.push_back(-1);
    own.push_back(std::move(b));
  }
  void add_segment(const V& a, const V& b) {
    const V e = b - a;
    const double n = e.norm();
    detail::PlanarCover c;
    c.L = L;
    c.polygon.resize(2, 2);
    c.polygon << 0, 0, n, 0;
    const V x = n > 0 ? V(e / n) : V::UnitX();
    add(std::make_unique<detail::PlanarBody3>(frame_along(a, x), std::move(c), false, L, d, 0.0, opt), Sweep3PieceKind::Segment);
    ++stats.segments;
  }
  void add_corner(CornerVolume3 c, int node) {
    corners.push_back(std::move(c));
    const CornerVolume3& cv = corners.back();
    error = std::max(error, cv.error_bound());
    for (const auto& part : cv.impl().parts) {
      pieces.push_back(part.get());
      kinds.push_back(cv.partial() ? Sweep3PieceKind::Lobe : Sweep3PieceKind::Corner);
      nodes.push_back(node);
    }
    ++(cv.partial() ? stats.partial_corners : stats.full_corners);
  }
  // The convex hull of a straddling stretch's four end positions; `move` is its excess.
  void add_hull(const std::array<V, 4>& p, double move) {
    ++stats.straddle_hulls;
    // The plane through the largest of the four triangles, and the height of the fourth point.
    double best_area = -1;
    int skip = 0;
    for (int k = 0; k < 4; ++k) {
      std::array<V, 3> t;
      int m = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k) t[size_t(m++)] = p[size_t(j)];
      const double a = (t[1] - t[0]).cross(t[2] - t[0]).norm();
      if (a > best_area) {
        best_area = a;
        skip = k;
      }
    }
    std::array<V, 3> t;
    int m = 0;
    for (int j = 0; j < 4; ++j)
      if (j != skip) t[size_t(m++)] = p[size_t(j)];
    const V nrm = (t[1] - t[0]).cross(t[2] - t[0]);
    const double h = best_area > 0 ? std::abs(nrm.dot(p[size_t(skip)] - t[0])) / best_area : 0;
    if (h > 1e-9 * L) {
      add(std::make_unique<detail::TetraBody3>(p, L, d, move, opt), Sweep3PieceKind::Hull);
      return;
    }
    // Coplanar (or collinear) to 1e-9 L: the planar hull in that plane, its excess grown by the
    // height the projection dropped (the projection moves the fourth point by h).
    V x = (t[1] - t[0]);
    for (const V& q : p)
      if ((q - t[0]).norm() > x.norm()) x = q - t[0];
    if (!(x.norm() > 0)) {  // all four points coincide
      add_segment(p[0], p[0]);
      return;
    }
    x.normalize();
    CornerFrame3 f = frame_along(t[0], x);
    if (best_area > 1e-300 * L * L) {
      f.normal = nrm.normalized();
      f.y = f.normal.cross(x).normalized();
    }
    std::vector<Eigen::Vector2d> q2;
    for (const V& q : p) {
      const V l = f.to_local(q);
      q2.emplace_back(l.x(), l.y());
    }
    const std::vector<Eigen::Vector2d> hull = hull2(q2);
    if (hull.size() < 3) {
      // Collinear: the segment between the extreme points (exact up to h).
      double lo = 0, hi = 0;
      for (const auto& q : q2) {
        lo = std::min(lo, q.x());
        hi = std::max(hi, q.x());
      }
      detail::PlanarCover c;
      c.L = L;
      c.polygon.resize(2, 2);
      c.polygon << lo, 0, hi, 0;
      add(std::make_unique<detail::PlanarBody3>(f, std::move(c), false, L, d, move + h, opt), Sweep3PieceKind::Hull);
      --stats.straddle_hulls, ++stats.straddle_hulls;
      return;
    }
    detail::PlanarCover c;
    c.L = L;
    c.straight = false;
    c.polygon.resize(Eigen::Index(hull.size()), 2);
    for (size_t i = 0; i < hull.size(); ++i) c.polygon.row(Eigen::Index(i)) = hull[i].transpose();
    add(std::make_unique<detail::PlanarBody3>(f, std::move(c), false, L, d, move + h, opt), Sweep3PieceKind::Hull);
  }
};

MotionSweep3::MotionSweep3(const FollowTheLeader<double, 3>& m, double half_width, const SweptVolumeOptions& options,
                           double tip_from, double tip_to)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (!std::isfinite(half_width) || !(half_width >= 0)) raise("half_width = ", half_width, ": expected a finite length >= 0");
  if (!std::isfinite(options.tolerance)) raise("options.tolerance = ", options.tolerance, ": expected a finite value");
  if (!std::isfinite(options.gjk_tolerance) || !(options.gjk_tolerance > 0))
    raise("options.gjk_tolerance = ", options.gjk_tolerance, ": expected a finite value > 0");
  const double L = m.link_length();
  s.L = L;
  s.d = half_width;
  s.opt = options;
  if (!(s.opt.tolerance > 0)) s.opt.tolerance = 1e-4 * L;
  const double tolerance = s.opt.tolerance;
  s.guard = 1e-7 * L + 100 * s.opt.gjk_tolerance;
  const double a0 = std::isnan(tip_from) ? m.start_arc() : tip_from;
  const double a1 = std::isnan(tip_to) ? m.end_arc() : tip_to;
  const double slack = 1e-9 * L;
  if (!std::isfinite(a0) || !std::isfinite(a1) || a0 < m.start_arc() - slack || a1 > m.end_arc() + slack || a0 > a1)
    raise("tip range [", a0, ", ", a1, "]: expected start_arc ", m.start_arc(), " <= tip_from <= tip_to <= end_arc ",
          m.end_arc());
  if (!(a1 > a0)) {  // no travel: the swept set is the links at rest
    const Eigen::VectorXd arcs = m.backbone_arcs(a0);
    for (Eigen::Index k = 0; k + 1 < arcs.size(); ++k) s.add_segment(m.point_at(arcs[k]), m.point_at(arcs[k + 1]));
    return;
  }
  const int K = m.nodes();
  const auto node = [&m](int i) { return V(m.path().row(i).transpose()); };
  const auto seg_len = [&](int i) { return (node(i + 1) - node(i)).norm(); };
  std::map<int, std::vector<Interval>> corner_t;  // node -> t ranges
  std::map<int, std::vector<Interval>> straight;  // segment -> arc ranges
  double snapped = 0;                             // extra excess from snapping t ranges

  double x0 = a0, x1 = a1;  // leading-end interval of the current link
  for (int k = 1; k <= m.links(); ++k) {
    if (k > 1) {
      x0 = m.chord_behind(x0);
      x1 = m.chord_behind(x1);
    }
    // Break points: nodes passed by the leading end, and where the trailing end passes a node.
    std::vector<double> br{x0, x1};
    const double b0 = m.chord_behind(x0), b1 = m.chord_behind(x1);
    for (int n = 0; n < K; ++n) {
      const double A = m.node_arc(n);
      if (A > x0 && A < x1) br.push_back(A);
      if (A > b0 && A < b1) {
        const double f = m.chord_ahead(A);
        if (!std::isfinite(f) || !(std::abs(m.chord_behind(f) - A) <= 1e-7 * L))
          raise("motion jumps: the backbone point behind arc ", f, " skips path node ", n,
                " (a deflection above 90 degrees across a short segment?)");
        if (f > x0 && f < x1) br.push_back(f);
      }
    }
    std::sort(br.begin(), br.end());
    for (size_t q = 0; q + 1 < br.size(); ++q) {
      const double xa = br[q], xb = br[q + 1];
      if (!(xb - xa > 1e-12 * L)) continue;
      const double xm = 0.5 * (xa + xb);
      const int j = m.segment_at(xm);
      const int i = m.segment_at(m.chord_behind(xm));
      if (i == j) {
        straight[j].push_back({m.chord_behind(xa), xb});
      } else if (i == j - 1) {
        const double alpha = angle_between(node(j) - node(j - 1), node(j + 1) - node(j));
        auto t_of = [&](double x) {
          const double v = std::clamp(x - m.node_arc(j), 0.0, L);
          if (!(alpha > kStraight)) return v / L;
          return std::clamp(std::asin(std::min(1.0, v * std::sin(alpha) / L)) / alpha, 0.0, 1.0);
        };
        double ta = t_of(xa), tb = t_of(xb);
        // Snap to the corner's ends only where the full slide fits on the segments.
        if (ta < kSnap && ta > 0 && seg_len(j - 1) >= L * (1 - 1e-9)) {
          snapped = std::max(snapped, ta);
          ta = 0;
        }
        if (tb > 1 - kSnap && tb < 1 && seg_len(j) >= L * (1 - 1e-9)) {
          snapped = std::max(snapped, 1 - tb);
          tb = 1;
        }
        corner_t[j].push_back({ta, tb});
      } else {
        // Straddle: halve until both ends move at most `tolerance`; each stretch lies in the
        // hull of its four end positions.
        struct Item { double xa, xb; int depth; };
        std::vector<Item> stack{{xa, xb, 0}};
        while (!stack.empty()) {
          const Item it = stack.back();
          stack.pop_back();
          const V Pa = m.point_at(m.chord_behind(it.xa)), Pb = m.point_at(m.chord_behind(it.xb));
          const V Qa = m.point_at(it.xa), Qb = m.point_at(it.xb);
          const double move = std::max((Pb - Pa).norm(), (Qb - Qa).norm());
          if (move <= tolerance || it.depth >= 60) {
            if (it.depth >= 60 && move > tolerance)
              raise("motion jumps near tip arc ", it.xa, ": a link end moves ", move, " over a vanishing stretch");
            s.add_hull({Pa, Pb, Qa, Qb}, move);
            if (s.stats.straddle_hulls > 200000)
              raise("MotionSweep3: more than 200000 straddle hulls; raise the tolerance (", tolerance, ")");
            continue;
          }
          const double xm2 = 0.5 * (it.xa + it.xb);
          stack.push_back({it.xa, xm2, it.depth + 1});
          stack.push_back({xm2, it.xb, it.depth + 1});
        }
      }
    }
  }
  for (auto& [seg, v] : straight)
    for (const Interval& r : merge(v, 1e-12 * L)) s.add_segment(m.point_at(r.first), m.point_at(r.second));
  for (auto& [n, v] : corner_t)
    for (const Interval& r : merge(v, 1e-12))
      s.add_corner(CornerVolume3(node(n - 1), node(n), node(n + 1), L, half_width, CornerRange{r.first, r.second}, s.opt), n);
  // A link end moves at most (pi/2) L per unit of t (|dv/dt| = L alpha cos(theta)/sin(alpha)).
  s.error = std::max(s.error, s.error + 1.5707963267948966 * L * snapped);
}

MotionSweep3::MotionSweep3(const Eigen::Ref<const Points3>& polyline, double half_width, double link_length,
                           const SweptVolumeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (!std::isfinite(half_width) || !(half_width >= 0)) raise("half_width = ", half_width, ": expected a finite length >= 0");
  if (!std::isfinite(link_length) || !(link_length > 0)) raise("link_length = ", link_length, ": expected a finite length > 0");
  if (!std::isfinite(options.tolerance)) raise("options.tolerance = ", options.tolerance, ": expected a finite value");
  if (!std::isfinite(options.gjk_tolerance) || !(options.gjk_tolerance > 0))
    raise("options.gjk_tolerance = ", options.gjk_tolerance, ": expected a finite value > 0");
  if (polyline.rows() < 2) raise("polyline: expected at least 2 points, got ", polyline.rows());
  if (!polyline.allFinite()) raise("polyline: expected finite points");
  s.L = link_length;
  s.d = half_width;
  s.opt = options;
  if (!(s.opt.tolerance > 0)) s.opt.tolerance = 1e-4 * link_length;
  s.guard = 1e-7 * link_length + 100 * s.opt.gjk_tolerance;
  for (Eigen::Index k = 0; k + 1 < polyline.rows(); ++k)
    s.add_segment(polyline.row(k).transpose(), polyline.row(k + 1).transpose());
}

MotionSweep3::MotionSweep3(MotionSweep3&&) noexcept = default;
MotionSweep3& MotionSweep3::operator=(MotionSweep3&&) noexcept = default;
MotionSweep3::~MotionSweep3() = default;

double MotionSweep3::half_width() const { return impl_->d; }
double MotionSweep3::link_length() const { return impl_->L; }
double MotionSweep3::error_bound() const { return impl_->error; }
double MotionSweep3::guard() const { return impl_->guard; }
const MotionSweep3Stats& MotionSweep3::stats() const { return impl_->stats; }
int MotionSweep3::piece_count() const { return int(impl_->pieces.size()); }

namespace {
void check_piece(const MotionSweep3& s, int i) {
  if (i < 0 || i >= s.piece_count()) raise("piece index ", i, ": expected 0..", s.piece_count() - 1);
}
MotionClearance3 to_clearance(const Distance3& r, int piece, double guard) {
  MotionClearance3 c;
  c.distance = r.exact ? r.distance : r.distance - guard;
  c.obstacle = r.index;
  c.piece = piece;
  c.on_body = r.on_body;
  c.on_obstacle = r.on_obstacle;
  c.exact = r.exact;
  return c;
}
}  // namespace

Sweep3PieceKind MotionSweep3::piece_kind(int i) const {
  check_piece(*this, i);
  return impl_->kinds[size_t(i)];
}
int MotionSweep3::piece_node(int i) const {
  check_piece(*this, i);
  return impl_->nodes[size_t(i)];
}
Points3 MotionSweep3::piece_points(int i) const {
  check_piece(*this, i);
  return impl_->pieces[size_t(i)]->points();
}

MotionClearance3 MotionSweep3::distance(const Shape3& obstacle) const {
  const detail::Prepared p = detail::prepare(obstacle, "");
  fcl::CollisionObjectd obj(p.geom, p.tf);
  obj.computeAABB();
  MotionClearance3 best;
  for (size_t i = 0; i < impl_->pieces.size(); ++i) {
    const MotionClearance3 r = to_clearance(impl_->pieces[i]->distance(p, obj), int(i), impl_->guard);
    if (r.distance < best.distance) best = r;
  }
  best.obstacle = -1;
  return best;
}

MotionClearance3 motion_clearance(const MotionSweep3& sweep, const CollisionWorld3& world, double cutoff) {
  const auto& s = sweep.impl();
  MotionClearance3 best;
  if (cutoff < best.distance) best.distance = cutoff;  // NaN keeps +inf
  for (size_t i = 0; i < s.pieces.size(); ++i) {
    // A GJK answer is lowered by the guard: only raw distances below best + guard can win.
    const Distance3 r = detail::nearest(world, *s.pieces[i], best.distance + s.guard);
    if (r.index < 0) continue;
    const MotionClearance3 c = to_clearance(r, int(i), s.guard);
    if (c.distance < best.distance) best = c;
    if (best.distance <= 0) break;
  }
  if (best.obstacle < 0) best.distance = std::numeric_limits<double>::infinity();  // nothing nearer than the cutoff
  return best;
}

MotionClearance3 motion_clearance_naive(const MotionSweep3& sweep, const CollisionWorld3& world) {
  const auto& s = sweep.impl();
  const auto& w = world.impl();
  MotionClearance3 best;
  for (size_t i = 0; i < s.pieces.size(); ++i)
    for (size_t k = 0; k < w.prepared.size(); ++k) {
      Distance3 r = s.pieces[i]->distance(w.prepared[k], *w.objects[k]);
      r.index = int(k);
      const MotionClearance3 c = to_clearance(r, int(i), s.guard);
      if (c.distance < best.distance) best = c;
    }
  return best;
}

MotionClearance3 chain_clearance3(const Eigen::Ref<const Points3>& path, const PlanarRobot& robot,
                                  const CollisionWorld3& world, const SweptVolumeOptions& options, double tip_from,
                                  double tip_to) {
  const FollowTheLeader<double, 3> motion(path, robot.links, robot.link_length, NodeSpacing::any,
                                          std::min(robot.joint_limit, 1.5707963267948966));
  const MotionSweep3 sweep(motion, robot.half_width, options, tip_from, tip_to);
  return motion_clearance(sweep, world);
}

}  // namespace hrmplan
