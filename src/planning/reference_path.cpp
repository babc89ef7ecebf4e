// The tip reference path: exact clearance world, grid A* fallback, PS-ABC optimiser.
// See include/hrmplan/planning/reference_path.hpp for the method and its documentation.
#include "hrmplan/planning/reference_path.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/geometry/distance2d.hpp"
#include "hrmplan/geometry/indexed_polygon.hpp"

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
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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
  /// Distance between two boxes (0 when they overlap): a lower bound of any distance between contents.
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

  double point(const V& p) const {
    switch (kind) {
      case k_circle: return (p - a).norm() - r;
      case k_polygon: return poly.point_distance(p);
      case k_arc: return point_arc(p, arcg).distance;
      case k_segment: return point_segment(p, a, b).distance;
    }
    return kInf;
  }
  double seg(const V& p, const V& q) const {
    switch (kind) {
      case k_circle: return segment_disc(p, q, a, r).distance;
      case k_polygon: return poly.segment_distance(p, q);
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
    for (const Prim& p : prims) bounds.add(p.box);
  }

  /// Exact (signed for solids) distance from p to the nearest primitive; `which` gets its index.
  double point_distance(const V& p, int* which = nullptr) const {
    double best = kInf;
    for (std::size_t i = 0; i < prims.size(); ++i) {
      if (prims[i].box.gap(p, p) >= best) continue;
      const double d = prims[i].point(p);
      if (d < best) {
        best = d;
        if (which) *which = int(i);
      }
    }
    return best;
  }

  /// Exact distance from segment [p, q] to the nearest primitive, when it is below `cutoff`
  /// (otherwise some value >= cutoff): primitives whose boxes lie farther are skipped.
  double segment_distance(const V& p, const V& q, double cutoff = kInf, int* which = nullptr) const {
    const V lo = p.cwiseMin(q), hi = p.cwiseMax(q);
    double best = cutoff;
    for (std::size_t i = 0; i < prims.size(); ++i) {
      if (prims[i].box.gap(lo, hi) >= best) continue;
      const double d = prims[i].seg(p, q);
      if (d < best) {
        best = d;
        if (which) *which = int(i);
      }
    }
    return best;
  }

  std::vector<Prim> prims;
  Aabb bounds;
};

/// Resolved numeric parameters of the cost.
struct CostParams {
  double r_tip = 0, band = 0, w_clear = 0, w_turn = 0, w_excess = 0;
  double allow = 0;        // turning allowed per link length (rad)
  double link_length = 0;
  double step = 0;         // sampling step of the clearance integral
  V heading = V(1, 0);     // start heading (the last link's direction)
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
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const V& a = pts[k];
      const V& b = pts[k + 1];
      const double len = (b - a).norm();
      c.length += len;
      const double thr = k == 0 ? thr0 : r;
      const V lo = a.cwiseMin(b), hi = a.cwiseMax(b);
      for (const Prim& prim : world_.prims) {
        if (prim.box.gap(lo, hi) >= reach) continue;
        const double d = prim.seg(a, b);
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
          const double dp = prim.point(a + (t0 + (t1 - t0) * double(i) / n) * (b - a));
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
    turning_terms(pts, c);
    c.violation = violation;
    c.feasible = violation == 0.0;
    c.total = c.length + c.clearance + c.turning + c.excess;
    // Infeasible paths rank below every feasible one, and among themselves by violation.
    if (!c.feasible) c.total += 1e9 + 1e3 * violation;
    return c;
  }

