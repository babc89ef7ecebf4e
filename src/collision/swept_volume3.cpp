// 3-D swept volumes: exact planar reductions and the FCL back-end (FCL stays private here).
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/collision/sweep_region.hpp"
#include "hrmplan/core/error.hpp"
#include "hrmplan/geometry/distance3d.hpp"

#include "detail/collision3.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/triangle_distance.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <utility>

namespace hrmplan {

using detail::raise;

namespace {

constexpr double kStraight = 1e-12;  // rad

bool finite3(const Eigen::Vector3d& p) { return p.allFinite(); }

std::string vec_str(const Eigen::Vector3d& p) { return detail::concat("[", p.x(), ", ", p.y(), ", ", p.z(), "]"); }

// A rotation whose z axis is `axis` (unit).
Eigen::Matrix3d frame_with_z(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

fcl::Transform3d frame_transform(const CornerFrame3& f) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear().col(0) = f.x;
  tf.linear().col(1) = f.y;
  tf.linear().col(2) = f.normal;
  tf.translation() = f.origin;
  return tf;
}

// Ear-clipping triangulation of a simple polygon (either orientation; collinear and repeated
// vertices allowed). Falls back to clipping the most convex vertex when no clean ear is left
// (rounding-level slivers), so it always returns n - 2 triangles.
std::vector<std::array<int, 3>> triangulate(const Points2& P) {
  const int n = int(P.rows());
  std::vector<std::array<int, 3>> out;
  if (n < 3) return out;
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    area += P(i, 0) * P(j, 1) - P(j, 0) * P(i, 1);
  }
  const double sgn = area >= 0 ? 1.0 : -1.0;
  std::vector<int> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  auto cross = [&](int a, int b, int c) {
    return sgn * ((P(b, 0) - P(a, 0)) * (P(c, 1) - P(a, 1)) - (P(b, 1) - P(a, 1)) * (P(c, 0) - P(a, 0)));
  };
  auto inside = [&](int p, int a, int b, int c) {
    return cross(a, b, p) > 0 && cross(b, c, p) > 0 && cross(c, a, p) > 0;
  };
  while (idx.size() > 3) {
    const size_t m = idx.size();
    size_t pick = m, best = 0;
    double best_cross = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < m && pick == m; ++k) {
      const int a = idx[(k + m - 1) % m], b = idx[k], c = idx[(k + 1) % m];
      const double cr = cross(a, b, c);
      if (cr > best_cross) {
        best_cross = cr;
        best = k;
      }
      if (!(cr > 0)) continue;
      bool ear = true;
      for (size_t q = 0; q < m && ear; ++q) {
        const int v = idx[q];
        if (v != a && v != b && v != c && inside(v, a, b, c)) ear = false;
      }
      if (ear) pick = k;
    }
    if (pick == m) pick = best;
    out.push_back({idx[(pick + m - 1) % m], idx[pick], idx[(pick + 1) % m]});
    idx.erase(idx.begin() + std::ptrdiff_t(pick));
  }
  out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

}  // namespace

namespace detail {

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

namespace {
void check_positive(double v, const std::string& what, const std::string& where) {
  if (!std::isfinite(v) || !(v > 0)) raise(where, what, " = ", v, ": expected a finite value > 0");
}

}  // namespace

// Fills the mesh's distance tree (see Prepared::dist_tree).
void split_for_distances(Prepared& p) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& v : p.tv) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double lmax = (hi - lo).maxCoeff() / 16.0;
  std::vector<Eigen::Vector3d> dv = p.tv;
  std::vector<std::array<int, 3>> dt;
  struct Job {
    std::array<int, 3> t;
    int depth;
  };
  std::vector<Job> stack;
  for (const auto& t : p.tt) {
    stack.push_back({t, 0});
    while (!stack.empty()) {
      const Job j = stack.back();
      stack.pop_back();
      int e = 0;  // longest edge (j.t[e], j.t[e + 1])
      double best = -1;
      for (int k = 0; k < 3; ++k) {
        const double l = (dv[size_t(j.t[size_t(k)])] - dv[size_t(j.t[size_t((k + 1) % 3)])]).norm();
        if (l > best) best = l, e = k;
      }
      if (!(best > lmax) || j.depth >= 12) {
        dt.push_back(j.t);
        continue;
      }
      const int a = j.t[size_t(e)], b = j.t[size_t((e + 1) % 3)], c = j.t[size_t((e + 2) % 3)];
      dv.push_back(0.5 * (dv[size_t(a)] + dv[size_t(b)]));
      const int m = int(dv.size()) - 1;
      stack.push_back({{a, m, c}, j.depth + 1});
      stack.push_back({{m, b, c}, j.depth + 1});
    }
  }
  p.dist_tree.build(dv, dt);
  p.dtri.clear();
  for (const int k : p.dist_tree.order) p.dtri.push_back({dv[size_t(dt[size_t(k)][0])], dv[size_t(dt[size_t(k)][1])], dv[size_t(dt[size_t(k)][2])]});
  p.dnormal.clear();
  for (const auto& t : p.dtri) {
    const Eigen::Vector3d e1 = t[1] - t[0], e2 = t[2] - t[0], c = e1.cross(e2);
    const bool conditioned = c.norm() > 1e-6 * e1.norm() * e2.norm();
    p.dnormal.push_back(conditioned ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d::Zero());
  }
}

