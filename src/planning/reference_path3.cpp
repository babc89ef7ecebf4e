// The 3-D tip reference path: exact point distances, a lazy grid A* under the base-plane rule,
// PS-ABC refinement. See include/hrmplan/planning/reference_path3.hpp for the method.
#include "hrmplan/planning/reference_path3.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/detail/bit_memo.hpp"

#include "detail/reference_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <queue>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace hrmplan {

namespace {

using V = Eigen::Vector3d;
using Path3 = std::vector<V>;
using detail::ref::Clock;
using detail::ref::kInf;
using detail::ref::kPi;
using detail::ref::seconds_since;
using CostParams3 = detail::ref::CostParams<3>;

std::string str(const V& p) { return detail::concat("(", p.x(), ", ", p.y(), ", ", p.z(), ")"); }

/// The obstacles as the reference planner queries them (the World of reference_common.hpp).
class World3 {
public:
  World3(const CollisionWorld3& world, double link_length) : w_(world), L_(link_length) {}

  /// Exact signed distance to the nearest obstacle (+inf in an empty world).
  double point_distance(const V& p) const { return w_.nearest_point(p).distance; }
  /// The same when below `cutoff`, else +inf.
  double point_distance(const V& p, double cutoff) const { return w_.nearest_point(p, cutoff).distance; }
  int nearest_index(const V& p) const { return w_.nearest_point(p).index; }

  /// A proof that the segment [a, b] stays at least `cutoff` from every obstacle: bisection in
  /// which a piece of half-length l around a point at distance d >= cutoff + l is free
  /// (Lipschitz). Returns `cutoff` when proven, otherwise a value < cutoff (a point distance
  /// below it, or, where the bisection reached 1e-9 link_length or kMaxProofQueries point
  /// queries without a verdict, a lower bound of the piece it stopped at). The query limit
  /// bounds the work: a segment that stays only slightly more than `cutoff` away along its
  /// length (a path along a pipe's axis) needs ~length / excess queries to prove, which cost
  /// seconds against meshes; such a segment counts as not free (conservative), whatever the clock.
  double segment_distance(const V& a, const V& b, double cutoff) const {
    const double len = (b - a).norm();
    struct Piece {
      double t0, t1;
      int depth;
    };
    Piece stack[96];
    int top = 0;
    stack[top++] = {0.0, 1.0, 0};
    int queries = 0;
    while (top > 0) {
      const Piece pc = stack[--top];
      const double tm = 0.5 * (pc.t0 + pc.t1), hl = 0.5 * (pc.t1 - pc.t0) * len;
      const double d = point_distance(V(a + tm * (b - a)), cutoff + hl);
      ++queries;
      if (d >= cutoff + hl) continue;
      if (d < cutoff) return d;
      if (pc.depth >= 60 || hl < 1e-9 * L_ || queries >= kMaxProofQueries) return d - hl;
      stack[top++] = {tm, pc.t1, pc.depth + 1};
      stack[top++] = {pc.t0, tm, pc.depth + 1};
    }
    return cutoff;
  }

  /// Smallest distance from the segment to the obstacles when it is below `best`; returns
  /// min(best, that). Branch and bound on the Lipschitz bound proves the answer within `tol`
  /// (a piece of half-length l around a point at distance d holds nothing below d - l); a
  /// golden-section search around the best sample then refines it (the value returned is always
  /// a distance some point of the segment has, so it is never below the true minimum).
  double segment_min(const V& a, const V& b, double best, double tol) const {
    const double len = (b - a).norm();
    auto at = [&](double t, double cutoff) { return point_distance(V(a + t * (b - a)), cutoff); };
    double t_best = 0.0;
    const double da = point_distance(a), db = point_distance(b);
    if (da < best) best = da, t_best = 0.0;
    if (db < best) best = db, t_best = 1.0;
    const double best_in = best;
    std::vector<std::pair<double, double>> stack{{0.0, 1.0}};
    while (!stack.empty()) {
      const auto [t0, t1] = stack.back();
      stack.pop_back();
      const double tm = 0.5 * (t0 + t1), hl = 0.5 * (t1 - t0) * len;
      const double d = at(tm, best + hl);
      if (d < best) best = d, t_best = tm;
      if (d - hl >= best - tol) continue;
      stack.push_back({tm, t1});
      stack.push_back({t0, tm});
    }
    if (!(best < best_in) || len == 0.0) return best;
    // Local refinement: the distance is smooth near an isolated minimum.
    double lo = std::max(0.0, t_best - tol / len), hi = std::min(1.0, t_best + tol / len);
    const double g = 0.6180339887498949;
    double c = hi - g * (hi - lo), e = lo + g * (hi - lo), fc = at(c, kInf), fe = at(e, kInf);
    for (int it = 0; it < 40; ++it) {
      if (fc < fe) {
        hi = e, e = c, fe = fc, c = hi - g * (hi - lo), fc = at(c, kInf);
      } else {
        lo = c, c = e, fc = fe, e = lo + g * (hi - lo), fe = at(e, kInf);
      }
    }
    return std::min({best, fc, fe});
  }

  const CollisionWorld3& world() const { return w_; }

  static constexpr int kMaxProofQueries = 1024;

private:
  const CollisionWorld3& w_;
  double L_;
};

/// The base-plane rule as the cost sees it.
struct FloorRule {
  double z0 = 0, tol = 0;
  double budget = 0;          // longest off-plane end
  bool start_on_floor = true; // false: the whole reference counts as off the plane
  double arc(const Path3& pts) const {
    if (!start_on_floor) return 0.0;
    double s = 0.0;
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      if (std::abs(pts[k].z() - z0) > tol || std::abs(pts[k + 1].z() - z0) > tol) return s;
      s += (pts[k + 1] - pts[k]).norm();
    }
    return s;
  }
};

/// Exact feasibility (tip ball and base-plane rule) and the cost J of a 3-D polyline. As in the
/// plane, except that the clearance integral takes the nearest obstacle at each sample (not a
/// sum over primitives), queried only up to r_tip + band (reach): beyond it the integrand is 0
/// either way. The cost's min_distance is the smallest sample distance, capped at reach.
///
/// A segment's terms depend only on its two ends and its threshold, and PS-ABC's onlooker moves
/// change one waypoint (two segments) of a path evaluated before: each segment's terms are kept,
/// keyed by the exact bits of (a, b, threshold), and reused, the same numbers added in the same
/// order, so a cost is bit for bit what evaluating afresh gives (one evaluator per call: no
/// state is shared between calls or threads).
class Evaluator3 {
public:
  Evaluator3(const World3& world, const CostParams3& params, const FloorRule& rule)
      : world_(world), p_(params), rule_(rule) {}

  ReferenceCost operator()(const Path3& pts) const {
    ReferenceCost c;
    const double r = p_.r_tip, L = p_.link_length;
    // The first segment starts where the robot is: it may begin closer than r_tip (never closer
    // than the start tip already is) as long as it does not approach further.
    const double d0 = world_.point_distance(pts.front());
    const double thr0 = std::min(r, d0);
    double violation = 0.0, clear_int = 0.0, min_d = kInf;
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const double thr = k == 0 ? thr0 : r;
      const Segment sg = segment(pts[k], pts[k + 1], thr);
      c.length += sg.len;
      if (!(sg.ds >= thr)) violation += thr - sg.ds + (sg.ds <= 0.0 ? r : 0.0);
      min_d = std::min(min_d, sg.min_d);
      clear_int += sg.clear;
      violation += sg.pen;
    }
    // The base-plane rule: the part after the path first leaves z = z0 fits in the budget.
    const double off = c.length - rule_.arc(pts);
    if (off > rule_.budget) violation += (off - rule_.budget) / L;
    c.min_distance = min_d;  // sampled, capped at reach (callers needing it exactly use exact_min_distance)
    c.clearance = p_.w_clear * clear_int;
    detail::ref::turning_terms<3>(p_, pts, c);
    c.violation = violation;
    c.feasible = violation == 0.0;
    c.total = c.length + c.clearance + c.turning + c.excess;
    if (!c.feasible) c.total += 1e9 + 1e3 * violation;
    return c;
  }

