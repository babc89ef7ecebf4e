// The tip reference path: exact clearance world, grid A* fallback, PS-ABC optimiser.
// See include/hrmplan/planning/reference_path.hpp for the method and its documentation.
#include "hrmplan/planning/reference_path.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/geometry/box_tree.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/geometry/indexed_polygon.hpp"

#include "detail/reference_common.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <utility>
#include <vector>

namespace hrmplan {

const char* to_string(ReferenceMethod method) {
  switch (method) {
    case ReferenceMethod::automatic: return "auto";
    case ReferenceMethod::psabc: return "psabc";
    case ReferenceMethod::grid: return "grid";
  }
  return "unknown";
}

ReferenceMethod reference_method_from_string(const std::string& name) {
  if (name == "auto" || name == "automatic") return ReferenceMethod::automatic;
  if (name == "psabc") return ReferenceMethod::psabc;
  if (name == "grid") return ReferenceMethod::grid;
  detail::raise<InvalidArgument>("method: expected \"auto\", \"psabc\" or \"grid\", got \"", name, "\"");
}

namespace {

using V = Vec2<double>;
using detail::ref::Clock;
using detail::ref::kInf;
using detail::ref::kPi;
using detail::ref::seconds_since;
using CostParams = detail::ref::CostParams<2>;

struct Aabb {
  V lo{kInf, kInf}, hi{-kInf, -kInf};
  void add(const V& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void add(const Aabb& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  /// A lower bound of the signed distance from anything in the query box to a primitive in this
  /// box: the gap when the boxes are apart, -inf when they overlap (the query may then lie inside
  /// a solid, below 0). Pruning by gap() alone skipped every primitive once the best value so far
  /// was 0 (a tip radius of 0): a segment through a circle was then "free".
  double bound(const V& qlo, const V& qhi) const {
    const double g = gap(qlo, qhi);
    return g > 0 ? g : -kInf;
  }
  /// Distance between two boxes (0 when they overlap): a lower bound of any unsigned distance between contents.
  double gap(const V& qlo, const V& qhi) const {
    const double dx = std::max({0.0, lo.x() - qhi.x(), qlo.x() - hi.x()});
    const double dy = std::max({0.0, lo.y() - qhi.y(), qlo.y() - hi.y()});
    // Not std::hypot: this runs for every primitive of every segment query (segments x obstacles)
    // and glibc's hypot costs several times a sqrt; |coordinates| <= 1e75 keeps the squares finite.
    return std::sqrt(dx * dx + dy * dy);
  }
};

/// One obstacle or wall piece with its exact distances. Solids (circle, polygon) give signed
/// point distances (negative inside); walls (arc, wall segment) unsigned ones.
struct Prim {
  enum Kind { k_circle, k_polygon, k_arc, k_segment } kind = k_circle;
  bool wall = false;
  int source = 0;  // index into scene.obstacles or scene.walls
  V a = V::Zero(), b = V::Zero();
  double r = 0.0;
  ArcGeometry<double> arcg;
  IndexedPolygon poly;  // edges in a BVH: values of point_polygon / segment_polygon, near-edge cost
  Aabb box;

  /// Values at or above `cutoff` need not be exact (some value >= cutoff): a big polygon stops
  /// its search there.
  double point(const V& p, double cutoff = kInf) const {
    switch (kind) {
      case k_circle: return (p - a).norm() - r;
      case k_polygon: return poly.point_distance(p, cutoff);
      case k_arc: return point_arc(p, arcg).distance;
      case k_segment: return point_segment(p, a, b).distance;
    }
    return kInf;
  }
  double seg(const V& p, const V& q, double cutoff = kInf) const {
    switch (kind) {
      case k_circle: return segment_disc(p, q, a, r).distance;
      case k_polygon: return poly.segment_distance(p, q, cutoff);
      case k_arc: return segment_arc(p, q, arcg).distance;
      case k_segment: return segment_segment(p, q, a, b).distance;
    }
    return kInf;
  }
  std::string name() const {
    static const char* kinds[] = {"circle", "polygon", "arc", "polyline"};
    return detail::concat(wall ? "walls[" : "obstacles[", source, "] (", kinds[kind], ")");
  }
};

Aabb arc_box(const ArcGeometry<double>& g) {
  Aabb b;
  b.add(g.first());
  b.add(g.last());
  for (int k = 0; k < 4; ++k) {
    const double th = k * kPi / 2;
    if (g.contains_angle(th)) b.add(V(g.center + g.radius * V(std::cos(th), std::sin(th))));
  }
  return b;
}

/// The scene's obstacles and walls as exact primitives with bounding boxes.
class World {
public:
  explicit World(const Scene& scene) {
    for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
      Prim p;
      p.source = int(i);
      if (const auto* c = std::get_if<Circle>(&scene.obstacles[i])) {
        p.kind = Prim::k_circle;
        p.a = c->center;
        p.r = c->radius;
        p.box.add(V(c->center - V(c->radius, c->radius)));
        p.box.add(V(c->center + V(c->radius, c->radius)));
      } else {
        const auto& g = std::get<Polygon>(scene.obstacles[i]);
        p.kind = Prim::k_polygon;
        p.poly = IndexedPolygon(g.points);
        for (Eigen::Index k = 0; k < g.points.rows(); ++k) p.box.add(V(g.points.row(k).transpose()));
      }
      prims.push_back(std::move(p));
    }
    for (std::size_t i = 0; i < scene.walls.size(); ++i) {
      if (const auto* a = std::get_if<Arc>(&scene.walls[i])) {
        Prim p;
        p.wall = true;
        p.source = int(i);
        p.kind = Prim::k_arc;
        p.arcg = ArcGeometry<double>::from_angles(a->center, a->radius, a->start, a->end);
        p.box = arc_box(p.arcg);
        prims.push_back(std::move(p));
      } else {
        const auto& pl = std::get<Polyline>(scene.walls[i]);
        for (Eigen::Index k = 0; k + 1 < pl.points.rows(); ++k) {
          Prim p;
          p.wall = true;
          p.source = int(i);
          p.kind = Prim::k_segment;
          p.a = pl.points.row(k).transpose();
          p.b = pl.points.row(k + 1).transpose();
          p.box.add(p.a);
          p.box.add(p.b);
          prims.push_back(std::move(p));
        }
      }
    }
    std::vector<Box2> boxes;
    boxes.reserve(prims.size());
    for (const Prim& p : prims) {
      bounds.add(p.box);
      Box2 b;
      b.lo = p.box.lo;
      b.hi = p.box.hi;
      boxes.push_back(b);
    }
    tree = BoxTree(std::move(boxes));
  }

  /// Exact (signed for solids) distance from p to the nearest primitive; `which` gets its index
  /// (the first in scene order among equals). Branch and bound over the primitives' boxes
  /// (BoxTree): the cost grows with what lies near p, not with the scene.
  double point_distance(const V& p, int* which = nullptr) const {
    return tree.nearest([&](const Box2& b) { return bound(b, p, p); },
                        [&](int i) { return prims[std::size_t(i)].point(p); }, kInf, which);
  }

  /// Exact distance from segment [p, q] to the nearest primitive, when it is below `cutoff`
  /// (otherwise `cutoff`): primitives whose boxes lie farther are skipped.
  double segment_distance(const V& p, const V& q, double cutoff = kInf, int* which = nullptr) const {
    const V lo = p.cwiseMin(q), hi = p.cwiseMax(q);
    return tree.nearest([&](const Box2& b) { return bound(b, lo, hi); },
                        [&](int i) { return prims[std::size_t(i)].seg(p, q, cutoff); }, cutoff, which);
  }

  std::vector<Prim> prims;
  Aabb bounds;
  BoxTree tree;  // over the primitives' boxes

private:
  // Aabb::bound of a tree box: the gap, or -inf where the boxes overlap (signed distances).
  static double bound(const Box2& b, const V& qlo, const V& qhi) {
    Aabb a;
    a.lo = b.lo;
    a.hi = b.hi;
    return a.bound(qlo, qhi);
  }
};

/// Exact feasibility and the cost J of a polyline (see the header).
class Evaluator {
public:
  Evaluator(const World& world, const CostParams& params) : world_(world), p_(params) {}

