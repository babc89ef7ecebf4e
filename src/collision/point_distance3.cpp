// Exact point-to-obstacle distances in 3-D (CollisionWorld3::nearest_point): closed forms for
// spheres, cylinders and boxes, face planes for convex meshes, exact closest points on the
// triangles of a mesh's AABB tree (the ray tree of the inside tests). No FCL query is made.
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/core/error.hpp"

#include "detail/collision3.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace hrmplan {
namespace detail {

// Distance from p to the box [lo, hi] (0 inside): a lower bound of the distance to anything in it.
double box_gap(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p) {
  const double dx = std::max({0.0, lo.x() - p.x(), p.x() - hi.x()});
  const double dy = std::max({0.0, lo.y() - p.y(), p.y() - hi.y()});
  const double dz = std::max({0.0, lo.z() - p.z(), p.z() - hi.z()});
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Any unit vector normal to u (unit).
Eigen::Vector3d some_normal(const Eigen::Vector3d& u) {
  const Eigen::Vector3d t = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return u.cross(t).normalized();
}

double sphere(const Sphere& s, const Eigen::Vector3d& p, Eigen::Vector3d& on) {
  const Eigen::Vector3d d = p - s.center;
  const double n = d.norm();
  on = s.center + s.radius * (n > 0 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitX());
  return n - s.radius;
}

// Solid finite cylinder: radial excess dr and axial excess dz; inside (both <= 0) the depth is
// the smaller of the two (the nearer of the side and the caps).
double cylinder(const Cylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d& on) {
  const Eigen::Vector3d a = c.axis.normalized();
  const double h = 0.5 * c.length;
  const Eigen::Vector3d d = p - c.center;
  const double t = d.dot(a);
  const Eigen::Vector3d w = d - t * a;
  const double rho = w.norm();
  const Eigen::Vector3d e = rho > 0 ? Eigen::Vector3d(w / rho) : some_normal(a);
  const double dr = rho - c.radius, dz = std::abs(t) - h;
  if (dr <= 0 && dz <= 0) {
    if (dr >= dz) {
      on = c.center + t * a + c.radius * e;
      return dr;
    }
    on = c.center + std::copysign(h, t) * a + rho * e;
    return dz;
  }
  on = c.center + std::clamp(t, -h, h) * a + std::min(rho, c.radius) * e;
  const double er = std::max(dr, 0.0), ez = std::max(dz, 0.0);
  return std::sqrt(er * er + ez * ez);
}

double box(const Box& b, const Eigen::Vector3d& p, Eigen::Vector3d& on) {
  const Eigen::Matrix3d R = b.rotation;
  const Eigen::Vector3d q = R.transpose() * (p - b.center), e = 0.5 * b.size;
  const Eigen::Vector3d ex = q.cwiseAbs() - e;
  if (ex.maxCoeff() <= 0) {
    int k = 0;
    const double depth = ex.maxCoeff(&k);  // the nearest face
    Eigen::Vector3d f = q;
    f[k] = std::copysign(e[k], q[k]);
    on = b.center + R * f;
    return depth;
  }
  const Eigen::Vector3d f = q.cwiseMax(-e).cwiseMin(e);
  on = b.center + R * f;
  return ex.cwiseMax(0.0).norm();
}

// Convex hull given by its triangulated faces: inside, minus the distance to the nearest face
// plane (for a convex solid that is the distance to its boundary); outside, the nearest point
// of the faces. Faces are oriented outwards with the vertices' centroid (inside the hull).
double convex(const ConvexMesh& m, const Eigen::Vector3d& p, Eigen::Vector3d& on) {
  const Eigen::Vector3d g = m.vertices.colwise().mean().transpose();
  double best = kInf, plane = -kInf;
  Eigen::Vector3d plane_on = p;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).transpose(), b = m.vertices.row(m.faces(f, 1)).transpose(),
                          c = m.vertices.row(m.faces(f, 2)).transpose();
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double nn = n.norm();
    if (nn > 0) {
      n /= nn;
      if (n.dot(a - g) < 0) n = -n;
      const double s = n.dot(p - a);
      if (s > plane) {
        plane = s;
        plane_on = p - s * n;
      }
    }
    const Eigen::Vector3d q = closest_on_triangle(p, a, b, c);
    const double dq = (q - p).norm();
    if (dq < best) {
      best = dq;
      on = q;
    }
  }
  if (plane <= 0) {
    on = plane_on;
    return plane;
  }
  return best;
}