Prepared prepare(Shape3 shape, const std::string& where) {
  Prepared p;
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    if (!finite3(s->center)) raise(where, "sphere center = ", vec_str(s->center), ": expected finite numbers");
    check_positive(s->radius, "sphere radius", where);
    p.geom = std::make_shared<fcl::Sphered>(s->radius);
    p.tf.translation() = s->center;
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    if (!finite3(c->center)) raise(where, "cylinder center = ", vec_str(c->center), ": expected finite numbers");
    if (!finite3(c->axis) || !(c->axis.norm() > 0))
      raise(where, "cylinder axis = ", vec_str(c->axis), ": expected a finite non-zero vector");
    check_positive(c->radius, "cylinder radius", where);
    check_positive(c->length, "cylinder length", where);
    p.geom = std::make_shared<fcl::Cylinderd>(c->radius, c->length);
    p.tf.linear() = frame_with_z(c->axis.normalized());
    p.tf.translation() = c->center;
  } else if (const auto* b = std::get_if<Box>(&shape)) {
    if (!finite3(b->center)) raise(where, "box center = ", vec_str(b->center), ": expected finite numbers");
    for (int k = 0; k < 3; ++k) check_positive(b->size[k], detail::concat("box size[", k, "]"), where);
    const Eigen::Matrix3d R = b->rotation;
    if (!R.allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || !(R.determinant() > 0))
      raise(where, "box rotation: expected a proper rotation (orthonormal, det +1), got det ", R.determinant());
    p.geom = std::make_shared<fcl::Boxd>(b->size);
    p.tf.linear() = R;
    p.tf.translation() = b->center;
  } else if (const auto* m = std::get_if<ConvexMesh>(&shape)) {
    const Eigen::Index n = m->vertices.rows();
    if (n < 4) raise(where, "convex mesh: expected >= 4 vertices, got ", n);
    if (!m->vertices.allFinite()) raise(where, "convex mesh vertices: expected finite numbers");
    if (m->faces.rows() < 4) raise(where, "convex mesh: expected >= 4 hull faces, got ", m->faces.rows());
    const Eigen::RowVector3d mean = m->vertices.colwise().mean();
    const Eigen::MatrixXd centred = m->vertices.rowwise() - mean;
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
    if (!(sv[2] > 1e-12 * sv[0])) raise(where, "convex mesh: vertices lie in one plane (no volume)");
    auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
    for (Eigen::Index i = 0; i < n; ++i) verts->push_back(m->vertices.row(i).transpose());
    auto faces = std::make_shared<std::vector<int>>();
    for (Eigen::Index f = 0; f < m->faces.rows(); ++f) {
      faces->push_back(3);
      for (int k = 0; k < 3; ++k) {
        const int i = m->faces(f, k);
        if (i < 0 || i >= n) raise(where, "convex mesh faces[", f, "][", k, "] = ", i, ": expected 0..", n - 1);
        faces->push_back(i);
      }
    }
    p.geom = std::make_shared<fcl::Convexd>(verts, int(m->faces.rows()), faces);
  } else {
    const auto& tm = std::get<TriangleMesh>(shape);
    const Eigen::Index n = tm.vertices.rows();
    if (tm.triangles.rows() < 1) raise(where, "triangle mesh: expected >= 1 triangle, got 0");
    if (!tm.vertices.allFinite()) raise(where, "triangle mesh vertices: expected finite numbers");
    auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    bvh->beginModel(int(tm.triangles.rows()), int(n));
    std::map<std::pair<int, int>, int> edges;
    for (Eigen::Index i = 0; i < n; ++i) p.tv.push_back(tm.vertices.row(i).transpose());
    for (Eigen::Index f = 0; f < tm.triangles.rows(); ++f) {
      std::array<int, 3> t{};
      for (int k = 0; k < 3; ++k) {
        t[size_t(k)] = tm.triangles(f, k);
        if (t[size_t(k)] < 0 || t[size_t(k)] >= n)
          raise(where, "triangle mesh triangles[", f, "][", k, "] = ", t[size_t(k)], ": expected 0..", n - 1);
      }
      p.tt.push_back(t);
      bvh->addTriangle(p.tv[size_t(t[0])], p.tv[size_t(t[1])], p.tv[size_t(t[2])]);
      for (int k = 0; k < 3; ++k) {
        const int a = t[size_t(k)], b2 = t[size_t((k + 1) % 3)];
        ++edges[{std::min(a, b2), std::max(a, b2)}];
      }
    }
    bvh->endModel();
    p.closed = std::all_of(edges.begin(), edges.end(), [](const auto& e) { return e.second == 2; });
    if (p.closed) p.rays.build(p.tv, p.tt);
    split_for_distances(p);
    p.tri_tree.build(p.tv, p.tt);
    p.tri.clear();
    for (const int k : p.tri_tree.order) p.tri.push_back({p.tv[size_t(p.tt[size_t(k)][0])], p.tv[size_t(p.tt[size_t(k)][1])], p.tv[size_t(p.tt[size_t(k)][2])]});
    p.geom = bvh;
  }
  p.geom->computeLocalAABB();
  p.shape = std::move(shape);
  return p;
}
// ---- the ray tree of closed meshes -------------------------------------------------------------

void RayTree::build(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& t) {
  order.resize(t.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<Eigen::Vector3d> centre(t.size());
  for (size_t i = 0; i < t.size(); ++i) centre[i] = (v[size_t(t[i][0])] + v[size_t(t[i][1])] + v[size_t(t[i][2])]) / 3;
  nodes.clear();
  nodes.reserve(2 * t.size() / 4 + 2);
  struct Job { int node, begin, end; };
  std::vector<Job> stack;
  nodes.push_back({});
  stack.push_back({0, 0, int(t.size())});
  while (!stack.empty()) {
    const Job j = stack.back();
    stack.pop_back();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int k = j.begin; k < j.end; ++k)
      for (int c = 0; c < 3; ++c) {
        lo = lo.cwiseMin(v[size_t(t[size_t(order[size_t(k)])][size_t(c)])]);
        hi = hi.cwiseMax(v[size_t(t[size_t(order[size_t(k)])][size_t(c)])]);
      }
    nodes[size_t(j.node)].lo = lo;
    nodes[size_t(j.node)].hi = hi;
    nodes[size_t(j.node)].begin = j.begin;
    nodes[size_t(j.node)].end = j.end;
    if (j.end - j.begin <= 4) continue;
    // Split along the widest spread of the triangles' centres, not of their box: pieces of
    // long slivers side by side (a casing cut in height) share their centre's height, and a
    // median split along the box's longest side (the height) would not separate them.
    Eigen::Vector3d clo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), chi = -clo;
    for (int k = j.begin; k < j.end; ++k) {
      clo = clo.cwiseMin(centre[size_t(order[size_t(k)])]);
      chi = chi.cwiseMax(centre[size_t(order[size_t(k)])]);
    }
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const int mid = (j.begin + j.end) / 2;
    std::nth_element(order.begin() + j.begin, order.begin() + mid, order.begin() + j.end,
                     [&](int a, int b) { return centre[size_t(a)][axis] < centre[size_t(b)][axis]; });
    const int l = int(nodes.size());
    nodes.push_back({});
    nodes.push_back({});
    nodes[size_t(j.node)].left = l;
    nodes[size_t(j.node)].right = l + 1;
    stack.push_back({l, j.begin, mid});
    stack.push_back({l + 1, mid, j.end});
  }
}

int RayTree::crossings(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& t,
                       const Eigen::Vector3d& q, const Eigen::Vector3d& dir) const {
  if (nodes.empty()) return 0;
  const Eigen::Vector3d inv = dir.cwiseInverse();  // the direction has no zero component
  int hits = 0;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& nd = nodes[size_t(stack.back())];
    stack.pop_back();
    // Slab test of the ray (s >= 0) against the node's box.
    double s0 = 0, s1 = std::numeric_limits<double>::infinity();
    for (int c = 0; c < 3; ++c) {
      double a = (nd.lo[c] - q[c]) * inv[c], b = (nd.hi[c] - q[c]) * inv[c];
      if (a > b) std::swap(a, b);
      s0 = std::max(s0, a);
      s1 = std::min(s1, b);
    }
    if (s0 > s1 * (1 + 1e-12) + 1e-300) continue;
    if (nd.left >= 0) {
      stack.push_back(nd.left);
      stack.push_back(nd.right);
      continue;
    }
    for (int k = nd.begin; k < nd.end; ++k) {
      const auto& tri = t[size_t(order[size_t(k)])];
      const Eigen::Vector3d& a = v[size_t(tri[0])];
      const Eigen::Vector3d e1 = v[size_t(tri[1])] - a, e2 = v[size_t(tri[2])] - a;
      const Eigen::Vector3d pv = dir.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-300) continue;
      const Eigen::Vector3d tv = q - a;
      const double u = tv.dot(pv) / det;
      if (u < 0 || u > 1) continue;
      const Eigen::Vector3d qv = tv.cross(e1);
      const double w = dir.dot(qv) / det;
      if (w < 0 || u + w > 1) continue;
      if (e2.dot(qv) / det > 0) ++hits;
    }
  }
  return hits;
}