private:
  /// One segment's terms: its length, its proof value (segment_distance), the smallest sampled
  /// distance, and its shares of the clearance integral and of the violation.
  struct Segment {
    double len = 0, ds = 0, min_d = kInf, clear = 0, pen = 0;
  };
  // At most this many kept segments (a cleared memo only costs recomputation).
  static constexpr std::size_t kMaxKept = std::size_t(1) << 14;

  Segment segment(const V& a, const V& b, double thr) const {
    const detail::BitMemo<7, Segment>::Key key{a[0], a[1], a[2], b[0], b[1], b[2], thr};
    if (const Segment* known = kept_.find(key)) return *known;
    Segment sg;
    const double reach = p_.r_tip + p_.band, L = p_.link_length;
    const double len = (b - a).norm();
    sg.len = len;
    sg.ds = world_.segment_distance(a, b, thr);
    const int n = int(std::clamp(std::ceil(len / p_.step), 1.0, double(1 << 16)));
    double acc = 0.0, pen = 0.0;
    for (int i = 0; i <= n; ++i) {
      // Only distances below reach enter the integrand and the violation (both terms are 0 at
      // reach and beyond, and thr <= r_tip <= reach): the query's cutoff is reach, and a sample
      // at least that far counts as reach. Cheaper than an exact distance up to reach + L with
      // Lipschitz skips of the next samples (which gave the same terms, bit for bit).
      double dp = world_.point_distance(V(a + (double(i) / n) * (b - a)), reach);
      if (std::isinf(dp)) dp = reach;
      sg.min_d = std::min(sg.min_d, dp);
      const double wgt = (i == 0 || i == n) ? 0.5 : 1.0;
      const double deficit = std::max(0.0, reach - dp) / p_.band;
      acc += wgt * deficit * deficit;
      pen += wgt * std::max(0.0, thr - dp);
    }
    sg.clear = acc * len / n;
    sg.pen = pen * len / n / L;
    kept_.put(key, sg);
    return sg;
  }

  const World3& world_;
  CostParams3 p_;
  FloorRule rule_;
  mutable detail::BitMemo<7, Segment> kept_{kMaxKept};
};

double exact_min_distance(const World3& world, const Path3& pts, double tol) {
  double best = kInf;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) best = world.segment_min(pts[k], pts[k + 1], best, tol);
  return best;
}

// ------------------------------------------------------------------------------------------
// Lazy grid

/// Open-addressing hash map from non-negative 64-bit keys to T (linear probing, grows at half
/// load): the grid's cells and states, only those the search touches.
template <class T>
class FlatMap {
public:
  FlatMap() { rehash(1 << 12); }
  std::size_t size() const { return size_; }
  /// The value of `key`, inserted as `init` when absent; `inserted` says which.
  T& get(std::int64_t key, const T& init, bool& inserted) {
    if (2 * (size_ + 1) > keys_.size()) rehash(2 * keys_.size());
    std::size_t i = slot(key);
    while (keys_[i] != -1 && keys_[i] != key) i = (i + 1) & mask_;
    inserted = keys_[i] == -1;
    if (inserted) {
      keys_[i] = key;
      vals_[i] = init;
      ++size_;
    }
    return vals_[i];
  }
  T* find(std::int64_t key) {
    std::size_t i = slot(key);
    while (keys_[i] != -1) {
      if (keys_[i] == key) return &vals_[i];
      i = (i + 1) & mask_;
    }
    return nullptr;
  }

private:
  std::size_t slot(std::int64_t key) const {
    std::uint64_t x = std::uint64_t(key) * 0x9E3779B97F4A7C15ULL;
    return std::size_t(x ^ (x >> 29)) & mask_;
  }
  void rehash(std::size_t cap) {
    std::vector<std::int64_t> ok = std::move(keys_);
    std::vector<T> ov = std::move(vals_);
    keys_.assign(cap, -1);
    vals_.assign(cap, T{});
    mask_ = cap - 1;
    size_ = 0;
    for (std::size_t i = 0; i < ok.size(); ++i) {
      if (ok[i] == -1) continue;
      std::size_t j = slot(ok[i]);
      while (keys_[j] != -1) j = (j + 1) & mask_;
      keys_[j] = ok[i];
      vals_[j] = ov[i];
      ++size_;
    }
  }
  std::vector<std::int64_t> keys_;
  std::vector<T> vals_;
  std::size_t mask_ = 0, size_ = 0;
};

struct GridOutcome3 {
  bool found = false, timed_out = false, out_of_cells = false, pruned = false;
  Path3 floor_part;  // W1 .. J (the departure point), empty when the start is off the plane
  Path3 air_part;    // J (or W1) .. end
  std::string message;
  V closest = V::Zero();
  double closest_gap = kInf;
};

/// Lazy 26-connected grid with one layer on z = z0, searched backwards from the target.
class Grid3 {
public:
  Grid3(const World3& world, const V& lo, const V& hi, double z0, double h, double r_tip, double band,
        std::size_t max_cells)
      : world_(world), r_(r_tip), band_(band), h_(h), z0_(z0), max_cells_(max_cells) {
    o_ = lo;
    nx_ = std::max<std::int64_t>(2, std::int64_t(std::ceil((hi.x() - lo.x()) / h)) + 1);
    ny_ = std::max<std::int64_t>(2, std::int64_t(std::ceil((hi.y() - lo.y()) / h)) + 1);
    k0_ = std::max<std::int64_t>(0, std::int64_t(std::ceil((z0 - lo.z()) / h)));
    nz_ = std::max<std::int64_t>(k0_ + 1, k0_ + std::int64_t(std::ceil((hi.z() - z0) / h)) + 1);
    // Below this a cell's clearance is evaluated exactly: above it every use (free test, the
    // corridor weight, the Lipschitz edge proof over the longest edge) gives the exact answer.
    thr_eval_ = r_ + band_ + h_ * std::sqrt(3.0);
    cap_ = thr_eval_ + 8 * h_;
  }

  int cells_touched() const { return int(cells_.size()); }
  int evaluations() const { return evaluations_; }
  double h() const { return h_; }

