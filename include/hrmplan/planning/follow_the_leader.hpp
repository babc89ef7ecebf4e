#pragma once
/// \file
/// The follow-the-leader motion of a node chain, planar or in space (formats.md, "Plan" and
/// "3-D scenes and plans": the motion a plan means).
///
/// Given the node chain G = `path` (K x Dim: the start backbone's links+1 points, base first,
/// then the nodes the tip visits), the tip slides along the path polyline from the start tip
/// path[links] to the last node, and every other backbone point is the point of the polyline,
/// searched backwards from its successor, at exactly one `link_length` (chord) from it: a
/// circle-segment intersection in the plane, a sphere-segment one in space (the same quadratic).
/// Between nodes the links cut corners; that swept region is what the dynamic safety envelope
/// (paper, Section 3, eq. 9) describes.
///
/// One implementation for both dimensions (Dim = 2 or 3): every query is written with dot
/// products only, so a planar chain embedded at z = const gives the planar motion to rounding.
/// What only the plane has (signed deflections, relative planar joint angles) is available for
/// Dim == 2 only; 3-D joint angles come from the arm model (planning/motion3_joints.hpp).
///
/// Conventions: `s` is the tip's arc length along the path from path[links] (path unit), in
/// [0, length()]. A backbone is (links+1) x Dim, base first. The base pose is the base point's
/// x, y plus the heading (rad) atan2(dy, dx) of the path segment it lies on (a point exactly on a
/// node counts as on the segment that leaves the node, except at the very end of the path); in
/// 3-D the base point's z is z0 = path[0].z on every valid plan (the base-plane rule of
/// formats.md, checked by the plan reader, not here). Planar joint angles are the `links`
/// relative angles: the first from the base heading to link 1, each next from link k-1 to link
/// k, counter-clockwise positive, in (-pi, pi].
///
/// Node deflection: the angle between the directions of the two segments at a node; signed
/// (counter-clockwise positive) in the plane, unsigned in [0, pi] in space. Valid chains have
/// every |deflection| <= 90 degrees (above it the motion jumps).
///
/// Arc positions: the low-level queries the link sweep needs (node_arc, point_at, chord_behind,
/// chord_ahead, backbone_arcs) take and return arc lengths `x` measured from path[0], so the tip
/// at `s` is at x = start_arc() + s. The chord searches are closed form (one quadratic per
/// segment visited, in a cancellation-free form), so backbones are exact to rounding.
/// Nodes within the spacing tolerance: a segment within 1e-6 relative of link_length counts as
/// exactly link_length (formats.md), so whenever a point sits on a node (to the rounding of arc
/// arithmetic) the point behind it is the previous node, exactly; elsewhere every link is exactly
/// one chord long.
///
/// Conditioning: a change e of a point's position along its segment moves the point behind it by
/// e / cos(phi) along that one's segment, phi the angle between the link and the trailing end's
/// segment (at a node passage: the node deflection). These gains multiply along the chain (the
/// speed gain of a backbone point over the tip), so rounding (float vs double, a 1-ulp change of
/// a node) or a node spacing off L by up to the tolerance moves a trailing point by that much
/// times the product of the gains behind the tip: eight corners of 81 degrees in series give
/// 6.25^8 = 2e6. At a deflection of exactly 90 degrees the trailing root is tangential (the gain
/// is unbounded): there a rounding-size change can move a point by a good part of a link
/// (tests/fuzz/README.md).
///
/// This is the library's one implementation of the motion: plan frames, plan I/O, the planner,
/// LinkSweep and chain_clearance all use it (python/hrmplan/check.py keeps an independent one on
/// purpose, as the referee).

#include "hrmplan/core/error.hpp"

#include <Eigen/Core>

#include <string>
#include <type_traits>
#include <vector>

