#pragma once
/// \file
/// The set swept by all links during a 3-D follow-the-leader motion, as conservative 3-D cover
/// pieces, and its clearance against a prepared 3-D scene (the 3-D counterpart of LinkSweep +
/// scene_clearance).
///
/// **Construction (as envelope/link_sweep.hpp).** Link k's leading end runs over the arc
/// interval [B^(k-1)(a0), B^(k-1)(a1)] (B = chord_behind). That interval is split where the
/// leading end passes a node or the trailing end does, so on each piece both ends stay on
/// fixed segments i <= j:
///  - i == j: the link slides along one segment: exactly a sub-segment (merged per segment);
///  - i == j - 1: the corner at node j (both ends on the two segments next to it, so the link
///    stays in their plane): a CornerVolume3, full when the merged t = theta/alpha range is
///    [0, 1], else the partial corner's two lobes;
///  - i < j - 1: the link straddles two or more nodes (after segments shorter than a link). Its
///    ends run along two straight segments, so over a short stretch the link lies in the convex
///    hull of the stretch's four end positions (a tetrahedron; a planar polygon or a segment
///    when the four are coplanar or collinear); stretches are halved until both ends move at
///    most `tolerance`, which bounds the hull's excess.
///
/// **Guarantee.** Every point of every link centreline at every instant of the motion lies in
/// a piece; every point of a piece is within error_bound() (<= tolerance) of such a point.
/// Distances are those of the pieces grown by d_w, with swept_volume3.hpp's sign rules
/// (<= 0: contact; a piece wholly inside a closed mesh is reported at minus its surface
/// distance). Exact closed forms answer spheres (all pieces), and cylinders / boxes with an axis
/// normal to a planar piece's plane; planar pieces against cylinders at other angles (through
/// the axis segment) and against triangle meshes (FCL's exact triangle distances without its
/// BVH-BVH traversal) as swept_volume3.hpp describes; everything else goes through FCL (GJK; a
/// piece's FCL objects are built on first use). All but the first group's answers (exact ==
/// false) are lowered by guard()
/// so that measured GJK errors (tests/cpp/test_motion_sweep3.cpp) cannot make them optimistic:
///     true clearance - error_bound() - guard() <= reported <= true clearance.
///
/// Units: the motion's length unit. Immutable after construction; queries are const and
/// thread-safe (one shared sweep and world may be queried from many threads).

#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include <limits>
#include <memory>

namespace hrmplan {

/// Counts of the pieces a MotionSweep3 produced, for diagnostics and tests.
struct MotionSweep3Stats {
  int full_corners = 0;    ///< corners covered over their full theta range
  int partial_corners = 0; ///< corner ranges covered by lobes
  int segments = 0;        ///< straight sub-segments
  int straddle_hulls = 0;  ///< hulls of straddling stretches (tetrahedra, planar hulls, segments)
};

/// What a piece of a MotionSweep3 stands for.
enum class Sweep3PieceKind {
  Corner,   ///< a full corner's E1 chord polygon (in the corner's plane)
  Lobe,     ///< a lobe of a partial corner (in the corner's plane)
  Hull,     ///< a straddling stretch's convex hull
  Segment,  ///< links sliding along one segment: exactly that segment
};

/// The nearest obstacle of a scene to a swept motion.
struct MotionClearance3 {
  double distance = std::numeric_limits<double>::infinity();  ///< signed clearance (see the file comment); +inf: empty scene
  int obstacle = -1;       ///< obstacle index (scene order), -1 for none
  int piece = -1;          ///< index of the nearest piece, -1 for none
  Eigen::Vector3d on_body = Eigen::Vector3d::Zero();      ///< witness on the swept body (a grown piece)
  Eigen::Vector3d on_obstacle = Eigen::Vector3d::Zero();  ///< witness on the obstacle
  bool exact = false;      ///< true when a closed form answered (no guard subtracted)
};

/// The swept set of a 3-D chain motion (see the file comment).
class MotionSweep3 {
public:
  /// \param motion     the node chain and its motion (any NodeSpacing)
  /// \param half_width d_w >= 0, the capsule radius of every link
  /// \param options    options.tolerance: allowed cover excess (<= 0: 1e-4 link_length), used
  ///                   for the E1 chords and the straddle halving; method and FCL settings
  /// \param tip_from   tip arc (from path[0]) where the motion starts (NaN: motion.start_arc())
  /// \param tip_to     tip arc where it ends (NaN: motion.end_arc())
  /// \throws InvalidArgument for bad numbers, a tip range outside [start_arc, end_arc], or a
  ///   motion that jumps (a trailing end skipping a node)
  MotionSweep3(const FollowTheLeader<double, 3>& motion, double half_width, const SweptVolumeOptions& options = {},
               double tip_from = std::numeric_limits<double>::quiet_NaN(),
               double tip_to = std::numeric_limits<double>::quiet_NaN());
  /// The capsules of a polyline at rest (no motion): one Segment piece per segment, radius
  /// `half_width` (the start backbone, or the expanded baseline's centreline grown by e).
  /// \param link_length L (> 0), the scale of the default tolerance and of the guard
  /// \throws InvalidArgument for fewer than 2 points, non-finite points or bad numbers
  MotionSweep3(const Eigen::Ref<const Points3>& polyline, double half_width, double link_length,
               const SweptVolumeOptions& options = {});
  MotionSweep3(MotionSweep3&&) noexcept;
  MotionSweep3& operator=(MotionSweep3&&) noexcept;
  ~MotionSweep3();

