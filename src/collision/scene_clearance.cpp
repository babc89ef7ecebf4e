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
}

SceneClearance scene_clearance(const SweepRegion<double>& region, const PreparedScene& scene,
                               const ClearanceOptions<double>& opt) {
  SceneClearance out;
  out.distance = std::numeric_limits<double>::infinity();
  const NearestClearance<double> n = nearest_shape(region, scene.shapes(), opt);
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
