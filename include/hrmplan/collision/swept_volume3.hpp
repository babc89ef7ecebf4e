#pragma once
/// \file
/// 3-D swept volumes of one follow-the-leader corner and their distances to 3-D obstacles
/// (spheres, cylinders, boxes, convex meshes, triangle meshes), with FCL as a private back-end.
///
/// **Geometry (method-notes, "Dynamic safety envelope", last bullet).** In 3-D both link ends
/// slide on the two segments G_{i-1} G_i and G_i G_{i+1} that share the corner node G_i, so the
/// link stays in the plane of those segments. The planar envelope of the paper (Section 3,
/// eq. 9) therefore applies in that plane: the link centreline sweeps the planar region R
/// bounded by the two path segments and E1, and a round link of radius d_w sweeps R grown by
/// d_w (exact for a capsule link, conservative for a cylinder). R is covered by the chord
/// polygon of E1 (O, E1(1), ..., E1(0): the same cover as the planar clearance queries, so
/// distances on an extruded scene equal the planar ones); its Hausdorff excess over R is
/// error_bound() <= tolerance. Every distance is
///     distance(body, obstacle) = distance(cover, obstacle) - d_w.
/// A collinear corner (alpha <= 1e-12 rad, rounding noise of collinear input) is the segment from G_i - L e to G_i + L e: the body is a
/// capsule of length 2 L and radius d_w.
///
/// **Corner frame.** origin = G_i; x = the incoming direction (G_i - G_{i-1})/|.|; y = the
/// in-plane unit vector towards the outgoing segment; normal = x cross y. In it the corner is
/// the paper's Fig. 6: the path comes in along +x and leaves at angle alpha (0 <= alpha <= pi/2).
///
/// **Exact and FCL paths.** With QueryMethod::Automatic, spheres, cylinders whose axis is normal
/// to the corner plane and boxes with an edge normal to it are answered by exact closed forms
/// (a planar distance to the cover, combined with the height above the plane). Cylinders at
/// any other angle are answered through their axis segment S (every cylinder point is within r
/// of S, so d(cover, cylinder) = d(cover, S) - r exactly when a nearest cover point projects
/// into the open segment; these answers keep exact = false, so motion clearances still subtract
/// the GJK guard from them); contact and nearest points over a cap go to FCL. Triangle meshes
/// are answered by FCL's exact triangle-triangle distance over the pairs of the cover's
/// triangles and the mesh's (a box tree of the mesh's own triangles prunes them): the same
/// distances as FCL's BVH-BVH traversal, bit for bit (tests/cpp/test_fast_queries3.cpp), without
/// building the cover's BVH. Everything else goes through FCL (the cover as a BVH triangle mesh,
/// built on first use, GJK per triangle). QueryMethod::Fcl sends every shape through FCL (for
/// cross-checks). FCL's GJK error on curved shapes is measured in tests/cpp/test_collision3d.cpp
/// and bench/RESULTS.md ("3-D swept volumes (FCL)").
///
/// **Penetration.** Only unsigned FCL queries are made (FCL's signed GJK_INDEP path aborts on
/// penetrating pairs in Debian's build). A penetrating pair reports a distance <= -d_w on the
/// FCL path (-d_w: the cover touches or enters the obstacle; no depth is computed) and a
/// value <= 0 on the exact paths (minus the planar depth of the obstacle in the cover when it
/// lies across the plane). Distances > 0 are clearances; <= 0 means contact.
///
/// Units: the scene's length unit throughout; angles in radians. No FCL type appears here.

#include "hrmplan/scene/scene.hpp"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace hrmplan {

/// N x 3 row-major triangle vertex indices (0-based).
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// A solid convex polyhedron given by its vertices (and, optionally, its triangulated faces,
/// used only to report them; distances use the convex hull of the vertices).
struct ConvexMesh {
  Points3 vertices;   ///< N x 3 vertices (N >= 4, not all in one plane), world frame
  Triangles faces;    ///< F x 3 triangles of the hull (may be empty)
};

/// A triangle mesh (world frame). As an obstacle it is the solid the mesh encloses when it is
/// closed (watertight), otherwise its surface.
struct TriangleMesh {
  Points3 vertices;    ///< N x 3 vertices
  Triangles triangles; ///< F x 3 vertex indices (F >= 1)
};