bool inside_closed_mesh(const Prepared& m, const Eigen::Vector3d& q) {
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5772156649, 0.6180339887, 0.5345224838).normalized();
  return m.rays.crossings(m.tv, m.tt, q, dir) % 2 == 1;
}

// ---- bodies ----------------------------------------------------------------------------------

Distance3 Body3::finish(double centre_dist, const Eigen::Vector3d& on_cover, const Eigen::Vector3d& on_obst, bool exact) const {
  Distance3 r;
  r.distance = centre_dist - d_;
  r.on_obstacle = on_obst;
  r.exact = exact;
  const Eigen::Vector3d g = on_obst - on_cover;
  const double n = g.norm();
  r.on_body = n > 0 && centre_dist > 0 ? Eigen::Vector3d(on_cover + std::min(d_, n) * g / n) : on_cover;
  return r;
}

namespace {
// Combines a planar signed distance s (<= 0: the projections overlap) with the gap dz >= 0
// along the plane normal into the distance of the product sets.
double combine(double s, double dz) { return s > 0 ? std::hypot(s, dz) : (dz > 0 ? dz : s); }

fcl::DistanceRequestd make_request(const SweptVolumeOptions& opt) {
  return fcl::DistanceRequestd(true, false, 0.0, 0.0, opt.gjk_tolerance,
                               opt.solver == GjkSolver::Libccd ? fcl::GST_LIBCCD : fcl::GST_INDEP);
}
}  // namespace

void Body3::set_bounds(const Points3& w) {
  lo_ = w.colwise().minCoeff().transpose();
  hi_ = w.colwise().maxCoeff().transpose();
  const double pad = 1e-9 * L_;
  lo_.array() -= pad;
  hi_.array() += pad;
}

PlanarBody3::PlanarBody3(const CornerFrame3& frame, detail::PlanarCover cover, bool corner, double L, double d,
                         double error, const SweptVolumeOptions& opt)
    : frame_(frame), cover_(std::move(cover)), corner_(corner) {
  opt_ = opt;
  L_ = L;
  d_ = d;
  error_ = error;
  tf_ = frame_transform(frame_);
  if (cover_.straight) {
    // A segment on the frame's x axis: a capsule of radius 0 (FCL's capsules lie along their z
    // axis), so that d_w is subtracted like everywhere else.
    const double a = cover_.polygon(0, 0), b = cover_.polygon(1, 0);
    fcl::Transform3d turn = fcl::Transform3d::Identity();
    turn.linear() = frame_with_z(Eigen::Vector3d::UnitX());
    turn.translation() = Eigen::Vector3d(0.5 * (a + b), 0, 0);
    tf_ = tf_ * turn;
  } else {
    const Eigen::Index n = cover_.polygon.rows();
    const auto v3 = [&](Eigen::Index i) { return fcl::Vector3d(cover_.polygon(i, 0), cover_.polygon(i, 1), 0); };
    const fcl::Vector3d o(0, 0, 0);
    if (corner_) {
      for (Eigen::Index i = 1; i + 1 < n; ++i) tris_.push_back({o, v3(i), v3(i + 1)});
      hull_.resize(3, 2);
      hull_.row(0) = cover_.polygon.row(0);
      hull_.row(1) = cover_.polygon.row(1);
      hull_.row(2) = cover_.polygon.row(n - 1);
      pocket_ = cover_.polygon.bottomRows(n - 1);
      hull3_ = {o, v3(1), v3(n - 1)};
    } else {
      for (const auto& t : triangulate(cover_.polygon)) tris_.push_back({v3(t[0]), v3(t[1]), v3(t[2])});
    }
    for (const auto& t : tris_) {
      Eigen::Vector4d b(t[0].x(), t[0].y(), t[0].x(), t[0].y());
      for (const auto& v : t) b = Eigen::Vector4d(std::min(b[0], v.x()), std::min(b[1], v.y()), std::max(b[2], v.x()), std::max(b[3], v.y()));
      tri_box_.push_back(b);
    }
    box2_ << cover_.polygon.col(0).minCoeff(), cover_.polygon.col(1).minCoeff(), cover_.polygon.col(0).maxCoeff(),
        cover_.polygon.col(1).maxCoeff();
  }
  set_bounds(points());
}

void PlanarBody3::build_fcl() const {
  if (cover_.straight) {
    const double a = cover_.polygon(0, 0), b = cover_.polygon(1, 0);
    geom_ = std::make_shared<fcl::Capsuled>(0.0, std::max(b - a, 1e-300));
  } else {
    auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    bvh->beginModel(int(tris_.size()), int(cover_.polygon.rows()));
    for (const auto& t : tris_) bvh->addTriangle(t[0], t[1], t[2]);
    bvh->endModel();
    if (corner_) {
      const fcl::Vector3d o(0, 0, 0);
      auto tri = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      tri->beginModel(1, 3);
      tri->addTriangle(o, fcl::Vector3d(hull_(1, 0), hull_(1, 1), 0), fcl::Vector3d(hull_(2, 0), hull_(2, 1), 0));
      tri->endModel();
      tri->computeLocalAABB();
      hull_object_ = std::make_unique<fcl::CollisionObjectd>(tri, tf_);
      hull_object_->computeAABB();
    }
    geom_ = bvh;
  }
  geom_->computeLocalAABB();
  object_ = std::make_unique<fcl::CollisionObjectd>(geom_, tf_);
  object_->computeAABB();
}

Points3 PlanarBody3::points() const {
  const auto& P = cover_.polygon;
  Points3 out(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) out.row(i) = world2(P.row(i).transpose()).transpose();
  return out;
}

std::optional<Distance3> PlanarBody3::exact(const Shape3& shape) const {
  const double par = 1e-12;  // |sin| of the angle under which an axis counts as normal to the plane
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    const Eigen::Vector3d c = frame_.to_local(s->center);
    const detail::Planar p = detail::cover_point(cover_, c.head<2>());
    const double h = std::abs(c.z());
    double dc = (p.distance > 0 ? std::hypot(p.distance, h) : h) - s->radius;
    if (dc < 0) dc += std::min(p.distance, 0.0);  // deeper when the centre lies over the cover
    const Eigen::Vector3d q = world2(p.on_cover);
    const Eigen::Vector3d g = q - s->center;
    const double n = g.norm();
    const Eigen::Vector3d w = n > 0 ? Eigen::Vector3d(s->center + std::min(s->radius, n) * g / n) : q;
    return finish(dc, q, w, true);
  }
  if (const auto* c = std::get_if<Cylinder>(&shape)) {
    const Eigen::Vector3d a = c->axis.normalized();
    if (a.cross(frame_.normal).norm() > par) return cylinder_by_axis(*c);
    const Eigen::Vector3d cl = frame_.to_local(c->center);
    const detail::Planar p = detail::cover_disc(cover_, cl.head<2>(), c->radius);
    const double half = 0.5 * c->length;
    const double dz = std::max(0.0, std::abs(cl.z()) - half);
    const double zw = std::clamp(0.0, cl.z() - half, cl.z() + half);
    // Overlapping projections: on_cover is a common point (centre or nearest cover point).
    const Eigen::Vector2d w2 = p.distance > 0 ? p.on_other : p.on_cover;
    return finish(combine(p.distance, dz), world2(p.on_cover), world2(w2, zw), true);
  }
  if (const auto* b = std::get_if<Box>(&shape)) {
    const Eigen::Matrix3d R = b->rotation;
    int k = -1;
    for (int j = 0; j < 3; ++j)
      if (R.col(j).cross(frame_.normal).norm() <= par) k = j;
    if (k < 0) return std::nullopt;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const Eigen::Vector3d cl = frame_.to_local(b->center);
    const Eigen::Vector2d ai(R.col(i).dot(frame_.x), R.col(i).dot(frame_.y));
    const Eigen::Vector2d aj(R.col(j).dot(frame_.x), R.col(j).dot(frame_.y));
    const Eigen::Vector2d hi = 0.5 * b->size[i] * ai, hj = 0.5 * b->size[j] * aj;
    Points2 rect(4, 2);
    const Eigen::Vector2d c2 = cl.head<2>();
    rect.row(0) = (c2 - hi - hj).transpose();
    rect.row(1) = (c2 + hi - hj).transpose();
    rect.row(2) = (c2 + hi + hj).transpose();
    rect.row(3) = (c2 - hi + hj).transpose();
    const detail::Planar p = detail::cover_polygon(cover_, rect);
    const double half = 0.5 * b->size[k];
    const double dz = std::max(0.0, std::abs(cl.z()) - half);
    const double zw = std::clamp(0.0, cl.z() - half, cl.z() + half);
    const Eigen::Vector2d w2 = p.distance > 0 ? p.on_other : p.on_cover;
    return finish(combine(p.distance, dz), world2(p.on_cover), world2(w2, zw), true);
  }
  return std::nullopt;
}