// Squared distance from p to the box [lo, hi] (0 inside).
double box_gap2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p) {
  const double dx = std::max({0.0, lo.x() - p.x(), p.x() - hi.x()});
  const double dy = std::max({0.0, lo.y() - p.y(), p.y() - hi.y()});
  const double dz = std::max({0.0, lo.z() - p.z(), p.z() - hi.z()});
  return dx * dx + dy * dy + dz * dz;
}

// Nodes of more triangles than this get no oriented box: the root's few large nodes of a curved
// surface are not flat (their axis box does as well), and the build stays O(n log(kFrameMax)).
constexpr int kFrameMax = 1024;

// The oriented box of triangles [b, e) of m.dtri: axis 0 the area-weighted normal (each
// triangle's normal flipped towards the sum so far), axis 1 the largest triangle's longest edge
// in that plane (a sliver's length). Any orthonormal frame gives a true box; this one is thin
// for a flat patch. The half extents are widened by 1e-9 of the vertices' largest 1-norm, far
// above the rounding of the projections (about 3e-16 of it). False: degenerate triangles only.
bool node_frame(const Prepared& m, int b, int e, Prepared::NodeFrames::Frame& f) {
  using V = Eigen::Vector3d;
  V n = V::Zero(), edge = V::Zero();
  double big = 0;
  for (int k = b; k < e; ++k) {
    const auto& t = m.dtri[size_t(k)];
    const V c = (t[1] - t[0]).cross(t[2] - t[0]);
    n += c.dot(n) < 0 ? V(-c) : c;
    if (c.squaredNorm() > big) {
      big = c.squaredNorm();
      const V e0 = t[1] - t[0], e1 = t[2] - t[1], e2 = t[0] - t[2];
      edge = e0.squaredNorm() >= e1.squaredNorm() && e0.squaredNorm() >= e2.squaredNorm() ? e0
             : e1.squaredNorm() >= e2.squaredNorm()                                       ? e1
                                                                                          : e2;
    }
  }
  if (!(n.norm() > 0)) return false;
  n.normalize();
  V u = edge - edge.dot(n) * n;
  u = u.norm() > 0 ? V(u.normalized()) : some_normal(n);
  const V w = n.cross(u).normalized();
  u = w.cross(n).normalized();
  f.axes.row(0) = n.transpose();
  f.axes.row(1) = u.transpose();
  f.axes.row(2) = w.transpose();
  V lo = V::Constant(kInf), hi = V::Constant(-kInf);
  double size = 0;
  for (int k = b; k < e; ++k)
    for (const V& v : m.dtri[size_t(k)]) {
      const V s = f.axes * v;
      lo = lo.cwiseMin(s);
      hi = hi.cwiseMax(s);
      size = std::max(size, v.cwiseAbs().sum());
    }
  f.mid = 0.5 * (lo + hi);
  f.half = (0.5 * (hi - lo)).array() + 1e-9 * size;
  return f.axes.allFinite() && f.mid.allFinite() && f.half.allFinite();
}

const Prepared::NodeFrames& node_frames(const Prepared& m) {
  Prepared::NodeFrames& nf = *m.dframes;
  std::call_once(nf.once, [&] {
    nf.slot.assign(m.dist_tree.nodes.size(), -1);
    Prepared::NodeFrames::Frame f;
    for (size_t i = 0; i < m.dist_tree.nodes.size(); ++i) {
      const RayTree::Node& nd = m.dist_tree.nodes[i];
      // Leaves (at most 4 triangles) get none: each triangle's plane bounds it in the leaf loop,
      // and measured, leaf frames did not pay for their memory (half the nodes).
      if (nd.left < 0 || nd.end - nd.begin > kFrameMax || !node_frame(m, nd.begin, nd.end, f)) continue;
      nf.slot[i] = int(nf.frames.size());
      nf.frames.push_back(f);
    }
  });
  return nf;
}

