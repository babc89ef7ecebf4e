#pragma once
/// \file
/// The result of planning: a follow-the-leader node chain plus samples of its motion.
///
/// These are plain values, read from and written to the plan format `hrmplan-plan/1`
/// (see io/plan_io.hpp and formats.md). Lengths are in the plan's unit, angles in radians.
/// The motion a plan means is fixed by `path` alone (planning/follow_the_leader.hpp);
/// `frames` are samples of it for plotting, replay and controllers.

#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/scene/scene.hpp"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hrmplan {

/// Whether a plan reached its target. "Not reached" is an outcome, not an error.
///
/// `if (plan.status)` is true exactly when the status is `reached`; the conversion is explicit
/// so that a status never silently turns into an integer.
class PlanStatus {
public:
  /// The two outcomes of formats.md.
  enum Value {
    reached,  ///< the tip ends within the scene's tolerance of the target
    failed    ///< the planner gave up; Plan::message says why and where
  };

  /// A status of the given value (implicit, so `PlanStatus s = PlanStatus::failed;` works).
  constexpr PlanStatus(Value v = failed) noexcept : value_(v) {}  // NOLINT(google-explicit-constructor)
  /// The enumerator.
  constexpr Value value() const noexcept { return value_; }
  /// True when reached.
  constexpr explicit operator bool() const noexcept { return value_ == reached; }
  /// The file form: "reached" or "failed".
  const char* str() const noexcept { return value_ == reached ? "reached" : "failed"; }
  /// Parses the file form; returns std::nullopt for anything else.
  static std::optional<PlanStatus> from_string(const std::string& s) noexcept {
    if (s == "reached") return PlanStatus(reached);
    if (s == "failed") return PlanStatus(failed);
    return std::nullopt;
  }
  constexpr bool operator==(PlanStatus o) const noexcept { return value_ == o.value_; }
  constexpr bool operator!=(PlanStatus o) const noexcept { return value_ != o.value_; }

private:
  Value value_;
};

/// The file form of a status ("reached" / "failed").
inline std::string to_string(PlanStatus s) { return s.str(); }

/// One sample of a plan's motion (formats.md, `frames[i]`).
struct PlanFrame {
  double s = 0.0;                                   ///< tip arc length along the path from the start tip path[links]
  Points2 backbone;                                 ///< links+1 backbone points, base first, tip last
  Eigen::Vector3d base = Eigen::Vector3d::Zero();   ///< base point x, y and the heading (rad) of the path segment it lies on
  Eigen::VectorXd joints;                           ///< `links` relative planar joint angles (rad, counter-clockwise positive, in (-pi, pi])
  /// Optional: the arm's revolute joint angles for a controller (2 per link: 16 for the bundled
  /// 8-link arm), in the order of the arm model. Not interpreted by the readers.
  std::optional<Eigen::VectorXd> arm_joints;
};

/// Planner statistics (formats.md, `stats`). Every entry is optional in the file.
struct PlanStats {
  std::optional<double> planning_time_ms;   ///< wall-clock planning time (ms)
  std::optional<double> min_clearance;      ///< the planner's own estimate of the smallest clearance of the motion (plan unit)
  std::optional<long long> iterations;      ///< planner iterations
  std::map<std::string, double> extra;      ///< any other numeric entries of `stats`, by key
};

/// One sample of a 3-D plan's motion (formats.md, "3-D scenes and plans": frames). There are
/// no planar `joints` in space.
struct PlanFrame3 {
  double s = 0.0;                                  ///< tip arc length along the path from the start tip path[links]
  Points3 backbone;                                ///< links+1 backbone points, base first, tip last
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< base point x, y and the heading (rad) of the path segment it lies on
  /// The arm's 2 links revolute angles (the robot model's order) such that the model's forward
  /// kinematics from the base frame [Rz(heading), (x, y, z0)] gives `backbone`.
  Eigen::VectorXd arm_joints;
  std::optional<Eigen::VectorXd> cable_lengths;  ///< optional: the robot model's cable lengths at arm_joints
};

/// A plan (formats.md, `hrmplan-plan/1`).
struct Plan {
  PlanStatus status = PlanStatus::failed;   ///< reached or failed
  std::string message;                      ///< why a plan failed and where it got stuck ("" when reached)
  std::optional<std::string> units;         ///< length unit; when present it must match the scene's
  PlanarRobot robot;                        ///< the robot the plan is for
  Points2 path;                             ///< K x 2 node chain G: the start backbone (links+1 points) then the nodes the tip visits
  std::vector<PlanFrame> frames;            ///< samples of the motion (may be empty)
  PlanStats stats;                          ///< planner statistics
};

/// A 3-D plan (formats.md, `hrmplan-plan/1` with 3-component `path`, "3-D scenes and plans"):
/// the same blocks as Plan; the base drives in the plane z = path[0].z.
struct Plan3 {
  PlanStatus status = PlanStatus::failed;   ///< reached or failed
  std::string message;                      ///< why a plan failed and where it got stuck ("" when reached)
  std::optional<std::string> units;         ///< length unit; when present it must match the scene's
  PlanarRobot robot;                        ///< the robot the plan is for
  Points3 path;                             ///< K x 3 node chain G: the start backbone (links+1 points) then the nodes the tip visits
  std::vector<PlanFrame3> frames;           ///< samples of the motion (may be empty)
  PlanStats stats;                          ///< planner statistics
};

/// Samples the follow-the-leader motion of `path` into frames (formats.md): s = 0, step, 2 step,
/// ... plus the final position; each frame's backbone, base pose and joint angles are computed
/// from `path` alone (planning/follow_the_leader.hpp). arm_joints are left empty.
/// \param path K x 2 node chain (validated; InvalidArgument when bad).
/// \param links number of links; \param link_length link length (path unit).
/// \param step tip arc-length step (path unit); <= 0 means half a link.
std::vector<PlanFrame> plan_frames(const Points2& path, int links, double link_length, double step = 0.0);

/// The 3-D frames of the motion of `path` (K x 3), sampled as the planar plan_frames(): s,
/// backbone, base [x, y, heading] and arm_joints (planning/motion_joints.hpp, the arm model of
/// the robot block: plan_arm()), with cable_lengths when `cable_lengths` is true.
/// \throws InvalidArgument for a bad path, an undefined motion, or a base that leaves the base
///   plane z = path[0].z at a frame.
std::vector<PlanFrame3> plan_frames(const Points3& path, int links, double link_length, double step = 0.0,
                                    bool cable_lengths = false);

/// The arm model a plan's robot block means (formats.md: "the robot model"): one universal joint
/// per link, link_length apart, the tip one link beyond the last pair, Table II's alternating
/// pair orders, the paper's cable layout with cables that would end beyond the last pair ending at
/// it, its rho and h scaled by link_length / 128.5 (the paper's arm drawn to the robot's scale:
/// cable lengths come out in the plan's own unit, and the bundled 128.5 mm arm is the paper's
/// exactly). `units` only labels the model. \throws InvalidArgument for a robot block the model
/// rejects.
HrmParameters plan_arm_parameters(const PlanarRobot& robot, const std::string& units = "mm");

}  // namespace hrmplan