  double half_width() const;     ///< d_w
  double link_length() const;    ///< L
  double error_bound() const;    ///< largest piece excess over the centreline sweep (<= tolerance)
  /// Subtracted from every GJK answer: 1e-7 L + 100 gjk_tolerance (measured GJK errors are
  /// below 1.1e-10 L with the default gjk_tolerance 1e-9; test_motion_sweep3.cpp).
  double guard() const;
  const MotionSweep3Stats& stats() const;  ///< piece counts
  int piece_count() const;                 ///< number of pieces
  Sweep3PieceKind piece_kind(int i) const; ///< what piece i stands for
  /// Node of a corner or lobe piece, else -1.
  int piece_node(int i) const;
  /// Vertices of piece i (world): a corner's or lobe's polygon, a hull's 4 points, a segment's 2.
  Points3 piece_points(int i) const;

  /// Signed distance of the swept body to one obstacle (min over the pieces; `obstacle` is -1).
  MotionClearance3 distance(const Shape3& obstacle) const;

  struct Impl;  ///< private (FCL objects)
  const Impl& impl() const { return *impl_; }

private:
  std::unique_ptr<Impl> impl_;
};

/// Nearest obstacle of `world` to the swept body, through the broad phase (obstacles in order of
/// their boxes' gap to the piece's; every piece starts with the best distance so far as its bound). Stops at the first
/// contact found (distance <= 0). With a finite `cutoff`, clearances above it need not be
/// exact: when nothing is nearer than the cutoff the result is +inf with obstacle -1 (a
/// decision against a margin needs no more, and the broad phase skips far obstacles sooner).
MotionClearance3 motion_clearance(const MotionSweep3& sweep, const CollisionWorld3& world,
                                  double cutoff = std::numeric_limits<double>::infinity());
/// The same by the naive loop over every piece and obstacle (reference for tests and timing).
MotionClearance3 motion_clearance_naive(const MotionSweep3& sweep, const CollisionWorld3& world);

/// Clearance of the follow-the-leader motion of a 3-D node chain, tip from path[links] to the
/// last node (or [tip_from, tip_to] in arcs from path[0]): FollowTheLeader<double, 3>(path,
/// robot.links, robot.link_length, NodeSpacing::any, min(robot.joint_limit, pi/2)), its
/// MotionSweep3 with the robot's half width, then motion_clearance.
MotionClearance3 chain_clearance3(const Eigen::Ref<const Points3>& path, const PlanarRobot& robot,
                                  const CollisionWorld3& world, const SweptVolumeOptions& options = {},
                                  double tip_from = std::numeric_limits<double>::quiet_NaN(),
                                  double tip_to = std::numeric_limits<double>::quiet_NaN());

}  // namespace hrmplan