  /// Turning angles (the start heading counts at vertex 0) and the turning per link length.
  void turning_terms(const std::vector<V>& pts, ReferenceCost& c) const {
    std::vector<double> theta, s;
    V prev_dir = p_.heading;
    double arc = 0.0, sum_sq = 0.0;
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const V d = pts[k + 1] - pts[k];
      const double len = d.norm();
      if (!(len > 1e-12 * p_.link_length)) continue;  // a repeated point turns nothing
      const V dir = d / len;
      const double th = std::atan2(prev_dir.x() * dir.y() - prev_dir.y() * dir.x(), prev_dir.dot(dir));
      theta.push_back(th);
      s.push_back(arc);
      sum_sq += th * th;
      prev_dir = dir;
      arc += len;
    }
    double excess = 0.0, max_t = 0.0;
    for (std::size_t i = 0; i < theta.size(); ++i) {
      double sum = 0.0, t = 0.0;
      for (std::size_t j = i; j < theta.size() && s[j] - s[i] < p_.link_length; ++j) {
        sum += theta[j];
        t = std::max(t, std::abs(sum));
      }
      max_t = std::max(max_t, t);
      const double e = std::max(0.0, t - p_.allow) / p_.allow;
      excess += e * e;
    }
    c.turning = p_.w_turn * p_.link_length * sum_sq;
    c.excess = p_.w_excess * p_.link_length * excess;
    c.max_turn_per_link = max_t;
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

/// Greedy shortcutting: from each kept vertex, extend to the farthest vertex that a straight
/// segment reaches with at least the clearance of the stretch it replaces (capped at r_tip + band)
/// less `slack` (one grid cell: a straight chord cannot keep the clearance of cell centres that
/// follow a curved wall), and never less than r_tip.
std::vector<V> shortcut(const World& world, const std::vector<V>& in, double r, double band, double slack,
                        Clock::time_point deadline) {
  if (in.size() <= 2 || Clock::now() > deadline) return in;
  std::vector<double> cl(in.size());
  for (std::size_t k = 0; k < in.size(); ++k) cl[k] = world.point_distance(in[k]);
  std::vector<V> out{in.front()};
  std::size_t i = 0;
  while (i + 1 < in.size()) {
    std::size_t j = i + 1;
    double stretch = std::min(cl[i], cl[j]);
    // Past the deadline, stop extending: every kept edge is already free (grid edges are).
    while (j + 1 < in.size() && ((j & 63) != 0 || Clock::now() <= deadline)) {
      const double need = std::max(r, std::min(r + band, std::min(stretch, cl[j + 1])) - slack);
      if (!(world.segment_distance(in[i], in[j + 1], need) >= need)) break;
      stretch = std::min(stretch, cl[j + 1]);
      ++j;
    }
    out.push_back(in[j]);
    i = j;
  }
  return out;
}

/// Removes interior vertices (never the tip, the first-segment end or the end) while that does
/// not raise the cost J: it takes out the cell-centre wiggles that shortcutting must keep where
/// the path follows a curved wall.
std::vector<V> prune(const Evaluator& eval, std::vector<V> p, Clock::time_point deadline) {
  if (Clock::now() > deadline) return p;
  double cost = eval(p).total;
  for (std::size_t i = 2; i + 1 < p.size() && Clock::now() <= deadline;) {
    std::vector<V> q = p;
    q.erase(q.begin() + std::ptrdiff_t(i));
    const double c = eval(q).total;
    if (c <= cost) {
      p = std::move(q);
      cost = c;
    } else {
      ++i;
    }
  }
  return p;
}

/// Rounds corners with chord-discretised circular fillets of radius link_length / allowance
/// (halved up to twice when the fillet is not free), so that the turn spreads over more than a
/// link. The first vertex (the start tip) stays; a fillet at the second keeps its first point on
/// the first segment, so the path still leaves along the last link.
std::vector<V> fillet(const World& world, const std::vector<V>& in, double r, double allow, double link_length,
                      Clock::time_point deadline) {
  if (in.size() <= 2 || Clock::now() > deadline) return in;
  std::vector<V> out{in[0]};
  const double r0 = 1.1 * link_length / allow;
  for (std::size_t k = 1; k + 1 < in.size(); ++k) {
    const V p = out.back(), q = in[k], n = in[k + 1];
    const V u1 = q - p, u2 = n - q;
    const double l1 = u1.norm(), l2 = u2.norm();
    const double th = (l1 > 0 && l2 > 0) ? std::atan2(u1.x() * u2.y() - u1.y() * u2.x(), u1.dot(u2)) : 0.0;
    if (std::abs(th) < 0.05 || Clock::now() > deadline) {  // past the deadline: keep the corner as is
      out.push_back(q);
      continue;
    }
    // The tangent lengths may use the whole previous segment (it is already final) and half the next.
    const double tmax = std::min(0.95 * l1, l2 * (k + 2 == in.size() ? 0.95 : 0.5));
    bool done = false;
    double last_t = -1.0;
    for (double rad = r0; rad >= r0 / 4.01 && !done; rad *= 0.5) {
      // Tangent length of this radius, shortened to what the segments allow.
      const double t = std::min(rad * std::tan(std::abs(th) / 2), tmax);
      if (t == last_t) continue;
      last_t = t;
      const double rr = t / std::tan(std::abs(th) / 2);
      const V a = q - t * (u1 / l1), b = q + t * (u2 / l2);
      const int m = std::max(2, int(std::ceil(std::abs(th) / 0.2)));
      // Arc from a to b, centre on the inner side.
      const V nrm = th > 0 ? V(-u1.y(), u1.x()) / l1 : V(u1.y(), -u1.x()) / l1;
      const V c = a + rr * nrm;
      const double a0 = std::atan2(a.y() - c.y(), a.x() - c.x());
      std::vector<V> arc{a};
      for (int i = 1; i < m; ++i) arc.push_back(c + rr * V(std::cos(a0 + th * i / m), std::sin(a0 + th * i / m)));
      arc.push_back(b);
      bool ok = true;
      for (std::size_t i = 0; i + 1 < arc.size() && ok; ++i) ok = world.segment_distance(arc[i], arc[i + 1], r) >= r;
      if (ok) {
        out.insert(out.end(), arc.begin(), arc.end());
        done = true;
      }
    }
    if (!done) out.push_back(q);
  }
  out.push_back(in.back());
  return out;
}

// ------------------------------------------------------------------------------------------
// PS-ABC

struct PsabcOutcome {
  std::vector<V> best;
  ReferenceCost cost;
  int iterations = 0, evaluations = 0;
};

class Psabc {
public:
  Psabc(const Evaluator& eval, const ReferenceOptions& opt, const V& tip, const V& heading, const Aabb& box,
        double link_length)
      : eval_(eval), opt_(opt), tip_(tip), u_(heading), box_(box), L_(link_length) {}