// A cylinder at any angle to the plane through its axis segment S (centre -+ length/2 along the
// axis). Every point of the cylinder is within r of S, so d(cover, cyl) >= d(cover, S) - r; when
// a nearest point p of the cover to S projects into the open segment (the nearest S point is
// not an end), its nearest cylinder point lies on the side: d(p, cyl) = d(p, S) - r, and the
// bound is attained. d(cover, S) is exact: the min of S crossing the cover, S's ends against
// the planar region (hypot of the in-plane distance and the height) and S against every cover
// edge (the minimiser of a segment and a planar region is one of these). Otherwise (a nearest
// point over an end cap) nullopt: FCL answers. The result keeps exact = false, so motion
// clearances subtract the guard from it as from the GJK answers it replaces.
std::optional<Distance3> PlanarBody3::cylinder_by_axis(const Cylinder& cyl) const {
  const Eigen::Vector3d ax = cyl.axis.normalized();
  const double h = 0.5 * cyl.length;
  const Eigen::Vector3d A = frame_.to_local(cyl.center - h * ax), B = frame_.to_local(cyl.center + h * ax);
  const Eigen::Vector3d AB = B - A;
  const double ab2 = AB.squaredNorm();
  if (!(ab2 > 0)) return std::nullopt;
  double best = std::numeric_limits<double>::infinity();  // d(cover, S)
  double best_s = 0;                                      // its parameter on S
  Eigen::Vector3d best_p = Eigen::Vector3d::Zero(), best_q = A;  // cover point (local, z = 0), S point
  const auto take = [&](double dist, double s, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    // Ties prefer a point inside S (then the bound is attained).
    const bool inner = s > 1e-9 && s < 1 - 1e-9;
    const bool best_inner = best_s > 1e-9 && best_s < 1 - 1e-9;
    if (dist < best || (dist == best && inner && !best_inner)) {
      best = dist;
      best_s = s;
      best_p = p;
      best_q = q;
    }
  };
  const auto& P = cover_.polygon;
  const Eigen::Index n = P.rows();
  const auto v3 = [&](Eigen::Index i) { return Eigen::Vector3d(P(i, 0), P(i, 1), 0); };
  if (!cover_.straight) {
    // S crossing the plane inside the region.
    if ((A.z() <= 0 && B.z() >= 0) || (A.z() >= 0 && B.z() <= 0)) {
      if (A.z() != B.z()) {
        const double s = A.z() / (A.z() - B.z());
        Eigen::Vector3d X = A + s * AB;
        X.z() = 0;
        if (cover_point(cover_, X.head<2>()).distance <= 0) take(0.0, s, X, A + s * AB);
      }
    }
    // S's ends against the region.
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3d& E = e == 0 ? A : B;
      const Planar pl = cover_point(cover_, E.head<2>());
      const double dist = pl.distance > 0 ? std::hypot(pl.distance, E.z()) : std::abs(E.z());
      take(dist, double(e), Eigen::Vector3d(pl.on_cover.x(), pl.on_cover.y(), 0), E);
    }
  }
  // S against the cover's edges (the segment itself for a straight cover).
  const Eigen::Index edges = cover_.straight ? 1 : n;
  for (Eigen::Index i = 0; i < edges; ++i) {
    const Closest3<double> c = segment_segment3<double>(A, B, v3(i), v3((i + 1) % n));
    const double s = std::clamp((c.on_first - A).dot(AB) / ab2, 0.0, 1.0);
    take(c.distance, s, c.on_second, c.on_first);
  }
  if (!(best_s > 1e-9 && best_s < 1 - 1e-9) || !std::isfinite(best)) return std::nullopt;
  // Contact: FCL answers (its witness, which orients the planner's next turn, as before),
  // unless the query only asks whether the body clears.
  if (!(best > cyl.radius) && opt_.contact_witness) return std::nullopt;
  const Eigen::Vector3d pw = world2(best_p.head<2>());
  const Eigen::Vector3d g = best_p - best_q;
  const Eigen::Vector3d qw = best > 0 ? frame_.to_world(best_q + cyl.radius * g / best) : pw;
  return finish(best - cyl.radius, pw, qw, false);
}

// FCL may swap a pair internally (shape vs BVH), and FCL 0.7 reports nearest points in
// different frames on different paths (world for GJK and BVH-BVH, the shapes' local frames
// for its sphere-triangle closed form). The obstacle witness is whichever reading lies at the
// reported distance from the planar set `region` (2-D signed distance, witness); the planar
// witness is then the point of that set nearest to it (exact).
template <class Region>
std::pair<Eigen::Vector3d, Eigen::Vector2d> PlanarBody3::read_witness(double min_distance, const Eigen::Vector3d& raw,
                                                                      const fcl::Transform3d& obj_tf, Region region) const {
  std::pair<Eigen::Vector3d, Eigen::Vector2d> out{raw, Eigen::Vector2d::Zero()};
  double best = std::numeric_limits<double>::infinity();
  // (the cover's hull object and its BVH share the transform tf_)
  for (const Eigen::Vector3d& c : {raw, Eigen::Vector3d(obj_tf * raw), Eigen::Vector3d(tf_ * raw)}) {
    if (!c.allFinite()) continue;
    const Eigen::Vector3d l = frame_.to_local(c);
    const detail::Planar p = region(Eigen::Vector2d(l.head<2>()));
    const double err = std::abs(std::hypot(std::max(p.distance, 0.0), l.z()) - std::max(min_distance, 0.0));
    if (err < best) {
      best = err;
      out = {c, p.on_cover};
    }
  }
  return out;
}