  /// Backwards A* from `end` to `w1`. `budget`: longest off-plane arc; `on_floor`: the start
  /// is on the plane (the path may run on it before leaving); `weighted`: corridor weights off
  /// the plane too (else pure length there, so the budget test is exact).
  GridOutcome3 search(const V& w1, const V& end, double budget, bool on_floor, bool weighted,
                      Clock::time_point deadline) {
    GridOutcome3 out;
    states_ = FlatMap<State>();
    using Item = std::tuple<double, double, std::int64_t>;  // f, -g (deeper first on ties), state key
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    auto heur = [&](const V& p) { return (p - w1).norm(); };
    auto lower_air = [&](const V& p) { return on_floor ? std::abs(p.z() - z0_) : (p - w1).norm(); };

    // Seeds: free cells near the target with a free link to it, off the plane.
    int seeds = 0;
    for (std::int64_t c : near_cells(end, true)) {
      const V pc = centre(c);
      const double len = (pc - end).norm();
      if (len + lower_air(pc) > budget) {
        out.pruned = true;
        continue;
      }
      if (!free_link(end, pc)) continue;
      const double g = len * (weighted ? weight(c) : 1.0);
      if (relax(key(c, 0), g, len, -1)) {
        open.push({g + heur(pc), -g, key(c, 0)});
        ++seeds;
      }
    }
    // Goals: free cells near W1 with a free link to it (on the plane when the start is).
    FlatMap<char> goal;
    int goals = 0;
    for (std::int64_t c : near_cells(w1, !on_floor))
      if (free_link(centre(c), w1)) {
        bool ins = false;
        goal.get(key(c, on_floor ? 1 : 0), 1, ins);
        ++goals;
      }
    if (seeds == 0 || goals == 0) {
      const bool at_end = seeds == 0;
      out.message = out.pruned && at_end ? std::string()
                                         : detail::concat("no free grid cell near ", at_end ? "the target " : "the start of the path ",
                                                          str(at_end ? end : w1), " at resolution ", h_);
      return out;
    }
    static const int kD[26][3] = {{1, 0, 0},  {-1, 0, 0},  {0, 1, 0},   {0, -1, 0},  {1, 1, 0},   {1, -1, 0},  {-1, 1, 0},
                                  {-1, -1, 0}, {0, 0, 1},  {0, 0, -1},  {1, 0, 1},   {-1, 0, 1},  {0, 1, 1},   {0, -1, 1},
                                  {1, 0, -1}, {-1, 0, -1}, {0, 1, -1},  {0, -1, -1}, {1, 1, 1},   {1, -1, 1},  {-1, 1, 1},
                                  {-1, -1, 1}, {1, 1, -1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, -1}};
    std::int64_t reached = -1, expansions = 0;
    while (!open.empty()) {
      const auto [f, ng, sk] = open.top();
      open.pop();
      State& st = *states_.find(sk);
      if (st.closed) continue;
      st.closed = true;
      if (goal.find(sk)) {
        reached = sk;
        break;
      }
      const std::int64_t c = sk >> 1;
      const int phase = int(sk & 1);
      const V pc = centre(c);
      const double hc = heur(pc);
      if (hc < out.closest_gap) {
        out.closest_gap = hc;
        out.closest = pc;
      }
      // Every 8 expansions: one expansion can cost up to 26 exact point queries against meshes
      // (milliseconds), and the clock is cheap (the time limit must hold within 10 % + 50 ms).
      if ((++expansions & 7) == 0 && Clock::now() > deadline) {
        out.timed_out = true;
        break;
      }
      if (cells_.size() > max_cells_) {
        out.out_of_cells = true;
        break;
      }
      const double g = st.g, len = st.len, cc = clearance(c, pc, -kInf);
      std::int64_t i, j, k;
      split(c, i, j, k);
      if (phase == 0 && on_floor && k == k0_) {
        // Onto the plane (backwards: the forward path leaves the plane here).
        if (relax(key(c, 1), g, len, sk)) open.push({g + hc, -g, key(c, 1)});
      }
      const int nd = phase == 0 ? 26 : 8;
      for (int d = 0; d < nd; ++d) {
        const std::int64_t ii = i + kD[d][0], jj = j + kD[d][1], kk = k + kD[d][2];
        if (ii < 0 || jj < 0 || kk < 0 || ii >= nx_ || jj >= ny_ || kk >= nz_) continue;
        const std::int64_t nb = index(ii, jj, kk);
        const std::int64_t nk = key(nb, phase);
        State* ns = states_.find(nk);
        if (ns && ns->closed) continue;
        const int steps = std::abs(kD[d][0]) + std::abs(kD[d][1]) + std::abs(kD[d][2]);
        const double el = h_ * (steps == 1 ? 1.0 : steps == 2 ? std::sqrt(2.0) : std::sqrt(3.0));
        const V pn = centre(nb);
        const double nl = phase == 0 ? len + el : len;
        if (phase == 0 && nl + lower_air(pn) > budget) {
          out.pruned = true;
          continue;
        }
        const double cn = clearance(nb, pn, cc - el);
        if (!(cn > r_)) continue;
        const double gn = g + el * ((phase == 1 || weighted) ? weight_of(cn) : 1.0);
        if (ns && !(gn < ns->g)) continue;
        // Lipschitz: every point of the edge is within el/2 of an end; else prove the segment.
        if (!(std::min(cc, cn) > r_ + 0.5 * el) && !free_link(pc, pn)) continue;
        if (relax(nk, gn, nl, sk)) open.push({gn + heur(pn), -gn, nk});
      }
    }
    if (reached < 0) return out;
    // Forward: W1, the goal cell, ..., the seed cell, end; the plane's states first.
    out.found = true;
    out.floor_part.push_back(w1);
    Path3 air;
    if (!on_floor) air.push_back(w1);
    for (std::int64_t s = reached; s >= 0;) {
      const V p = centre(s >> 1);
      if ((s & 1) == 1) {
        out.floor_part.push_back(p);
      } else if (air.empty() && on_floor) {
        air.push_back(p);  // the departure cell, J (also the floor part's last point)
      } else if (!air.empty() && air.back() == p) {
        // the same cell in the other layer
      } else {
        air.push_back(p);
      }
      s = states_.find(s)->parent;
    }
    if (on_floor && air.empty()) air.push_back(out.floor_part.back());
    if (on_floor && !(air.front() == out.floor_part.back())) air.insert(air.begin(), out.floor_part.back());
    air.push_back(end);
    out.air_part = std::move(air);
    if (!on_floor) out.floor_part.clear();
    return out;
  }

  /// A lower bound of the cost g (and of the centre polyline's length) of every path search()
  /// can find on this grid from the cells near `end` to those near `w1` (either layer, any
  /// budget, weighted or not), by pure-length A* on a supergraph of search()'s: every cell that
  /// might hold a free point (clearance >= r_tip - h sqrt(3) / 2; search() needs > r_tip at the
  /// centre), all 26 neighbours, no edge proof, no base-plane rule, edge cost its length
  /// (search()'s weights are >= 1), every seed and goal candidate (no link test) at cost 0.
  /// Returns the optimum, kInf when that graph joins no seed to a goal (search() then finds
  /// nothing either), a value >= `stop_at` as soon as every remaining path is proven to cost at
  /// least that, or -1 without a verdict (more than `max_touched` or max_grid_cells cells, or the
  /// deadline). The cells' clearances are kept for a later search() on this grid.
  double lower_bound(const V& w1, const V& end, bool on_floor, double stop_at, std::size_t max_touched,
                     Clock::time_point deadline) {
    states_ = FlatMap<State>();
    using Item = std::pair<double, std::int64_t>;  // f, cell
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    // Every goal cell is within 2 cells (per axis) of w1's nearest cell: |centre - w1| <= 2.5 sqrt(3) h.
    const double slack = 2.5 * std::sqrt(3.0) * h_;
    auto heur = [&](const V& p) { return std::max(0.0, (p - w1).norm() - slack); };  // consistent
    const double thr = r_ - 0.5 * std::sqrt(3.0) * h_;  // a cell that might hold a free point
    for (std::int64_t c : near_cells(end, true, thr, true))
      if (relax(c, 0.0, 0.0, -1)) open.push({heur(centre(c)), c});
    FlatMap<char> goal;
    bool any_goal = false;
    for (std::int64_t c : near_cells(w1, !on_floor, thr, true)) {
      bool ins = false;
      goal.get(c, 1, ins);
      any_goal = true;
    }
    if (!any_goal) return kInf;
    std::int64_t expansions = 0;
    while (!open.empty()) {
      const auto [f, c] = open.top();
      open.pop();
      State& st = *states_.find(c);
      if (st.closed) continue;
      st.closed = true;
      if (f >= stop_at) return f;
      if (goal.find(c)) return st.g;
      if ((++expansions & 7) == 0 && Clock::now() > deadline) return -1;
      if (cells_.size() > std::min(max_cells_, max_touched)) return -1;
      const V pc = centre(c);
      const double g = st.g, cc = optimistic_clearance(c, pc, -kInf, thr);
      std::int64_t i, j, k;
      split(c, i, j, k);
      for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj)
          for (int dk = -1; dk <= 1; ++dk) {
            if (di == 0 && dj == 0 && dk == 0) continue;
            const std::int64_t ii = i + di, jj = j + dj, kk = k + dk;
            if (ii < 0 || jj < 0 || kk < 0 || ii >= nx_ || jj >= ny_ || kk >= nz_) continue;
            const std::int64_t nb = index(ii, jj, kk);
            State* ns = states_.find(nb);
            if (ns && ns->closed) continue;
            const int steps = std::abs(di) + std::abs(dj) + std::abs(dk);
            const double el = h_ * (steps == 1 ? 1.0 : steps == 2 ? std::sqrt(2.0) : std::sqrt(3.0));
            const V pn = centre(nb);
            if (!(optimistic_clearance(nb, pn, cc - el, thr) >= thr)) continue;
            if (relax(nb, g + el, 0.0, c)) open.push({g + el + heur(pn), nb});
          }
    }
    return kInf;
  }

