#pragma once
// The private side of the 3-D collision queries (swept_volume3.cpp, motion_sweep3.cpp): prepared
// obstacles (FCL objects, a ray tree for inside tests of closed meshes) and the swept bodies the
// queries take (a planar piece in its plane, or a tetrahedral hull), each grown by d_w.
//
// FCL types stay in the library's sources (toolchain-notes: Eigen alignment across library
// boundaries); nothing here is installed.

#include "hrmplan/collision/swept_volume3.hpp"

#include "planar_cover.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <array>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace hrmplan::detail {

// An axis-aligned bounding-box tree over a mesh's triangles for ray-parity inside tests
// (O(log F) per ray instead of a loop over every triangle).
struct RayTree {
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    int left = -1, right = -1;  // children (inner node), or -1
    int begin = 0, end = 0;     // triangle range in `order` (leaf)
  };
  std::vector<Node> nodes;
  std::vector<int> order;  // triangle indices, grouped by leaf
  void build(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& t);
  // Number of triangles the ray q + s dir (s > 0) crosses.
  int crossings(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& t,
                const Eigen::Vector3d& q, const Eigen::Vector3d& dir) const;
};

// Everything a query needs about one obstacle, built once.
struct Prepared {
  Shape3 shape;
  std::shared_ptr<fcl::CollisionGeometryd> geom;
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  // Triangle meshes: whether the mesh is closed (then it bounds a solid), for inside tests.
  bool closed = false;
  std::vector<Eigen::Vector3d> tv;     // mesh vertices (world)
  std::vector<std::array<int, 3>> tt;  // mesh triangles
  RayTree rays;                        // closed meshes only: inside tests
  // Point distances: the triangles cut (longest-edge bisection) until no edge is longer than
  // 1/16 of the mesh's extent, in a box tree. The same surface, but tight boxes: long thin
  // triangles (a casing's slivers) would give boxes that overlap almost everywhere. `dtri`
  // holds their corners in the tree's leaf order (contiguous: the queries are memory-bound).
  std::vector<std::array<Eigen::Vector3d, 3>> dtri;
  // Unit normals of `dtri` (zero for a triangle whose corner angle at vertex 0 is below ~1e-6
  // rad: its computed normal could be off): the plane distance prunes triangles in the leaves.
  std::vector<Eigen::Vector3d> dnormal;
  RayTree dist_tree;
  // Oriented boxes of the distance tree's nodes (one axis along the node's mean normal, so a
  // flat patch of slivers gets a thin box that an axis box of it is not), built on the first
  // point query (point_distance3.cpp); copies share them, as they share the tree.
  struct NodeFrames {
    struct Frame {
      Eigen::Matrix3d axes;  // rows: unit normal, then two in-plane axes
      Eigen::Vector3d mid, half;  // the box in frame coordinates (axes * x): mid +- half
    };
    std::once_flag once;
    std::vector<int> slot;      // per dist_tree node: its frame in `frames`, or -1
    std::vector<Frame> frames;  // inner nodes of at most kFrameMax triangles (point_distance3.cpp)
  };
  std::shared_ptr<NodeFrames> dframes = std::make_shared<NodeFrames>();
  // Triangle meshes: a box tree over the original triangles (`tri` holds their corners in its
  // leaf order) for the cover-to-mesh queries (PlanarBody3::mesh_distance): the triangles FCL's
  // BVH holds, so the exact triangle-pair distances are FCL's own.
  RayTree tri_tree;
  std::vector<std::array<Eigen::Vector3d, 3>> tri;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // bounds (conservative)
};

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c);

// Distance from p to the box [lo, hi] (0 inside).
double box_gap(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p);

// Signed distance from p to one prepared obstacle (see CollisionWorld3::nearest_point): exact
// when below `cutoff`, otherwise +inf (nothing of the obstacle is nearer than cutoff); the
// nearest surface point goes to `on`.
double point_distance(const Prepared& ob, const Eigen::Vector3d& p, double cutoff, Eigen::Vector3d& on);