/// A 3-D obstacle shape as the collision queries take it. Scene3 obstacles map onto it
/// (Mesh files are loaded into TriangleMesh).
using Shape3 = std::variant<Sphere, Cylinder, Box, ConvexMesh, TriangleMesh>;

/// Reads an STL (ASCII or binary) or Wavefront OBJ file (v / f lines; polygons are fanned into
/// triangles; negative OBJ indices are relative). Shared vertices of STL files are merged
/// exactly (same coordinates).
/// \throws FormatError naming the file, the line or triangle and what was expected
TriangleMesh read_mesh(const std::string& path);

/// Which path answers a distance query.
enum class QueryMethod {
  Automatic,  ///< exact closed forms where the shapes allow them, FCL otherwise
  Fcl,        ///< FCL for every shape (sphere and capsule use FCL's own closed forms)
};

/// FCL's narrow-phase solver for the GJK queries.
enum class GjkSolver {
  Libccd,       ///< libccd's GJK (FCL's default)
  Independent,  ///< FCL's own GJK (GST_INDEP); only unsigned queries are ever made with it
};

/// Settings of the 3-D corner queries.
struct SweptVolumeOptions {
  /// Allowed Hausdorff excess of the E1 chord cover over the true centreline region (scene
  /// length unit). <= 0 means 1e-4 link_length (the planar chain_clearance default).
  double tolerance = 0;
  QueryMethod method = QueryMethod::Automatic;  ///< exact paths where possible, or FCL throughout
  GjkSolver solver = GjkSolver::Libccd;         ///< FCL GJK solver
  /// FCL's GJK stopping tolerance (absolute, scene length unit). FCL's own default, 1e-6, gives
  /// up to 4.5e-8 L (libccd) and 2.2e-6 L (independent GJK) on extruded cylinders at
  /// L = 128.5; 1e-9 gives 1.1e-10 L and 1.0e-9 L for about 17% more time (bench/RESULTS.md).
  double gjk_tolerance = 1e-9;
  /// false: a query that only asks whether the body clears (a planner's pass/fail check) takes
  /// a contact that a closed form proves (a cylinder crossing a cover's plane region) as it is,
  /// without FCL's contact witness; the distance is then the closed form's, at or below the
  /// contact's, and the witnesses approximate. true: FCL's witness (it orients a planner's turn).
  bool contact_witness = true;
};

/// Result of a distance query between a corner's swept body and an obstacle.
struct Distance3 {
  double distance = std::numeric_limits<double>::infinity();  ///< signed clearance (see file comment)
  Eigen::Vector3d on_body = Eigen::Vector3d::Zero();      ///< witness on the swept body (the grown cover), world
  Eigen::Vector3d on_obstacle = Eigen::Vector3d::Zero();  ///< witness on the obstacle, world
  int index = -1;          ///< obstacle index (nearest-of-many queries), -1 for none / single queries
  bool exact = false;      ///< true when a closed form answered (no GJK error)
};

/// The part of a corner's slide a CornerVolume3 covers, in t = theta/alpha (CornerEnvelope's
/// sample parameter: 0 = the link on the incoming segment, 1 = on the outgoing one).
struct CornerRange {
  double t_from = 0;  ///< start, in [0, t_to]
  double t_to = 1;    ///< end, in [t_from, 1]
};

/// Orthonormal frame of a corner (world): see the file comment.
struct CornerFrame3 {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   ///< the corner node G_i
  Eigen::Vector3d x = Eigen::Vector3d::UnitX();       ///< incoming direction
  Eigen::Vector3d y = Eigen::Vector3d::UnitY();       ///< in-plane, towards the outgoing segment
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< x cross y
  /// Corner-frame point (x, y, height) to world.
  Eigen::Vector3d to_world(const Eigen::Vector3d& p) const { return origin + p.x() * x + p.y() * y + p.z() * normal; }
  /// World point to corner-frame (x, y, height above the corner plane).
  Eigen::Vector3d to_local(const Eigen::Vector3d& w) const {
    const Eigen::Vector3d d = w - origin;
    return {d.dot(x), d.dot(y), d.dot(normal)};
  }
};

