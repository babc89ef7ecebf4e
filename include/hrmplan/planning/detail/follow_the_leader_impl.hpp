#pragma once
// Bodies of planning/follow_the_leader.hpp (included at its bottom).
#include "hrmplan/core/numeric_range.hpp"


#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace hrmplan {

namespace detail {

// Angle from direction a to direction b, counter-clockwise positive, in (-pi, pi].
template <class Scalar>
Scalar relative_angle(const Eigen::Matrix<Scalar, 2, 1>& a, const Eigen::Matrix<Scalar, 2, 1>& b) {
  using std::atan2;
  const Scalar cross = a.x() * b.y() - a.y() * b.x();
  const Scalar dot = a.dot(b);
  Scalar t = atan2(cross, dot);
  const Scalar pi = Scalar(3.14159265358979323846);
  if (t <= -pi) t = pi;  // atan2 gives -pi for a negative-zero cross product
  return t;
}

// "[x, y]" or "[x, y, z]": a row of a point list, for messages.
template <class Derived>
std::string point_text(const Eigen::DenseBase<Derived>& p) {
  std::ostringstream os;
  os.precision(10);
  os << "[";
  for (Eigen::Index c = 0; c < p.size(); ++c) os << (c ? ", " : "") << p(c);
  os << "]";
  return os.str();
}

}  // namespace detail

template <class Scalar, int Dim>
Scalar FollowTheLeader<Scalar, Dim>::deflection_between(const Point& a, const Point& b) {
  if constexpr (Dim == 2) {
    return detail::relative_angle<Scalar>(a, b);
  } else {
    // Unsigned angle, atan2(|a x b|, a.b): accurate near 0 and pi, unlike acos of the cosine.
    using std::atan2;
    using std::sqrt;
    const Scalar cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
    return atan2(sqrt(cx * cx + cy * cy + cz * cz), a.dot(b));
  }
}

template <class Scalar, int Dim>
std::string FollowTheLeader<Scalar, Dim>::check_path(const Points& path, int links, Scalar link_length,
                                                NodeSpacing spacing, Scalar max_deflection) {
  using std::abs;
  using std::isfinite;
  std::ostringstream os;
  os.precision(10);
  if (links < 2) {
    os << "links must be >= 2, got " << links;
    return os.str();
  }
  if (!(in_planar_range(link_length) && link_length > Scalar(0))) {
    os << "link_length must be a finite number > 0 (and <= " << max_planar_magnitude_text<Scalar>() << "), got " << link_length;
    return os.str();
  }
  // The few-ulp slack lets pi/2 rounded to Scalar through.
  const Scalar limit = Scalar(half_pi) * (Scalar(1) + Scalar(4) * std::numeric_limits<Scalar>::epsilon());
  if (!(isfinite(max_deflection) && max_deflection > Scalar(0) && max_deflection <= limit)) {
    os << "max_deflection = " << max_deflection << ": expected a value in (0, pi/2] (rad)";
    return os.str();
  }
  const Eigen::Index k = path.rows();
  if (k < links + 1) {
    os << "path needs at least links+1 = " << links + 1 << " points (the start backbone; expected at least links + 1 "
       << "nodes), got " << k;
    return os.str();
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    if (!path.row(i).allFinite()) {
      os << "path[" << i << "] is not finite: " << detail::point_text(path.row(i));
      return os.str();
    }
    for (int c = 0; c < Dim; ++c)
      if (!in_planar_range(path(i, c))) {
        os << "path[" << i << "] = " << detail::point_text(path.row(i)) << " is outside the valid range |x| <= "
           << max_planar_magnitude_text<Scalar>() << " (core/numeric_range.hpp)";
        return os.str();
      }
  }
  const Scalar tol = Scalar(spacing_tolerance) * link_length;
  for (Eigen::Index i = 0; i + 1 < k; ++i) {
    const Scalar len = (path.row(i + 1) - path.row(i)).norm();
    if (i < links) {
      if (abs(len - link_length) > tol) {
        os << "path[" << i << "] -> path[" << i + 1 << "]: consecutive nodes must be link_length = " << link_length
           << " apart (within 1e-6 relative; a link of the start backbone), got " << len;
        return os.str();
      }
    } else if (spacing == NodeSpacing::any) {
      // Directions of vanishing segments are meaningless; anything longer is a valid chain.
      if (!(len > Scalar(1e-12) * link_length)) {
        os << "path[" << i << "] -> path[" << i + 1 << "]: the nodes coincide (distance " << len
           << "): expected distinct nodes";
        return os.str();
      }
    } else if (i + 2 == k) {
      if (!(len > Scalar(0)) || len > link_length + tol) {
        os << "path[" << i << "] -> path[" << i + 1 << "]: the last segment must be in (0, link_length = "
           << link_length << "], got " << len;
        return os.str();
      }
    } else if (abs(len - link_length) > tol) {
      os << "path[" << i << "] -> path[" << i + 1 << "]: consecutive nodes must be link_length = "
         << link_length << " apart (within 1e-6 relative), got " << len;
      return os.str();
    }
  }
  for (Eigen::Index i = 1; i + 1 < k; ++i) {
    const Point a = (path.row(i) - path.row(i - 1)).transpose();
    const Point b = (path.row(i + 1) - path.row(i)).transpose();
    const Scalar defl = deflection_between(a, b);
    if (abs(defl) > max_deflection + Scalar(1e-9)) {
      os << "path[" << i << "]: node deflection " << defl << " rad (" << defl * Scalar(180) / Scalar(2 * half_pi)
         << " deg) exceeds the limit " << max_deflection << " rad (min(joint limit, 90 deg)); above 90 deg the "
         << "follow-the-leader motion jumps";
      return os.str();
    }
  }
  return {};
}