  ReferenceCost operator()(const std::vector<V>& pts) const {
    ReferenceCost c;
    const double r = p_.r_tip, reach = p_.r_tip + p_.band;
    // The first segment starts where the robot is: it may begin closer than r_tip (never closer
    // than the start tip already is) as long as it does not approach further.
    const double d0 = world_.point_distance(pts.front());
    const double thr0 = std::min(r, d0);
    double violation = 0.0, clear_int = 0.0, min_d = kInf;
    std::vector<int> near;
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const V& a = pts[k];
      const V& b = pts[k + 1];
      const double len = (b - a).norm();
      c.length += len;
      const double thr = k == 0 ? thr0 : r;
      const V lo = a.cwiseMin(b), hi = a.cwiseMax(b);
      // The primitives whose boxes come within reach, found through the tree and taken in scene
      // order (the sums then have the bits of a scan over all primitives).
      Box2 q;
      q.lo = lo;
      q.hi = hi;
      near.clear();
      world_.tree.descend([&](const Box2& bx) { return bx.gap(q) < reach; }, [&](int i) { near.push_back(i); });
      std::sort(near.begin(), near.end());
      for (const int pi : near) {
        const Prim& prim = world_.prims[std::size_t(pi)];
        if (prim.box.gap(lo, hi) >= reach) continue;
        const double d = prim.seg(a, b, reach);  // (at or beyond reach it adds nothing below)
        min_d = std::min(min_d, d);
        if (d >= reach) continue;
        if (d < thr || d <= 0.0) violation += thr - d + (d <= 0.0 ? r : 0.0);
        // Integral of the squared clearance deficit along the segment (trapezoid, exact distances).
        // Outside the primitive's box grown by `reach` both integrands are 0, so a long segment
        // (a huge workspace) is sampled only over the parameter interval inside that box: the
        // cost of an evaluation stays bounded by the primitive's size, not the segment's length.
        double t0 = 0.0, t1 = 1.0;
        const double n_full = std::ceil(len / p_.step);
        if (n_full > kMaxSamplesUnclipped) clip_to_box(a, b, prim.box, reach, t0, t1);
        const double sub = (t1 - t0) * len;
        const int n = int(std::clamp(std::ceil(sub / p_.step), 1.0, double(kMaxSamplesPerSegment)));
        double acc = 0.0, pen = 0.0;
        for (int i = 0; i <= n; ++i) {
          const double dp = prim.point(a + (t0 + (t1 - t0) * double(i) / n) * (b - a), reach);
          const double wgt = (i == 0 || i == n) ? 0.5 : 1.0;
          const double deficit = std::max(0.0, reach - dp) / p_.band;
          acc += wgt * deficit * deficit;
          pen += wgt * std::max(0.0, thr - dp);
        }
        clear_int += acc * sub / n;
        violation += pen * sub / n / p_.link_length;
      }
    }
    c.min_distance = min_d;  // exact only below r_tip + band (callers needing it exactly use World)
    c.clearance = p_.w_clear * clear_int;
    detail::ref::turning_terms<2>(p_, pts, c);
    c.violation = violation;
    c.feasible = violation == 0.0;
    c.total = c.length + c.clearance + c.turning + c.excess;
    // Infeasible paths rank below every feasible one, and among themselves by violation.
    if (!c.feasible) c.total += 1e9 + 1e3 * violation;
    return c;
  }

private:
  /// Segments sampled with at most this many points are integrated whole (the usual case, so
  /// ordinary scenes keep their exact historical costs); longer ones are clipped first.
  static constexpr double kMaxSamplesUnclipped = 256;
  /// Hard cap on the samples of one segment-primitive pair (a clipped piece is at most the size
  /// of the primitive's box grown by reach; beyond this the step grows instead).
  static constexpr int kMaxSamplesPerSegment = 1 << 16;