// FCL: unsigned distance only (never the aborting signed GST_INDEP path).
namespace {
// The raw FCL centreline distance below which a body's result (centre distance - d_) can be
// below `bound`; +inf for no bound. FCL's traversals keep result.min_distance as their pruning
// bound and only ever lower it, so seeding it skips everything beyond (distance-inl.h does not
// reset the result).
double fcl_seed(double bound, double d) { return std::isfinite(bound) ? bound + d : std::numeric_limits<double>::max(); }
}  // namespace

namespace {
// The raw witness FCL reports for the obstacle: nearest_points[1] unless it swapped the pair.
Eigen::Vector3d raw_obstacle_witness(const fcl::DistanceResultd& res, const fcl::CollisionObjectd& mine) {
  const bool swapped = res.o1 != mine.collisionGeometry().get();
  return res.nearest_points[swapped ? 0 : 1];
}
}  // namespace

Distance3 PlanarBody3::fcl_distance(const Prepared& ob, const fcl::CollisionObjectd& obj, double bound) const {
  ensure_fcl();
  const fcl::DistanceRequestd req = make_request(opt_);
  const double seed = fcl_seed(bound, d_);
  // Not for spheres: FCL's sphere-triangle closed form reports its witnesses in the shapes'
  // local frames, which makes the pocket test below ambiguous (the fan is cheap for them).
  if (hull_object_ && !std::holds_alternative<TriangleMesh>(ob.shape) && !std::holds_alternative<Sphere>(ob.shape)) {
    // One GJK call against the cover's convex hull, the triangle T = (O, E1(1), E1(0)). The
    // cover is T minus the convex pocket between the chord E1(0) E1(1) and the E1 chords; if
    // T's witness lies outside the pocket it lies in the cover, and d(cover) = d(T).
    fcl::DistanceResultd rt;
    rt.min_distance = seed;
    fcl::distance(hull_object_.get(), &obj, req, rt);
    // The hull contains the cover: nothing of the hull below the seed, nothing of the cover.
    if (!(rt.min_distance < seed)) {
      Distance3 r;
      r.distance = std::numeric_limits<double>::infinity();
      return r;
    }
    if (rt.min_distance > 0) {
      const auto hull_region = [this](const Eigen::Vector2d& q) {
        const Closest2<double> c = point_polygon<double>(q, hull_);
        return detail::Planar{c.distance, c.distance < 0 ? q : Eigen::Vector2d(c.on_second), q};
      };
      const auto [on_obst, w] = read_witness(rt.min_distance, raw_obstacle_witness(rt, *hull_object_), obj.getTransform(), hull_region);
      const double margin = 1e-9 * L_ + 10 * opt_.gjk_tolerance;
      if (point_polygon<double>(w, pocket_).distance > margin) return finish(rt.min_distance, world2(w), on_obst, false);
    }
  }
  fcl::DistanceResultd res;
  res.min_distance = seed;
  fcl::distance(object_.get(), &obj, req, res);
  return finish_unsigned(ob, &obj, res.min_distance, raw_obstacle_witness(res, *object_), seed);
}

Distance3 PlanarBody3::finish_unsigned(const Prepared& ob, const fcl::CollisionObjectd* obj, double dc,
                                       const Eigen::Vector3d& raw, double seed) const {
  if (!(dc < seed)) {
    // Nothing of the surface below the seed: clear by at least the bound, unless the cover lies
    // inside a closed mesh (then its depth is needed: the exact query).
    if (!(ob.closed && inside_closed_mesh(ob, anchor()))) {
      Distance3 r;
      r.distance = std::numeric_limits<double>::infinity();
      return r;
    }
    if (obj) return fcl_distance(ob, *obj, std::numeric_limits<double>::infinity());
    return mesh_distance(ob, std::numeric_limits<double>::infinity());
  }
  const auto cover_region = [this](const Eigen::Vector2d& q) { return detail::cover_point(cover_, q); };
  const auto [on_obst, w] = read_witness(dc, raw, obj ? obj->getTransform() : ob.tf, cover_region);
  const Eigen::Vector3d on_cover = world2(w);
  if (!(dc > 0)) {
    // Contact or penetration (FCL's unsigned queries report -1 there, without a depth):
    // the cover touches or enters the obstacle.
    return finish(0, on_cover, on_cover, false);
  }
  if (ob.closed && inside_closed_mesh(ob, anchor())) {
    // The whole (connected) cover lies inside the solid the mesh encloses: at least this deep.
    Distance3 r = finish(0, on_cover, on_obst, false);
    r.distance = -dc - d_;
    return r;
  }
  return finish(dc, on_cover, on_obst, false);
}

namespace {
double box_gap3(const Eigen::Vector3d& alo, const Eigen::Vector3d& ahi, const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi) {
  const Eigen::Vector3d g = (blo - ahi).cwiseMax(alo - bhi).cwiseMax(0.0);
  return g.norm();
}
}  // namespace

Distance3 PlanarBody3::mesh_distance(const Prepared& ob, double bound) const {
  const double seed = fcl_seed(bound, d_);
  double best = seed;  // raw centreline distance, as FCL's result.min_distance
  fcl::Vector3d P = fcl::Vector3d::Zero(), Q = fcl::Vector3d::Zero();
  // FCL's relative transform of the pair: the mesh in the cover's frame.
  const fcl::Transform3d rel = tf_.inverse(Eigen::Isometry) * ob.tf;
  const Eigen::Vector3d n = frame_.normal, o = frame_.origin;
  // Pruning bounds shrink by a rounding slack so that no pair FCL would evaluate is skipped.
  const double slack = 1e-12 * L_;
  const RayTree& tree = ob.tri_tree;
  if (!tree.nodes.empty()) {
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const RayTree::Node& nd = tree.nodes[size_t(stack[--top])];
      // Lower bound: the world boxes' gap, and the box's gap to the cover's plane.
      double lb = box_gap3(lo_, hi_, nd.lo, nd.hi);
      const Eigen::Vector3d c = 0.5 * (nd.lo + nd.hi), e = 0.5 * (nd.hi - nd.lo);
      const double h = n.dot(c - o), r = n.cwiseAbs().dot(e);
      lb = std::max(lb, std::abs(h) - r);
      if (!(lb - slack < best)) continue;
      if (nd.left >= 0) {
        // Nearer child last (popped first).
        const RayTree::Node& l = tree.nodes[size_t(nd.left)];
        const RayTree::Node& rr = tree.nodes[size_t(nd.right)];
        const double gl = box_gap3(lo_, hi_, l.lo, l.hi), gr = box_gap3(lo_, hi_, rr.lo, rr.hi);
        if (top + 2 > 128) raise("mesh_distance: tree too deep");
        if (gl < gr) {
          stack[top++] = nd.right;
          stack[top++] = nd.left;
        } else {
          stack[top++] = nd.left;
          stack[top++] = nd.right;
        }
        continue;
      }
      for (int k = nd.begin; k < nd.end; ++k) {
        const auto& t = ob.tri[size_t(k)];
        const fcl::Vector3d T0 = rel * t[0], T1 = rel * t[1], T2 = rel * t[2];
        const Eigen::Vector3d tlo = T0.cwiseMin(T1).cwiseMin(T2), thi = T0.cwiseMax(T1).cwiseMax(T2);
        const double gz = std::max({0.0, tlo.z(), -thi.z()});
        const double gx = std::max({0.0, tlo.x() - box2_[2], box2_[0] - thi.x()});
        const double gy = std::max({0.0, tlo.y() - box2_[3], box2_[1] - thi.y()});
        if (!(std::sqrt(gx * gx + gy * gy + gz * gz) - slack < best)) continue;
        if (corner_ && tris_.size() > 2) {
          // A full corner's cover lies in its hull triangle (O, E1(1), E1(0)): one triangle
          // distance bounds all of the fan's.
          fcl::Vector3d p, q;
          const double dh = fcl::detail::TriangleDistance<double>::triDistance(hull3_[0], hull3_[1], hull3_[2], T0, T1, T2, p, q);
          if (!(dh - slack < best)) continue;
        }
        for (size_t j = 0; j < tris_.size(); ++j) {
          const Eigen::Vector4d& b = tri_box_[j];
          const double hx = std::max({0.0, tlo.x() - b[2], b[0] - thi.x()});
          const double hy = std::max({0.0, tlo.y() - b[3], b[1] - thi.y()});
          if (!(std::sqrt(hx * hx + hy * hy + gz * gz) - slack < best)) continue;
          fcl::Vector3d p, q;
          const auto& s3 = tris_[j];
          // (FCL's own overload: it transforms the mesh triangle itself, as in its traversal)
          const double dd = fcl::detail::TriangleDistance<double>::triDistance(s3[0], s3[1], s3[2], t[0], t[1], t[2], rel, p, q);
          if (dd < best) {
            best = dd;
            P = p;
            Q = q;
          }
        }
      }
    }
  }
  (void)P;
  // FCL's postprocess: the witnesses back to the world (tf1 * point).
  return finish_unsigned(ob, nullptr, best, Eigen::Vector3d(tf_ * Q), seed);
}

