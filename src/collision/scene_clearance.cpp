// Whole-scene clearance queries (scene_clearance.hpp).
#include "hrmplan/collision/scene_clearance.hpp"

#include <algorithm>
#include <limits>

namespace hrmplan {

PreparedScene::PreparedScene(const Scene& scene) {
  for (size_t i = 0; i < scene.obstacles.size(); ++i) {
    try {
      if (const Circle* c = std::get_if<Circle>(&scene.obstacles[i]))
        shapes_.push_back(PreparedShape<double>::circle(c->center, c->radius));
      else
        shapes_.push_back(PreparedShape<double>::polygon(std::get<Polygon>(scene.obstacles[i]).points));
    } catch (const InvalidArgument& e) {
      detail::raise("obstacles[", i, "]: ", e.what());
    }
  }
  obstacles_ = int(shapes_.size());
  for (size_t i = 0; i < scene.walls.size(); ++i) {
    try {
      if (const Arc* a = std::get_if<Arc>(&scene.walls[i]))
        shapes_.push_back(PreparedShape<double>::arc_wall(ArcGeometry<double>::from_angles(a->center, a->radius, a->start, a->end)));
      else
        shapes_.push_back(PreparedShape<double>::polyline(std::get<Polyline>(scene.walls[i]).points));
    } catch (const InvalidArgument& e) {
      detail::raise("walls[", i, "]: ", e.what());
    }
  }
  std::vector<Box2> boxes(shapes_.size());
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    boxes[k].lo = shapes_[k].lo;
    boxes[k].hi = shapes_[k].hi;
  }
  tree_ = BoxTree(std::move(boxes));
}

namespace {

// Below this many shapes the linear scan of nearest_shape() is as fast as the tree.
constexpr std::size_t kTreeFrom = 32;

// nearest_shape(region, scene.shapes(), opt) with the tree as broad phase, the same result bit
// for bit: the scan considers the shape of the nearest box first (the first such in order),
// then every other shape in order unless its box bound reaches the cutoff so far; the cutoff
// only falls, so the shapes it can consider are among those below the cutoff left by the
// first, which the tree lists; taken in order with the same test, they give the scan's result.
NearestClearance<double> nearest_of(const SweepRegion<double>& region, const PreparedScene& scene,
                                    const ClearanceOptions<double>& opt) {
  const std::vector<PreparedShape<double>>& shapes = scene.shapes();
  if (shapes.size() < kTreeFrom || region.empty() || !opt.use_bounds) return nearest_shape(region, shapes, opt);
  const Vec2<double> rlo = region.lo(), rhi = region.hi();
  auto box_bound = [&](const Box2& b) { return detail::box_box_distance(rlo, rhi, b.lo, b.hi); };
  int first = -1;
  scene.tree().nearest(box_bound, [&](int i) { return box_bound(scene.tree().box(i)); },
                       std::numeric_limits<double>::infinity(), &first);
  NearestClearance<double> best;
  ClearanceOptions<double> o = opt;
  auto consider = [&](std::size_t i) { detail::consider_shape(region, shapes[i], int(i), best, o); };
  if (first < 0) return nearest_shape(region, shapes, opt);  // (boxes with NaN: the scan decides)
  consider(std::size_t(first));
  const double hw = region.half_width(), cut = o.cutoff;
  std::vector<int> cand;
  scene.tree().descend([&](const Box2& b) { return !(box_bound(b) - hw >= cut); }, [&](int i) {
    if (i != first && !(box_bound(scene.tree().box(i)) - hw >= cut)) cand.push_back(i);
  });
  std::sort(cand.begin(), cand.end());
  for (const int i : cand)
    if (!(detail::box_box_distance(rlo, rhi, shapes[std::size_t(i)].lo, shapes[std::size_t(i)].hi) - hw >= o.cutoff))
      consider(std::size_t(i));
  return best;
}

}  // namespace

SceneClearance scene_clearance(const SweepRegion<double>& region, const PreparedScene& scene,
                               const ClearanceOptions<double>& opt) {
  SceneClearance out;
  out.distance = std::numeric_limits<double>::infinity();
  const NearestClearance<double> n = nearest_of(region, scene, opt);
  out.distance = n.distance;
  if (n.index < 0) return out;
  const bool obstacle = n.index < scene.obstacle_count();
  out.kind = obstacle ? SceneClearance::Kind::Obstacle : SceneClearance::Kind::Wall;
  out.index = obstacle ? n.index : n.index - scene.obstacle_count();
  out.on_body = n.on_body;
  out.on_other = n.on_other;
  out.piece = n.piece;
  return out;
}

SceneClearance chain_clearance(const Eigen::Ref<const Points2>& path, const PlanarRobot& robot,
                               const PreparedScene& scene, double tolerance, const ClearanceOptions<double>& opt) {
  // Deflections above 90 degrees are invalid whatever the joints allow (the motion jumps); a
  // scene's joint_limit is often 1.5708, just above pi/2.
  const FollowTheLeaderd motion(path, robot.links, robot.link_length, NodeSpacing::any,
                                std::min(robot.joint_limit, FollowTheLeaderd::half_pi));
  const double tol = tolerance > 0 ? tolerance : 1e-4 * robot.link_length;
  const LinkSweep sweep(motion, robot.half_width, tol);
  return scene_clearance(sweep.region(), scene, opt);
}

}  // namespace hrmplan