  /// Clips the parameter interval [t0, t1] of a + t (b - a) to the box grown by `pad` (slab
  /// method); an empty intersection leaves a degenerate interval (the caller's d >= reach test
  /// has already skipped segments that never come near).
  static void clip_to_box(const V& a, const V& b, const Aabb& box, double pad, double& t0, double& t1) {
    for (int k = 0; k < 2; ++k) {
      const double lo = box.lo[k] - pad, hi = box.hi[k] + pad, d = b[k] - a[k];
      if (d == 0.0) continue;
      double ta = (lo - a[k]) / d, tb = (hi - a[k]) / d;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (!(t1 > t0)) t1 = t0;
  }

  const World& world_;
  CostParams p_;
};

// ------------------------------------------------------------------------------------------
// Grid planner

struct GridOutcome {
  bool found = false;
  std::vector<V> path;  // W1 ... end (cell centres between)
  std::string message;
  bool timed_out = false;
};

class GridPlanner {
public:
  /// `h` must keep the cell count within the caller's budget (grid_cell_size()). Filling the
  /// clearances stops at `deadline` (checked every grid row of every primitive); search() then
  /// reports the time limit.
  GridPlanner(const World& world, const Aabb& region, double h, double r_tip, double band, Clock::time_point deadline)
      : world_(world), r_(r_tip), band_(band), h_(h) {
    origin_ = region.lo;
    nx_ = std::max(2, int(std::ceil((region.hi.x() - region.lo.x()) / h)) + 1);
    ny_ = std::max(2, int(std::ceil((region.hi.y() - region.lo.y()) / h)) + 1);
    const double cap = r_tip + band + 2 * h;
    clear_.assign(std::size_t(nx_) * std::size_t(ny_), cap);
    // Each primitive lowers the clearance of the cells near it (exact distance at cell centres).
    for (const Prim& p : world.prims) {
      const int i0 = std::max(0, int(std::floor((p.box.lo.x() - cap - origin_.x()) / h)));
      const int i1 = std::min(nx_ - 1, int(std::ceil((p.box.hi.x() + cap - origin_.x()) / h)));
      const int j0 = std::max(0, int(std::floor((p.box.lo.y() - cap - origin_.y()) / h)));
      const int j1 = std::min(ny_ - 1, int(std::ceil((p.box.hi.y() + cap - origin_.y()) / h)));
      if (p.kind == Prim::k_polygon) {
        // Edge by edge (cost ~ perimeter, not cells x vertices); the same values where they
        // matter (cells deeper than cap inside get -cap: blocked either way).
        if (!p.poly.fill_grid(
                i0, i1, j0, j1, cap, [&](int i, int j) { return centre(i, j); },
                [&](int i, int j) -> double& { return clear_[idx(i, j)]; }, [&] { return Clock::now() <= deadline; })) {
          build_timed_out_ = true;
          return;
        }
        continue;
      }
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          double& c = clear_[idx(i, j)];
          c = std::min(c, p.point(centre(i, j)));
        }
        if (Clock::now() > deadline) {
          build_timed_out_ = true;
          return;
        }
      }
    }
  }

  int cells() const { return nx_ * ny_; }