Distance3 PlanarBody3::distance(const Prepared& ob, const fcl::CollisionObjectd& obj, double bound) const {
  if (opt_.method == QueryMethod::Automatic) {
    if (auto r = exact(ob.shape)) return *r;
    if (!cover_.straight && std::holds_alternative<TriangleMesh>(ob.shape)) return mesh_distance(ob, bound);
  }
  return fcl_distance(ob, obj, bound);
}

namespace {
// Signed distance from p to the tetrahedron (negative inside: minus the depth) and the nearest
// point of it (p itself inside).
std::pair<double, Eigen::Vector3d> point_tetra(const std::array<Eigen::Vector3d, 4>& v,
                                               const std::array<std::array<int, 3>, 4>& faces, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity(), depth = std::numeric_limits<double>::infinity();
  Eigen::Vector3d on = p;
  bool inside = true;
  for (const auto& f : faces) {
    const Eigen::Vector3d &a = v[size_t(f[0])], &b = v[size_t(f[1])], &c = v[size_t(f[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const double h = n.dot(p - a);
    if (h > 0) inside = false;
    depth = std::min(depth, -h);
    const Eigen::Vector3d q = closest_on_triangle(p, a, b, c);
    const double dq = (q - p).norm();
    if (dq < best) {
      best = dq;
      on = q;
    }
  }
  if (inside) return {-depth, p};
  return {best, on};
}
}  // namespace

TetraBody3::TetraBody3(const std::array<Eigen::Vector3d, 4>& p, double L, double d, double error,
                       const SweptVolumeOptions& opt)
    : p_(p) {
  opt_ = opt;
  L_ = L;
  d_ = d;
  error_ = error;
  // Faces opposite each vertex, turned outward.
  for (int k = 0; k < 4; ++k) {
    std::array<int, 3> f{};
    int m = 0;
    for (int j = 0; j < 4; ++j)
      if (j != k) f[size_t(m++)] = j;
    const Eigen::Vector3d n = (p_[size_t(f[1])] - p_[size_t(f[0])]).cross(p_[size_t(f[2])] - p_[size_t(f[0])]);
    if (n.dot(p_[size_t(k)] - p_[size_t(f[0])]) > 0) std::swap(f[1], f[2]);
    faces_[size_t(k)] = f;
  }
  set_bounds(points());
}

void TetraBody3::build_fcl() const {
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>(p_.begin(), p_.end());
  auto fl = std::make_shared<std::vector<int>>();
  for (const auto& f : faces_) {
    fl->push_back(3);
    for (int i : f) fl->push_back(i);
  }
  geom_ = std::make_shared<fcl::Convexd>(verts, 4, fl);
  geom_->computeLocalAABB();
  object_ = std::make_unique<fcl::CollisionObjectd>(geom_, fcl::Transform3d::Identity());
  object_->computeAABB();
}

Points3 TetraBody3::points() const {
  Points3 out(4, 3);
  for (int k = 0; k < 4; ++k) out.row(k) = p_[size_t(k)].transpose();
  return out;
}

Distance3 TetraBody3::distance(const Prepared& ob, const fcl::CollisionObjectd& obj, double bound) const {
  if (opt_.method == QueryMethod::Automatic) {
    if (const auto* s = std::get_if<Sphere>(&ob.shape)) {
      const auto [dc, q] = point_tetra(p_, faces_, s->center);
      const Eigen::Vector3d g = q - s->center;
      const double n = g.norm();
      const Eigen::Vector3d w = n > 0 ? Eigen::Vector3d(s->center + std::min(s->radius, n) * g / n) : q;
      return finish(dc - s->radius, q, w, true);
    }
  }
  ensure_fcl();
  fcl::DistanceResultd res;
  const double seed = fcl_seed(bound, d_);
  res.min_distance = seed;
  fcl::distance(object_.get(), &obj, make_request(opt_), res);
  if (!(res.min_distance < seed)) {  // nothing below the bound (see PlanarBody3::fcl_distance)
    if (ob.closed && inside_closed_mesh(ob, anchor())) return distance(ob, obj, std::numeric_limits<double>::infinity());
    Distance3 r;
    r.distance = std::numeric_limits<double>::infinity();
    return r;
  }
  const double dc = res.min_distance;
  // The obstacle witness: whichever frame reading lies at the reported distance.
  const bool swapped = res.o1 != geom_.get();
  const Eigen::Vector3d raw = res.nearest_points[swapped ? 0 : 1];
  Eigen::Vector3d on_obst = raw, on_cover = p_[0];
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : {raw, Eigen::Vector3d(obj.getTransform() * raw)}) {
    if (!c.allFinite()) continue;
    const auto [dq, q] = point_tetra(p_, faces_, c);
    const double err = std::abs(std::max(dq, 0.0) - std::max(dc, 0.0));
    if (err < best) {
      best = err;
      on_obst = c;
      on_cover = q;
    }
  }
  if (!(dc > 0)) return finish(0, on_cover, on_cover, false);
  if (ob.closed && inside_closed_mesh(ob, anchor())) {
    Distance3 r = finish(0, on_cover, on_obst, false);
    r.distance = -dc - d_;
    return r;
  }
  return finish(dc, on_cover, on_obst, false);
}

}  // namespace detail

// ---- the corner ----------------------------------------------------------------------------

void CornerVolume3::Impl::build() {
  parts.clear();
  const bool straight = !(alpha > kStraight);
  if (!partial_range()) {
    detail::PlanarCover c = detail::make_planar_cover(straight ? 0.0 : alpha, L, opt.tolerance);
    error = c.error;
    parts.push_back(std::make_unique<detail::PlanarBody3>(frame, std::move(c), !straight, L, d, error, opt));
    return;
  }
  if (straight) {
    detail::PlanarCover c;
    c.L = L;
    c.polygon.resize(2, 2);
    c.polygon << -(1 - t0) * L, 0, t1 * L, 0;
    error = 0;
    parts.push_back(std::make_unique<detail::PlanarBody3>(frame, std::move(c), false, L, d, 0.0, opt));
    return;
  }
  // The lobes of SweepRegion::add_corner_part, in the corner frame (the same cover as the
  // planar partial corners).
  const CornerEnvelope<double> env(alpha, L, 0.0);
  SweepRegion<double> lobes(0.0);
  lobes.add_corner_part(env, CornerFrame<double>(), t0, t1, opt.tolerance);
  error = lobes.error_bound();
  for (const auto& piece : lobes.pieces()) {
    detail::PlanarCover c;
    c.alpha = alpha;
    c.L = L;
    c.straight = !piece.solid;
    c.polygon = piece.points;
    c.error = piece.error;
    parts.push_back(std::make_unique<detail::PlanarBody3>(frame, std::move(c), false, L, d, piece.error, opt));
  }
}

namespace {
void check_corner(const Eigen::Vector3d& previous, const Eigen::Vector3d& node, const Eigen::Vector3d& next,
                  double link_length, double half_width, const SweptVolumeOptions& options, double max_deflection) {
  if (!finite3(previous)) raise("previous = ", vec_str(previous), ": expected finite numbers");
  if (!finite3(node)) raise("node = ", vec_str(node), ": expected finite numbers");
  if (!finite3(next)) raise("next = ", vec_str(next), ": expected finite numbers");
  if (!std::isfinite(link_length) || !(link_length > 0)) raise("link_length = ", link_length, ": expected a finite value > 0");
  if (!std::isfinite(half_width) || !(half_width >= 0)) raise("half_width = ", half_width, ": expected a finite value >= 0");
  if (!std::isfinite(max_deflection) || !(max_deflection > 0) || max_deflection > 1.5707963267948966)
    raise("max_deflection = ", max_deflection, ": expected a value in (0, pi/2]");
  if (!std::isfinite(options.gjk_tolerance) || !(options.gjk_tolerance > 0))
    raise("options.gjk_tolerance = ", options.gjk_tolerance, ": expected a finite value > 0");
  if (!std::isfinite(options.tolerance)) raise("options.tolerance = ", options.tolerance, ": expected a finite value");
  if (!((node - previous).norm() > 0)) raise("|node - previous| = 0: expected a segment of positive length");
  if (!((next - node).norm() > 0)) raise("|next - node| = 0: expected a segment of positive length");
}
}  // namespace

CornerVolume3::CornerVolume3(const Eigen::Vector3d& previous, const Eigen::Vector3d& node, const Eigen::Vector3d& next,
                             double link_length, double half_width, const SweptVolumeOptions& options,
                             double max_deflection)
    : CornerVolume3(previous, node, next, link_length, half_width, CornerRange{}, options, max_deflection) {}

CornerVolume3::CornerVolume3(const Eigen::Vector3d& previous, const Eigen::Vector3d& node, const Eigen::Vector3d& next,
                             double link_length, double half_width, CornerRange range,
                             const SweptVolumeOptions& options, double max_deflection)
    : impl_(std::make_unique<Impl>()) {
  const double t_from = range.t_from, t_to = range.t_to;
  check_corner(previous, node, next, link_length, half_width, options, max_deflection);
  if (!(t_from >= 0 && t_to <= 1 && t_from <= t_to))
    raise("corner range [t_from, t_to] = [", t_from, ", ", t_to, "]: expected 0 <= t_from <= t_to <= 1");
  const Eigen::Vector3d in = node - previous, out = next - node;
  Impl& m = *impl_;
  m.L = link_length;
  m.d = half_width;
  m.opt = options;
  m.t0 = t_from;
  m.t1 = t_to;
  if (!(m.opt.tolerance > 0)) m.opt.tolerance = 1e-4 * link_length;
  const Eigen::Vector3d ex = in.normalized(), eo = out.normalized();
  const Eigen::Vector3d cr = ex.cross(eo);
  double alpha = std::atan2(cr.norm(), ex.dot(eo));
  // 1e-12 rad of slack: a 90-degree corner built from rounded points (a motion's own check
  // allows as much) must not be rejected; it is then evaluated at the limit (an O(1e-12 L) change).
  if (alpha > max_deflection + 1e-12)
    raise("corner deflection alpha = ", alpha, " rad: expected <= max_deflection = ", max_deflection,
          " (above 90 degrees the follow-the-leader slide is not continuous)");
  alpha = std::min(alpha, max_deflection);
  // Deflections below kStraight are rounding noise of collinear input (their region differs
  // from the segment by L tan(alpha/2)/2 < 1e-12 L): the corner is the straight capsule.
  const bool straight = !(alpha > kStraight);
  // How far the ends travel along their segments: the trailing end's farthest point from the
  // node is at t_from, the leading end's at t_to.
  const CornerEnvelope<double> env(straight ? 0.0 : alpha, link_length, 0.0);
  const double need_in = -env.trailing_end(t_from).x(), need_out = env.leading_end(t_to).norm();
  const double slack = 1 - 1e-9;
  if (!(in.norm() >= slack * need_in))
    raise("|node - previous| = ", in.norm(), ": expected >= ", need_in, " (link_length = ", link_length,
          "; the trailing link end must stay on its segment over the corner's slide)");
  if (!(out.norm() >= slack * need_out))
    raise("|next - node| = ", out.norm(), ": expected >= ", need_out, " (link_length = ", link_length,
          "; the leading link end must stay on its segment over the corner's slide)");
  m.alpha = straight ? 0.0 : alpha;
  m.frame.origin = node;
  m.frame.x = ex;
  Eigen::Vector3d nrm = straight ? Eigen::Vector3d::Zero() : Eigen::Vector3d(cr - cr.dot(ex) * ex);
  if (straight) {
    const Eigen::Vector3d t = std::abs(ex.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    nrm = ex.cross(t);
  }
  // Orthonormal by construction (y = normal x x), whatever the rounding in the inputs.
  m.frame.normal = nrm.normalized();
  m.frame.y = m.frame.normal.cross(ex).normalized();
  m.build();
}

CornerVolume3::CornerVolume3(const CornerVolume3& o) : impl_(std::make_unique<Impl>()) {
  impl_->frame = o.impl_->frame;
  impl_->alpha = o.impl_->alpha;
  impl_->L = o.impl_->L;
  impl_->d = o.impl_->d;
  impl_->t0 = o.impl_->t0;
  impl_->t1 = o.impl_->t1;
  impl_->opt = o.impl_->opt;
  impl_->build();
}
CornerVolume3::CornerVolume3(CornerVolume3&&) noexcept = default;
CornerVolume3& CornerVolume3::operator=(const CornerVolume3& o) {
  if (this != &o) *this = CornerVolume3(o);
  return *this;
}
CornerVolume3& CornerVolume3::operator=(CornerVolume3&&) noexcept = default;
CornerVolume3::~CornerVolume3() = default;

double CornerVolume3::alpha() const { return impl_->alpha; }
double CornerVolume3::link_length() const { return impl_->L; }
double CornerVolume3::half_width() const { return impl_->d; }
double CornerVolume3::error_bound() const { return impl_->error; }
double CornerVolume3::t_from() const { return impl_->t0; }
double CornerVolume3::t_to() const { return impl_->t1; }
bool CornerVolume3::partial() const { return impl_->partial_range(); }
const CornerFrame3& CornerVolume3::frame() const { return impl_->frame; }
const SweptVolumeOptions& CornerVolume3::options() const { return impl_->opt; }
Points3 CornerVolume3::cover_points() const { return impl_->parts.front()->points(); }
int CornerVolume3::part_count() const { return int(impl_->parts.size()); }
Points3 CornerVolume3::part_points(int i) const {
  if (i < 0 || i >= part_count()) raise("part index ", i, ": expected 0..", part_count() - 1);
  return impl_->parts[size_t(i)]->points();
}

Distance3 CornerVolume3::distance(const Shape3& obstacle) const {
  const detail::Prepared p = detail::prepare(obstacle, "");
  fcl::CollisionObjectd obj(p.geom, p.tf);
  obj.computeAABB();
  Distance3 best;
  for (const auto& part : impl_->parts) {
    const Distance3 r = part->distance(p, obj);
    if (r.distance < best.distance) best = r;
  }
  return best;
}

bool CornerVolume3::collides(const Shape3& obstacle) const { return distance(obstacle).distance <= 0; }

// ---- many obstacles --------------------------------------------------------------------------

void CollisionWorld3::Impl::build(std::vector<Shape3> in) {
  shapes = std::move(in);
  for (size_t i = 0; i < shapes.size(); ++i) {
    prepared.push_back(detail::prepare(shapes[i], detail::concat("obstacles[", i, "]: ")));
    auto o = std::make_unique<fcl::CollisionObjectd>(prepared.back().geom, prepared.back().tf);
    o->computeAABB();
    prepared.back().lo = o->getAABB().min_;
    prepared.back().hi = o->getAABB().max_;
    o->setUserData(reinterpret_cast<void*>(i));
    objects.push_back(std::move(o));
  }
}

CollisionWorld3::CollisionWorld3(std::vector<Shape3> obstacles) : impl_(std::make_unique<Impl>()) {
  impl_->build(std::move(obstacles));
}

CollisionWorld3::CollisionWorld3(const Scene3& scene) : impl_(std::make_unique<Impl>()) {
  std::vector<Shape3> shapes;
  for (const auto& o : scene.obstacles) {
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, Mesh>) {
            shapes.emplace_back(read_mesh(v.resolved_path.empty() ? v.file : v.resolved_path));
          } else {
            shapes.emplace_back(v);
          }
        },
        o);
  }
  impl_->build(std::move(shapes));
}