private:
  struct Cell {
    double clear = -kInf;
    bool exact = false;
  };
  struct State {
    double g = kInf, len = 0;
    std::int64_t parent = -1;
    bool closed = false;
  };

  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const { return i + nx_ * (j + ny_ * k); }
  void split(std::int64_t c, std::int64_t& i, std::int64_t& j, std::int64_t& k) const {
    i = c % nx_;
    j = (c / nx_) % ny_;
    k = c / (nx_ * ny_);
  }
  static std::int64_t key(std::int64_t cell, int phase) { return (cell << 1) | phase; }
  V centre(std::int64_t c) const {
    std::int64_t i, j, k;
    split(c, i, j, k);
    // The plane's layer is exactly z0 (k - k0 = 0).
    return V(o_.x() + h_ * double(i), o_.y() + h_ * double(j), z0_ + h_ * double(k - k0_));
  }
  bool relax(std::int64_t sk, double g, double len, std::int64_t parent) {
    bool ins = false;
    State& s = states_.get(sk, State{}, ins);
    if (!(g < s.g)) return false;
    s.g = g;
    s.len = len;
    s.parent = parent;
    return true;
  }
  /// Clearance of cell c, exact below thr_eval_, else a lower bound >= thr_eval_ (`lb`: a bound
  /// implied by a neighbour).
  double clearance(std::int64_t c, const V& p, double lb) {
    bool ins = false;
    Cell& e = cells_.get(c, Cell{}, ins);
    if (e.exact || e.clear >= thr_eval_) return e.clear;
    if (lb > e.clear) e.clear = lb;
    if (e.clear >= thr_eval_) return e.clear;
    const double d = world_.point_distance(p, cap_);
    e.clear = std::isinf(d) ? cap_ : d;
    e.exact = true;
    ++evaluations_;
    return e.clear;
  }
  /// The clearance of cell c as far as the test ">= thr" needs it: a query with the cheap
  /// cutoff thr + 2 h, kept as a lower bound (not exact) when the cutoff is reached, so that
  /// search() still evaluates the cell exactly where it needs the value (its results unchanged).
  double optimistic_clearance(std::int64_t c, const V& p, double lb, double thr) {
    bool ins = false;
    Cell& e = cells_.get(c, Cell{}, ins);
    if (e.exact || e.clear >= thr) return e.clear;
    if (lb > e.clear) e.clear = lb;
    if (e.clear >= thr) return e.clear;
    const double cut = thr + 2 * h_;
    const double d = world_.point_distance(p, cut);
    ++evaluations_;
    if (std::isinf(d)) {
      e.clear = std::max(e.clear, cut);
    } else {
      e.clear = d;
      e.exact = true;
    }
    return e.clear;
  }
  double weight_of(double clear) const {
    const double def = std::max(0.0, r_ + band_ - clear) / band_;
    return 1.0 + 2.0 * def * def;
  }
  double weight(std::int64_t c) { return weight_of(clearance(c, centre(c), -kInf)); }
  bool free_link(const V& p, const V& q) const { return world_.segment_distance(p, q, r_) >= r_; }
  /// Free cells within two cells of p (5 x 5 x 5 around it; only the plane's layer when !all).
  std::vector<std::int64_t> near_cells(const V& p, bool all) { return near_cells(p, all, r_, false); }
  /// The same with clearance > `free_above` (or >= it when `or_equal`).
  std::vector<std::int64_t> near_cells(const V& p, bool all, double free_above, bool or_equal) {
    std::vector<std::int64_t> out;
    const std::int64_t ic = std::llround((p.x() - o_.x()) / h_), jc = std::llround((p.y() - o_.y()) / h_),
                       kc = std::llround((p.z() - z0_) / h_) + k0_;
    for (std::int64_t k = all ? kc - 2 : k0_; k <= (all ? kc + 2 : k0_); ++k)
      for (std::int64_t j = jc - 2; j <= jc + 2; ++j)
        for (std::int64_t i = ic - 2; i <= ic + 2; ++i) {
          if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) continue;
          const std::int64_t c = index(i, j, k);
          const double cl = clearance(c, centre(c), -kInf);
          if (cl > free_above || (or_equal && cl == free_above)) out.push_back(c);
        }
    return out;
  }

  const World3& world_;
  double r_, band_, h_, z0_;
  std::size_t max_cells_;
  V o_;
  std::int64_t nx_ = 0, ny_ = 0, nz_ = 0, k0_ = 0;
  double thr_eval_ = 0, cap_ = 0;
  int evaluations_ = 0;
  FlatMap<Cell> cells_;
  FlatMap<State> states_;
};

/// The proof that no corridor exists (see the header, "A proof that no corridor exists"): the
/// closed cubes of side s centred on a lattice over [lo, hi] (a box outside which every point is
/// farther than `radius` from every obstacle), a cube possibly free when its centre's exact
/// clearance is >= radius - s sqrt(3) / 2 (point distances are 1-Lipschitz: a cube holding a
/// point at distance >= radius has its centre at >= radius - half its diagonal). A tip path is a
/// connected set of points at distance >= radius; the cubes it meets are possibly free and
/// 26-connected, and it leaves the lattice's cubes only through a cube of the boundary layer
/// (outside, everything is free and connected). Two floods, from the start tip's cube and from
/// the possibly free cubes that meet the target's tolerance ball, alternate one cube each; the
/// start and the target are apart (no tip path, at any resolution) when one flood is exhausted
/// without meeting the other and without reaching the boundary layer, and they may be joined
/// when the floods meet or both reach the boundary. A cube's clearance is evaluated exactly only
/// when the exact value of a cell nearby (the one a neighbour's bound came from) does not
/// already imply (Lipschitz) that it is possibly free.
class CorridorProof {
public:
  enum class Verdict { apart, joined, unknown };

  CorridorProof(const World3& world, const V& lo, const V& hi, double s, double radius, std::size_t max_cells)
      : world_(world), s_(s), max_cells_(max_cells), o_(lo) {
    for (int a = 0; a < 3; ++a) n_[a] = std::max<std::int64_t>(2, std::int64_t(std::ceil((hi[a] - lo[a]) / s)) + 1);
    // Rounding of the centre's clearance and of the half diagonal: a hair more optimistic.
    thr_ = radius - 0.5 * std::sqrt(3.0) * s - 1e-9 * (std::abs(radius) + s);
    cap_ = thr_ + 2 * s;  // queries with a tight cutoff are cheap: larger caps cost more than the evaluations they save
  }

  int cells_touched() const { return int(cells_.size()); }
  int evaluations() const { return evaluations_; }