  /// A* from `w1` to `goal` (both free points). Deadline checked every 1024 expansions.
  GridOutcome search(const V& w1, const V& goal, Clock::time_point deadline) const {
    GridOutcome out;
    if (build_timed_out_) {
      out.timed_out = true;
      out.message = detail::concat("time limit reached while building the grid (resolution ", h_, ", ", nx_, " x ", ny_,
                                   " cells)");
      return out;
    }
    const std::size_t n = clear_.size();
    std::vector<double> g(n, kInf);
    std::vector<std::int32_t> parent(n, -1);
    std::vector<char> closed(n, 0), is_goal(n, 0);
    using Item = std::pair<double, std::int32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    auto heur = [&](std::size_t c) { return (centre_of(c) - goal).norm(); };

    int seeds = 0, goals = 0;
    for (std::size_t c : near_cells(w1)) {
      if (!free_link(w1, centre_of(c))) continue;
      const double gc = (centre_of(c) - w1).norm() * weight(c);
      if (gc < g[c]) {
        g[c] = gc;
        open.push({gc + heur(c), std::int32_t(c)});
        ++seeds;
      }
    }
    for (std::size_t c : near_cells(goal))
      if (free_link(centre_of(c), goal)) {
        is_goal[c] = 1;
        ++goals;
      }
    if (seeds == 0) {
      out.message = detail::concat("no free grid cell near the start of the path (", w1.x(), ", ", w1.y(),
                                   ") at resolution ", h_);
      return out;
    }
    if (goals == 0) {
      out.message = detail::concat("no free grid cell near the target (", goal.x(), ", ", goal.y(),
                                   ") at resolution ", h_);
      return out;
    }
    static const int di[8] = {1, -1, 0, 0, 1, 1, -1, -1};
    static const int dj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    std::int64_t expansions = 0;
    std::int32_t reached = -1;
    double best_h = kInf;
    std::size_t best_cell = 0;
    while (!open.empty()) {
      const auto [f, ci] = open.top();
      open.pop();
      const std::size_t c = std::size_t(ci);
      if (closed[c]) continue;
      closed[c] = 1;
      if (is_goal[c]) {
        reached = ci;
        break;
      }
      const double hc = heur(c);
      if (hc < best_h) {
        best_h = hc;
        best_cell = c;
      }
      if ((++expansions & 1023) == 0 && Clock::now() > deadline) {
        out.timed_out = true;
        break;
      }
      const int i = int(c % std::size_t(nx_)), j = int(c / std::size_t(nx_));
      const V pc = centre(i, j);
      for (int k = 0; k < 8; ++k) {
        const int ii = i + di[k], jj = j + dj[k];
        if (ii < 0 || jj < 0 || ii >= nx_ || jj >= ny_) continue;
        const std::size_t nb = idx(ii, jj);
        if (closed[nb] || !(clear_[nb] > r_)) continue;
        const double len = k < 4 ? h_ : h_ * std::sqrt(2.0);
        const double gn = g[c] + len * weight(nb);
        if (!(gn < g[nb])) continue;
        // Lipschitz: every point of the edge is within len/2 of an end.
        if (!(std::min(clear_[c], clear_[nb]) > r_ + 0.5 * len) && !(world_.segment_distance(pc, centre(ii, jj), r_) >= r_))
          continue;
        g[nb] = gn;
        parent[nb] = ci;
        open.push({gn + heur(nb), std::int32_t(nb)});
      }
    }
    if (reached < 0) {
      const V pb = centre_of(best_cell);
      out.message = out.timed_out
                        ? detail::concat("time limit reached in the grid search (resolution ", h_, ")")
                        : detail::concat("no corridor wide enough for the tip disc (radius ", r_,
                                         ") leads from the start to the target (grid resolution ", h_,
                                         "); the closest reachable point is (", pb.x(), ", ", pb.y(), "), ", best_h,
                                         " from the target");
      return out;
    }
    std::vector<V> rev{goal};
    for (std::int32_t c = reached; c >= 0; c = parent[std::size_t(c)]) rev.push_back(centre_of(std::size_t(c)));
    rev.push_back(w1);
    out.path.assign(rev.rbegin(), rev.rend());
    out.found = true;
    return out;
  }

private:
  std::size_t idx(int i, int j) const { return std::size_t(j) * std::size_t(nx_) + std::size_t(i); }
  V centre(int i, int j) const { return origin_ + h_ * V(i, j); }
  V centre_of(std::size_t c) const { return centre(int(c % std::size_t(nx_)), int(c / std::size_t(nx_))); }
  // A* prefers the middle of corridors: cells within r_tip + band cost more per unit length.
  double weight(std::size_t c) const {
    const double def = std::max(0.0, r_ + band_ - clear_[c]) / band_;
    return 1.0 + 2.0 * def * def;
  }
  bool free_link(const V& p, const V& q) const { return world_.segment_distance(p, q, r_) >= r_; }
  std::vector<std::size_t> near_cells(const V& p) const {
    std::vector<std::size_t> out;
    const int ic = int(std::lround((p.x() - origin_.x()) / h_)), jc = int(std::lround((p.y() - origin_.y()) / h_));
    for (int j = jc - 2; j <= jc + 2; ++j)
      for (int i = ic - 2; i <= ic + 2; ++i)
        if (i >= 0 && j >= 0 && i < nx_ && j < ny_ && clear_[idx(i, j)] > r_) out.push_back(idx(i, j));
    return out;
  }