template <class Scalar, int Dim>
void FollowTheLeader<Scalar, Dim>::validate_path(const Points& path, int links, Scalar link_length, NodeSpacing spacing,
                                            Scalar max_deflection) {
  const std::string why = check_path(path, links, link_length, spacing, max_deflection);
  if (!why.empty()) detail::raise<InvalidArgument>("follow_the_leader: ", why);
}

template <class Scalar, int Dim>
FollowTheLeader<Scalar, Dim>::FollowTheLeader(const Points& path, int links, Scalar link_length, NodeSpacing spacing,
                                         Scalar max_deflection)
    : path_(path), links_(links), link_length_(link_length), spacing_(spacing), max_deflection_(max_deflection) {
  validate_path(path_, links_, link_length_, spacing_, max_deflection_);
  const Eigen::Index k = path_.rows();
  cumulative_.resize(k);
  seg_len_.resize(k - 1);
  dir_.resize(k - 1, Dim);
  defl_ = VectorX::Zero(k);
  cumulative_[0] = Scalar(0);
  for (Eigen::Index i = 1; i < k; ++i) {
    const Point d = (path_.row(i) - path_.row(i - 1)).transpose();
    seg_len_[i - 1] = d.norm();
    dir_.row(i - 1) = (d / seg_len_[i - 1]).transpose();
    cumulative_[i] = cumulative_[i - 1] + seg_len_[i - 1];
  }
  for (Eigen::Index i = 1; i + 1 < k; ++i)
    defl_[i] = deflection_between((path_.row(i) - path_.row(i - 1)).transpose(),
                                  (path_.row(i + 1) - path_.row(i)).transpose());
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::Point FollowTheLeader<Scalar, Dim>::node(int i) const {
  if (i < 0 || i >= path_.rows())
    detail::raise<InvalidArgument>("node: node index must be in [0, ", path_.rows() - 1, "], got ", i);
  return path_.row(i).transpose();
}

template <class Scalar, int Dim>
void FollowTheLeader<Scalar, Dim>::push_node(const Point& p) {
  using std::abs;
  using std::isfinite;
  const Eigen::Index k = path_.rows();  // the new node is path[k]
  bool ok = true;
  for (int c = 0; c < Dim; ++c) ok = ok && isfinite(p[c]) && in_planar_range(p[c]);
  if (!ok)
    detail::raise<InvalidArgument>("push_node: path[", k, "] = ", detail::point_text(p),
                                   ": expected a finite point with |x| <= ", max_planar_magnitude_text<Scalar>());
  const Point last = path_.row(k - 1).transpose();
  const Point d = p - last;
  const Scalar len = d.norm();
  // The same spacing and deflection rules as check_path() on the longer path.
  const Scalar tol = Scalar(spacing_tolerance) * link_length_;
  if (spacing_ == NodeSpacing::any) {
    if (!(len > Scalar(1e-12) * link_length_))
      detail::raise<InvalidArgument>("push_node: path[", k - 1, "] -> path[", k, "]: the nodes coincide (distance ", len,
                                     "): expected distinct nodes");
  } else {
    if (!(len > Scalar(0)) || len > link_length_ + tol)
      detail::raise<InvalidArgument>("push_node: path[", k - 1, "] -> path[", k, "]: the last segment must be in (0, link_length = ",
                                     link_length_, "], got ", len);
    if (k - 1 > links_ && abs(seg_len_[k - 2] - link_length_) > tol)
      detail::raise<InvalidArgument>("push_node: path[", k - 2, "] -> path[", k - 1, "]: consecutive nodes must be link_length = ",
                                     link_length_, " apart (within 1e-6 relative) before another node, got ", seg_len_[k - 2]);
  }
  const Scalar defl = deflection_between((path_.row(k - 1) - path_.row(k - 2)).transpose(), d);
  if (abs(defl) > max_deflection_ + Scalar(1e-9))
    detail::raise<InvalidArgument>("push_node: path[", k - 1, "]: node deflection ", defl, " rad exceeds the limit ", max_deflection_,
                                   " rad (min(joint limit, 90 deg)); above 90 deg the follow-the-leader motion jumps");
  // As the constructor computes them, so that the arrays are bitwise those of the longer path.
  path_.conservativeResize(k + 1, Eigen::NoChange);
  path_.row(k) = p.transpose();
  seg_len_.conservativeResize(k);
  seg_len_[k - 1] = len;
  dir_.conservativeResize(k, Eigen::NoChange);
  dir_.row(k - 1) = (d / len).transpose();
  cumulative_.conservativeResize(k + 1);
  cumulative_[k] = cumulative_[k - 1] + len;
  defl_.conservativeResize(k + 1);
  defl_[k - 1] = defl;
  defl_[k] = Scalar(0);
}

template <class Scalar, int Dim>
void FollowTheLeader<Scalar, Dim>::pop_node() {
  const Eigen::Index k = path_.rows();
  if (k <= links_ + 1)
    detail::raise<InvalidArgument>("pop_node: only the start backbone (links + 1 = ", links_ + 1, " nodes) is left");
  path_.conservativeResize(k - 1, Eigen::NoChange);
  seg_len_.conservativeResize(k - 2);
  dir_.conservativeResize(k - 2, Eigen::NoChange);
  cumulative_.conservativeResize(k - 1);
  defl_.conservativeResize(k - 1);
  defl_[k - 2] = Scalar(0);
}

template <class Scalar, int Dim>
Scalar FollowTheLeader<Scalar, Dim>::node_s(int k) const {
  if (k < links_ || k >= path_.rows())
    detail::raise<InvalidArgument>("node_s: node index must be in [", links_, ", ", path_.rows() - 1, "], got ", k);
  return cumulative_[k] - cumulative_[links_];
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::VectorX FollowTheLeader<Scalar, Dim>::node_deflections() const {
  using std::abs;
  const Eigen::Index k = path_.rows();
  VectorX out(std::max<Eigen::Index>(k - 2, 0));
  for (Eigen::Index i = 1; i + 1 < k; ++i) {
    const Point a = (path_.row(i) - path_.row(i - 1)).transpose();
    const Point b = (path_.row(i + 1) - path_.row(i)).transpose();
    out[i - 1] = abs(deflection_between(a, b));
  }
  return out;
}

template <class Scalar, int Dim>
PathPosition<Scalar> FollowTheLeader<Scalar, Dim>::tip_position(Scalar s) const {
  using std::isfinite;
  const Scalar total = length();
  const Scalar slack = Scalar(1e-9) * link_length_;
  if (!isfinite(s) || s < -slack || s > total + slack)
    detail::raise<InvalidArgument>("follow_the_leader: s must be in [0, ", total, "] (the tip's travel), got ", s);
  const int last = int(path_.rows()) - 2;
  if (last < links_) return {last, Scalar(1)};  // the tip never moves: it sits at path[links]
  const Scalar abs_s = cumulative_[links_] + std::clamp(s, Scalar(0), total);
  // Segment i with cumulative_[i] <= abs_s < cumulative_[i+1]; a node belongs to the segment that
  // leaves it, except the last node.
  auto it = std::upper_bound(cumulative_.data() + links_, cumulative_.data() + cumulative_.size(), abs_s);
  int seg = int(it - cumulative_.data()) - 1;
  seg = std::clamp(seg, links_, last);
  const Scalar len = cumulative_[seg + 1] - cumulative_[seg];
  const Scalar u = std::clamp((abs_s - cumulative_[seg]) / len, Scalar(0), Scalar(1));
  return {seg, u};
}

template <class Scalar, int Dim>
inline typename FollowTheLeader<Scalar, Dim>::Point FollowTheLeader<Scalar, Dim>::point(const PathPosition<Scalar>& p) const {
  return (path_.row(p.segment) + p.u * (path_.row(p.segment + 1) - path_.row(p.segment))).transpose();
}

template <class Scalar, int Dim>
bool FollowTheLeader<Scalar, Dim>::search_behind(const PathPosition<Scalar>& from, const Point& p,
                                            PathPosition<Scalar>& out, Scalar* short_by) const {
  using std::abs;
  using std::sqrt;
  const Scalar l2 = link_length_ * link_length_;
  // Walk back from `from`: on each segment, the squared distance to p minus L^2 is a convex
  // quadratic q(u) = a u^2 + 2 b u + c that is <= 0 at the segment's upper end; the first
  // crossing met walking backwards is its smaller root, when q(0) = c > 0.
  // A leader on a node m (to the rounding of arc arithmetic): formats.md counts a segment within
  // the spacing tolerance of L as exactly L, so the trailing point is then node m-1 itself, not
  // the exact chord root near it. Without this a chain whose segments are L only within the
  // tolerance drifts off its nodes by the tolerance times the product of the gains
  // 1/cos(link, segment) of the links behind (45 mm on a chain of eight 81-degree corners with the
  // tip on the last node; fuzz_float, tests/fuzz/README.md).
  const Scalar on_node = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  const int leader_node = from.u <= on_node ? from.segment : (from.u >= Scalar(1) - on_node ? from.segment + 1 : -1);
  for (int i = from.segment; i >= 0; --i) {
    const Scalar u_hi = (i == from.segment) ? from.u : Scalar(1);
    const Point a0 = path_.row(i).transpose();
    const Point d = (path_.row(i + 1) - path_.row(i)).transpose();
    const Point f = a0 - p;
    const Scalar a = d.squaredNorm();
    const Scalar b = f.dot(d);
    const Scalar c = f.squaredNorm() - l2;
    const Scalar disc = std::max(b * b - a * c, Scalar(0));
    if (i == leader_node - 1 && abs(sqrt(f.squaredNorm()) - link_length_) <= Scalar(spacing_tolerance) * link_length_) {
      out = {i, Scalar(0)};
      return true;
    }
    if (abs(c) <= Scalar(16) * std::numeric_limits<Scalar>::epsilon() * (f.squaredNorm() + l2)) {
      // path[i] itself is one link from p, up to rounding: take the node exactly. Searching on
      // when rounding made c slightly negative would meet segment i-1 at its end, which at a
      // corner of exactly 90 degrees is a tangency, resolved only to ~sqrt(eps) L (so the s = 0
      // backbone was not the start backbone, and errors compounding over several such corners
      // put the base "before path[0]" on valid chains).
      out = {i, Scalar(0)};
      return true;
    }
    if (c > Scalar(0)) {
      // Stable smaller root c / (-b + sqrt(b^2 - a c)); here b < 0 because both roots are > 0.
      const Scalar den = -b + sqrt(disc);
      Scalar u = den > Scalar(0) ? c / den : Scalar(0);
      u = std::clamp(u, Scalar(0), u_hi);
      out = {i, u};
      return true;
    }
    if (i == 0) {
      // path[0] itself is within L of p: the point exactly L away lies on segment 0's backward
      // extension, -u |d| before path[0] (smaller root, c <= 0, cancellation-free). Node spacings
      // are only L within 1e-6 relative, and each backbone point inherits its successor's
      // offset, so accept up to (links+1) 1e-6 L and take path[0]; else the motion is undefined.
      const Scalar sq = sqrt(disc);
      const Scalar u = b > Scalar(0) ? (-b - sq) / a : (sq - b > Scalar(0) ? c / (sq - b) : Scalar(0));
      const Scalar by = -u * sqrt(a);
      if (short_by) *short_by = by;
      if (by <= Scalar(spacing_tolerance) * link_length_ * Scalar(links_ + 1)) {
        out = {0, Scalar(0)};
        return true;
      }
      return false;
    }
  }
  return false;
}

template <class Scalar, int Dim>
std::vector<PathPosition<Scalar>> FollowTheLeader<Scalar, Dim>::positions(Scalar s) const {
  std::vector<PathPosition<Scalar>> out;
  positions(s, out);
  return out;
}

template <class Scalar, int Dim>
void FollowTheLeader<Scalar, Dim>::positions(Scalar s, std::vector<PathPosition<Scalar>>& out) const {
  out.resize(size_t(links_ + 1));
  out[links_] = tip_position(s);
  for (int j = links_ - 1; j >= 0; --j) {
    const PathPosition<Scalar> succ = out[j + 1];
    Scalar by = 0;
    if (!search_behind(succ, point(succ), out[j], &by))
      detail::raise<InvalidArgument>("follow_the_leader: at s = ", s, " backbone point ", j,
                                     " would lie before path[0] (by ", by, "): the motion is undefined there");
    // A point on a node belongs to the segment that leaves it (deterministic base heading).
    if (out[j].u > Scalar(1) - Scalar(1e-9) && out[j].segment + 2 < int(path_.rows()))
      out[j] = {out[j].segment + 1, Scalar(0)};
  }
}

template <class Scalar, int Dim>
Scalar FollowTheLeader<Scalar, Dim>::heading_at(const PathPosition<Scalar>& base_position) const {
  using std::atan2;
  const int seg = base_position.segment;
  return atan2(path_(seg + 1, 1) - path_(seg, 1), path_(seg + 1, 0) - path_(seg, 0));
}

template <class Scalar, int Dim>
void FollowTheLeader<Scalar, Dim>::pose(Scalar s, Points& bb, Vector3& base_pose) const {
  const auto pos = positions(s);
  bb.resize(links_ + 1, Dim);
  for (int j = 0; j <= links_; ++j) bb.row(j) = point(pos[j]).transpose();
  base_pose << bb(0, 0), bb(0, 1), heading_at(pos[0]);
}

template <class Scalar, int Dim>
template <int D, std::enable_if_t<D == 2, int>>
void FollowTheLeader<Scalar, Dim>::state(Scalar s, Points& bb, Vector3& base_pose, VectorX& q) const {
  pose(s, bb, base_pose);
  q = planar_joints<Scalar>(bb, base_pose[2]);
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::Points FollowTheLeader<Scalar, Dim>::backbone(Scalar s) const {
  const auto pos = positions(s);
  Points bb(links_ + 1, Dim);
  for (int j = 0; j <= links_; ++j) bb.row(j) = point(pos[j]).transpose();
  return bb;
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::Vector3 FollowTheLeader<Scalar, Dim>::base(Scalar s) const {
  Points bb;
  Vector3 b;
  pose(s, bb, b);
  return b;
}

template <class Scalar, int Dim>
template <int D, std::enable_if_t<D == 2, int>>
typename FollowTheLeader<Scalar, Dim>::VectorX FollowTheLeader<Scalar, Dim>::joints(Scalar s) const {
  Points bb;
  Vector3 b;
  VectorX q;
  state(s, bb, b, q);
  return q;
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::BackboneRows FollowTheLeader<Scalar, Dim>::backbones(const VectorX& s) const {
  BackboneRows out(s.size(), Dim * (links_ + 1));
  for (Eigen::Index n = 0; n < s.size(); ++n) {
    const auto pos = positions(s[n]);
    for (int j = 0; j <= links_; ++j) {
      const Point p = point(pos[j]);
      for (int c = 0; c < Dim; ++c) out(n, Dim * j + c) = p[c];
    }
  }
  return out;
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::VectorX FollowTheLeader<Scalar, Dim>::frame_s(Scalar step) const {
  using std::isfinite;
  if (!isfinite(step)) detail::raise<InvalidArgument>("frame_s: step must be finite, got ", step);
  if (step <= Scalar(0)) step = link_length_ / Scalar(2);
  const Scalar total = length();
  // Drop a regular sample that would sit within 1e-9 L of the final one (no near-duplicates).
  const Scalar eps = Scalar(1e-9) * link_length_;
  std::vector<Scalar> v;
  for (long long i = 0;; ++i) {
    const Scalar si = Scalar(i) * step;
    if (si >= total - eps) break;
    v.push_back(si);
  }
  v.push_back(total);
  VectorX out(Eigen::Index(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out[Eigen::Index(i)] = v[i];
  return out;
}

template <class Scalar, int Dim>
inline Scalar FollowTheLeader<Scalar, Dim>::node_arc(int i) const {
  if (i < 0 || i >= path_.rows())
    detail::raise<InvalidArgument>("node_arc: node index must be in [0, ", path_.rows() - 1, "], got ", i);
  return cumulative_[i];
}

template <class Scalar, int Dim>
Scalar FollowTheLeader<Scalar, Dim>::deflection(int node) const {
  if (node < 0 || node >= path_.rows())
    detail::raise<InvalidArgument>("deflection: node index must be in [0, ", path_.rows() - 1, "], got ", node);
  return defl_[node];
}

template <class Scalar, int Dim>
inline typename FollowTheLeader<Scalar, Dim>::Point FollowTheLeader<Scalar, Dim>::direction(int segment) const {
  if (segment < 0 || segment + 1 >= path_.rows())
    detail::raise<InvalidArgument>("direction: segment index must be in [0, ", path_.rows() - 2, "], got ", segment);
  return dir_.row(segment).transpose();
}

template <class Scalar, int Dim>
inline int FollowTheLeader<Scalar, Dim>::segment_at(Scalar x) const {
  const int last = int(path_.rows()) - 2;
  const Scalar* begin = cumulative_.data();
  const Scalar* it = std::upper_bound(begin, begin + cumulative_.size(), x);
  return std::clamp(int(it - begin) - 1, 0, last);
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::Point FollowTheLeader<Scalar, Dim>::point_at(Scalar x) const {
  const int i = segment_at(x);
  return path_.row(i).transpose() + (x - cumulative_[i]) * dir_.row(i).transpose();
}

template <class Scalar, int Dim>
Scalar FollowTheLeader<Scalar, Dim>::chord_behind(Scalar x) const {
  using std::isfinite;
  if (!isfinite(x)) detail::raise<InvalidArgument>("chord_behind: arc x = ", x, ": expected a finite arc length");
  Scalar by = link_length_ - x;
  PathPosition<Scalar> out;
  if (x >= Scalar(0)) {
    const int i = segment_at(x);
    if (search_behind({i, (x - cumulative_[i]) / seg_len_[i]}, point_at(x), out, &by))
      return cumulative_[out.segment] + out.u * seg_len_[out.segment];
  }
  detail::raise<InvalidArgument>("follow_the_leader: motion undefined: the backbone point one link behind arc ", x,
                                 " would lie before path[0] (by ", by, ")");
  return Scalar(0);
}

template <class Scalar, int Dim>
inline int FollowTheLeader<Scalar, Dim>::segment_at_hint(Scalar x, int hint) const noexcept {
  // segment_at() is upper_bound - 1 clamped to [0, last]: on a non-decreasing array that is
  // `hint` exactly when cumulative_[hint] <= x < cumulative_[hint + 1] (or hint is the last
  // segment and cumulative_[hint] <= x).
  const int last = int(path_.rows()) - 2;
  if (hint >= 0 && hint <= last && cumulative_[hint] <= x && (hint == last || x < cumulative_[hint + 1])) return hint;
  return segment_at(x);
}

template <class Scalar, int Dim>
bool FollowTheLeader<Scalar, Dim>::chord_behind_point(Scalar x, Scalar& arc, Point& point) const noexcept {
  using std::isfinite;
  // The same steps as chord_behind() + point_at(), with point_at(x) on the segment found once.
  if (!isfinite(x) || !(x >= Scalar(0))) return false;
  const int i = segment_at(x);
  const Point px = path_.row(i).transpose() + (x - cumulative_[i]) * dir_.row(i).transpose();
  PathPosition<Scalar> out;
  if (!search_behind({i, (x - cumulative_[i]) / seg_len_[i]}, px, out, nullptr)) return false;
  const Scalar a = cumulative_[out.segment] + out.u * seg_len_[out.segment];
  const int j = segment_at_hint(a, out.segment);
  point = path_.row(j).transpose() + (a - cumulative_[j]) * dir_.row(j).transpose();
  arc = a;
  return true;
}

template <class Scalar, int Dim>
Scalar FollowTheLeader<Scalar, Dim>::chord_ahead(Scalar x) const {
  using std::sqrt;
  const Point X = point_at(x);
  const Scalar l2 = link_length_ * link_length_;
  const int last = int(path_.rows()) - 2;
  for (int i = segment_at(x); i <= last; ++i) {
    const Point f = path_.row(i).transpose() - X;
    const Scalar b = dir_.row(i).dot(f.transpose()), c = f.squaredNorm() - l2;
    const Scalar sq = sqrt(std::max(Scalar(0), b * b - c));
    // Larger root of tau^2 + 2 b tau + c (tau: arc offset from path[i]), cancellation-free.
    const Scalar tau = b < Scalar(0) ? sq - b : (b + sq > Scalar(0) ? -c / (b + sq) : -b);
    if (tau <= seg_len_[i] + Scalar(1e-12) * link_length_) return cumulative_[i] + tau;
  }
  return std::numeric_limits<Scalar>::infinity();
}

template <class Scalar, int Dim>
typename FollowTheLeader<Scalar, Dim>::VectorX FollowTheLeader<Scalar, Dim>::backbone_arcs(Scalar tip) const {
  using std::isfinite;
  if (!isfinite(tip)) detail::raise<InvalidArgument>("backbone_arcs: tip arc = ", tip, ": expected a finite arc length");
  VectorX out(links_ + 1);
  out[links_] = tip;
  for (int k = links_ - 1; k >= 0; --k) out[k] = chord_behind(out[k + 1]);
  return out;
}

template <class Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> planar_joints(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor>& backbone, Scalar heading) {
  using std::cos;
  using std::sin;
  const Eigen::Index n = backbone.rows() - 1;
  if (n < 1) detail::raise<InvalidArgument>("planar_joints: backbone needs >= 2 points, got ", backbone.rows());
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> q(n);
  Eigen::Matrix<Scalar, 2, 1> prev(cos(heading), sin(heading));
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Matrix<Scalar, 2, 1> dir = (backbone.row(k + 1) - backbone.row(k)).transpose();
    q[k] = detail::relative_angle<Scalar>(prev, dir);
    prev = dir;
  }
  return q;
}

template <class Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor> planar_backbone(
    const Eigen::Matrix<Scalar, 2, 1>& base, Scalar heading,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& joints, Scalar link_length) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor> bb(joints.size() + 1, 2);
  bb.row(0) = base.transpose();
  Scalar theta = heading;
  for (Eigen::Index k = 0; k < joints.size(); ++k) {
    theta += joints[k];
    bb(k + 1, 0) = bb(k, 0) + link_length * cos(theta);
    bb(k + 1, 1) = bb(k, 1) + link_length * sin(theta);
  }
  return bb;
}

}  // namespace hrmplan