  PsabcOutcome run(const std::vector<double>& seed, Clock::time_point deadline) {
    const std::size_t D = seed.size();
    const int N = opt_.population;
    std::mt19937_64 rng(opt_.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    lo_.assign(D, 0.0);
    hi_.assign(D, 0.0);
    vmax_.assign(D, 0.5 * L_);
    lo_[0] = 0.05 * L_;
    hi_[0] = 2.0 * L_;
    vmax_[0] = 0.25 * L_;
    for (std::size_t d = 1; d < D; ++d) {
      lo_[d] = (d % 2 == 1) ? box_.lo.x() : box_.lo.y();
      hi_[d] = (d % 2 == 1) ? box_.hi.x() : box_.hi.y();
    }
    const double sigma0 = 0.25 * L_;

    const std::size_t NN = std::size_t(N);
    std::vector<std::vector<double>> x(NN, seed), v(NN, std::vector<double>(D, 0.0));
    std::vector<std::vector<double>> pb(NN);
    std::vector<double> pcost(NN, kInf);
    std::vector<int> age(NN, 0);
    PsabcOutcome out;
    // Initial colony: the seed itself, then perturbations of growing spread around it.
    for (int i = 0; i < N; ++i) {
      auto& xi = x[std::size_t(i)];
      if (i > 0 && Clock::now() > deadline) {  // no time: the colony is what was evaluated so far
        for (int k = i; k < N; ++k) pb[std::size_t(k)] = x[std::size_t(k)];
        break;
      }
      if (i > 0) {
        const double s = sigma0 * double(i) / double(std::max(1, N - 1));
        xi[0] += 0.5 * s * gauss(rng);
        for (std::size_t d = 1; d < D; ++d) xi[d] += s * gauss(rng);
        clamp(xi);
      }
      pb[std::size_t(i)] = xi;
      pcost[std::size_t(i)] = evaluate(xi, out);
    }
    std::size_t gi = std::size_t(std::min_element(pcost.begin(), pcost.end()) - pcost.begin());
    std::vector<double> gbest = pb[gi];
    double gcost = pcost[gi];

    const int T = opt_.max_iterations;
    std::vector<std::size_t> order(NN);
    std::vector<double> cum_rank(NN);
    int t = 0;
    for (; t < T; ++t) {
      if (Clock::now() > deadline) break;
      const double w = T > 1 ? 0.9 - 0.5 * double(t) / double(T - 1) : 0.9;
      // Linear-ranking roulette over the food sources (pbests): the costs of feasible paths
      // differ by percents, so ABC's 1 / (1 + f) would make the choice almost uniform.
      std::iota(order.begin(), order.end(), std::size_t(0));
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return pcost[a] < pcost[b]; });
      double acc = 0.0;
      for (int r = 0; r < N; ++r) cum_rank[std::size_t(r)] = (acc += double(N - r));
      bool late = false;
      for (int i = 0; i < N; ++i) {
        if (i > 0 && Clock::now() > deadline) {
          late = true;  // the iteration is not complete; it is not counted
          break;
        }
        const std::size_t ii = std::size_t(i);
        auto& xi = x[ii];
        auto& vi = v[ii];
        if (age[ii] < opt_.pso_age_limit) {
          // PSO phase (local search; the employed bees' role).
          for (std::size_t d = 0; d < D; ++d) {
            const double r1 = uni(rng), r2 = uni(rng);
            vi[d] = w * vi[d] + 1.5 * r1 * (pb[ii][d] - xi[d]) + 1.5 * r2 * (gbest[d] - xi[d]);
            vi[d] = std::clamp(vi[d], -vmax_[d], vmax_[d]);
            xi[d] += vi[d];
          }
          clamp(xi, &vi);
          const double c = evaluate(xi, out);
          if (c < pcost[ii]) {
            pb[ii] = xi;
            pcost[ii] = c;
            age[ii] = 0;
          } else {
            ++age[ii];
          }
        } else if (age[ii] < opt_.scout_age_limit) {
          // Onlooker-bee phase (global search around a food source chosen by rank).
          const double pick = uni(rng) * cum_rank.back();
          const std::size_t s =
              order[std::size_t(std::lower_bound(cum_rank.begin(), cum_rank.end(), pick) - cum_rank.begin())];
          std::size_t k = std::size_t(std::uniform_int_distribution<int>(0, N - 2)(rng));
          if (k >= s) ++k;
          std::vector<double> cand = pb[s];
          const std::size_t nw = (D - 1) / 2;
          const std::size_t j = std::size_t(std::uniform_int_distribution<std::size_t>(0, nw)(rng));
          const std::size_t d0 = j == 0 ? 0 : 2 * j - 1, d1 = j == 0 ? 1 : 2 * j + 1;
          for (std::size_t d = d0; d < d1; ++d) cand[d] += (2.0 * uni(rng) - 1.0) * (cand[d] - pb[k][d]);
          clamp(cand);
          const double c = evaluate(cand, out);
          bool improved = false;
          if (c < pcost[s]) {  // ABC's greedy selection on the visited source
            pb[s] = cand;
            pcost[s] = c;
            age[s] = 0;
            improved = s == ii;
          }
          if (s != ii && c < pcost[ii]) {  // the stagnant individual joins the richer source
            pb[ii] = cand;
            pcost[ii] = c;
            improved = true;
          }
          if (improved) {
            xi = cand;
            std::fill(vi.begin(), vi.end(), 0.0);
            age[ii] = 0;
          } else {
            ++age[ii];
          }
        } else {
          // Modified scout-bee phase: abandon the pbest, restart around gbest.
          const double s = sigma0 * (1.0 - double(t) / double(std::max(1, T))) + 0.05 * L_;
          xi = gbest;
          xi[0] += 0.5 * s * gauss(rng);
          for (std::size_t d = 1; d < D; ++d) xi[d] += s * gauss(rng);
          clamp(xi);
          std::fill(vi.begin(), vi.end(), 0.0);
          pb[ii] = xi;
          pcost[ii] = evaluate(xi, out);
          age[ii] = 0;
        }
        if (pcost[ii] < gcost) {
          gcost = pcost[ii];
          gbest = pb[ii];
        }
        for (std::size_t q = 0; q < std::size_t(N); ++q)
          if (pcost[q] < gcost) {
            gcost = pcost[q];
            gbest = pb[q];
          }
      }
      if (late) break;
    }
    out.iterations = t;
    out.best = decode(gbest);
    out.cost = eval_(out.best);
    return out;
  }