  const World& world_;
  double r_, band_, h_;
  V origin_;
  int nx_ = 0, ny_ = 0;
  bool build_timed_out_ = false;
  std::vector<double> clear_;
};

/// Cell size for a region of extent `ext`: at least `h`, and large enough that the grid's
/// (ceil(ex/h)+1) x (ceil(ey/h)+1) cells stay within `max_cells` (a huge workspace is coarsened,
/// never allocated cell by cell; the count is computed in double, so no int overflow).
double grid_cell_size(const V& ext, double h, int max_cells) {
  const double m = double(max_cells);
  h = std::max({h, std::sqrt(ext.x() * ext.y() / m), std::max(ext.x(), ext.y()) / (0.5 * m - 2.0)});
  auto count = [&](double hh) { return (std::ceil(ext.x() / hh) + 1) * (std::ceil(ext.y() / hh) + 1); };
  for (int k = 0; k < 200 && count(h) > m; ++k) h *= 1.02;
  return h;
}

double exact_min_distance(const World& world, const std::vector<V>& pts, int* which = nullptr) {
  double best = kInf;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    int w = -1;
    const double d = world.segment_distance(pts[k], pts[k + 1], kInf, &w);
    if (d < best) {
      best = d;
      if (which) *which = w;
    }
  }
  return best;
}

void check_finite(const V& p, const std::string& name) {
  if (!p.allFinite()) detail::raise<InvalidArgument>(name, ": expected finite coordinates, got (", p.x(), ", ", p.y(), ")");
}

void check_points(const Points2& pts, const std::string& name, Eigen::Index min_rows) {
  if (pts.rows() < min_rows)
    detail::raise<InvalidArgument>(name, ": expected at least ", min_rows, " points, got ", pts.rows());
  for (Eigen::Index k = 0; k < pts.rows(); ++k)  // the key path is formatted only for a bad point
    if (!pts.row(k).allFinite()) check_finite(pts.row(k).transpose(), detail::concat(name, "[", k, "]"));
}

}  // namespace

void detail::ref::validate_options(const ReferenceOptions& o) {
  using detail::raise;
  if (o.method != ReferenceMethod::automatic && o.method != ReferenceMethod::psabc && o.method != ReferenceMethod::grid)
    raise<InvalidArgument>("options.method: expected auto, psabc or grid, got ", int(o.method));
  if (!(o.time_limit > 0) || !std::isfinite(o.time_limit))
    raise<InvalidArgument>("options.time_limit: expected a finite number of seconds > 0, got ", o.time_limit);
  if (o.max_iterations < 0) raise<InvalidArgument>("options.max_iterations: expected >= 0, got ", o.max_iterations);
  if (o.population < 2) raise<InvalidArgument>("options.population: expected >= 2, got ", o.population);
  if (o.waypoints < 0 || o.waypoints > 1000)
    raise<InvalidArgument>("options.waypoints: expected 0 (automatic) or 1..1000, got ", o.waypoints);
  if (o.pso_age_limit < 1) raise<InvalidArgument>("options.pso_age_limit: expected >= 1, got ", o.pso_age_limit);
  if (o.scout_age_limit <= o.pso_age_limit)
    raise<InvalidArgument>("options.scout_age_limit: expected > pso_age_limit (", o.pso_age_limit, "), got ",
                           o.scout_age_limit);
  for (auto [name, val] : {std::pair<const char*, double>{"tip_margin", o.tip_margin},
                           {"clearance_band", o.clearance_band},
                           {"grid_resolution", o.grid_resolution},
                           {"proof_tip_margin", o.proof_tip_margin}})
    if (!std::isfinite(val)) raise<InvalidArgument>("options.", name, ": expected a finite value, got ", val);
  for (auto [name, val] : {std::pair<const char*, double>{"w_clearance", o.w_clearance},
                           {"w_turn", o.w_turn},
                           {"w_excess", o.w_excess}})
    if (!(val >= 0) || !std::isfinite(val))
      raise<InvalidArgument>("options.", name, ": expected a finite weight >= 0, got ", val);
  if (!(o.turn_allowance > 0 && o.turn_allowance <= 1))
    raise<InvalidArgument>("options.turn_allowance: expected a value in (0, 1], got ", o.turn_allowance);
  if (o.max_grid_cells < 100) raise<InvalidArgument>("options.max_grid_cells: expected >= 100, got ", o.max_grid_cells);
}

namespace {

using detail::ref::validate_options;

CostParams cost_params(const Scene& scene, const ReferenceOptions& o) {
  const Eigen::Index n = scene.start_backbone.rows();
  const V d = (scene.start_backbone.row(n - 1) - scene.start_backbone.row(n - 2)).transpose();
  return detail::ref::cost_params<2>(scene.robot, o, V(d / d.norm()));
}

}  // namespace