/// The swept body of one 3-D corner: the planar centreline cover in the plane of the two
/// segments, grown by d_w. Immutable after construction; queries are const and thread-safe.
class CornerVolume3 {
public:
  /// \param previous       G_{i-1} (world)
  /// \param node           G_i, the corner node
  /// \param next           G_{i+1}
  /// \param link_length    L (> 0); both segments must be at least L long (1e-9 relative slack):
  ///                       over the corner's slide each link end stays on its segment
  /// \param half_width     d_w >= 0, the link radius
  /// \param options        cover tolerance, method and FCL settings
  /// \param max_deflection joint limit in (0, pi/2]; the corner's deflection must not exceed it
  /// \throws InvalidArgument for non-finite points, short or zero segments, a deflection above
  ///   max_deflection, or bad numbers (each message names the value)
  CornerVolume3(const Eigen::Vector3d& previous, const Eigen::Vector3d& node, const Eigen::Vector3d& next,
                double link_length, double half_width, const SweptVolumeOptions& options = {},
                double max_deflection = 1.5707963267948966);
  /// A partial corner: only the part t = theta/alpha in [range.t_from, range.t_to] of the slide (the start
  /// or end of a motion, or a segment shorter than L). Covered like LinkSweep's partial corners:
  /// the two lobes swept by the link's trailing and leading parts (bounded by the end traces, the
  /// extreme links and E1), E1 by chords; error_bound() as for the full corner. For alpha = 0 the
  /// cover is the segment from -(1 - t_from) L to t_to L along x. The segments need only be as
  /// long as the travelled parts: |node - previous| >= L sin(alpha - theta_from) / sin(alpha)
  /// (the trailing end's farthest point) and |next - node| >= L sin(theta_to) / sin(alpha)
  /// (1e-9 relative slack). t_from = 0, t_to = 1 is the full corner (same cover, same answers).
  /// \throws InvalidArgument as the full constructor, and for t outside 0 <= t_from <= t_to <= 1
  CornerVolume3(const Eigen::Vector3d& previous, const Eigen::Vector3d& node, const Eigen::Vector3d& next,
                double link_length, double half_width, CornerRange range,
                const SweptVolumeOptions& options = {}, double max_deflection = 1.5707963267948966);
  CornerVolume3(const CornerVolume3&);
  CornerVolume3(CornerVolume3&&) noexcept;
  CornerVolume3& operator=(const CornerVolume3&);
  CornerVolume3& operator=(CornerVolume3&&) noexcept;
  ~CornerVolume3();

  double alpha() const;          ///< deflection (rad), in [0, pi/2]
  double link_length() const;    ///< L
  double half_width() const;     ///< d_w
  double error_bound() const;    ///< Hausdorff excess of the cover over the centreline region (<= tolerance)
  const CornerFrame3& frame() const;  ///< the corner frame
  const SweptVolumeOptions& options() const;  ///< the settings it was built with (tolerance resolved)
  double t_from() const;         ///< start of the covered slide (t = theta/alpha), 0 for a full corner
  double t_to() const;           ///< its end, 1 for a full corner
  bool partial() const;          ///< true unless [t_from, t_to] = [0, 1]
  /// The cover polygon in the corner plane (world): O, E1(1), ..., E1(0), (K + 2) x 3; for
  /// alpha = 0 the two ends of the segment, 2 x 3. Partial corners: part_points(0) (the
  /// trailing lobe; see part_points for both).
  Points3 cover_points() const;
  /// Number of cover parts: 1 for a full or straight corner, 1 or 2 lobes for a partial one.
  int part_count() const;
  /// Vertices of cover part i (world): a polygon (solid, >= 3 rows) or a segment (2 rows).
  Points3 part_points(int i) const;

  /// Signed distance between the swept body and one obstacle (see the file comment).
  /// \throws InvalidArgument for a degenerate shape (non-positive size, zero axis, bad rotation,
  ///   empty mesh or out-of-range index)
  Distance3 distance(const Shape3& obstacle) const;
  /// True when the body touches or overlaps the obstacle (distance <= 0).
  bool collides(const Shape3& obstacle) const;

  struct Impl;  ///< private (FCL objects); public only so that the library's sources can reach it
  const Impl& impl() const { return *impl_; }

private:
  std::unique_ptr<Impl> impl_;
};