  std::vector<V> decode(const std::vector<double>& xv) const {
    std::vector<V> pts;
    pts.reserve(xv.size() / 2 + 2);
    pts.push_back(tip_);
    pts.push_back(tip_ + xv[0] * u_);
    for (std::size_t d = 1; d + 1 < xv.size(); d += 2) pts.emplace_back(xv[d], xv[d + 1]);
    pts.push_back(end_);
    return pts;
  }
  void set_end(const V& e) { end_ = e; }

private:
  double evaluate(const std::vector<double>& xv, PsabcOutcome& out) const {
    ++out.evaluations;
    return eval_(decode(xv)).total;
  }
  void clamp(std::vector<double>& xv, std::vector<double>* vel = nullptr) const {
    for (std::size_t d = 0; d < xv.size(); ++d) {
      if (xv[d] < lo_[d] || xv[d] > hi_[d]) {
        xv[d] = std::clamp(xv[d], lo_[d], hi_[d]);
        if (vel) (*vel)[d] = 0.0;
      }
    }
  }

  const Evaluator& eval_;
  const ReferenceOptions& opt_;
  V tip_, u_, end_ = V::Zero();
  Aabb box_;
  double L_;
  std::vector<double> lo_, hi_, vmax_;
};

/// Encodes a path [tip, W1, q_1..q_m, end] as the optimiser's vector [lead, K waypoints]:
/// exact (extra points on the longest segments) when m <= K, arc-length resampled otherwise.
std::vector<double> encode_seed(const std::vector<V>& path, const V& tip, int K) {
  std::vector<double> x{(path[1] - tip).norm()};
  const std::vector<V> free_part(path.begin() + 1, path.end());  // W1 .. end
  const int m = int(free_part.size()) - 2;
  std::vector<V> pts;
  if (m <= K) {
    // Distribute K - m extra points over the segments by length (largest remainder).
    const std::size_t nseg = free_part.size() - 1;
    std::vector<double> len(nseg);
    double total = 0.0;
    for (std::size_t k = 0; k < nseg; ++k) total += (len[k] = (free_part[k + 1] - free_part[k]).norm());
    std::vector<int> extra(nseg, 0);
    const int spare = K - m;
    for (int e = 0; e < spare; ++e) {
      // Give the next point to the segment whose pieces are currently longest.
      std::size_t best = 0;
      for (std::size_t k = 1; k < nseg; ++k)
        if (len[k] / (extra[k] + 1) > len[best] / (extra[best] + 1)) best = k;
      ++extra[best];
    }
    for (std::size_t k = 0; k < nseg; ++k) {
      if (k > 0) pts.push_back(free_part[k]);
      for (int e = 1; e <= extra[k]; ++e)
        pts.push_back(free_part[k] + (double(e) / (extra[k] + 1)) * (free_part[k + 1] - free_part[k]));
    }
  } else {
    std::vector<double> cum{0.0};
    for (std::size_t k = 0; k + 1 < free_part.size(); ++k)
      cum.push_back(cum.back() + (free_part[k + 1] - free_part[k]).norm());
    for (int e = 1; e <= K; ++e) {
      const double s = cum.back() * e / (K + 1);
      std::size_t k = std::size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin()) - 1;
      k = std::min(k, free_part.size() - 2);
      const double seg = cum[k + 1] - cum[k];
      const double t = seg > 0 ? (s - cum[k]) / seg : 0.0;
      pts.push_back(free_part[k] + t * (free_part[k + 1] - free_part[k]));
    }
  }
  for (const V& p : pts) {
    x.push_back(p.x());
    x.push_back(p.y());
  }
  return x;
}