void validate_reference_scene(const Scene& scene) {
  using detail::raise;
  if (scene.dimension != 2) raise<InvalidArgument>("scene.dimension: the reference planner is planar, got ", scene.dimension);
  const PlanarRobot& rb = scene.robot;
  if (rb.links < 2) raise<InvalidArgument>("robot.links: expected >= 2, got ", rb.links);
  if (!(rb.link_length > 0) || !std::isfinite(rb.link_length))
    raise<InvalidArgument>("robot.link_length: expected a finite value > 0, got ", rb.link_length);
  if (!(rb.half_width >= 0) || !std::isfinite(rb.half_width))
    raise<InvalidArgument>("robot.half_width: expected a finite value >= 0, got ", rb.half_width);
  if (!(rb.joint_limit > 0 && rb.joint_limit <= kPi / 2 * (1 + 1e-9)))
    raise<InvalidArgument>("robot.joint_limit: expected a value in (0, pi/2], got ", rb.joint_limit);
  if (scene.start_backbone.rows() != rb.links + 1)
    raise<InvalidArgument>("start.backbone: expected links + 1 = ", rb.links + 1, " points, got ",
                           scene.start_backbone.rows());
  check_points(scene.start_backbone, "start.backbone", rb.links + 1);
  for (Eigen::Index k = 0; k + 1 < scene.start_backbone.rows(); ++k) {
    const double d = (scene.start_backbone.row(k + 1) - scene.start_backbone.row(k)).norm();
    if (std::abs(d - rb.link_length) > 1e-6 * rb.link_length)
      raise<InvalidArgument>("start.backbone[", k + 1, "]: expected link_length = ", rb.link_length,
                             " from the previous point (within 1e-6 relative), got ", d);
  }
  check_finite(scene.target, "target");
  if (!(scene.tolerance > 0) || !std::isfinite(scene.tolerance))
    raise<InvalidArgument>("tolerance: expected a finite value > 0, got ", scene.tolerance);
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const std::string name = detail::concat("obstacles[", i, "]");
    if (const auto* c = std::get_if<Circle>(&scene.obstacles[i])) {
      check_finite(c->center, name + ".center");
      if (!(c->radius > 0) || !std::isfinite(c->radius))
        raise<InvalidArgument>(name, ".radius: must be finite and > 0, got ", c->radius);
    } else {
      check_points(std::get<Polygon>(scene.obstacles[i]).points, name + ".points", 3);
    }
  }
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    const std::string name = detail::concat("walls[", i, "]");
    if (const auto* a = std::get_if<Arc>(&scene.walls[i])) {
      check_finite(a->center, name + ".center");
      if (!(a->radius > 0) || !std::isfinite(a->radius))
        raise<InvalidArgument>(name, ".radius: must be finite and > 0, got ", a->radius);
      if (!std::isfinite(a->start) || !std::isfinite(a->end) || a->start == a->end)
        raise<InvalidArgument>(name, ": expected finite start != end, got start ", a->start, ", end ", a->end);
    } else {
      check_points(std::get<Polyline>(scene.walls[i]).points, name + ".points", 2);
    }
  }
}

ReferenceCost evaluate_reference_path(const Scene& scene, const Points2& path, const ReferenceOptions& options) {
  validate_reference_scene(scene);
  validate_options(options);
  check_points(path, "path", 2);
  const World world(scene);
  const Evaluator eval(world, cost_params(scene, options));
  std::vector<V> pts;
  for (Eigen::Index k = 0; k < path.rows(); ++k) pts.emplace_back(path.row(k).transpose());
  ReferenceCost c = eval(pts);
  c.min_distance = exact_min_distance(world, pts);
  return c;
}

