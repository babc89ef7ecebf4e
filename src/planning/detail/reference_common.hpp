#pragma once
// The dimension-free parts of the tip reference planners (reference_path.cpp in the plane,
// reference_path3.cpp in 3-D): option checks, the cost's turning terms, pruning, shortcutting,
// filleting, and the PS-ABC optimiser with its seed encoding, templated on the dimension N of
// the points (2 or 3). The planar planner's documentation (planning/reference_path.hpp) is the
// reference for every algorithm here; in the plane these templates compute exactly what the
// planar planner always computed (the N = 2 branches keep its arithmetic, so its results are
// unchanged bit for bit).
//
// A `World` is anything with
//   double point_distance(const Vec<N>& p) const;                        // signed, exact
//   double segment_distance(const Vec<N>& p, const Vec<N>& q, double cutoff) const;
//     // >= cutoff only when the segment is proven at least `cutoff` from everything
// and an `Eval` anything with `ReferenceCost operator()(const std::vector<Vec<N>>&) const`.

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/reference_path.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products (3-D turning angles, fillet planes)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

namespace hrmplan::detail::ref {

using Clock = std::chrono::steady_clock;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.14159265358979323846;

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int N>
using Path = std::vector<Vec<N>>;

inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
inline Clock::time_point after(Clock::time_point t0, double seconds) {
  return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

/// The box of the reference grid: the box [lo, hi] of the start backbone and the target, grown
/// by every obstacle box (boxes[i] = {lo, hi}, one per obstacle or wall) that comes within `pad`
/// of it, again and again (a chain of obstacles that touch joins whole), then padded by `pad`.
/// What nothing near the way touches (a far part of a big scene) stays out, so it does not
/// enlarge the grid; the caller falls back to every box when the grid finds no path in it.
/// After `max_passes` growth passes (a long chain), every box joins. Returns whether some box
/// stayed out.
template <int N>
bool grow_region(const std::vector<std::pair<Vec<N>, Vec<N>>>& boxes, Vec<N>& lo, Vec<N>& hi, double pad,
                 int max_passes = 64) {
  std::vector<char> in(boxes.size(), 0);
  bool changed = true;
  for (int pass = 0; changed; ++pass) {
    changed = false;
    const bool all = pass >= max_passes;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (in[i]) continue;
      const Vec<N>& a = boxes[i].first;
      const Vec<N>& b = boxes[i].second;
      // the gap between the boxes, per axis (0 where they overlap)
      const Vec<N> gap = (a - hi).cwiseMax(lo - b).cwiseMax(Vec<N>::Zero());
      if (all || gap.squaredNorm() <= pad * pad) {
        in[i] = 1;
        lo = lo.cwiseMin(a);
        hi = hi.cwiseMax(b);
        changed = true;
      }
    }
  }
  lo -= Vec<N>::Constant(pad);
  hi += Vec<N>::Constant(pad);
  for (char c : in)
    if (!c) return true;
  return false;
}

/// Checks every field of the options (names the bad one). Defined in reference_path.cpp.
void validate_options(const ReferenceOptions& o);

/// Resolved numeric parameters of the cost (see reference_path.hpp).
template <int N>
struct CostParams {
  double r_tip = 0, band = 0, w_clear = 0, w_turn = 0, w_excess = 0;
  double allow = 0;        // turning allowed per link length (rad)
  double link_length = 0;
  double step = 0;         // sampling step of the clearance integral
  Vec<N> heading = Vec<N>::UnitX();  // start heading (the last link's direction)
};

/// The options' tip radius, band, weights and sampling step for `robot`, leaving along `heading`.
template <int N>
CostParams<N> cost_params(const PlanarRobot& rb, const ReferenceOptions& o, const Vec<N>& heading) {
  CostParams<N> p;
  const double margin = o.tip_margin >= 0 ? o.tip_margin : 0.02 * rb.link_length;
  p.r_tip = rb.half_width + margin;
  p.band = o.clearance_band > 0 ? o.clearance_band : (rb.half_width > 0 ? rb.half_width : 0.2 * rb.link_length);
  p.w_clear = o.w_clearance;
  p.w_turn = o.w_turn;
  p.w_excess = o.w_excess;
  p.allow = o.turn_allowance * rb.joint_limit;
  p.link_length = rb.link_length;
  p.step = std::max(p.r_tip, 0.05 * rb.link_length) / 2;
  p.heading = heading;
  return p;
}

/// Turning angle from direction a to direction b (unit vectors): signed (counter-clockwise
/// positive) in the plane, unsigned in 3-D.
template <int N>
double turn_angle(const Vec<N>& a, const Vec<N>& b) {
  if constexpr (N == 2) {
    return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  } else {
    return std::atan2(a.cross(b).norm(), a.dot(b));
  }
}

/// The turning terms of the cost: theta_i at every vertex (the start heading counts at vertex 0)
/// and T_i, the turning that falls within one link length of arc from vertex i. In the plane
/// T_i is the largest |sum of consecutive signed turns| (the paper's planar bends); in 3-D,
/// where turns do not add as numbers, it is the largest angle between the direction entering
/// vertex i and the direction leaving a vertex within one link length after it (the same
/// quantity wherever the plane's partial sums stay within pi).
template <int N>
void turning_terms(const CostParams<N>& p, const Path<N>& pts, ReferenceCost& c) {
  std::vector<double> theta, s;
  std::vector<Vec<N>> in_dir, out_dir;
  Vec<N> prev_dir = p.heading;
  double arc = 0.0, sum_sq = 0.0;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const Vec<N> d = pts[k + 1] - pts[k];
    const double len = d.norm();
    if (!(len > 1e-12 * p.link_length)) continue;  // a repeated point turns nothing
    const Vec<N> dir = d / len;
    const double th = turn_angle<N>(prev_dir, dir);
    theta.push_back(th);
    s.push_back(arc);
    if constexpr (N != 2) {
      in_dir.push_back(prev_dir);
      out_dir.push_back(dir);
    }
    sum_sq += th * th;
    prev_dir = dir;
    arc += len;
  }
  double excess = 0.0, max_t = 0.0;
  for (std::size_t i = 0; i < theta.size(); ++i) {
    double sum = 0.0, t = 0.0;
    for (std::size_t j = i; j < theta.size() && s[j] - s[i] < p.link_length; ++j) {
      if constexpr (N == 2) {
        sum += theta[j];
        t = std::max(t, std::abs(sum));
      } else {
        t = std::max(t, turn_angle<N>(in_dir[i], out_dir[j]));
      }
    }
    max_t = std::max(max_t, t);
    const double e = std::max(0.0, t - p.allow) / p.allow;
    excess += e * e;
  }
  c.turning = p.w_turn * p.link_length * sum_sq;
  c.excess = p.w_excess * p.link_length * excess;
  c.max_turn_per_link = max_t;
}