  Verdict run(const V& start, const V& target, double tol, Clock::time_point deadline) {
    using Item = std::pair<double, std::int64_t>;  // priority (smaller first), cell
    using Queue = std::priority_queue<Item, std::vector<Item>, std::greater<Item>>;
    Queue q[2];
    bool outside[2] = {false, false};
    const V aim[2] = {target, start};  // each flood heads for the other side or the boundary
    auto priority = [&](int side, std::int64_t c) {
      const V p = centre(c);
      double b = kInf;
      for (int a = 0; a < 3; ++a)
        b = std::min({b, p[a] - o_[a], o_[a] + s_ * double(n_[a] - 1) - p[a]});
      return std::min((p - aim[side]).norm(), b);
    };
    // Returns false when the floods meet.
    auto visit = [&](int side, std::int64_t c) {
      Cell& e = cell(c);
      if (e.seen & (1 << side)) return true;
      if (e.seen & (1 << (1 - side))) return false;
      e.seen |= char(1 << side);
      if (boundary(c)) outside[side] = true;
      q[side].push({priority(side, c), c});
      return true;
    };
    // Side 0: the start tip's cube (it holds the tip, which is at distance >= radius).
    // Cell keys are i + n0 (j + n1 k): a lattice beyond 2^62 cells gives no verdict.
    if (double(n_[0]) * double(n_[1]) * double(n_[2]) > 4e18) return Verdict::unknown;
    const std::int64_t c0 = nearest(start);
    if (c0 < 0 || !free(c0, -kInf, -1)) return Verdict::unknown;  // not expected: the tip is in the box and free
    visit(0, c0);
    // Side 1: every possibly free cube meeting the ball of radius tol around the target (a ball
    // that is not inside the lattice's cubes reaches the outside itself).
    {
      const double reach = tol + 0.5 * std::sqrt(3.0) * s_;
      for (int a = 0; a < 3; ++a)
        if (target[a] - tol < o_[a] || target[a] + tol > o_[a] + s_ * double(n_[a] - 1)) outside[1] = true;
      std::int64_t lo_i[3], hi_i[3];
      for (int a = 0; a < 3; ++a) {
        lo_i[a] = std::max<std::int64_t>(0, std::int64_t(std::floor((target[a] - reach - o_[a]) / s_)));
        hi_i[a] = std::min<std::int64_t>(n_[a] - 1, std::int64_t(std::ceil((target[a] + reach - o_[a]) / s_)));
      }
      for (std::int64_t k = lo_i[2]; k <= hi_i[2]; ++k)
        for (std::int64_t j = lo_i[1]; j <= hi_i[1]; ++j)
          for (std::int64_t i = lo_i[0]; i <= hi_i[0]; ++i) {
            const std::int64_t c = index(i, j, k);
            if ((centre(c) - target).norm() > reach || !free(c, -kInf, -1)) continue;
            if (!visit(1, c)) return Verdict::joined;
          }
    }
    std::int64_t pops = 0;
    for (;;) {
      if (outside[0] && outside[1]) return Verdict::joined;
      for (int side = 0; side < 2; ++side)
        if (!outside[side] && q[side].empty()) return Verdict::apart;
      for (int side = 0; side < 2; ++side) {
        if (outside[side]) continue;  // this side reaches everything outside: the other flood decides
        const std::int64_t c = q[side].top().second;
        q[side].pop();
        if ((++pops & 63) == 0 && Clock::now() > deadline) return Verdict::unknown;
        if (cells_.size() > max_cells_) return Verdict::unknown;
        // Lipschitz from the exact cell nearest in the chain (c itself, or the one its bound came from).
        const Cell& ec = cell(c);
        const std::int64_t anchor = ec.exact ? c : ec.anchor;
        const V pa = centre(anchor);
        const double da = cell(anchor).value;
        std::int64_t i, j, k;
        split(c, i, j, k);
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj)
            for (int dk = -1; dk <= 1; ++dk) {
              if (di == 0 && dj == 0 && dk == 0) continue;
              const std::int64_t ii = i + di, jj = j + dj, kk = k + dk;
              if (ii < 0 || jj < 0 || kk < 0 || ii >= n_[0] || jj >= n_[1] || kk >= n_[2]) continue;
              const std::int64_t nb = index(ii, jj, kk);
              const Cell* e = cells_.find(nb);
              if (e && (e->seen & (1 << side))) continue;  // (a cell is seen only when possibly free)
              if (!free(nb, da - (centre(nb) - pa).norm(), anchor)) continue;
              if (!visit(side, nb)) return Verdict::joined;
            }
      }
    }
  }

private:
  struct Cell {
    double value = -kInf;  // the exact clearance (capped) when exact, else a lower bound
    bool exact = false;
    char seen = 0;         // bit 0: reached from the start, bit 1: from the target
    std::int64_t anchor = -1;  // not exact: the exact cell the bound comes from
  };
  Cell& cell(std::int64_t c) {
    bool ins = false;
    return cells_.get(c, Cell{}, ins);
  }
  /// Possibly free: the exact clearance >= thr_, or the bound `lb` (the exact value at cell
  /// `anchor` less the distance) already says so.
  bool free(std::int64_t c, double lb, std::int64_t anchor) {
    Cell& e = cell(c);
    if (e.value >= thr_) return true;
    if (e.exact) return false;
    if (lb > e.value) e.value = lb, e.anchor = anchor;
    if (e.value >= thr_) return true;
    const double d = world_.point_distance(centre(c), cap_);
    e.value = std::isinf(d) ? cap_ : d;
    e.exact = true;
    ++evaluations_;
    return e.value >= thr_;
  }
  bool boundary(std::int64_t c) const {
    std::int64_t i, j, k;
    split(c, i, j, k);
    return i == 0 || j == 0 || k == 0 || i == n_[0] - 1 || j == n_[1] - 1 || k == n_[2] - 1;
  }
  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const { return i + n_[0] * (j + n_[1] * k); }
  void split(std::int64_t c, std::int64_t& i, std::int64_t& j, std::int64_t& k) const {
    i = c % n_[0];
    j = (c / n_[0]) % n_[1];
    k = c / (n_[0] * n_[1]);
  }
  V centre(std::int64_t c) const {
    std::int64_t i, j, k;
    split(c, i, j, k);
    return V(o_.x() + s_ * double(i), o_.y() + s_ * double(j), o_.z() + s_ * double(k));
  }
  /// The cube holding p (-1 outside the lattice).
  std::int64_t nearest(const V& p) const {
    std::int64_t id[3];
    for (int a = 0; a < 3; ++a) {
      id[a] = std::llround((p[a] - o_[a]) / s_);
      if (id[a] < 0 || id[a] >= n_[a]) return -1;
    }
    return index(id[0], id[1], id[2]);
  }

  const World3& world_;
  double s_;
  std::size_t max_cells_;
  V o_;
  std::int64_t n_[3] = {0, 0, 0};
  double thr_ = 0, cap_ = 0;
  int evaluations_ = 0;
  FlatMap<Cell> cells_;
};

// ------------------------------------------------------------------------------------------
// Checks

void check_finite3(const V& p, const std::string& name) {
  if (!p.allFinite()) detail::raise<InvalidArgument>(name, ": expected finite coordinates, got ", str(p));
}

void validate_scene3(const Scene3& scene) {
  using detail::raise;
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
  for (Eigen::Index k = 0; k < scene.start_backbone.rows(); ++k)
    check_finite3(scene.start_backbone.row(k).transpose(), detail::concat("start.backbone[", k, "]"));
  for (Eigen::Index k = 0; k + 1 < scene.start_backbone.rows(); ++k) {
    const double d = (scene.start_backbone.row(k + 1) - scene.start_backbone.row(k)).norm();
    if (std::abs(d - rb.link_length) > 1e-6 * rb.link_length)
      raise<InvalidArgument>("start.backbone[", k + 1, "]: expected link_length = ", rb.link_length,
                             " from the previous point (within 1e-6 relative), got ", d);
  }
  const double dz = scene.start_backbone(1, 2) - scene.start_backbone(0, 2);
  if (std::abs(dz) > 1e-6 * rb.link_length)
    raise<InvalidArgument>("start.backbone[1]: the first segment must lie in the base plane z = ",
                           scene.start_backbone(0, 2), " (|dz| <= 1e-6 link_length), got dz = ", dz);
  check_finite3(scene.target, "target");
  if (!(scene.tolerance > 0) || !std::isfinite(scene.tolerance))
    raise<InvalidArgument>("tolerance: expected a finite value > 0, got ", scene.tolerance);
}