ReferenceResult plan_reference_path(const Scene& scene, const ReferenceOptions& options) {
  const Clock::time_point t0 = Clock::now();
  validate_reference_scene(scene);
  validate_options(options);
  const Clock::time_point deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.time_limit));
  const World world(scene);
  const CostParams cp = cost_params(scene, options);
  const Evaluator eval(world, cp);
  const PlanarRobot& rb = scene.robot;
  const double L = rb.link_length, r = cp.r_tip;

  ReferenceResult res;
  res.tip_radius = r;
  auto finish = [&](ReferenceResult& rr) -> ReferenceResult {
    rr.time_ms = 1e3 * seconds_since(t0);
    return std::move(rr);
  };

  const V tip = scene.start_backbone.row(rb.links).transpose();
  const V u = cp.heading;
  // Start tip: the robot must be clear there (the capsule of radius half_width).
  int which = -1;
  const double d_tip = world.point_distance(tip, &which);
  if (!(d_tip > rb.half_width)) {
    res.message = detail::concat("the start tip (", tip.x(), ", ", tip.y(), ") is in collision with ",
                                 world.prims[std::size_t(which)].name(), ": distance ", d_tip, " <= half_width ",
                                 rb.half_width);
    return finish(res);
  }
  // Target: inside a solid, too close to something, or fine; within tolerance we may move it.
  V end = scene.target;
  const double d_target = world.point_distance(end, &which);
  if (d_target < r) {
    const std::string what = world.prims.empty() ? std::string() : world.prims[std::size_t(which)].name();
    if (d_target < 0) {
      res.message = detail::concat("the target (", end.x(), ", ", end.y(), ") lies inside ", what, " (", -d_target,
                                   " deep)");
      return finish(res);
    }
    // The nearest point within tolerance where the tip disc fits (a polar sample, nearest first).
    bool moved = false;
    for (int ir = 1; ir <= 8 && !moved; ++ir) {
      const double rad = scene.tolerance * ir / 8.0;
      double best = -kInf;
      V best_p = end;
      for (int ia = 0; ia < 32; ++ia) {
        const V p = scene.target + rad * V(std::cos(2 * kPi * ia / 32), std::sin(2 * kPi * ia / 32));
        const double d = world.point_distance(p);
        if (d >= r && d > best) {
          best = d;
          best_p = p;
        }
      }
      if (best >= r) {
        end = best_p;
        moved = true;
      }
    }
    if (!moved) {
      res.message = detail::concat("the target (", end.x(), ", ", end.y(), ") is ", d_target, " from ", what,
                                   ": the tip disc (radius ", r, ") does not fit there nor anywhere within the tolerance ",
                                   scene.tolerance);
      return finish(res);
    }
    res.message = detail::concat("the target is ", d_target, " from ", what, "; the path ends at (", end.x(), ", ",
                                 end.y(), "), ", (end - scene.target).norm(), " from it (within tolerance)");
  }
  // The first segment leaves along the last link: the longest lead up to L/2 that is free.
  const double thr0 = std::min(r, d_tip);
  double lead = 0.0;
  for (double a = 0.5 * L; a >= 0.05 * L * 0.999; a *= 0.5) {
    if (world.segment_distance(tip, tip + a * u, thr0) >= thr0 && world.point_distance(tip + a * u) >= r) {
      lead = a;
      break;
    }
  }
  if (lead == 0.0) {
    res.message = detail::concat("the tip cannot move forward along its last link from (", tip.x(), ", ", tip.y(),
                                 "): something lies within ", 0.05 * L, " ahead of it");
    return finish(res);
  }
  const V w1 = tip + lead * u;

  // Region of the grid and of the optimiser: the start and the target grown by the obstacles
  // near them (detail::ref::grow_region), padded; everything in the scene when that region has
  // no grid path.
  const double pad = std::max(2 * L, 4 * r);
  Aabb full = world.bounds;
  for (Eigen::Index k = 0; k < scene.start_backbone.rows(); ++k) full.add(V(scene.start_backbone.row(k).transpose()));
  full.add(scene.target);
  full.lo -= V(pad, pad);
  full.hi += V(pad, pad);
  Aabb region;
  for (Eigen::Index k = 0; k < scene.start_backbone.rows(); ++k) region.add(V(scene.start_backbone.row(k).transpose()));
  region.add(scene.target);
  bool partial = false;
  {
    std::vector<std::pair<V, V>> boxes;  // one per obstacle and per wall
    std::vector<int> group(2 * (scene.obstacles.size() + scene.walls.size()) + 2, -1);
    for (const Prim& p : world.prims) {
      int& g = group[std::size_t(2 * p.source + (p.wall ? 1 : 0))];
      if (g < 0) {
        g = int(boxes.size());
        boxes.push_back({p.box.lo, p.box.hi});
      } else {
        boxes[std::size_t(g)].first = boxes[std::size_t(g)].first.cwiseMin(p.box.lo);
        boxes[std::size_t(g)].second = boxes[std::size_t(g)].second.cwiseMax(p.box.hi);
      }
    }
    partial = detail::ref::grow_region<2>(boxes, region.lo, region.hi, pad);
  }

  // ---- grid planner
  std::vector<V> grid_path;
  std::string grid_message;
  auto grid_search = [&](const Aabb& box) {
    grid_path.clear();
    grid_message.clear();
    const V ext = box.hi - box.lo;
    double h = options.grid_resolution > 0 ? options.grid_resolution : std::max(r, 0.05 * L) / 2;
    h = grid_cell_size(ext, h, options.max_grid_cells);
    for (int level = 0; level < 2; ++level) {
      const Clock::time_point tl = Clock::now();
      GridPlanner gp(world, box, h, r, cp.band, deadline);
      GridOutcome go = gp.search(w1, end, deadline);
      if (go.found) {
        // Post-processing stops improving at the deadline; the path it returns is free either way.
        std::vector<V> p = detail::ref::shortcut<2>(world, go.path, r, cp.band, 0.0, deadline);
        p = detail::ref::shortcut<2>(world, p, r, cp.band, 0.0, deadline);
        p.insert(p.begin(), tip);
        p = detail::ref::prune<2>(eval, p, deadline);
        p = detail::ref::fillet<2>(world, p, r, cp.allow, L, deadline);
        p = detail::ref::prune<2>(eval, p, deadline);
        grid_path = std::move(p);
        break;
      }
      if (level == 1) {
        // Keep the coarse grid's reason; say what the finer one did.
        grid_message += go.timed_out ? detail::concat("; a finer grid (resolution ", h, ") ran out of time")
                                     : detail::concat("; a finer grid (resolution ", h, ") found none either");
        break;
      }
      grid_message = go.message;
      // One finer try (a corridor narrower than about one cell may have been missed), when it
      // fits in the cell budget and, at about 4x the coarse grid's time, in the time left.
      const double hf = h / 2;
      const double coarse = seconds_since(tl);
      if (go.timed_out) break;
      if ((std::ceil(ext.x() / hf) + 1) * (std::ceil(ext.y() / hf) + 1) > double(options.max_grid_cells)) {
        grid_message += detail::concat("; a finer grid (resolution ", hf, ") would exceed max_grid_cells = ", options.max_grid_cells);
        break;
      }
      if (Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(5 * coarse)) > deadline) {
        grid_message += "; no time left for a finer grid";
        break;
      }
      h = hf;
    }
  };
  grid_search(region);
  if (grid_path.empty() && partial && Clock::now() <= deadline) {
    region = full;
    grid_search(region);
  }
  ReferenceCost grid_cost;
  if (!grid_path.empty()) {
    grid_cost = eval(grid_path);
    res.grid_cost = grid_cost.total;
    // The grid's edges are proven free, so this never fires; it keeps a bug in a proof from
    // becoming a reference through an obstacle.
    if (!grid_cost.feasible) {
      grid_message = detail::concat("the grid path failed its exact check (min distance ", exact_min_distance(world, grid_path),
                                    ", tip radius ", r, "): a bug, please report it");
      grid_path.clear();
    }
  }

  std::vector<V> best_path;
  ReferenceCost best_cost;
  std::string method;
  if (!grid_path.empty()) {
    best_path = grid_path;
    best_cost = grid_cost;
    method = "grid";
  }
  // PS-ABC only with time left (out of time it could not improve the grid path, and its first
  // colony alone would cost population x segments x obstacles).
  const bool run_psabc = options.max_iterations > 0 && Clock::now() <= deadline &&
                         (options.method == ReferenceMethod::psabc ||
                          (options.method == ReferenceMethod::automatic && !grid_path.empty()));
  if (run_psabc) {
    std::vector<V> seed_path = grid_path;
    if (seed_path.empty()) seed_path = {tip, w1, end};
    const int K = detail::ref::waypoint_count<2>(options, seed_path, L);
    // max_evaluations > 0 as an iteration cap (each iteration evaluates `population` paths; < 0
    // is unbounded in the plane).
    ReferenceOptions popt = options;
    popt.max_iterations = detail::ref::iterations_within(options, options.max_evaluations);
    detail::ref::Psabc<2, Evaluator> opt(eval, popt, tip, u, L);
    std::vector<double> lo, hi;  // every waypoint within the region
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 2; ++c) {
        lo.push_back(region.lo[c]);
        hi.push_back(region.hi[c]);
      }
    opt.set_end(end);
    const detail::ref::PsabcOutcome<2> po = opt.run(detail::ref::encode_seed<2>(seed_path, tip, K), lo, hi, deadline);
    res.iterations = po.iterations;
    res.evaluations = po.evaluations;
    detail::ref::adopt_psabc<2>(po, best_path, best_cost, method, res.message);
  }

  if (best_path.empty()) {
    res.message = detail::ref::not_found_message(grid_message, options.method == ReferenceMethod::psabc, res.message);
    return finish(res);
  }
  res.found = true;
  res.method = method;
  res.waypoints = detail::ref::to_points<2>(best_path);
  res.length = best_cost.length;
  res.min_distance = exact_min_distance(world, best_path);
  res.min_clearance = res.min_distance - rb.half_width;
  res.max_turn_per_link = best_cost.max_turn_per_link;
  res.cost = best_cost.total;
  return finish(res);
}