/// Greedy shortcutting: from each kept vertex, extend to the farthest vertex that a straight
/// segment reaches with at least the clearance of the stretch it replaces (capped at r_tip + band)
/// less `slack` (one grid cell: a straight chord cannot keep the clearance of cell centres that
/// follow a curved wall), and never less than r_tip. The result is a subsequence of `in`.
template <int N, class World>
Path<N> shortcut(const World& world, const Path<N>& in, double r, double band, double slack, Clock::time_point deadline) {
  if (in.size() <= 2 || Clock::now() > deadline) return in;
  std::vector<double> cl(in.size());
  for (std::size_t k = 0; k < in.size(); ++k) cl[k] = world.point_distance(in[k]);
  Path<N> out{in.front()};
  std::size_t i = 0;
  while (i + 1 < in.size()) {
    std::size_t j = i + 1;
    double stretch = std::min(cl[i], cl[j]);
    // Past the deadline, stop extending: every kept edge is already free (grid edges are). The
    // clock is read before every extension: one segment proof against meshes can cost
    // milliseconds, and reading it only every 64th j never read it when extensions kept failing
    // early (pipe3d's grown reference overran a 0.5 s limit by 10 s here).
    while (j + 1 < in.size() && Clock::now() <= deadline) {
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
template <int N, class Eval>
Path<N> prune(const Eval& eval, Path<N> p, Clock::time_point deadline) {
  if (Clock::now() > deadline) return p;
  double cost = eval(p).total;
  for (std::size_t i = 2; i + 1 < p.size() && Clock::now() <= deadline;) {
    Path<N> q = p;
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
/// the first segment, so the path still leaves along the last link. In 3-D each fillet lies in
/// the plane of its two segments (so fillets of a path in a plane stay in that plane).
template <int N, class World>
Path<N> fillet(const World& world, const Path<N>& in, double r, double allow, double link_length,
               Clock::time_point deadline) {
  using V = Vec<N>;
  if (in.size() <= 2 || Clock::now() > deadline) return in;
  Path<N> out{in[0]};
  const double r0 = 1.1 * link_length / allow;
  for (std::size_t k = 1; k + 1 < in.size(); ++k) {
    const V p = out.back(), q = in[k], n = in[k + 1];
    const V u1 = q - p, u2 = n - q;
    const double l1 = u1.norm(), l2 = u2.norm();
    const double th = (l1 > 0 && l2 > 0) ? turn_angle<N>(u1, u2) : 0.0;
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
      Path<N> arc{a};
      if constexpr (N == 2) {
        const V nrm = th > 0 ? V(-u1.y(), u1.x()) / l1 : V(u1.y(), -u1.x()) / l1;
        const V c = a + rr * nrm;
        const double a0 = std::atan2(a.y() - c.y(), a.x() - c.x());
        for (int i = 1; i < m; ++i) arc.push_back(c + rr * V(std::cos(a0 + th * i / m), std::sin(a0 + th * i / m)));
      } else {
        const V t1 = u1 / l1;
        const V nrm = (u2 / l2 - t1.dot(u2 / l2) * t1).normalized();  // in-plane, towards the turn
        const V c = a + rr * nrm;
        for (int i = 1; i < m; ++i) {
          const double ph = th * i / m;
          arc.push_back(c + rr * (std::sin(ph) * t1 - std::cos(ph) * nrm));
        }
      }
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

template <int N>
struct PsabcOutcome {
  Path<N> best;
  ReferenceCost cost;
  int iterations = 0, evaluations = 0;
};

/// Adopts PS-ABC's path when it is feasible and cheaper than the grid path (or there is none);
/// a PS-ABC run that found nothing feasible while the grid path stands adds a note to `notes`.
template <int N>
void adopt_psabc(const PsabcOutcome<N>& po, Path<N>& best_path, ReferenceCost& best_cost, std::string& method,
                 std::string& notes) {
  if (po.cost.feasible && (best_path.empty() || po.cost.total < best_cost.total)) {
    best_path = po.best;
    best_cost = po.cost;
    method = "psabc";
  } else if (!po.cost.feasible && !best_path.empty()) {
    notes += std::string(notes.empty() ? "" : "; ") +
             "PS-ABC found no collision-free path better than the grid path; the grid path is returned";
  }
}

/// The message of a reference that was not found: the reason first (plan_dse reads its prefix,
/// e.g. "no corridor", to decide on a retry with a smaller tip margin), earlier notes after.
inline std::string not_found_message(std::string why, bool psabc_requested, const std::string& notes) {
  if (psabc_requested) why += (why.empty() ? "" : "; ") + std::string("PS-ABC found no collision-free path either");
  return notes.empty() ? why : why + "; " + notes;
}

/// The PS-ABC optimiser (reference_path.hpp) over the vector [lead, K waypoints of N
/// coordinates]. Each coordinate has its own bounds [lo, hi] (a coordinate with lo = hi is held
/// there exactly: the 3-D planner pins the height of waypoints on the base plane).
template <int N, class Eval>
class Psabc {
public:
  Psabc(const Eval& eval, const ReferenceOptions& opt, const Vec<N>& tip, const Vec<N>& heading, double link_length)
      : eval_(eval), opt_(opt), tip_(tip), u_(heading), L_(link_length) {}

  /// Bounds of the waypoint coordinates (K N values each, waypoint by waypoint); the lead's
  /// bounds [0.05, 2] L are added here.
  PsabcOutcome<N> run(const std::vector<double>& seed, const std::vector<double>& coord_lo,
                      const std::vector<double>& coord_hi, Clock::time_point deadline) {
    const std::size_t D = seed.size();
    const int Np = opt_.population;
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
      lo_[d] = coord_lo[d - 1];
      hi_[d] = coord_hi[d - 1];
    }
    const double sigma0 = 0.25 * L_;

    const std::size_t NN = std::size_t(Np);
    std::vector<std::vector<double>> x(NN, seed), v(NN, std::vector<double>(D, 0.0));
    std::vector<std::vector<double>> pb(NN);
    std::vector<double> pcost(NN, kInf);
    std::vector<int> age(NN, 0);
    PsabcOutcome<N> out;
    // Initial colony: the seed itself, then perturbations of growing spread around it.
    for (int i = 0; i < Np; ++i) {
      auto& xi = x[std::size_t(i)];
      if (i > 0 && Clock::now() > deadline) {  // no time: the colony is what was evaluated so far
        for (int k = i; k < Np; ++k) pb[std::size_t(k)] = x[std::size_t(k)];
        break;
      }
      if (i > 0) {
        const double s = sigma0 * double(i) / double(std::max(1, Np - 1));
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
      for (int r = 0; r < Np; ++r) cum_rank[std::size_t(r)] = (acc += double(Np - r));
      bool late = false;
      for (int i = 0; i < Np; ++i) {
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
          std::size_t k = std::size_t(std::uniform_int_distribution<int>(0, Np - 2)(rng));
          if (k >= s) ++k;
          std::vector<double> cand = pb[s];
          // One "dimension" of the food source: the lead (j = 0) or waypoint j (its N coordinates).
          const std::size_t nw = (D - 1) / N;
          const std::size_t j = std::size_t(std::uniform_int_distribution<std::size_t>(0, nw)(rng));
          const std::size_t d0 = j == 0 ? 0 : N * (j - 1) + 1, d1 = j == 0 ? 1 : N * j + 1;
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
        for (std::size_t q = 0; q < std::size_t(Np); ++q)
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

  Path<N> decode(const std::vector<double>& xv) const {
    Path<N> pts;
    pts.reserve(xv.size() / N + 2);
    pts.push_back(tip_);
    pts.push_back(tip_ + xv[0] * u_);
    for (std::size_t d = 1; d + N - 1 < xv.size(); d += N) pts.push_back(Eigen::Map<const Vec<N>>(xv.data() + d));
    pts.push_back(end_);
    return pts;
  }
  void set_end(const Vec<N>& e) { end_ = e; }

private:
  double evaluate(const std::vector<double>& xv, PsabcOutcome<N>& out) const {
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

  const Eval& eval_;
  const ReferenceOptions& opt_;
  Vec<N> tip_, u_, end_ = Vec<N>::Zero();
  double L_;
  std::vector<double> lo_, hi_, vmax_;
};

/// Encodes a path [tip, W1, q_1..q_m, end] as the optimiser's vector [lead, K waypoints]:
/// exact (extra points on the longest segments) when m <= K, arc-length resampled otherwise.
template <int N>
std::vector<double> encode_seed(const Path<N>& path, const Vec<N>& tip, int K) {
  using V = Vec<N>;
  std::vector<double> x{(path[1] - tip).norm()};
  const Path<N> free_part(path.begin() + 1, path.end());  // W1 .. end
  const int m = int(free_part.size()) - 2;
  Path<N> pts;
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
      pts.push_back(V(free_part[k] + t * (free_part[k + 1] - free_part[k])));
    }
  }
  for (const V& p : pts)
    for (int c = 0; c < N; ++c) x.push_back(p[c]);
  return x;
}

/// PS-ABC's iterations within a budget of cost evaluations: the colony (population paths)
/// first, then `population` an iteration; a budget <= 0 leaves max_iterations as it is.
inline int iterations_within(const ReferenceOptions& options, int max_evaluations) {
  if (max_evaluations <= 0) return options.max_iterations;
  return std::min(options.max_iterations, std::max(0, (max_evaluations - options.population) / options.population));
}

/// The automatic waypoint count: the seed's corners plus one per 1.5 link lengths, in [3, 32].
template <int N>
int waypoint_count(const ReferenceOptions& options, const Path<N>& seed_path, double link_length) {
  const int corners = int(seed_path.size()) - 3;
  double len = 0.0;
  for (std::size_t k = 0; k + 1 < seed_path.size(); ++k) len += (seed_path[k + 1] - seed_path[k]).norm();
  return options.waypoints > 0 ? options.waypoints
                               : std::clamp(std::max(corners, int(std::ceil(len / (1.5 * link_length)))), 3, 32);
}

/// Rows of points.
template <int N>
Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor> to_points(const Path<N>& pts) {
  Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor> out(Eigen::Index(pts.size()), N);
  for (std::size_t k = 0; k < pts.size(); ++k) out.row(Eigen::Index(k)) = pts[k].transpose();
  return out;
}

}  // namespace hrmplan::detail::ref