/// The base-plane rule of this scene (see the header): the plane, the tolerance, and the
/// off-plane budget left for the reference.
FloorRule floor_rule(const Scene3& scene) {
  const PlanarRobot& rb = scene.robot;
  FloorRule f;
  f.z0 = scene.start_backbone(0, 2);
  f.tol = 1e-6 * rb.link_length;
  int m = 0;  // leading backbone segments in the plane
  while (m < rb.links && std::abs(scene.start_backbone(m + 1, 2) - f.z0) <= f.tol) ++m;
  f.start_on_floor = m == rb.links;
  f.budget = kOffPlaneReachFraction * rb.links * rb.link_length - double(rb.links - m) * rb.link_length;
  return f;
}

std::string plane_name(const FloorRule& f) { return detail::concat("the base plane z = ", f.z0); }

ReferenceResult3 finish(ReferenceResult3& r, Clock::time_point t0) {
  r.time_ms = 1e3 * seconds_since(t0);
  return std::move(r);
}

/// Fills the result's path fields from a feasible path.
void describe(ReferenceResult3& res, const World3& world, const Evaluator3& eval, const FloorRule& rule,
              const Path3& path, double half_width, double link_length) {
  const ReferenceCost c = eval(path);
  res.waypoints = detail::ref::to_points<3>(path);
  res.length = c.length;
  res.cost = c.total;
  res.max_turn_per_link = c.max_turn_per_link;
  res.min_distance = exact_min_distance(world, path, 1e-3 * link_length);
  res.min_clearance = res.min_distance - half_width;
  res.floor_arc = rule.start_on_floor ? rule.arc(path) : 0.0;
}

}  // namespace

double floor_arc(const Points3& path, double z0, double tol) {
  FloorRule f;
  f.z0 = z0;
  f.tol = tol;
  Path3 p;
  for (Eigen::Index k = 0; k < path.rows(); ++k) p.emplace_back(path.row(k).transpose());
  return f.arc(p);
}

ReferenceCost evaluate_reference_path(const Scene3& scene, const CollisionWorld3& world, const Points3& path,
                                      const ReferenceOptions& options) {
  validate_scene3(scene);
  detail::ref::validate_options(options);
  if (path.rows() < 2) detail::raise<InvalidArgument>("path: expected at least 2 points, got ", path.rows());
  Path3 pts;
  for (Eigen::Index k = 0; k < path.rows(); ++k) {
    pts.emplace_back(path.row(k).transpose());
    check_finite3(pts.back(), detail::concat("path[", k, "]"));
  }
  const Eigen::Index n = scene.start_backbone.rows();
  const V u = (scene.start_backbone.row(n - 1) - scene.start_backbone.row(n - 2)).transpose().normalized();
  const World3 w(world, scene.robot.link_length);
  const Evaluator3 eval(w, detail::ref::cost_params<3>(scene.robot, options, u), floor_rule(scene));
  ReferenceCost c = eval(pts);
  c.min_distance = exact_min_distance(w, pts, 1e-3 * scene.robot.link_length);
  return c;
}