Points2 to_points(const std::vector<V>& pts) {
  Points2 out(Eigen::Index(pts.size()), 2);
  for (std::size_t k = 0; k < pts.size(); ++k) out.row(Eigen::Index(k)) = pts[k].transpose();
  return out;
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
  for (Eigen::Index k = 0; k < pts.rows(); ++k) check_finite(pts.row(k).transpose(), detail::concat(name, "[", k, "]"));
}

void validate_options(const ReferenceOptions& o) {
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
                           {"grid_resolution", o.grid_resolution}})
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

CostParams cost_params(const Scene& scene, const ReferenceOptions& o) {
  const PlanarRobot& rb = scene.robot;
  CostParams p;
  const double margin = o.tip_margin >= 0 ? o.tip_margin : 0.02 * rb.link_length;
  p.r_tip = rb.half_width + margin;
  p.band = o.clearance_band > 0 ? o.clearance_band : (rb.half_width > 0 ? rb.half_width : 0.2 * rb.link_length);
  p.w_clear = o.w_clearance;
  p.w_turn = o.w_turn;
  p.w_excess = o.w_excess;
  p.allow = o.turn_allowance * rb.joint_limit;
  p.link_length = rb.link_length;
  p.step = std::max(p.r_tip, 0.05 * rb.link_length) / 2;
  const Eigen::Index n = scene.start_backbone.rows();
  const V d = (scene.start_backbone.row(n - 1) - scene.start_backbone.row(n - 2)).transpose();
  p.heading = d / d.norm();
  return p;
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

  // Region of the grid and of the optimiser: everything in the scene, padded.
  Aabb region = world.bounds;
  for (Eigen::Index k = 0; k < scene.start_backbone.rows(); ++k) region.add(V(scene.start_backbone.row(k).transpose()));
  region.add(scene.target);
  const double pad = std::max(2 * L, 4 * r);
  region.lo -= V(pad, pad);
  region.hi += V(pad, pad);

  // ---- grid planner
  std::vector<V> grid_path;
  std::string grid_message;
  {
    const V ext = region.hi - region.lo;
    double h = options.grid_resolution > 0 ? options.grid_resolution : std::max(r, 0.05 * L) / 2;
    h = grid_cell_size(ext, h, options.max_grid_cells);
    for (int level = 0; level < 2; ++level) {
      const Clock::time_point tl = Clock::now();
      GridPlanner gp(world, region, h, r, cp.band, deadline);
      GridOutcome go = gp.search(w1, end, deadline);
      if (go.found) {
        // Post-processing stops improving at the deadline; the path it returns is free either way.
        std::vector<V> p = shortcut(world, go.path, r, cp.band, 0.0, deadline);
        p = shortcut(world, p, r, cp.band, 0.0, deadline);
        p.insert(p.begin(), tip);
        p = prune(eval, p, deadline);
        p = fillet(world, p, r, cp.allow, L, deadline);
        p = prune(eval, p, deadline);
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
      if (go.timed_out || (std::ceil(ext.x() / hf) + 1) * (std::ceil(ext.y() / hf) + 1) > double(options.max_grid_cells) ||
          Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(5 * coarse)) >
              deadline) {
        if (!go.timed_out) grid_message += "; no time left for a finer grid";
        break;
      }
      h = hf;
    }
  }
  ReferenceCost grid_cost;
  if (!grid_path.empty()) {
    grid_cost = eval(grid_path);
    res.grid_cost = grid_cost.total;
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
    const int corners = int(seed_path.size()) - 3;
    double len = 0.0;
    for (std::size_t k = 0; k + 1 < seed_path.size(); ++k) len += (seed_path[k + 1] - seed_path[k]).norm();
    const int K = options.waypoints > 0 ? options.waypoints
                                        : std::clamp(std::max(corners, int(std::ceil(len / (1.5 * L)))), 3, 32);
    Psabc opt(eval, options, tip, u, region, L);
    opt.set_end(end);
    const PsabcOutcome po = opt.run(encode_seed(seed_path, tip, K), deadline);
    res.iterations = po.iterations;
    res.evaluations = po.evaluations;
    if (po.cost.feasible && (best_path.empty() || po.cost.total < best_cost.total)) {
      best_path = po.best;
      best_cost = po.cost;
      method = "psabc";
    } else if (!po.cost.feasible && !best_path.empty()) {
      res.message += std::string(res.message.empty() ? "" : "; ") +
                     "PS-ABC found no collision-free path better than the grid path; the grid path is returned";
    }
  }

  if (best_path.empty()) {
    std::string why = grid_message;
    if (options.method == ReferenceMethod::psabc)
      why += (why.empty() ? "" : "; ") + std::string("PS-ABC found no collision-free path either");
    res.message = res.message.empty() ? why : res.message + "; " + why;
    return finish(res);
  }
  res.found = true;
  res.method = method;
  res.waypoints = to_points(best_path);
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