// The lower bound that node `node` of m.dist_tree's oriented box gives for the squared distance
// from p to its triangles (0 when the node has none); for the tests.
double node_frame_gap2(const Prepared& m, std::size_t node, const Eigen::Vector3d& p);

// Validates and prepares one shape; `where` prefixes error messages (e.g. "obstacles[3]: ").
Prepared prepare(Shape3 shape, const std::string& where);

// Ray-parity inside test for a closed mesh (a fixed generic direction: a ray through an edge is
// practically impossible with it and would only flip a verdict on a measure-zero set).
bool inside_closed_mesh(const Prepared& m, const Eigen::Vector3d& q);

// A swept body: a connected conservative cover of link centrelines, grown by d_w. distance()
// follows swept_volume3.hpp's sign rules; results from GJK have exact == false.
class Body3 {
public:
  virtual ~Body3() = default;
  // With a finite `bound`, a distance at or above it need not be computed: the result is then
  // +inf (the FCL traversals start from the bound and prune every pair of boxes beyond it; the
  // body's nearest-obstacle queries pass the best distance so far).
  virtual Distance3 distance(const Prepared& ob, const fcl::CollisionObjectd& obj,
                             double bound = std::numeric_limits<double>::infinity()) const = 0;
  // The FCL object of the cover, built on first use (thread-safe: std::call_once): most queries
  // are answered without FCL (closed forms, the mesh queries), and building a cover's BVH costs
  // more than those queries.
  const fcl::CollisionObjectd& object() const {
    ensure_fcl();
    return *object_;
  }
  // Axis-aligned bounds of the (ungrown) cover, world, padded by 1e-9 L (the broad phase).
  const Eigen::Vector3d& box_lo() const { return lo_; }
  const Eigen::Vector3d& box_hi() const { return hi_; }
  double half_width() const { return d_; }
  double error() const { return error_; }  // Hausdorff excess over the centreline sweep it covers
  // Some point of the cover (for inside tests: a connected cover that does not touch a closed
  // mesh's surface lies wholly inside or wholly outside it).
  virtual Eigen::Vector3d anchor() const = 0;
  virtual Points3 points() const = 0;  // the cover's vertices (world)

protected:
  Distance3 finish(double centre_dist, const Eigen::Vector3d& on_cover, const Eigen::Vector3d& on_obst, bool exact) const;
  // Shared FCL tail: unsigned distance from `mine` to the obstacle, contact and closed-mesh
  // containment handled; `region` maps a world point to its nearest cover point and distance.
  void ensure_fcl() const {
    std::call_once(fcl_once_, [this] { build_fcl(); });
  }
  virtual void build_fcl() const = 0;  // fills geom_ and object_
  void set_bounds(const Points3& world_points);
  SweptVolumeOptions opt_;
  double d_ = 0, error_ = 0, L_ = 1;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero(), hi_ = Eigen::Vector3d::Zero();
  mutable std::once_flag fcl_once_;
  mutable std::shared_ptr<fcl::CollisionGeometryd> geom_;
  mutable std::unique_ptr<fcl::CollisionObjectd> object_;
};