/// Many obstacles prepared once (FCL objects, bounding boxes, box trees of the meshes) for
/// repeated nearest-obstacle queries of corner bodies. The broad phase visits the obstacles in
/// order of their boxes' gap to the cover's box and stops at the first no nearer than the best
/// distance so far.
///
/// Threads: immutable after construction; the const queries may run on one shared world (and
/// shared corners) from many threads at once. They only read the FCL objects: FCL 0.7's
/// distance/collide take const objects, BVH models are OBBRSS (queried in place; FCL copies only
/// AABB models), its function tables are C++11 function-local statics (thread-safe
/// initialisation), and every query keeps its request/result/solver on the stack; the broad
/// phase's order lives in per-thread scratch, and a cover's FCL objects are built once under
/// std::call_once. tests/cpp/test_threads.cpp checks concurrent answers against sequential ones.
class CollisionWorld3 {
public:
  /// \throws InvalidArgument naming the index of a degenerate shape
  explicit CollisionWorld3(std::vector<Shape3> obstacles);
  /// The obstacles of a 3-D scene (mesh files are read; FormatError for a bad file).
  explicit CollisionWorld3(const Scene3& scene);
  CollisionWorld3(CollisionWorld3&&) noexcept;
  CollisionWorld3& operator=(CollisionWorld3&&) noexcept;
  ~CollisionWorld3();

  int size() const;  ///< number of obstacles
  const std::vector<Shape3>& obstacles() const;  ///< the shapes, in input order

  /// The nearest obstacle to the corner's body (index, signed distance, witnesses) through the
  /// broad phase: obstacles whose bounding box is farther than the best distance so far are
  /// skipped. Empty world: distance +inf, index -1. When several overlap, one of them.
  Distance3 nearest(const CornerVolume3& corner) const;
  /// Same answer by the naive loop over every obstacle (reference for tests and timing).
  Distance3 nearest_naive(const CornerVolume3& corner) const;
  /// Distance to every obstacle (size() values, input order).
  std::vector<Distance3> distances(const CornerVolume3& corner) const;
  /// True when the body touches or overlaps any obstacle; first such index in `hit` (optional).
  bool collides(const CornerVolume3& corner, int* hit = nullptr) const;

  /// The nearest obstacle to the point `p`, exactly: `distance` is signed for solids (minus the
  /// distance to the surface inside a sphere, cylinder, box, convex mesh or closed triangle
  /// mesh) and unsigned for open meshes (walls); `on_obstacle` is the nearest point of the
  /// obstacle's surface, `on_body` = p, `exact` = true. Only obstacles nearer than `cutoff`
  /// count (their bounding boxes prune the loop, and a mesh's AABB tree prunes its triangles):
  /// when none is, distance +inf and index -1, so the answer is exact wherever it is < cutoff.
  /// Closed forms for spheres, cylinders and boxes; a convex mesh by its face planes (inside)
  /// and its faces' closest points (outside), so its faces must triangulate its hull; triangle
  /// meshes by the exact closest point of their triangles (the ray-parity inside test of the
  /// corner queries decides the sign of a closed one). No FCL call: cheap enough for grids.
  /// \throws InvalidArgument for a non-finite point
  Distance3 nearest_point(const Eigen::Vector3d& p, double cutoff = std::numeric_limits<double>::infinity()) const;
  /// The same signed distance from `p` to obstacle i alone (no cutoff).
  /// \throws InvalidArgument for i out of range
  Distance3 point_distance(const Eigen::Vector3d& p, int i) const;
  /// Axis-aligned bounds of obstacle i (conservative: FCL's box of the shape; exact for meshes).
  /// \throws InvalidArgument for i out of range
  void obstacle_bounds(int i, Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;

  struct Impl;  ///< private (FCL objects); public only so that the library's sources can reach it
  const Impl& impl() const { return *impl_; }

private:
  std::unique_ptr<Impl> impl_;
};

/// Nearest obstacle to each interior node's corner body of a node chain (K x 3, K >= 3):
/// K - 2 results, corner k at node k + 1. Both segments of every corner must be >= L.
std::vector<Distance3> chain_corner_distances(const Eigen::Ref<const Points3>& nodes, double link_length,
                                              double half_width, const CollisionWorld3& world,
                                              const SweptVolumeOptions& options = {},
                                              double max_deflection = 1.5707963267948966);

}  // namespace hrmplan