CollisionWorld3::CollisionWorld3(CollisionWorld3&&) noexcept = default;
CollisionWorld3& CollisionWorld3::operator=(CollisionWorld3&&) noexcept = default;
CollisionWorld3::~CollisionWorld3() = default;

int CollisionWorld3::size() const { return int(impl_->shapes.size()); }
const std::vector<Shape3>& CollisionWorld3::obstacles() const { return impl_->shapes; }

Distance3 detail::nearest(const CollisionWorld3& world, const detail::Body3& body, double bound) {
  // The broad phase: obstacles in order of their bounding boxes' gap to the cover's (ties by
  // index), each queried with the best distance so far as its bound, until the next box is no
  // nearer than that (a world of a few dozen obstacles: a sorted loop beats a tree, and it needs
  // no FCL object of the cover). Per-thread scratch: no allocation once warm.
  const auto& w = world.impl();
  Distance3 best;
  best.distance = bound;
  if (w.shapes.empty()) return best;
  const double d = body.half_width();
  thread_local std::vector<std::pair<double, int>> order;
  order.clear();
  for (size_t k = 0; k < w.prepared.size(); ++k) {
    const Eigen::Vector3d g = (w.prepared[k].lo - body.box_hi()).cwiseMax(body.box_lo() - w.prepared[k].hi).cwiseMax(0.0);
    const double gap = g.norm();
    if (gap - d < best.distance) order.emplace_back(gap, int(k));
  }
  std::sort(order.begin(), order.end());
  for (const auto& [gap, k] : order) {
    if (!(gap - d < best.distance)) break;
    const Distance3 r = body.distance(w.prepared[size_t(k)], *w.objects[size_t(k)], best.distance);
    if (r.distance < best.distance) {
      best = r;
      best.index = k;
    }
    if (best.distance + d <= 0) break;  // contact found: stop
  }
  if (best.index < 0) best.distance = std::numeric_limits<double>::infinity();
  return best;
}