namespace hrmplan {

/// A place on a path polyline: segment `segment` (from path[segment] to path[segment+1]) at
/// parameter `u` in [0, 1].
template <class Scalar>
struct PathPosition {
  int segment = 0;   ///< segment index in [0, K-2]
  Scalar u = 0;      ///< parameter along the segment in [0, 1]
};

/// How check_path() constrains the node spacing after the start backbone (the start backbone's
/// links are always link_length within 1e-6 relative).
enum class NodeSpacing {
  /// formats.md (plans, the planner): every segment link_length within 1e-6 relative, except
  /// that the very last segment (a tip segment) may be shorter, but not zero.
  plan,
  /// Any node chain the link sweep handles: later segments of any length > 0, so a link may
  /// straddle two or more nodes after short segments.
  any,
};

/// The follow-the-leader motion of one node chain in Dim = 2 or 3 dimensions. Immutable once
/// built (but for push_node/pop_node); thread-safe to query.
template <class Scalar, int Dim = 2>
class FollowTheLeader {
  static_assert(Dim == 2 || Dim == 3, "FollowTheLeader: Dim must be 2 or 3");
  // Enables a member for the plane only.
  template <int D>
  using Planar = std::enable_if_t<D == 2, int>;

public:
  static constexpr int dimension = Dim;  ///< 2 (planar) or 3 (space)
  using Points = Eigen::Matrix<Scalar, Eigen::Dynamic, Dim, Eigen::RowMajor>;  ///< N x Dim points
  using Point = Eigen::Matrix<Scalar, Dim, 1>;                                ///< a point (or direction)
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;                                ///< a planar vector
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;                                ///< a base pose x, y, heading
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;                   ///< a list of numbers
  /// N x (Dim (links+1)) row-major: one flattened backbone (x0, y0, [z0,] x1, ...) per row.
  using BackboneRows = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// Relative tolerance on node spacing (formats.md: link_length within 1e-6 relative).
  static constexpr double spacing_tolerance = 1e-6;
  /// The largest node deflection for which the motion is continuous (90 degrees, rad).
  static constexpr double half_pi = 1.57079632679489661923;

  /// Builds the motion of `path` after validate_path(); throws InvalidArgument naming the bad
  /// node, the value and what was expected.
  /// \param path K x Dim node chain, K >= links + 1 (path unit).
  /// \param links number of links (>= 2).
  /// \param link_length link length L (> 0, path unit).
  /// \param spacing which node spacings are valid (NodeSpacing::plan: formats.md).
  /// \param max_deflection bound on every |node deflection| (rad) in (0, pi/2], e.g.
  ///   min(joint limit, pi/2); above pi/2 the motion jumps.
  FollowTheLeader(const Points& path, int links, Scalar link_length, NodeSpacing spacing = NodeSpacing::plan,
                  Scalar max_deflection = Scalar(half_pi));

  /// Checks a node chain: links >= 2; K >= links+1 finite points; the start backbone's links
  /// link_length apart within 1e-6 relative; later segments as `spacing` says; every |node
  /// deflection| <= max_deflection (<= 90 degrees: above it the motion jumps).
  /// \return "" when valid, else the reason (naming the node and the values).
  static std::string check_path(const Points& path, int links, Scalar link_length,
                                NodeSpacing spacing = NodeSpacing::plan, Scalar max_deflection = Scalar(half_pi));
  /// check_path() that throws InvalidArgument with the reason.
  static void validate_path(const Points& path, int links, Scalar link_length,
                            NodeSpacing spacing = NodeSpacing::plan, Scalar max_deflection = Scalar(half_pi));
  /// The deflection at the node between segment directions (or segments) a and b: signed
  /// (counter-clockwise positive, in (-pi, pi]) for Dim 2, unsigned in [0, pi] for Dim 3.
  static Scalar deflection_between(const Point& a, const Point& b);

  const Points& path() const noexcept { return path_; }      ///< the node chain (K x Dim)
  /// Node i of the chain (0 <= i < K; throws InvalidArgument otherwise).
  Point node(int i) const;
  int links() const noexcept { return links_; }              ///< number of links
  int nodes() const noexcept { return int(path_.rows()); }   ///< number of nodes K
  Scalar link_length() const noexcept { return link_length_; }  ///< link length L
  NodeSpacing spacing() const noexcept { return spacing_; }  ///< the spacing rule it was checked with
  Scalar max_deflection() const noexcept { return max_deflection_; }  ///< the deflection bound (rad)
  /// Total tip travel: the polyline length from path[links] to the last node (>= 0).
  Scalar length() const noexcept { return cumulative_[cumulative_.size() - 1] - cumulative_[links_]; }
  /// Tip arc length s at which the tip is at node k (links <= k <= K-1).
  Scalar node_s(int k) const;
  /// Deflection angle (rad, in [0, pi]) at every interior node 1..K-2: entry i-1 is the turn at
  /// path[i] between segment i-1 and segment i.
  VectorX node_deflections() const;