// A planar cover in the plane of `frame`: one polygon (solid; a corner's E1 chord polygon, a lobe
// of a partial corner, a planar hull) or one segment (a straight part), in frame coordinates.
class PlanarBody3 final : public Body3 {
public:
  // `corner`: the polygon is a full corner's cover O, E1(1), ..., E1(0) (a fan from vertex 0,
  // and the one-GJK hull shortcut); otherwise any simple polygon (ear-clipped) or 2 points.
  PlanarBody3(const CornerFrame3& frame, detail::PlanarCover cover, bool corner, double L, double d, double error,
              const SweptVolumeOptions& opt);
  Distance3 distance(const Prepared& ob, const fcl::CollisionObjectd& obj,
                     double bound = std::numeric_limits<double>::infinity()) const override;
  Eigen::Vector3d anchor() const override { return world2(cover_.polygon.row(0).transpose()); }
  Points3 points() const override;
  const CornerFrame3& frame() const { return frame_; }
  const detail::PlanarCover& cover() const { return cover_; }
  std::optional<Distance3> exact(const Shape3& shape) const;
  // A cylinder at an angle to the plane, through its axis segment (nullopt: FCL must answer).
  std::optional<Distance3> cylinder_by_axis(const Cylinder& c) const;
  // A polygon cover against a triangle mesh without FCL's BVH-BVH traversal: the mesh's box
  // tree (Prepared::tri_tree) against the cover's triangles (the ones FCL's BVH of the cover
  // holds), each pair by FCL's exact triangle distance in the cover frame, as FCL computes it:
  // the same distances, bit for bit. Only for polygon covers (not straight ones).
  Distance3 mesh_distance(const Prepared& ob, double bound) const;

private:
  Eigen::Vector3d world2(const Eigen::Vector2d& q, double h = 0) const { return frame_.to_world({q.x(), q.y(), h}); }
  Distance3 fcl_distance(const Prepared& ob, const fcl::CollisionObjectd& obj, double bound) const;
  // The tail of a polygon cover's unsigned query (FCL's or mesh_distance's): `dc` the raw
  // centreline distance, `raw` the obstacle witness as FCL reports it.
  Distance3 finish_unsigned(const Prepared& ob, const fcl::CollisionObjectd* obj, double dc, const Eigen::Vector3d& raw,
                            double seed) const;
  template <class Region>
  std::pair<Eigen::Vector3d, Eigen::Vector2d> read_witness(double min_distance, const Eigen::Vector3d& raw,
                                                           const fcl::Transform3d& obj_tf, Region region) const;
  void build_fcl() const override;
  CornerFrame3 frame_;
  detail::PlanarCover cover_;
  bool corner_ = false;
  fcl::Transform3d tf_ = fcl::Transform3d::Identity();  // the cover's FCL transform (frame; straight: turned)
  mutable std::unique_ptr<fcl::CollisionObjectd> hull_object_;  // full corners: the hull triangle T
  Points2 hull_, pocket_;
  std::array<fcl::Vector3d, 3> hull3_{};  // full corners: the hull triangle T in frame coordinates
  // The cover's triangles as FCL's BVH of it holds them (frame coordinates, z = 0), and their
  // planar bounds (x0, y0, x1, y1); the cover's planar bounds.
  std::vector<std::array<fcl::Vector3d, 3>> tris_;
  std::vector<Eigen::Vector4d> tri_box_;
  Eigen::Vector4d box2_ = Eigen::Vector4d::Zero();
};

// The convex hull of 4 points that do not lie in one plane (a tetrahedron): the cover of a
// short stretch of a link whose ends slide on two skew segments.
class TetraBody3 final : public Body3 {
public:
  TetraBody3(const std::array<Eigen::Vector3d, 4>& p, double L, double d, double error, const SweptVolumeOptions& opt);
  Distance3 distance(const Prepared& ob, const fcl::CollisionObjectd& obj,
                     double bound = std::numeric_limits<double>::infinity()) const override;
  Eigen::Vector3d anchor() const override { return p_[0]; }
  Points3 points() const override;

private:
  void build_fcl() const override;
  std::array<Eigen::Vector3d, 4> p_;
  std::array<std::array<int, 3>, 4> faces_{};  // outward
};

// Nearest obstacle of `world` to `body` through the broad phase. Obstacles whose bounding box is
// at least `bound` + d_w from the body's are skipped (pass +inf for none); when nothing is nearer
// than `bound` the result has distance +inf, index -1.
Distance3 nearest(const CollisionWorld3& world, const Body3& body, double bound);

}  // namespace hrmplan::detail

namespace hrmplan {

struct CornerVolume3::Impl {
  CornerFrame3 frame;
  double alpha = 0, L = 1, d = 0, t0 = 0, t1 = 1, error = 0;
  SweptVolumeOptions opt;
  std::vector<std::unique_ptr<detail::PlanarBody3>> parts;  // the full cover, or the two lobes
  bool partial_range() const { return !(t0 == 0 && t1 == 1); }
  void build();
};

struct CollisionWorld3::Impl {
  std::vector<Shape3> shapes;
  std::vector<detail::Prepared> prepared;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  void build(std::vector<Shape3> in);
};

}  // namespace hrmplan