Distance3 CollisionWorld3::nearest(const CornerVolume3& corner) const {
  Distance3 best;
  for (const auto& part : corner.impl().parts) {
    const Distance3 r = detail::nearest(*this, *part, best.distance);
    if (r.distance < best.distance) best = r;
    if (best.distance + corner.half_width() <= 0) break;
  }
  return best;
}

Distance3 CollisionWorld3::nearest_naive(const CornerVolume3& corner) const {
  Distance3 best;
  for (size_t i = 0; i < impl_->prepared.size(); ++i)
    for (const auto& part : corner.impl().parts) {
      Distance3 r = part->distance(impl_->prepared[i], *impl_->objects[i]);
      if (r.distance < best.distance) {
        best = r;
        best.index = int(i);
      }
    }
  return best;
}

std::vector<Distance3> CollisionWorld3::distances(const CornerVolume3& corner) const {
  std::vector<Distance3> out;
  for (size_t i = 0; i < impl_->prepared.size(); ++i) {
    Distance3 best;
    for (const auto& part : corner.impl().parts) {
      const Distance3 r = part->distance(impl_->prepared[i], *impl_->objects[i]);
      if (r.distance < best.distance) best = r;
    }
    best.index = int(i);
    out.push_back(best);
  }
  return out;
}

bool CollisionWorld3::collides(const CornerVolume3& corner, int* hit) const {
  const Distance3 r = nearest(corner);
  if (hit) *hit = r.distance <= 0 ? r.index : -1;
  return r.distance <= 0;
}

std::vector<Distance3> chain_corner_distances(const Eigen::Ref<const Points3>& nodes, double link_length,
                                              double half_width, const CollisionWorld3& world,
                                              const SweptVolumeOptions& options, double max_deflection) {
  if (nodes.rows() < 3) raise("nodes: expected a chain of K >= 3 points (K x 3), got ", nodes.rows());
  std::vector<Distance3> out;
  for (Eigen::Index k = 1; k + 1 < nodes.rows(); ++k) {
    try {
      const CornerVolume3 c(nodes.row(k - 1).transpose(), nodes.row(k).transpose(), nodes.row(k + 1).transpose(),
                            link_length, half_width, options, max_deflection);
      out.push_back(world.nearest(c));
    } catch (const InvalidArgument& e) {
      raise("nodes[", k, "] (corner ", k - 1, "): ", std::string(e.what()).substr(10));
    }
  }
  return out;
}

}  // namespace hrmplan