  /// Where the tip is at arc length s (throws InvalidArgument outside [0, length()] + 1e-9 L).
  PathPosition<Scalar> tip_position(Scalar s) const;
  /// The polyline point at a position.
  Point point(const PathPosition<Scalar>& p) const;
  /// Positions of all links+1 backbone points at tip arc length s (base first). Throws
  /// InvalidArgument when a point would lie before path[0] (the motion is undefined there).
  std::vector<PathPosition<Scalar>> positions(Scalar s) const;
  /// positions(s) into `out` (resized to links+1; its capacity is reused, so a caller that
  /// keeps the vector places backbones without allocating). Throws as positions(s).
  void positions(Scalar s, std::vector<PathPosition<Scalar>>& out) const;

  /// The (links+1) x Dim backbone at tip arc length s.
  Points backbone(Scalar s) const;
  /// Base point x, y and heading (rad) at tip arc length s (in 3-D the base's z is path[0].z on a
  /// valid plan).
  Vector3 base(Scalar s) const;
  /// Backbone and base at once (one backward search).
  void pose(Scalar s, Points& backbone, Vector3& base) const;
  /// The heading (rad) of a backbone whose base lies at `base_position`: atan2 of the xy of the
  /// segment it lies on.
  Scalar heading_at(const PathPosition<Scalar>& base_position) const;
  /// The `links` relative joint angles (rad, in (-pi, pi]) at tip arc length s (planar only).
  template <int D = Dim, Planar<D> = 0>
  VectorX joints(Scalar s) const;
  /// Backbone, base and planar joints at once (one backward search; planar only).
  template <int D = Dim, Planar<D> = 0>
  void state(Scalar s, Points& backbone, Vector3& base, VectorX& joints) const;
  /// Backbones at many s, one flattened backbone per row: returns N x Dim (links+1).
  BackboneRows backbones(const VectorX& s) const;

  /// The frame sampling of formats.md: s = 0, step, 2 step, ... below length(), plus length()
  /// itself. `step` <= 0 means half a link (the default of the bundled plans).
  VectorX frame_s(Scalar step = Scalar(0)) const;

  // ------------------------------------------------ a growing chain (a planner's search)
  /// Appends node p to the end of the chain, as if the motion had been built from the longer
  /// path: every query afterwards returns exactly (bitwise) what a FollowTheLeader built from
  /// the whole path would. The new segment must satisfy `spacing()` (NodeSpacing::plan: the old
  /// last segment must then be link_length within 1e-6 relative, the new one in (0,
  /// link_length]; NodeSpacing::any: the new one longer than 1e-12 link_length), and the
  /// deflection at the old last node must be at most max_deflection() (+1e-9 rad), the rules of
  /// check_path(). O(K): the node arrays are copied (cheap next to any sweep query).
  /// \throws InvalidArgument naming the node and the value; the motion is then unchanged.
  void push_node(const Point& p);
  /// Removes the last node: undoes push_node() exactly. The start backbone stays.
  /// \throws InvalidArgument when only the start backbone (links+1 nodes) is left.
  void pop_node();