// A lower bound of the squared distance from p to anything in the frame's box, below the
// distance the queries compute to any triangle in it: each axis gap less `slack` = 1e-9 |p|_1
// (rounding of the projection of p and of the computed closest points; the box's own share is
// in its extents), and the sum shrunk by 1e-12 for the axes' departure from orthonormality
// (about 1e-16).
double frame_gap2(const Prepared::NodeFrames::Frame& f, const Eigen::Vector3d& p, double slack) {
  const Eigen::Vector3d s = f.axes * p - f.mid;
  double g2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double g = std::abs(s[k]) - f.half[k] - slack;
    if (g > 0) g2 += g * g;
  }
  return g2 * (1 - 1e-12);
}

// Nearest triangle of a mesh through its distance tree, nearer child first; nodes whose axis
// box or oriented box is no nearer than `best` are skipped (squared distances throughout).
// +inf when nothing is nearer than best.
double mesh_surface(const Prepared& m, const Eigen::Vector3d& p, double best, Eigen::Vector3d& on) {
  const RayTree& tree = m.dist_tree;
  if (tree.nodes.empty()) return kInf;
  const Prepared::NodeFrames& nf = node_frames(m);
  const double slack = 1e-9 * p.cwiseAbs().sum();
  double best2 = best * best;
  bool found = false;
  auto leaf = [&](const RayTree::Node& nd) {
    for (int k = nd.begin; k < nd.end; ++k) {
      const auto& t = m.dtri[size_t(k)];
      // The distance to the triangle's plane bounds the distance to it from below; the slack
      // covers the rounding of the stored normal (well-conditioned triangles only, see
      // Prepared::dnormal), so no triangle that could be nearer is skipped.
      const Eigen::Vector3d ap = p - t[0];
      const double h = std::abs(m.dnormal[size_t(k)].dot(ap)) - 1e-9 * ap.cwiseAbs().sum();
      if (h > 0 && h * h >= best2) continue;
      const Eigen::Vector3d q = closest_on_triangle(p, t[0], t[1], t[2]);
      const double dq2 = (q - p).squaredNorm();
      if (dq2 < best2) {
        best2 = dq2;
        found = true;
        on = q;
      }
    }
  };
  // A node's lower bound: the larger of its axis box's and its oriented box's gap. Children are
  // visited nearer bound first (the oriented box orders the leaves of a flat patch, whose axis
  // boxes may all have the same gap); each entry keeps its bound, computed once.
  auto bound2 = [&](int i) {
    const RayTree::Node& nd = tree.nodes[size_t(i)];
    const double g = box_gap2(nd.lo, nd.hi, p);
    const int k = nf.slot[size_t(i)];
    return g >= best2 || k < 0 ? g : std::max(g, frame_gap2(nf.frames[size_t(k)], p, slack));
  };
  struct Entry {
    int node;
    double gap2;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, bound2(0)};
  while (top > 0) {
    const Entry en = stack[--top];
    if (en.gap2 >= best2) continue;
    const RayTree::Node& nd = tree.nodes[size_t(en.node)];
    if (nd.left < 0 || top + 2 > 128) {  // a leaf (or, beyond any balanced depth, the whole range)
      leaf(nd);
      continue;
    }
    const double gl = bound2(nd.left), gr = bound2(nd.right);
    const bool left_first = gl <= gr;
    stack[top++] = left_first ? Entry{nd.right, gr} : Entry{nd.left, gl};
    stack[top++] = left_first ? Entry{nd.left, gl} : Entry{nd.right, gr};
  }
  return found ? std::sqrt(best2) : kInf;
}

}  // namespace