ReferenceResult3 plan_reference_path(const Scene3& scene, const CollisionWorld3& cworld, const ReferenceOptions& options) {
  const Clock::time_point t0 = Clock::now();
  validate_scene3(scene);
  detail::ref::validate_options(options);
  const Clock::time_point deadline = detail::ref::after(t0, options.time_limit);
  const PlanarRobot& rb = scene.robot;
  const double L = rb.link_length;
  const World3 world(cworld, L);
  const FloorRule rule = floor_rule(scene);
  const V tip = scene.start_backbone.row(rb.links).transpose();
  V u = (scene.start_backbone.row(rb.links) - scene.start_backbone.row(rb.links - 1)).transpose();
  if (rule.start_on_floor) u.z() = 0.0;  // the last link lies in the plane: leave along it exactly
  u.normalize();
  const CostParams3 cp = detail::ref::cost_params<3>(rb, options, u);
  const Evaluator3 eval(world, cp, rule);
  const double r = cp.r_tip;

  ReferenceResult3 res;
  res.tip_radius = r;
  res.z0 = rule.z0;
  res.off_plane_budget = rule.budget;
  if (!(rule.budget > 0)) {
    res.message = detail::concat("the base-plane rule leaves no reach: the start backbone leaves ", plane_name(rule),
                                 " so early that its own off-plane part exceeds ", kOffPlaneReachFraction,
                                 " of the reach links x link_length = ", rb.links * L);
    return finish(res, t0);
  }

  // Start tip: the robot must be clear there.
  {
    const Distance3 d = cworld.nearest_point(tip);
    if (!(d.distance > rb.half_width)) {
      res.message = detail::concat("the start tip ", str(tip), " is in collision with obstacles[", d.index,
                                   "]: distance ", d.distance, " <= half_width ", rb.half_width);
      return finish(res, t0);
    }
  }
  // Target: inside a solid, too close to something, or fine; within tolerance we may move it.
  V end = scene.target;
  {
    const Distance3 dt = cworld.nearest_point(end);
    if (dt.distance < r) {
      const std::string what = detail::concat("obstacles[", dt.index, "]");
      if (dt.distance < 0) {
        res.message = detail::concat("the target ", str(end), " lies inside ", what, " (", -dt.distance, " deep)");
        return finish(res, t0);
      }
      // The freest point on spheres of growing radius within the tolerance (Fibonacci directions).
      bool moved = false;
      for (int ir = 1; ir <= 8 && !moved; ++ir) {
        const double rad = scene.tolerance * ir / 8.0;
        double best = -kInf;
        V best_p = end;
        for (int ia = 0; ia < 64; ++ia) {
          const double zc = 1.0 - (2.0 * ia + 1.0) / 64.0, rc = std::sqrt(std::max(0.0, 1.0 - zc * zc));
          const double ph = ia * kPi * (3.0 - std::sqrt(5.0));
          const V p = scene.target + rad * V(rc * std::cos(ph), rc * std::sin(ph), zc);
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
        res.message = detail::concat("the target ", str(end), " is ", dt.distance, " from ", what,
                                     ": the tip ball (radius ", r, ") does not fit there nor anywhere within the tolerance ",
                                     scene.tolerance);
        return finish(res, t0);
      }
      res.message = detail::concat("the target is ", dt.distance, " from ", what, "; the path ends at ", str(end), ", ",
                                   (end - scene.target).norm(), " from it (within tolerance)");
    }
  }
  // The base-plane rule, at once where it obviously decides.
  {
    const double need = rule.start_on_floor ? std::abs(end.z() - rule.z0) : (end - tip).norm();
    if (need > rule.budget) {
      res.message = detail::concat(
          "the base-plane rule makes the target unreachable: the target is ", need,
          rule.start_on_floor ? std::string(" from ") + plane_name(rule) : std::string(" from the start tip (whose backbone leaves the plane)"),
          ", farther than the off-plane reach ", rule.budget, " (", kOffPlaneReachFraction,
          " of links x link_length less what the start backbone already spends off the plane)");
      return finish(res, t0);
    }
  }
  // The first segment leaves along the last link: the longest lead up to L/2 that is free.
  const double thr0 = std::min(r, world.point_distance(tip));
  double lead = 0.0;
  for (double a = 0.5 * L; a >= 0.05 * L * 0.999; a *= 0.5) {
    if (world.segment_distance(tip, V(tip + a * u), thr0) >= thr0 && world.point_distance(V(tip + a * u)) >= r) {
      lead = a;
      break;
    }
  }
  if (lead == 0.0) {
    res.message = detail::concat("the tip cannot move forward along its last link from ", str(tip),
                                 ": something lies within ", 0.05 * L, " ahead of it");
    return finish(res, t0);
  }
  V w1 = tip + lead * u;
  if (rule.start_on_floor) w1.z() = rule.z0;
  const double air_budget = rule.start_on_floor ? rule.budget : rule.budget - lead;

  // Region: the start and the target grown by the obstacles near them
  // (detail::ref::grow_region), padded; every obstacle's box when that region has no grid path.
  V lo = V::Constant(kInf), hi = V::Constant(-kInf);
  for (Eigen::Index k = 0; k < scene.start_backbone.rows(); ++k) {
    lo = lo.cwiseMin(V(scene.start_backbone.row(k).transpose()));
    hi = hi.cwiseMax(V(scene.start_backbone.row(k).transpose()));
  }
  lo = lo.cwiseMin(end);
  hi = hi.cwiseMax(end);
  const double pad = std::max(2 * L, 4 * r);
  std::vector<std::pair<V, V>> boxes(std::size_t(cworld.size()));
  V full_lo = lo, full_hi = hi;
  for (int i = 0; i < cworld.size(); ++i) {
    cworld.obstacle_bounds(i, boxes[std::size_t(i)].first, boxes[std::size_t(i)].second);
    full_lo = full_lo.cwiseMin(boxes[std::size_t(i)].first);
    full_hi = full_hi.cwiseMax(boxes[std::size_t(i)].second);
  }
  full_lo -= V::Constant(pad);
  full_hi += V::Constant(pad);
  const bool partial = detail::ref::grow_region<3>(boxes, lo, hi, pad);

  // ---- grid planner
  Path3 grid_path;
  std::string grid_message;
  // The proof that no corridor exists (once per call, on the full box): at the radius of
  // options.proof_tip_margin (at most r), and never above the start tip's own distance (the first
  // segment may begin closer than r_tip).
  bool proof_ran = false, proven = false;
  const double proof_r = std::min({r, options.proof_tip_margin >= 0 ? rb.half_width + options.proof_tip_margin : r,
                                   world.point_distance(tip)});
  auto try_proof = [&]() {
    if (!options.prove_no_corridor || proof_ran || Clock::now() > deadline) return;
    proof_ran = true;
    CorridorProof proof(world, full_lo, full_hi, kProofCellFraction * proof_r, proof_r,
                        std::size_t(options.max_grid_cells));
    proven = proof.run(tip, scene.target, scene.tolerance, deadline) == CorridorProof::Verdict::apart;
    res.grid_cells += proof.cells_touched();
    res.grid_evaluations += proof.evaluations();
    if (!proven) return;
    res.no_corridor_radius = proof_r;
    grid_message = detail::concat("no corridor wide enough for the tip ball (radius ", r,
                                  ") leads from the start to the target at any resolution: proven for every tip radius >= ",
                                  proof_r, " (cubes of ", kProofCellFraction * proof_r,
                                  " that might hold a free point leave the start tip and the target's tolerance ball apart)");
  };
  // The grid path of an outcome, shortcut, pruned and filleted (empty when it fails its own check).
  auto finish_grid = [&](const GridOutcome3& go) -> Path3 {
    using detail::ref::shortcut;
    Path3 fp = go.floor_part, ap = go.air_part;
    if (!fp.empty()) fp = shortcut<3>(world, shortcut<3>(world, fp, r, cp.band, 0.0, deadline), r, cp.band, 0.0, deadline);
    ap = shortcut<3>(world, shortcut<3>(world, ap, r, cp.band, 0.0, deadline), r, cp.band, 0.0, deadline);
    Path3 p{tip};
    p.insert(p.end(), fp.begin(), fp.end());
    p.insert(p.end(), ap.begin() + (fp.empty() ? 0 : 1), ap.end());
    p = detail::ref::prune<3>(eval, p, deadline);
    // Fillets on each side of the departure point (it stays), so that the plane's part stays in it.
    std::size_t dep = p.size() - 1;
    if (rule.start_on_floor) {
      for (std::size_t k = 0; k + 1 < p.size(); ++k)
        if (std::abs(p[k + 1].z() - rule.z0) > rule.tol) {
          dep = k;
          break;
        }
    } else {
      dep = 0;
    }
    Path3 a(p.begin(), p.begin() + std::ptrdiff_t(dep) + 1), b(p.begin() + std::ptrdiff_t(dep), p.end());
    a = detail::ref::fillet<3>(world, a, r, cp.allow, L, deadline);
    b = detail::ref::fillet<3>(world, b, r, cp.allow, L, deadline);
    Path3 q = a;
    q.insert(q.end(), b.begin() + 1, b.end());
    q = detail::ref::prune<3>(eval, q, deadline);
    // Every step keeps feasibility; the evaluator is the judge (a fillet could lengthen the off-plane end).
    return eval(q).feasible ? q : (eval(p).feasible ? p : Path3{});
  };
  // One level: the search, and the budget's reruns (see the header).
  struct Level {
    GridOutcome3 go;
    bool rule_blocks = false;
  };
  auto run_level = [&](Grid3& grid, bool verdict) {
    Level lv;
    GridOutcome3& go = lv.go;
    go = grid.search(w1, end, air_budget, rule.start_on_floor, true, deadline);
    if (!go.found && go.pruned && !go.timed_out && !go.out_of_cells) {
      // The budget cut branches: search off the plane by pure length (exact budget test), and
      // if that fails too, without the budget, to tell the rule from the corridor (not on the
      // coarse level, which gives no verdict).
      go = grid.search(w1, end, air_budget, rule.start_on_floor, false, deadline);
      if (verdict && !go.found && go.pruned && !go.timed_out && !go.out_of_cells) {
        const GridOutcome3 free = grid.search(w1, end, kInf, false, false, deadline);
        lv.rule_blocks = free.found;
        go.timed_out = free.timed_out;
        go.out_of_cells = free.out_of_cells;
      }
    }
    return lv;
  };
  auto grid_search = [&]() {
    grid_path.clear();
    if (!proven) grid_message.clear();
    if (proven) return;
    const bool automatic = !(options.grid_resolution > 0);
    double h = automatic ? std::max(r, 0.05 * L) / 2 : options.grid_resolution;
    // Coarse to fine (automatic resolution only; see the header): the coarse level's path gives
    // way when the optimistic h grid's lower bound proves it more than kCoarseAcceptFactor times
    // what the h grid could find (it stands when the bound proves nothing within its cells);
    // then levels 0 (h) and 1 (h / 2) run as without it, and the coarse path is used only when
    // they find none. A coarse level that finds nothing leaves no trace.
    Path3 coarse_path;
    std::optional<Grid3> fine;  // the h grid: its cells' clearances serve the bound and level 0
    if (automatic) {
      Grid3 grid(world, lo, hi, rule.z0, kCoarseGridFactor * h, r, cp.band, std::size_t(options.max_grid_cells));
      const Level lv = run_level(grid, false);
      res.grid_cells += grid.cells_touched();
      res.grid_evaluations += grid.evaluations();
      if (lv.go.found) coarse_path = finish_grid(lv.go);
      if (coarse_path.empty()) {
        if (!lv.go.timed_out) try_proof();
        if (proven) return;
      } else {
        double lc = 0.0;
        for (std::size_t k = 0; k + 1 < coarse_path.size(); ++k) lc += (coarse_path[k + 1] - coarse_path[k]).norm();
        // The h grid's path runs tip -> w1 -> its cells -> end: compare lead + the bound. The
        // bound may touch as many cells as the coarse search did; without a verdict by then the
        // coarse path stands.
        fine.emplace(world, lo, hi, rule.z0, h, r, cp.band, std::size_t(options.max_grid_cells));
        const double stop = lc / kCoarseAcceptFactor - lead;
        const double bound = fine->lower_bound(w1, end, rule.start_on_floor, stop,
                                               std::size_t(std::max(grid.cells_touched(), 1000)), deadline);
        if (bound >= stop || bound < 0) {
          grid_path = std::move(coarse_path);
          res.grid_cells += fine->cells_touched();
          res.grid_evaluations += fine->evaluations();
          return;
        }
      }
    }
    for (int level = 0; level < 2 && grid_path.empty(); ++level) {
      std::optional<Grid3> own;
      if (level > 0 || !fine) own.emplace(world, lo, hi, rule.z0, h, r, cp.band, std::size_t(options.max_grid_cells));
      Grid3& grid = own ? *own : *fine;
      const Level lv = run_level(grid, true);
      const GridOutcome3& go = lv.go;
      res.grid_cells += grid.cells_touched();
      res.grid_evaluations += grid.evaluations();
      if (go.found) {
        grid_path = finish_grid(go);
        if (grid_path.empty()) grid_message = "internal: the grid path failed its own check";
        break;
      }
      const double hh = grid.h();
      if (go.timed_out) {
        grid_message = detail::concat("time limit reached in the 3-D grid search (resolution ", hh, ", ",
                                      grid.cells_touched(), " cells touched)");
        break;
      }
      if (go.out_of_cells) {
        grid_message = detail::concat("the 3-D grid search touched max_grid_cells = ", options.max_grid_cells,
                                      " cells (resolution ", hh, ") without a verdict; raise max_grid_cells");
        if (!automatic && coarse_path.empty()) try_proof();
        break;
      }
      if (lv.rule_blocks) {
        grid_message = detail::concat("the base-plane rule makes the target unreachable: a tip path exists, but none "
                                      "whose part off ", plane_name(rule), " is at most ", rule.budget, " long (",
                                      kOffPlaneReachFraction, " of links x link_length); the base would have to leave the plane");
        break;
      }
      std::string msg = !go.message.empty()
                            ? go.message
                            : detail::concat("no corridor wide enough for the tip ball (radius ", r,
                                             ") leads from the start to the target (grid resolution ", hh, ")",
                                             std::isinf(go.closest_gap)
                                                 ? std::string()
                                                 : detail::concat("; the closest reachable point is ", str(go.closest),
                                                                  ", ", go.closest_gap, " from the start"));
      if (level == 1) {
        grid_message += detail::concat("; a finer grid (resolution ", hh, ") found none either");
        break;
      }
      grid_message = msg;
      if (!automatic && coarse_path.empty()) {
        try_proof();
        if (proven) return;
      }
      // One finer try (a corridor narrower than about one cell may have been missed); the
      // deadline, not a prediction of its time, stops it.
      h /= 2;
    }
    if (grid_path.empty() && !coarse_path.empty()) {
      // The fine levels found none (or ran out of cells or time): the coarse path stands.
      grid_path = std::move(coarse_path);
      grid_message.clear();
    }
  };
  grid_search();
  if (grid_path.empty() && partial && Clock::now() <= deadline) {
    lo = full_lo;
    hi = full_hi;
    grid_search();
  }

  ReferenceCost best_cost;
  Path3 best_path;
  std::string method;
  if (!grid_path.empty()) {
    best_cost = eval(grid_path);
    res.grid_cost = best_cost.total;
    best_path = grid_path;
    method = "grid";
  }
  // A proof that no corridor exists covers PS-ABC too (no path of any shape).
  const bool run_psabc = !proven && options.max_iterations > 0 && Clock::now() <= deadline &&
                         (options.method == ReferenceMethod::psabc ||
                          (options.method == ReferenceMethod::automatic && !grid_path.empty()));
  if (run_psabc) {
    Path3 seed_path = grid_path;
    if (seed_path.empty()) seed_path = {tip, w1, end};
    const int K = detail::ref::waypoint_count<3>(options, seed_path, L);
    const std::vector<double> x0 = detail::ref::encode_seed<3>(seed_path, tip, K);
    // Bounds: the region; the leading waypoints on the plane keep z = z0 exactly.
    std::vector<double> clo, chi;
    bool floor_run = rule.start_on_floor;
    for (int k = 0; k < K; ++k) {
      const double z = x0[std::size_t(1 + 3 * k + 2)];
      floor_run = floor_run && z == rule.z0;
      for (int c = 0; c < 3; ++c) {
        const bool pin = c == 2 && floor_run;
        clo.push_back(pin ? rule.z0 : lo[c]);
        chi.push_back(pin ? rule.z0 : hi[c]);
      }
    }
    // The evaluation budget as an iteration cap (each iteration evaluates `population` paths).
    ReferenceOptions popt = options;
    popt.max_iterations = detail::ref::iterations_within(
        options, options.max_evaluations < 0 ? kPsabcEvaluations3 : options.max_evaluations);
    detail::ref::Psabc<3, Evaluator3> opt(eval, popt, tip, u, L);
    opt.set_end(end);
    const detail::ref::PsabcOutcome<3> po = opt.run(x0, clo, chi, deadline);
    res.iterations = po.iterations;
    res.evaluations = po.evaluations;
    detail::ref::adopt_psabc<3>(po, best_path, best_cost, method, res.message);
  }
  if (best_path.empty()) {
    res.message = detail::ref::not_found_message(grid_message, !proven && options.method == ReferenceMethod::psabc, res.message);
    return finish(res, t0);
  }
  res.found = true;
  res.method = method;
  describe(res, world, eval, rule, best_path, rb.half_width, L);
  return finish(res, t0);
}

ReferenceResult3 reference_for_scene(const Scene3& scene, const CollisionWorld3& world, const ReferenceOptions& options) {
  if (!scene.reference) return plan_reference_path(scene, world, options);
  const Clock::time_point t0 = Clock::now();
  validate_scene3(scene);
  detail::ref::validate_options(options);
  const Points3& ref = *scene.reference;
  if (ref.rows() < 2) detail::raise<InvalidArgument>("reference: expected at least 2 points, got ", ref.rows());
  Path3 pts;
  for (Eigen::Index k = 0; k < ref.rows(); ++k) {
    pts.emplace_back(ref.row(k).transpose());
    check_finite3(pts.back(), detail::concat("reference[", k, "]"));
  }
  const Eigen::Index n = scene.start_backbone.rows();
  const V u = (scene.start_backbone.row(n - 1) - scene.start_backbone.row(n - 2)).transpose().normalized();
  const World3 w(world, scene.robot.link_length);
  const FloorRule rule = floor_rule(scene);
  const CostParams3 cp = detail::ref::cost_params<3>(scene.robot, options, u);
  const Evaluator3 eval(w, cp, rule);
  ReferenceResult3 res;
  res.found = true;
  res.method = "scene";
  res.tip_radius = cp.r_tip;
  res.z0 = rule.z0;
  res.off_plane_budget = rule.budget;
  describe(res, w, eval, rule, pts, scene.robot.half_width, scene.robot.link_length);
  const ReferenceCost c = eval(pts);
  if (!c.feasible)
    res.message = detail::concat("the scene's reference comes within ", res.min_distance,
                                 " of an obstacle (tip ball radius ", cp.r_tip, ") or leaves ", plane_name(rule),
                                 " for more than ", rule.budget, " (off-plane part ", res.length - res.floor_arc,
                                 "); used as given");
  res.time_ms = 1e3 * seconds_since(t0);
  return res;
}

}  // namespace hrmplan