  // ------------------------------------------------ arc positions (from path[0], path unit)
  /// Arc length of node i (0 <= i < K) from path[0].
  Scalar node_arc(int i) const;
  Scalar start_arc() const noexcept { return cumulative_[links_]; }  ///< tip arc at the start (path[links])
  Scalar end_arc() const noexcept { return cumulative_[cumulative_.size() - 1]; }  ///< tip arc at the end (last node)
  /// Deflection (rad) at node i: the turn from segment i-1 to segment i, signed
  /// (counter-clockwise positive, in (-pi, pi]) in the plane, unsigned (in [0, pi]) in space; 0
  /// at the two end nodes (0 <= i < K).
  Scalar deflection(int node) const;
  /// Unit direction of segment i, from path[i] to path[i+1] (0 <= i <= K-2).
  Point direction(int segment) const;
  /// Index i of the segment [path[i], path[i+1]] that holds arc x (a node belongs to the segment
  /// that leaves it, the last node to the last segment; clamped to [0, K-2]).
  int segment_at(Scalar x) const;
  /// segment_at(x), the same index: `hint` when x lies on segment `hint` (checked in O(1)), else
  /// the binary search. Any hint is allowed (e.g. the segment of a nearby position).
  int segment_at_hint(Scalar x, int hint) const noexcept;
  /// The polyline point at arc x; x < 0 extends segment 0 backwards, x > end_arc() the last one.
  Point point_at(Scalar x) const;
  /// Arc of the first polyline point behind x (searching backwards) at exactly one link_length
  /// from point_at(x). A point up to (links+1) 1e-6 link_length before path[0] (node spacings are
  /// only link_length within 1e-6 relative) is taken as path[0].
  /// \throws InvalidArgument for a non-finite x, or when that point would lie before path[0]
  Scalar chord_behind(Scalar x) const;
  /// chord_behind() that also gives the point and never throws (for hot loops: the planner's
  /// joint and self-overlap checks): on success `arc` is bitwise chord_behind(x) and `point`
  /// bitwise point_at(arc), found without a second search over the nodes. Returns false (and
  /// leaves both unchanged) exactly where chord_behind() throws: a non-finite or negative x, or
  /// a point before path[0].
  bool chord_behind_point(Scalar x, Scalar& arc, Point& point) const noexcept;
  /// Arc of the first point ahead of x at exactly one link_length from point_at(x); +infinity
  /// when there is none up to the last node.
  Scalar chord_ahead(Scalar x) const;
  /// Arcs of the links+1 backbone points (base first) for the tip at arc `tip` (the tip at `s`
  /// is at tip = start_arc() + s); backbone(s) is point_at() of these up to rounding.
  /// \throws InvalidArgument for a non-finite tip or a point before path[0]
  VectorX backbone_arcs(Scalar tip) const;

private:
  // The first point walking backwards from `from` (on segment from.segment, at most at from.u)
  // at exactly one link from `p`; false when it would lie before path[0] (by `*short_by`).
  bool search_behind(const PathPosition<Scalar>& from, const Point& p, PathPosition<Scalar>& out,
                     Scalar* short_by) const;

  Points path_;
  int links_ = 0;
  Scalar link_length_ = 0;
  NodeSpacing spacing_ = NodeSpacing::plan;
  Scalar max_deflection_ = Scalar(half_pi);
  VectorX cumulative_;  // cumulative_[i] = polyline length from path[0] to path[i]
  VectorX seg_len_;     // seg_len_[i] = |path[i+1] - path[i]| (> 0)
  Points dir_;          // unit direction of segment i
  VectorX defl_;        // deflection at node i (0 at the ends): signed in the plane
};

/// Relative joint angles (rad, in (-pi, pi]) of a planar backbone: the first from `heading` to
/// link 1, each next from link k-1 to link k, counter-clockwise positive.
/// \param backbone (links+1) x 2 points, base first.
/// \param heading base heading (rad).
template <class Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> planar_joints(
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor>& backbone, Scalar heading);

/// The planar backbone of a base pose and relative joint angles (the inverse of planar_joints):
/// link k points along heading + joints[0] + ... + joints[k-1], each link_length long.
/// \return (joints.size()+1) x 2 points, base first.
template <class Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor> planar_backbone(
    const Eigen::Matrix<Scalar, 2, 1>& base, Scalar heading,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& joints, Scalar link_length);

using FollowTheLeaderd = FollowTheLeader<double>;      ///< double planar motion
using FollowTheLeaderf = FollowTheLeader<float>;       ///< float planar motion
using FollowTheLeader3d = FollowTheLeader<double, 3>;  ///< double motion in space
using FollowTheLeader3f = FollowTheLeader<float, 3>;   ///< float motion in space

}  // namespace hrmplan

#include "hrmplan/planning/detail/follow_the_leader_impl.hpp"

namespace hrmplan {
extern template class FollowTheLeader<double, 2>;
extern template class FollowTheLeader<double, 3>;
}  // namespace hrmplan
