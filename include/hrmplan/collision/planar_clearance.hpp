#pragma once
/// \file
/// Signed distances between a swept body (a SweepRegion: a conservative centreline cover grown
/// by the capsule radius d_w) and planar obstacles and walls: points, circles, polygons,
/// polylines and arcs.
///
/// **Guarantee.** Let D be the true signed distance between the obstacle and the swept body
/// (the union of the link capsules over the motion) and r the reported value. Then
///   - r <= D when D > 0 (the reported clearance is never larger than the true one),
///   - r <= 0 whenever D <= 0 (a contact is never called safe),
///   - r >= D - region.error_bound() - guard when r > 0 (tight), guard = 64 eps (|coords| + d_w + radius),
///     a rounding allowance (about 1e-11 for double at unit 1000, 1e-2 for float).
/// Negative values report overlap: -(d_w + depth), depth a lower bound of how deep the
/// obstacle's vertices (or the circle's centre) reach into the centreline cover (0 when only
/// edges cross). Witnesses (on_body, on_other) realise r when r > 0; for overlaps they mark
/// the deepest point found. Exactly collinear overlapping edges count as crossing (conservative).
///
/// **Cost.** Each piece is first rejected by its bounding box (and a full corner by its bounding
/// triangle, whose path edges give the exact distance directly) against the best value so far or
/// `cutoff`; only then are the chord-polygon edges scanned, eight at a time.

#include "hrmplan/collision/sweep_region.hpp"
#include "hrmplan/geometry/box_tree.hpp"
#include "hrmplan/geometry/distance2d.hpp"

#include <limits>
#include <memory>

namespace hrmplan {

/// Result of a clearance query.
template <class Scalar>
struct Clearance {
  Scalar distance = std::numeric_limits<Scalar>::infinity();  ///< signed distance body-obstacle (see file comment)
  Vec2<Scalar> on_body = Vec2<Scalar>::Zero();                ///< witness on the body (grown cover)
  Vec2<Scalar> on_other = Vec2<Scalar>::Zero();               ///< witness on the obstacle / wall
  int piece = -1;                                             ///< index of the nearest region piece (-1: none within cutoff)
};

/// Query switches.
template <class Scalar>
struct ClearanceOptions {
  /// Skip pieces whose bounding box (or triangle) proves them no nearer than the best so far.
  bool use_bounds = true;
  /// Values at or above `cutoff` need not be exact: pieces proven farther are skipped, and if all
  /// are, the result has distance >= cutoff (a lower bound) and piece = -1.
  Scalar cutoff = std::numeric_limits<Scalar>::infinity();
};

/// Signed distance from point p to the body (negative inside).
template <class Scalar>
Clearance<Scalar> point_clearance(const SweepRegion<Scalar>& region, const Vec2<Scalar>& p,
                                  const ClearanceOptions<Scalar>& opt = {});
/// Signed distance between a solid disc and the body.
template <class Scalar>
Clearance<Scalar> circle_clearance(const SweepRegion<Scalar>& region, const Vec2<Scalar>& center, Scalar radius,
                                   const ClearanceOptions<Scalar>& opt = {});
/// Signed distance between a solid simple polygon (N x 2, N >= 3) and the body.
template <class Scalar>
Clearance<Scalar> polygon_clearance(const SweepRegion<Scalar>& region, const PointsX2<Scalar>& polygon,
                                    const ClearanceOptions<Scalar>& opt = {});
/// Signed distance between a polyline wall (N x 2, N >= 2, zero thickness) and the body.
template <class Scalar>
Clearance<Scalar> polyline_clearance(const SweepRegion<Scalar>& region, const PointsX2<Scalar>& polyline,
                                     const ClearanceOptions<Scalar>& opt = {});
/// Signed distance between an arc wall and the body.
template <class Scalar>
Clearance<Scalar> arc_clearance(const SweepRegion<Scalar>& region, const ArcGeometry<Scalar>& arc,
                                const ClearanceOptions<Scalar>& opt = {});

/// Obstacle / wall prepared for repeated queries (edge arrays and bounds built once).
template <class Scalar>
struct PreparedShape {
  enum class Type { Circle, Polygon, Polyline, Arc } type = Type::Circle;
  Vec2<Scalar> center = Vec2<Scalar>::Zero();  ///< circle / arc centre
  Scalar radius = 0;                           ///< circle / arc radius
  ArcGeometry<Scalar> arc;                     ///< arc geometry
  SweepPiece<Scalar> shape;                    ///< polygon / polyline edges
  Vec2<Scalar> lo, hi;                         ///< bounding box
  /// A polygon of kEdgeTreeFrom edges or more (double): a BVH over its edges' boxes, so that
  /// the clearance of a sweep piece costs what lies near the piece, not the whole outline.
  std::shared_ptr<const BoxTree> edge_tree;
  static constexpr int kEdgeTreeFrom = 64;

  static PreparedShape circle(const Vec2<Scalar>& c, Scalar r);
  static PreparedShape polygon(const PointsX2<Scalar>& pts);
  static PreparedShape polyline(const PointsX2<Scalar>& pts);
  static PreparedShape arc_wall(const ArcGeometry<Scalar>& a);
};

/// Signed distance between one prepared shape and the body.
template <class Scalar>
Clearance<Scalar> shape_clearance(const SweepRegion<Scalar>& region, const PreparedShape<Scalar>& shape,
                                  const ClearanceOptions<Scalar>& opt = {});

/// Result of a nearest-of-many query: the clearance of the nearest shape and its index.
template <class Scalar>
struct NearestClearance : Clearance<Scalar> {
  int index = -1;  ///< index of the nearest shape in the input list (-1: none within cutoff)
};

/// The nearest of `shapes` to the body. The shape with the smallest bounding-box bound is
/// evaluated first; every other one is then only refined if its bounds allow it to be nearer.
template <class Scalar>
NearestClearance<Scalar> nearest_shape(const SweepRegion<Scalar>& region, const std::vector<PreparedShape<Scalar>>& shapes,
                                       const ClearanceOptions<Scalar>& opt = {});

}  // namespace hrmplan

#include "hrmplan/collision/detail/planar_clearance_impl.hpp"