ReferenceResult reference_for_scene(const Scene& scene, const ReferenceOptions& options) {
  if (!scene.reference) return plan_reference_path(scene, options);
  const Clock::time_point t0 = Clock::now();
  validate_reference_scene(scene);
  validate_options(options);
  const Points2& ref = *scene.reference;
  check_points(ref, "reference", 2);
  const World world(scene);
  const CostParams cp = cost_params(scene, options);
  std::vector<V> pts;
  for (Eigen::Index k = 0; k < ref.rows(); ++k) pts.emplace_back(ref.row(k).transpose());
  const ReferenceCost c = Evaluator(world, cp)(pts);
  ReferenceResult res;
  res.found = true;
  res.method = "scene";
  res.waypoints = ref;
  res.tip_radius = cp.r_tip;
  res.length = c.length;
  res.min_distance = exact_min_distance(world, pts);
  res.min_clearance = res.min_distance - scene.robot.half_width;
  res.max_turn_per_link = c.max_turn_per_link;
  res.cost = c.total;
  if (!c.feasible)
    res.message = detail::concat("the scene's reference comes within ", res.min_distance,
                                 " of an obstacle or wall (tip disc radius ", cp.r_tip, "); used as given");
  res.time_ms = 1e3 * seconds_since(t0);
  return res;
}

}  // namespace hrmplan