double node_frame_gap2(const Prepared& m, std::size_t node, const Eigen::Vector3d& p) {
  const Prepared::NodeFrames& nf = node_frames(m);
  const int k = nf.slot.at(node);
  return k < 0 ? 0.0 : frame_gap2(nf.frames[size_t(k)], p, 1e-9 * p.cwiseAbs().sum());
}

double point_distance(const Prepared& ob, const Eigen::Vector3d& p, double cutoff, Eigen::Vector3d& on) {
  // Outside the box the point is outside the shape too, at least `gap` from it.
  const double gap = box_gap(ob.lo, ob.hi, p);
  if (gap > 0 && gap >= cutoff) return kInf;
  double d = kInf;
  if (const auto* s = std::get_if<Sphere>(&ob.shape)) {
    d = sphere(*s, p, on);
  } else if (const auto* c = std::get_if<Cylinder>(&ob.shape)) {
    d = cylinder(*c, p, on);
  } else if (const auto* b = std::get_if<Box>(&ob.shape)) {
    d = box(*b, p, on);
  } else if (const auto* m = std::get_if<ConvexMesh>(&ob.shape)) {
    d = convex(*m, p, on);
  } else {
    // A point inside a closed mesh's solid: minus the exact distance to the surface, whatever the cutoff.
    const bool inside = ob.closed && gap == 0 && inside_closed_mesh(ob, p);
    d = mesh_surface(ob, p, inside ? kInf : cutoff, on);
    if (inside) d = -d;
  }
  return d < cutoff ? d : kInf;
}

}  // namespace detail

Distance3 CollisionWorld3::nearest_point(const Eigen::Vector3d& p, double cutoff) const {
  if (!p.allFinite()) detail::raise<InvalidArgument>("nearest_point: expected a finite point, got (", p.x(), ", ", p.y(), ", ", p.z(), ")");
  Distance3 best;
  best.on_body = p;
  best.exact = true;
  double bound = cutoff;
  Eigen::Vector3d on;
  const auto& prep = impl_->prepared;
  // Nearest boxes first, so that the bound shrinks before the costly (mesh) queries. A scene's
  // few dozen obstacles sort in a stack array: no heap allocation per query.
  using Item = std::pair<double, std::size_t>;
  constexpr std::size_t kLocal = 64;
  Item local[kLocal];
  std::vector<Item> heap;
  Item* order = local;
  if (prep.size() > kLocal) {
    heap.resize(prep.size());
    order = heap.data();
  }
  std::size_t count = 0;
  for (size_t i = 0; i < prep.size(); ++i) {
    const double g = detail::box_gap(prep[i].lo, prep[i].hi, p);
    if (!(g > 0 && g >= cutoff)) order[count++] = {g, i};
  }
  std::sort(order, order + count);
  for (std::size_t k = 0; k < count; ++k) {
    const auto& [g, i] = order[k];
    if (g > 0 && g >= bound) break;  // every later box is at least as far
    const double d = detail::point_distance(prep[i], p, bound, on);
    if (d < bound) {
      bound = d;
      best.distance = d;
      best.on_obstacle = on;
      best.index = int(i);
    }
  }
  return best;
}

Distance3 CollisionWorld3::point_distance(const Eigen::Vector3d& p, int i) const {
  if (i < 0 || i >= size()) detail::raise<InvalidArgument>("point_distance: obstacle index ", i, " out of range 0..", size() - 1);
  Distance3 r;
  r.on_body = p;
  r.exact = true;
  r.index = i;
  r.distance = detail::point_distance(impl_->prepared[size_t(i)], p, std::numeric_limits<double>::infinity(), r.on_obstacle);
  return r;
}

void CollisionWorld3::obstacle_bounds(int i, Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  if (i < 0 || i >= size()) detail::raise<InvalidArgument>("obstacle_bounds: obstacle index ", i, " out of range 0..", size() - 1);
  lo = impl_->prepared[size_t(i)].lo;
  hi = impl_->prepared[size_t(i)].hi;
}

}  // namespace hrmplan
