#pragma once
/// \file
/// Whole-scene clearance of a swept body: the nearest obstacle or wall of a planar Scene,
/// its signed distance and witness points (guarantees as in planar_clearance.hpp), and the
/// one call a planner or checker needs for a candidate node chain (chain_clearance).

#include "hrmplan/collision/planar_clearance.hpp"
#include "hrmplan/geometry/box_tree.hpp"
#include "hrmplan/envelope/link_sweep.hpp"
#include "hrmplan/scene/scene.hpp"

#include <vector>

namespace hrmplan {

/// A Scene's obstacles and walls prepared once for many clearance queries. Immutable after
/// construction (no caches): scene_clearance() / chain_clearance() on one shared PreparedScene
/// are safe from many threads at once.
class PreparedScene {
public:
  /// \throws InvalidArgument for a degenerate obstacle or wall (names its index)
  explicit PreparedScene(const Scene& scene);
  const std::vector<PreparedShape<double>>& shapes() const { return shapes_; }  ///< obstacles first, then walls
  int obstacle_count() const { return obstacles_; }                              ///< number of obstacles
  const BoxTree& tree() const { return tree_; }  ///< over the shapes' boxes (the broad phase of scene_clearance)

private:
  std::vector<PreparedShape<double>> shapes_;
  int obstacles_ = 0;
  BoxTree tree_;
};

/// The nearest thing in a scene.
struct SceneClearance {
  enum class Kind { None, Obstacle, Wall };
  double distance = 0;          ///< signed clearance (see planar_clearance.hpp); +inf for an empty scene
  Kind kind = Kind::None;       ///< obstacle, wall, or none (empty scene / nothing within cutoff)
  int index = -1;               ///< index into scene.obstacles or scene.walls
  Eigen::Vector2d on_body = Eigen::Vector2d::Zero();   ///< witness on the swept body
  Eigen::Vector2d on_other = Eigen::Vector2d::Zero();  ///< witness on the obstacle / wall
  int piece = -1;               ///< sweep piece index
};

/// Nearest obstacle or wall of `scene` to the swept body `region`: the result of nearest_shape()
/// over scene.shapes(), bit for bit; in a scene of many shapes the candidates come from the
/// scene's BoxTree, so the cost grows with the shapes near the body.
SceneClearance scene_clearance(const SweepRegion<double>& region, const PreparedScene& scene,
                               const ClearanceOptions<double>& opt = {});

/// Clearance of the whole follow-the-leader motion of a node chain in a scene: builds
/// FollowTheLeaderd(path, robot.links, robot.link_length, NodeSpacing::any, min(robot.joint_limit,
/// pi/2)) and its LinkSweep with the robot's half width, then scene_clearance. `tolerance` <= 0 means 1e-4 link_length.
/// The plan is collision-free (up to the tolerance) iff the result's distance is > 0.
SceneClearance chain_clearance(const Eigen::Ref<const Points2>& path, const PlanarRobot& robot,
                               const PreparedScene& scene, double tolerance = 0,
                               const ClearanceOptions<double>& opt = {});

}  // namespace hrmplan
