"""
hrmplan compiled core: kinematics, cables, envelopes, collision, planning (C++17).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import os
import typing
__all__: list[str] = ['Arc', 'Box', 'CableInverseReport', 'CableLayout', 'Circle', 'CollisionWorld3', 'CornerVolume3', 'Cylinder', 'Distance3', 'FollowTheLeader', 'FollowTheLeader3', 'FormatError', 'Hrm', 'InvalidArgument', 'LimitPeak', 'Mesh', 'MotionSweep3', 'NodePrediction', 'NodeSpacing', 'Plan', 'Plan3', 'PlanFrame', 'PlanFrame3', 'PlanStats', 'PlanStatus', 'PlanarRobot', 'PlannerResult', 'PlannerResult3', 'Polygon', 'Polyline', 'ReferenceCost', 'ReferenceResult', 'ReferenceResult3', 'Scene', 'Scene3', 'Sphere', 'SweepRegion', 'Trajectory', 'TrajectoryLimits', 'TrajectoryRecord', 'TrajectoryTable', 'TrajectoryUsage', 'arc_node_chain', 'arm_joints_of_backbone', 'backbone_of_arm_joints', 'cable_jacobian', 'cable_length_rates', 'cable_lengths', 'chain_corner_distances', 'chain_safety_envelopes', 'chain_swept_regions', 'check_plan_matches_scene', 'corner_sweep', 'envelope_area', 'evaluate_reference_path', 'follow_the_leader_backbone', 'follow_the_leader_frames', 'format_plan', 'format_scene', 'format_trajectory', 'format_trajectory_csv', 'joints_from_cable_lengths', 'kinematics_isa', 'link_sweep', 'max_expanded_size', 'max_incursion', 'motion_clearance', 'parse_limits', 'parse_plan', 'parse_scene', 'parse_trajectory', 'plan', 'plan_arm', 'plan_dse', 'plan_file', 'plan_frames', 'plan_local', 'plan_reference', 'plan_reference3', 'plan_reference_path', 'planar_backbone', 'planar_joints', 'predict_nodes', 'project_onto_polyline', 'read_limits', 'read_mesh', 'read_plan', 'read_scene', 'read_trajectory', 'reference_floor_arc', 'safety_envelope', 'swept_region', 'time_parameterize', 'trajectory_usage', 'universal_joint_cable_length', 'universal_joint_transform', 'validate_plan', 'validate_scene', 'write_plan', 'write_scene', 'write_trajectory', 'write_trajectory_csv']
class InvalidArgument(ValueError):
    pass
class FormatError(ValueError):
    pass
class CableLayout:
    """
    Routing of the driving cables (paper Sec. 2.2.2).
    
    rho: hole-circle radius; h: disk to joint-centre distance (length unit); hole_angles (m,): each
    cable's hole angle in the arm's y-z cross-section, from +y towards +z (rad); end_joint (m,): the
    universal joint (0-based) where each cable is anchored; it crosses joints 0..end_joint.
    """
    @staticmethod
    def paper(universal_joints: typing.SupportsInt | typing.SupportsIndex = 8) -> CableLayout:
        """
        The paper arm's layout with our defaults: rho = 20 mm, h = 20 mm, 3 cables per
        joint; cable 3k+i ends at joint k at angle k*120/n + 120 i degrees.
        """
    def __init__(self, rho: typing.SupportsFloat | typing.SupportsIndex, h: typing.SupportsFloat | typing.SupportsIndex, hole_angles: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], end_joint: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        """
        A validated layout (raises InvalidArgument naming the bad field, index and value).
        """
    def __repr__(self) -> str:
        ...
    def max_bend_angle(self) -> float:
        """
        2 atan(h / rho) (rad): the largest joint bend for which eq. (4) is physical
        """
    def min_universal_joints(self) -> int:
        """
        max(end_joint) + 1
        """
    def validate(self, throw_on_error: bool = True) -> bool:
        """
        Checks the layout; raises InvalidArgument (or returns False) when invalid.
        """
    @property
    def cables(self) -> int:
        """
        number of cables m
        """
    @property
    def end_joint(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (m,) universal joint (0-based) at which each cable ends; returns a copy
        """
    @end_joint.setter
    def end_joint(self, arg1: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def h(self) -> float:
        """
        disk to universal-joint centre distance (length unit)
        """
    @h.setter
    def h(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hole_angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (m,) hole angle of each cable (rad, arm y-z plane, from +y towards +z); returns a copy
        """
    @hole_angles.setter
    def hole_angles(self, arg1: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def rho(self) -> float:
        """
        hole-circle radius (length unit)
        """
    @rho.setter
    def rho(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CableInverseReport:
    """
    Outcome of joints_from_cable_lengths().
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def converged(self) -> bool:
        """
        residual_norm <= tolerance
        """
    @property
    def iterations(self) -> int:
        """
        accepted steps
        """
    @property
    def message(self) -> str:
        """
        what happened, in words
        """
    @property
    def residual_norm(self) -> float:
        """
        ||L(q) - L*||_2 (length unit)
        """
class ReferenceResult:
    """
    A tip reference path (see plan_reference). Lengths in the scene's unit.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def cost(self) -> float:
        """
        cost J of the returned path
        """
    @property
    def evaluations(self) -> int:
        """
        PS-ABC cost evaluations
        """
    @property
    def found(self) -> bool:
        """
        a collision-free path for the tip disc was found
        """
    @property
    def grid_cost(self) -> float:
        """
        cost J of the grid path (0 if none)
        """
    @property
    def iterations(self) -> int:
        """
        PS-ABC iterations run
        """
    @property
    def length(self) -> float:
        """
        path length
        """
    @property
    def max_turn_per_link(self) -> float:
        """
        largest turning within one link length of path (rad)
        """
    @property
    def message(self) -> str:
        """
        why nothing was found, or notes
        """
    @property
    def method(self) -> str:
        """
        "grid", "psabc", "scene" or "" (nothing found)
        """
    @property
    def min_clearance(self) -> float:
        """
        min_distance - half_width
        """
    @property
    def min_distance(self) -> float:
        """
        exact smallest distance from the path to any obstacle or wall
        """
    @property
    def time_ms(self) -> float:
        """
        wall-clock time of the call (ms)
        """
    @property
    def tip_radius(self) -> float:
        """
        radius of the tip disc kept clear (half_width + margin)
        """
    @property
    def waypoints(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (M, 2) waypoints: the start tip first, the target (or a free point within tolerance) last
        """
class ReferenceCost:
    """
    The parts of the reference cost J (see evaluate_reference_path).
    """
    def __repr__(self) -> str:
        ...
    @property
    def clearance(self) -> float:
        ...
    @property
    def excess(self) -> float:
        ...
    @property
    def feasible(self) -> bool:
        ...
    @property
    def length(self) -> float:
        ...
    @property
    def max_turn_per_link(self) -> float:
        ...
    @property
    def min_distance(self) -> float:
        ...
    @property
    def total(self) -> float:
        ...
    @property
    def turning(self) -> float:
        ...
    @property
    def violation(self) -> float:
        ...
class NodePrediction:
    """
    Nodes predicted on a reference by eq. (15) (see predict_nodes).
    """
    def __bool__(self) -> bool:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def message(self) -> str:
        ...
    @property
    def nodes(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (k, 2) predicted nodes, k <= count
        """
    @property
    def s(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (k,) their arc-length positions on the reference
        """
    @property
    def status(self) -> str:
        """
        "ok", "reached_end", "at_end" or "no_intersection"
        """
class PlanarRobot:
    """
    The planar robot of a scene: `links` capsules of length `link_length` and radius `half_width` (scene unit); `joint_limit` (rad, in (0, pi/2]) bounds every relative joint angle and node deflection. Defaults: the bundled HRM (8 x 128.5 mm, 25 mm, pi/2).
    """
    def __init__(self, links: typing.SupportsInt | typing.SupportsIndex = 8, link_length: typing.SupportsFloat | typing.SupportsIndex = 128.5, half_width: typing.SupportsFloat | typing.SupportsIndex = 25.0, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def half_width(self) -> float:
        """
        capsule radius d_w (scene unit, >= 0)
        """
    @half_width.setter
    def half_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_limit(self) -> float:
        """
        joint and node-deflection bound (rad, in (0, pi/2])
        """
    @joint_limit.setter
    def joint_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def link_length(self) -> float:
        """
        link length L (scene unit, > 0)
        """
    @link_length.setter
    def link_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def links(self) -> int:
        """
        number of links (>= 2)
        """
    @links.setter
    def links(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class Circle:
    """
    A solid disc obstacle.
    """
    def __init__(self, center: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        centre, shape (2,)
        """
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        radius (> 0)
        """
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Polygon:
    """
    A solid simple polygon obstacle (>= 3 points, either orientation).
    """
    def __init__(self, points: typing.Any) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        vertices, shape (N, 2)
        """
    @points.setter
    def points(self, arg1: typing.Any) -> None:
        ...
class Arc:
    """
    A zero-thickness arc wall, counter-clockwise from `start` to `end` (rad).
    """
    def __init__(self, center: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex, start: typing.SupportsFloat | typing.SupportsIndex, end: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        centre, shape (2,)
        """
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def end(self) -> float:
        """
        end angle (rad); a span of 2 pi or more is a full circle
        """
    @end.setter
    def end(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        radius (> 0)
        """
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start(self) -> float:
        """
        start angle (rad)
        """
    @start.setter
    def start(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Polyline:
    """
    A zero-thickness open polyline wall (>= 2 points).
    """
    def __init__(self, points: typing.Any) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        vertices, shape (N, 2)
        """
    @points.setter
    def points(self, arg1: typing.Any) -> None:
        ...
class Scene:
    """
    A planar scene (hrmplan-scene/1, dimension 2). Lists (obstacles, walls) are returned as copies: assign a new list to change them.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def dimension(self) -> int:
        """
        2
        """
    @property
    def obstacles(self) -> list[Circle | Polygon]:
        """
        list of Circle / Polygon (file order)
        """
    @obstacles.setter
    def obstacles(self, arg0: collections.abc.Sequence[Circle | Polygon]) -> None:
        ...
    @property
    def reference(self) -> typing.Any:
        """
        optional tip reference waypoints, shape (N, 2), or None
        """
    @reference.setter
    def reference(self, arg1: typing.Any) -> None:
        ...
    @property
    def robot(self) -> PlanarRobot:
        """
        the robot block (PlanarRobot)
        """
    @robot.setter
    def robot(self, arg0: PlanarRobot) -> None:
        ...
    @property
    def start_backbone(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        start shape, shape (links+1, 2), base first
        """
    @start_backbone.setter
    def start_backbone(self, arg1: typing.Any) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        target, shape (2,)
        """
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        reach tolerance (scene unit, > 0)
        """
    @tolerance.setter
    def tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def units(self) -> str:
        """
        length unit name
        """
    @units.setter
    def units(self, arg0: str) -> None:
        ...
    @property
    def walls(self) -> list[Arc | Polyline]:
        """
        list of Arc / Polyline (file order)
        """
    @walls.setter
    def walls(self, arg0: collections.abc.Sequence[Arc | Polyline]) -> None:
        ...
class Sphere:
    """
    A solid ball obstacle (dimension 3).
    """
    def __init__(self, center: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        centre, shape (3,)
        """
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        radius (> 0)
        """
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Cylinder:
    """
    A solid finite cylinder (dimension 3), centred on `center` along `axis`.
    """
    def __init__(self, center: typing.Any, axis: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        axis direction, shape (3,)
        """
    @axis.setter
    def axis(self, arg1: typing.Any) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        centre, shape (3,)
        """
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def length(self) -> float:
        """
        length along the axis (> 0)
        """
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        radius (> 0)
        """
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Box:
    """
    A solid box (dimension 3): edge lengths `size`, turned by `rotation` about `center`.
    """
    def __init__(self, center: typing.Any, size: typing.Any, rotation: typing.Any = None) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        centre, shape (3,)
        """
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        rotation, shape (3, 3)
        """
    @rotation.setter
    def rotation(self, arg1: typing.Any) -> None:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        edge lengths, shape (3,)
        """
    @size.setter
    def size(self, arg1: typing.Any) -> None:
        ...
class Mesh:
    """
    A solid triangle mesh obstacle given by an STL/OBJ file (dimension 3).
    """
    def __init__(self, file: str, resolved_path: str = '') -> None:
        ...
    @property
    def file(self) -> str:
        """
        path as written in the scene file
        """
    @file.setter
    def file(self, arg0: str) -> None:
        ...
    @property
    def resolved_path(self) -> str:
        """
        path resolved against the scene file's directory
        """
    @resolved_path.setter
    def resolved_path(self, arg0: str) -> None:
        ...
class Scene3:
    """
    A 3-D scene (hrmplan-scene/1, dimension 3): points have 3 components; no walls.
    """
    def __init__(self) -> None:
        ...
    @property
    def dimension(self) -> int:
        """
        3
        """
    @property
    def obstacles(self) -> list[Sphere | Cylinder | Box | Mesh]:
        """
        list of Sphere / Cylinder / Box / Mesh
        """
    @obstacles.setter
    def obstacles(self, arg0: collections.abc.Sequence[Sphere | Cylinder | Box | Mesh]) -> None:
        ...
    @property
    def reference(self) -> typing.Any:
        """
        optional reference waypoints, shape (N, 3), or None
        """
    @reference.setter
    def reference(self, arg1: typing.Any) -> None:
        ...
    @property
    def robot(self) -> PlanarRobot:
        """
        the robot block (PlanarRobot)
        """
    @robot.setter
    def robot(self, arg0: PlanarRobot) -> None:
        ...
    @property
    def start_backbone(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        start shape, shape (links+1, 3)
        """
    @start_backbone.setter
    def start_backbone(self, arg1: typing.Any) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        target, shape (3,)
        """
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        reach tolerance (> 0)
        """
    @tolerance.setter
    def tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def units(self) -> str:
        """
        length unit name
        """
    @units.setter
    def units(self, arg0: str) -> None:
        ...
class PlanStatus:
    """
    Outcome of planning: PlanStatus.reached or PlanStatus.failed. bool(status) is True when reached; str(status) is the file form.
    """
    failed: typing.ClassVar[PlanStatus]
    reached: typing.ClassVar[PlanStatus]
    def __bool__(self) -> bool:
        ...
    @typing.overload
    def __eq__(self, arg0: PlanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, arg0: str) -> bool:
        ...
    def __hash__(self) -> int:
        ...
    def __init__(self, status: str) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __str__(self) -> str:
        ...
class PlanFrame:
    """
    One sample of a plan's motion (formats.md frames[i]).
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def arm_joints(self) -> typing.Any:
        """
        optional arm joint angles for controllers (2 per link), shape (2 links,), or None
        """
    @arm_joints.setter
    def arm_joints(self, arg1: typing.Any) -> None:
        ...
    @property
    def backbone(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        backbone, shape (links+1, 2), base first
        """
    @backbone.setter
    def backbone(self, arg1: typing.Any) -> None:
        ...
    @property
    def base(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        base x, y and heading (rad), shape (3,)
        """
    @base.setter
    def base(self, arg1: typing.Any) -> None:
        ...
    @property
    def joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        relative planar joint angles (rad), shape (links,)
        """
    @joints.setter
    def joints(self, arg1: typing.Any) -> None:
        ...
    @property
    def s(self) -> float:
        """
        tip arc length from the start tip path[links] (plan unit)
        """
    @s.setter
    def s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PlanFrame3:
    """
    One sample of a 3-D plan's motion (formats.md, "3-D scenes and plans"): no planar joints.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def arm_joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        the arm's 2 links joint angles (model order; FK from [Rz(heading), (x, y, z0)] gives backbone)
        """
    @arm_joints.setter
    def arm_joints(self, arg1: typing.Any) -> None:
        ...
    @property
    def backbone(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        backbone, shape (links+1, 3), base first
        """
    @backbone.setter
    def backbone(self, arg1: typing.Any) -> None:
        ...
    @property
    def base(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        base x, y and the heading (rad) of the path segment it lies on, shape (3,)
        """
    @base.setter
    def base(self, arg1: typing.Any) -> None:
        ...
    @property
    def cable_lengths(self) -> typing.Any:
        """
        optional cable lengths at arm_joints (the robot model's cables), or None
        """
    @cable_lengths.setter
    def cable_lengths(self, arg1: typing.Any) -> None:
        ...
    @property
    def s(self) -> float:
        """
        tip arc length from the start tip path[links] (plan unit)
        """
    @s.setter
    def s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PlanStats:
    """
    Planner statistics; every entry may be None.
    """
    def __init__(self) -> None:
        ...
    @property
    def extra(self) -> dict[str, float]:
        """
        other numeric entries (dict, a copy)
        """
    @extra.setter
    def extra(self, arg0: collections.abc.Mapping[str, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def iterations(self) -> int | None:
        """
        iterations or None
        """
    @iterations.setter
    def iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex | None) -> None:
        ...
    @property
    def min_clearance(self) -> float | None:
        """
        planner's smallest-clearance estimate (plan unit) or None
        """
    @min_clearance.setter
    def min_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def planning_time_ms(self) -> float | None:
        """
        planning time (ms) or None
        """
    @planning_time_ms.setter
    def planning_time_ms(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
class Plan:
    """
    A plan (hrmplan-plan/1): node chain `path` plus frames and stats.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def frames(self) -> list[PlanFrame]:
        """
        list of PlanFrame (a copy)
        """
    @frames.setter
    def frames(self, arg0: collections.abc.Sequence[PlanFrame]) -> None:
        ...
    @property
    def message(self) -> str:
        """
        why a plan failed and where
        """
    @message.setter
    def message(self, arg0: str) -> None:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        node chain G, shape (K, 2): start backbone then the nodes the tip visits
        """
    @path.setter
    def path(self, arg1: typing.Any) -> None:
        ...
    @property
    def robot(self) -> PlanarRobot:
        """
        the robot (PlanarRobot)
        """
    @robot.setter
    def robot(self, arg0: PlanarRobot) -> None:
        ...
    @property
    def stats(self) -> PlanStats:
        """
        PlanStats
        """
    @stats.setter
    def stats(self, arg0: PlanStats) -> None:
        ...
    @property
    def status(self) -> PlanStatus:
        """
        PlanStatus (assigning 'reached'/'failed' works too)
        """
    @status.setter
    def status(self, arg0: PlanStatus) -> None:
        ...
    @property
    def units(self) -> str | None:
        """
        length unit or None
        """
    @units.setter
    def units(self, arg0: str | None) -> None:
        ...
class Plan3:
    """
    A 3-D plan (hrmplan-plan/1 with 3-component path): node chain `path` plus frames and stats.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def dimension(self) -> int:
        """
        3
        """
    @property
    def frames(self) -> list[PlanFrame3]:
        """
        list of PlanFrame3 (a copy)
        """
    @frames.setter
    def frames(self, arg0: collections.abc.Sequence[PlanFrame3]) -> None:
        ...
    @property
    def message(self) -> str:
        """
        why a plan failed and where
        """
    @message.setter
    def message(self, arg0: str) -> None:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        node chain G, shape (K, 3): start backbone then the nodes the tip visits
        """
    @path.setter
    def path(self, arg1: typing.Any) -> None:
        ...
    @property
    def robot(self) -> PlanarRobot:
        """
        the robot (PlanarRobot)
        """
    @robot.setter
    def robot(self, arg0: PlanarRobot) -> None:
        ...
    @property
    def stats(self) -> PlanStats:
        """
        PlanStats
        """
    @stats.setter
    def stats(self, arg0: PlanStats) -> None:
        ...
    @property
    def status(self) -> PlanStatus:
        """
        PlanStatus (assigning 'reached'/'failed' works too)
        """
    @status.setter
    def status(self, arg0: PlanStatus) -> None:
        ...
    @property
    def units(self) -> str | None:
        """
        length unit or None
        """
    @units.setter
    def units(self, arg0: str | None) -> None:
        ...
class NodeSpacing:
    """
    Which node spacings after the start backbone a FollowTheLeader accepts.
    
    Members:
    
      plan : formats.md: every segment link_length (1e-6 relative), the last one may be shorter (not zero)
    
      any : any segment length > 0 (links may straddle nodes), as link_sweep accepts
    """
    __members__: typing.ClassVar[dict[str, NodeSpacing]]
    any: typing.ClassVar[NodeSpacing]
    plan: typing.ClassVar[NodeSpacing]
    @typing.overload
    def __eq__(self, other: NodeSpacing) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: NodeSpacing) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class FollowTheLeader:
    """
    The follow-the-leader motion of a planar node chain (formats.md): the tip slides along the path from path[links]; each other backbone point is the polyline point, searched backwards from its successor, one link_length (chord) from it. `s` is the tip's arc length from path[links], in [0, length]. Methods taking `s` accept a number or an (N,) array and return one result or N stacked results.
    """
    def __init__(self, path: typing.Any, links: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, spacing: NodeSpacing = ..., max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> None:
        """
        path: (K, 2) node chain, K >= links+1; raises InvalidArgument for a spacing that `spacing` rejects or a node deflection above max_deflection (rad, in (0, pi/2]).
        """
    def __repr__(self) -> str:
        ...
    def backbone(self, s: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        backbone(s): (links+1, 2) for a number, (N, links+1, 2) for an (N,) array
        """
    def backbone_arcs(self, tip: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        arcs from path[0] of the links+1 backbone points, tip at arc `tip`
        """
    def base(self, s: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        base x, y, heading (rad) of the segment the base point lies on: (3,) or (N, 3)
        """
    def chord_ahead(self, x: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        arc of the first point ahead of arc x one link_length from it; inf when none up to the last node
        """
    def chord_behind(self, x: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        arc of the first polyline point behind arc x one link_length from point_at(x); raises where the motion is undefined (before path[0])
        """
    def deflection(self, node: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        signed deflection (rad, counter-clockwise positive) at a node; 0 at the two ends
        """
    def frame_s(self, step: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        frame sampling: 0, step, 2 step, ... plus the end; step <= 0 means half a link
        """
    def frames(self, step: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> list[PlanFrame]:
        """
        list of PlanFrame sampled every `step` (default half a link) plus the end
        """
    def joints(self, s: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        relative joint angles (rad, in (-pi, pi]): (links,) or (N, links)
        """
    def node_arc(self, i: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        arc length of node i from path[0]
        """
    def node_deflections(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        deflection (rad, in [0, pi]) at nodes 1..K-2, shape (K-2,)
        """
    def node_s(self, k: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        tip arc length at which the tip is on node k (links <= k < K)
        """
    def point_at(self, x: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        polyline point at arc x from path[0]
        """
    def pop_node(self) -> None:
        """
        removes the last node (never the start backbone)
        """
    def push_node(self, p: typing.Any) -> None:
        """
        appends a node (the rules of the constructor); the motion is unchanged when it raises
        """
    @property
    def end_arc(self) -> float:
        """
        arc length of the last node from path[0]
        """
    @property
    def length(self) -> float:
        """
        total tip travel (path unit)
        """
    @property
    def link_length(self) -> float:
        ...
    @property
    def links(self) -> int:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        node chain, shape (K, 2)
        """
    @property
    def start_arc(self) -> float:
        """
        arc length of path[links] from path[0]: the tip at s is at arc start_arc + s
        """
class FollowTheLeader3:
    """
    The follow-the-leader motion of a node chain in space (formats.md, "3-D scenes and plans"): the same rule and queries as FollowTheLeader, with (K, 3) nodes and (links+1, 3) backbones; the chord search is a sphere-segment intersection and node deflections are unsigned. The base heading is atan2 of the xy of the path segment the base point lies on.
    """
    def __init__(self, path: typing.Any, links: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, spacing: NodeSpacing = ..., max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> None:
        """
        path: (K, 3) node chain, K >= links+1; raises InvalidArgument for a spacing that `spacing` rejects or a node deflection above max_deflection (rad, in (0, pi/2]).
        """
    def __repr__(self) -> str:
        ...
    def arm_joints(self, model: ..., s: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        the arm's 2 links joint angles (model order) at s, base frame [Rz(heading), (x, y, path[0].z)]: (2 links,) or (N, 2 links); raises where the base leaves the base plane
        """
    def backbone(self, s: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        backbone(s): (links+1, 3) for a number, (N, links+1, 3) for an (N,) array
        """
    def backbone_arcs(self, tip: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        arcs from path[0] of the links+1 backbone points, tip at arc `tip`
        """
    def base(self, s: typing.Any) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        base x, y, heading (rad) of the segment the base point lies on: (3,) or (N, 3)
        """
    def cable_lengths(self, model: ..., s: typing.Any) -> typing.Any:
        """
        the model's cable lengths at arm_joints(model, s): (cables,) or (N, cables)
        """
    def chord_ahead(self, x: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        arc of the first point ahead of arc x one link_length from it; inf when none up to the last node
        """
    def chord_behind(self, x: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        arc of the first polyline point behind arc x one link_length from point_at(x); raises where the motion is undefined (before path[0])
        """
    def deflection(self, node: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        deflection (rad, the unsigned angle between the segment directions) at a node; 0 at the ends
        """
    def frame_s(self, step: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        frame sampling: 0, step, 2 step, ... plus the end; step <= 0 means half a link
        """
    def frames(self, step: typing.SupportsFloat | typing.SupportsIndex = 0.0, cable_lengths: bool = False) -> list[PlanFrame3]:
        """
        list of PlanFrame3 sampled every `step` (default half a link) plus the end, with arm_joints of the plan's arm model (and cable_lengths when asked)
        """
    def max_arm_joint(self, model: ..., s0: typing.SupportsFloat | typing.SupportsIndex, s1: typing.SupportsFloat | typing.SupportsIndex, samples_per_link: typing.SupportsInt | typing.SupportsIndex = 16) -> tuple[float, float, int]:
        """
        (angle, s, joint): the largest |arm joint angle| over tip arcs [s0, s1], sampled at the node passages plus samples_per_link per link and refined (mid-slide bends count)
        """
    def node_arc(self, i: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        arc length of node i from path[0]
        """
    def node_deflections(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        deflection (rad, in [0, pi]) at nodes 1..K-2, shape (K-2,)
        """
    def node_s(self, k: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        tip arc length at which the tip is on node k (links <= k < K)
        """
    def point_at(self, x: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        polyline point at arc x from path[0]
        """
    def pop_node(self) -> None:
        """
        removes the last node (never the start backbone)
        """
    def push_node(self, p: typing.Any) -> None:
        """
        appends a node (the rules of the constructor); the motion is unchanged when it raises
        """
    @property
    def end_arc(self) -> float:
        """
        arc length of the last node from path[0]
        """
    @property
    def length(self) -> float:
        """
        total tip travel (path unit)
        """
    @property
    def link_length(self) -> float:
        ...
    @property
    def links(self) -> int:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        node chain, shape (K, 3)
        """
    @property
    def start_arc(self) -> float:
        """
        arc length of path[links] from path[0]: the tip at s is at arc start_arc + s
        """
class PlannerResult:
    """
    Outcome of plan_dse() on a planar scene: node chain, status, message and diagnostics. to_plan() makes the Plan file value.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def to_plan(self, frame_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, frames: bool = True, arm_joints: bool = True) -> Plan:
        """
        The Plan: frames every frame_step of tip travel (<= 0: half a link) with arm_joints (2 per link).
        """
    @property
    def backtracks(self) -> int:
        """
        nodes removed again
        """
    @property
    def expanded_size(self) -> float:
        """
        (L/2) tan(alpha_max/2) + d_w
        """
    @property
    def iterations(self) -> int:
        """
        candidate node evaluations
        """
    @property
    def joint_limit_margin(self) -> float:
        """
        joint_limit - max_joint_angle (rad; NaN when not verified)
        """
    @property
    def local_time_ms(self) -> float:
        """
        prediction + update, Algorithm 1 (ms)
        """
    @property
    def max_joint_angle(self) -> float:
        """
        largest |joint angle| over the motion (rad)
        """
    @property
    def max_speed_gain(self) -> float:
        """
        largest ratio of a backbone point's speed to the tip's along the motion
        """
    @property
    def max_speed_gain_point(self) -> int:
        """
        backbone point (0 = base) that moves fastest there
        """
    @property
    def max_speed_gain_s(self) -> float:
        """
        tip arc s where the largest speed gain occurs
        """
    @property
    def message(self) -> str:
        """
        why and where it failed ('' when reached)
        """
    @property
    def method(self) -> str:
        """
        'dse' or 'expanded'
        """
    @property
    def min_clearance(self) -> float:
        """
        smallest clearance of the whole motion (conservative; NaN when not verified)
        """
    @property
    def min_self_clearance(self) -> float:
        """
        smallest distance between non-neighbour link capsules (sampled)
        """
    @property
    def objective(self) -> float:
        """
        the objective's penalty J of the returned chain
        """
    @property
    def objective_first(self) -> float:
        """
        J of the first chain reached (before post-optimisation)
        """
    @property
    def optimized_moves(self) -> int:
        """
        post-optimisation moves kept
        """
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        node chain, shape (K, 2): start backbone (links+1 points, base first) then G_1..G_k
        """
    @property
    def planning_time_ms(self) -> float:
        """
        whole call (ms)
        """
    @property
    def reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        the tip reference path tracked, shape (M, 2)
        """
    @property
    def reference_time_ms(self) -> float:
        """
        reference planner (ms)
        """
    @property
    def reference_tip_margin(self) -> float:
        """
        tip margin of the reference tip disc used (r_tip - half_width)
        """
    @property
    def robot(self) -> PlanarRobot:
        """
        the scene's robot (PlanarRobot)
        """
    @property
    def rotations(self) -> int:
        """
        accepted nodes rotated away from the prediction
        """
    @property
    def second_choices(self) -> int:
        """
        accepted nodes whose look-ahead failed
        """
    @property
    def status(self) -> PlanStatus:
        """
        PlanStatus
        """
    @property
    def tip_error(self) -> float:
        """
        distance from the last node to the target
        """
    @property
    def units(self) -> str:
        """
        the scene's length unit
        """
    @property
    def verify_time_ms(self) -> float:
        """
        final verification (ms)
        """
class PlannerResult3:
    """
    Outcome of plan_dse() on a 3-D scene: node chain (K, 3), status, message and diagnostics (the arm's 2 links joints). to_plan() makes the Plan3 file value.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def to_plan(self, frame_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, frames: bool = True, cable_lengths: bool = True) -> Plan3:
        """
        The Plan3: frames every frame_step of tip travel (<= 0: half a link) with arm_joints (2 per link) and, with cable_lengths, the robot model's cable lengths.
        """
    @property
    def backtracks(self) -> int:
        """
        nodes removed again
        """
    @property
    def expanded_size(self) -> float:
        """
        (L/2) tan(alpha_max/2) + d_w
        """
    @property
    def iterations(self) -> int:
        """
        candidate node evaluations
        """
    @property
    def joint_limit_margin(self) -> float:
        """
        joint_limit - max_joint_angle (rad; NaN when not verified)
        """
    @property
    def local_time_ms(self) -> float:
        """
        prediction + update, Algorithm 1 (ms)
        """
    @property
    def max_joint_angle(self) -> float:
        """
        largest |arm joint angle| (any of the 2 links angles) over the motion (rad)
        """
    @property
    def max_speed_gain(self) -> float:
        """
        largest ratio of a backbone point's speed to the tip's along the motion
        """
    @property
    def max_speed_gain_point(self) -> int:
        """
        backbone point (0 = base) that moves fastest there
        """
    @property
    def max_speed_gain_s(self) -> float:
        """
        tip arc s where the largest speed gain occurs
        """
    @property
    def message(self) -> str:
        """
        why and where it failed ('' when reached)
        """
    @property
    def method(self) -> str:
        """
        'dse' or 'expanded'
        """
    @property
    def min_clearance(self) -> float:
        """
        smallest clearance of the whole motion (conservative; NaN when not verified)
        """
    @property
    def min_self_clearance(self) -> float:
        """
        smallest distance between non-neighbour link capsules (sampled)
        """
    @property
    def objective(self) -> float:
        """
        the objective's penalty J of the returned chain
        """
    @property
    def objective_first(self) -> float:
        """
        J of the first chain reached (before post-optimisation)
        """
    @property
    def optimized_moves(self) -> int:
        """
        post-optimisation moves kept
        """
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        node chain, shape (K, 3): start backbone (links+1 points, base first) then G_1..G_k
        """
    @property
    def planning_time_ms(self) -> float:
        """
        whole call (ms)
        """
    @property
    def reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        the tip reference path tracked, shape (M, 3)
        """
    @property
    def reference_time_ms(self) -> float:
        """
        reference planner (ms)
        """
    @property
    def reference_tip_margin(self) -> float:
        """
        tip margin of the reference tip disc used (r_tip - half_width)
        """
    @property
    def robot(self) -> PlanarRobot:
        """
        the scene's robot (PlanarRobot)
        """
    @property
    def rotations(self) -> int:
        """
        accepted nodes rotated away from the prediction
        """
    @property
    def second_choices(self) -> int:
        """
        accepted nodes whose look-ahead failed
        """
    @property
    def status(self) -> PlanStatus:
        """
        PlanStatus
        """
    @property
    def tip_error(self) -> float:
        """
        distance from the last node to the target
        """
    @property
    def units(self) -> str:
        """
        the scene's length unit
        """
    @property
    def verify_time_ms(self) -> float:
        """
        final verification (ms)
        """
class Hrm:
    """
    The paper's hyper-redundant arm (Section 2, Table II, eq. 1), immutable.
    
    Frames: base frame B at pair 0's centre, +x along the straight arm, +z up. Pair k sits at
    [k d_l, 0, 0]; Table II's axis order alternates (z, -y), (-y, z), ... Joint vector q: the 2n
    angles theta_1..theta_2n in Table II order (rad). Backbone: n+1 points (pair centres, then the
    tip), in B, length unit of the model (mm for the paper robot). Twists are [v; omega].
    Batched calls take (N, 16) arrays, loop in C++ (GIL released for big batches) and return arrays.
    """
    @staticmethod
    def from_json(path: str) -> Hrm:
        """
        Loads a robot JSON file (hrmplan-robot/1). Raises FormatError naming file and key path.
        """
    @staticmethod
    def from_json_text(text: str) -> Hrm:
        """
        Parses robot JSON text.
        """
    @staticmethod
    def paper() -> Hrm:
        """
        The paper's arm: 8 universal joints, d_l = 128.5 mm, 2-DOF base (18 DOF).
        """
    def __init__(self, *, universal_joints: typing.SupportsInt | typing.SupportsIndex = 8, link_length: typing.SupportsFloat | typing.SupportsIndex = 128.5, tip_offset: typing.SupportsFloat | typing.SupportsIndex | None = None, pair_axes: typing.Any = None, base: str = 'differential_drive', half_width: typing.SupportsFloat | typing.SupportsIndex = 25.0, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, units: str = 'mm') -> None:
        """
        Builds a model. tip_offset: last pair centre to tip (default link_length);
        pair_axes: one ("z", "-y") or ("-y", "z") per pair (default Table II, alternating);
        base: "differential_drive" (2 DOF: forward speed, yaw rate) or "fixed".
        Raises InvalidArgument naming the bad parameter.
        """
    def __repr__(self) -> str:
        ...
    def arm_joints_from_planar(self, planar: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Arm joints of a plan in the arm's x-z plane: the -y joints get the planar relative angles (positive turns +x towards +z), z joints 0: (8,) -> (16,); (N, 8) -> (N, 16).
        """
    def backbone(self, q: typing.Any, *, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Backbone points in the base frame: q (16,) -> (9, 3); (N, 16) -> (N, 9, 3). out: optional float64 array of the result's shape to write into (returned).
        """
    def body_jacobian(self, q: typing.Any, *, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Body Jacobian J_b = Ad(T_B_E^-1) J_s: (16,) -> (6, 16); (N, 16) -> (N, 6, 16). out: optional float64 array of the result's shape to write into (returned).
        """
    def cable_jacobian(self, q):
        """
        J_L_q of this arm's cables: q (16,) or (N, 16) -> (24, 16) or (N, 24, 16).
        """
    def cable_lengths(self, q):
        """
        Lengths of this arm's driving cables (``self.cables``), eq. (4) summed per cable.
        
            q: (16,) or (N, 16) joint angles (rad, Table II order) -> (24,) or (N, 24), in mm.
        """
    def frames(self, q: typing.Any, *, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Link frames F_0..F_n (F_k at pair k's centre, +x along link k; F_n = tip pose): (16,) -> (9, 4, 4); (N, 16) -> (N, 9, 4, 4). out: optional float64 array of the result's shape to write into (returned).
        """
    def joints_from_backbone(self, points: typing.Any, rel_tol: typing.SupportsFloat | typing.SupportsIndex | None = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Joint angles from backbone points (base frame): (9, 3) -> (16,); (N, 9, 3) -> (N, 16). Closed form per universal joint, |second angle| <= pi/2. rel_tol: link-length tolerance (default 1e-6). Raises InvalidArgument naming the point index and distance when the points are not a backbone.
        """
    def joints_from_cable_lengths(self, lengths, q0 = None, **options):
        """
        Joint angles from cable lengths (damped Gauss-Newton): -> (q, report).
        """
    def json_text(self) -> str:
        """
        The robot JSON text of this model.
        """
    def pitch_joint(self, k: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        index in q of pair k's -y (pitch) joint
        """
    def planar_from_arm_joints(self, q: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> numpy.typing.NDArray[numpy.float64]:
        """
        Inverse of arm_joints_from_planar: (16,) -> (8,); (N, 16) -> (N, 8). Raises if a z joint exceeds tol (rad).
        """
    def space_jacobian(self, q: typing.Any, *, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Space Jacobian J_s, twist [v; omega] in B: (16,) -> (6, 16); (N, 16) -> (N, 6, 16). out: optional float64 array of the result's shape to write into (returned).
        """
    def tip_pose(self, q: typing.Any, *, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        T_B_E(q) (eq. 1): (16,) -> (4, 4); (N, 16) -> (N, 4, 4). out: optional float64 array of the result's shape to write into (returned).
        """
    def to_json(self, path: str) -> None:
        """
        Writes the parameters to a robot JSON file.
        """
    def to_urdf(self, path: str | None = None, *, robot_name: str = 'hrm', scale: typing.SupportsFloat | typing.SupportsIndex = 0.0, effort_limit: typing.SupportsFloat | typing.SupportsIndex = 1.0, velocity_limit: typing.SupportsFloat | typing.SupportsIndex = 1.0, geometry: bool = True) -> str:
        """
        The URDF of this model (XML text; written atomically to `path` too when given).
        Joints theta_1..theta_2n (revolute, Table II order = arm_joints), links base_link, pair_<k>_cross,
        link_<k> (frame F_k, with the link's capsule as a cylinder and two spheres) and tip (T_B_E, fixed
        joint). base_link is the base frame B, driven from outside (ROS's odom -> base_link). Lengths in
        metres: scale = metres per model unit, 0 = from the model's units ("mm" -> 1e-3). Raises
        InvalidArgument for a bad option, FormatError if the file cannot be written.
        """
    def world_backbone(self, base: typing.Any, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        World backbone T_W_B(x, y, heading) P_k: base (3,) + q (16,) -> (9, 3); base (N, 3) + q (N, 16) -> (N, 9, 3).
        """
    def world_body_jacobian(self, base: typing.Any, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Ad(T_W_E^-1) world_space_jacobian: (6, 18) or (N, 6, 18).
        """
    def world_frames(self, base: typing.Any, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        World frames T_W_B F_k: (9, 4, 4) or (N, 9, 4, 4).
        """
    def world_space_jacobian(self, base: typing.Any, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        World space Jacobian for [u, r, qdot] (u forward speed, r yaw rate): (6, 18) or (N, 6, 18). Columns 0, 1: [cos h, sin h, 0, 0, 0, 0] and [y, -x, 0, 0, 0, 1]; the rest Ad(T_W_B) J_s.
        """
    def world_tip_pose(self, base: typing.Any, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        T_W_E = T_W_B(base) T_B_E(q): (4, 4) or (N, 4, 4).
        """
    def yaw_joint(self, k: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        index in q of pair k's z (yaw) joint
        """
    @property
    def base_type(self) -> str:
        """
        "differential_drive" or "fixed"
        """
    @property
    def cables(self) -> CableLayout:
        """
        the arm's CableLayout (see cable_lengths())
        """
    @property
    def half_width(self) -> float:
        """
        link half width d_w (length unit)
        """
    @property
    def home_pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        T_B_E(0), (4, 4)
        """
    @property
    def joint_limit(self) -> float:
        """
        joint angle bound (rad)
        """
    @property
    def link_length(self) -> float:
        """
        d_l (length unit)
        """
    @property
    def num_base_dofs(self) -> int:
        """
        2 for a differential-drive base, 0 for fixed
        """
    @property
    def num_dofs(self) -> int:
        """
        base + arm DOF (18 for the paper robot)
        """
    @property
    def num_joints(self) -> int:
        """
        2n arm joints
        """
    @property
    def num_points(self) -> int:
        """
        n+1 backbone points
        """
    @property
    def pair_axes(self) -> list:
        """
        per pair, its two axes in order, e.g. [('z', '-y'), ('-y', 'z'), ...]
        """
    @property
    def tip_offset(self) -> float:
        """
        last pair centre to tip (length unit)
        """
    @property
    def units(self) -> str:
        """
        length unit name
        """
    @property
    def universal_joints(self) -> int:
        """
        n, the number of universal joints
        """
    @property
    def urdf_joint_names(self) -> list[str]:
        """
        names of the URDF's revolute joints in q order: theta_1 .. theta_2n
        """
class Distance3:
    """
    Signed distance between a corner's swept body and an obstacle, with witnesses.
    """
    def __repr__(self) -> str:
        ...
    @property
    def distance(self) -> float:
        """
        signed clearance (scene unit); <= 0 means contact
        """
    @property
    def exact(self) -> bool:
        """
        True when a closed form answered (no GJK error)
        """
    @property
    def index(self) -> int:
        """
        obstacle index (nearest queries), -1 otherwise
        """
    @property
    def on_body(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        witness on the swept body, shape (3,), world
        """
    @property
    def on_obstacle(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        witness on the obstacle, shape (3,), world
        """
class CornerVolume3:
    """
    The swept body of one 3-D corner G_{i-1}, G_i, G_{i+1}: the planar centreline region of
    the paper's envelope (eq. 9) in the plane of the two segments, grown by the link radius d_w.
    Distances are distance(cover, obstacle) - d_w; exact closed forms for spheres and for
    cylinders/boxes normal to the corner plane, FCL otherwise (method='fcl': FCL throughout).
    """
    def __init__(self, previous: typing.Any, node: typing.Any, next: typing.Any, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, *, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, method: str = 'automatic', solver: str = 'libccd', gjk_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, t_from: typing.SupportsFloat | typing.SupportsIndex = 0.0, t_to: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        """
        previous, node, next: (3,) points (scene unit); both segments >= link_length (or, for a partial
        corner, as long as the travelled parts). t_from, t_to: the covered part of the slide in
        t = theta/alpha (0 <= t_from <= t_to <= 1; [0, 1] is the full corner, else two lobes).
        half_width: link radius d_w >= 0. tolerance: cover chord error (<= 0: 1e-4 link_length).
        method: 'automatic' | 'fcl'; solver: 'libccd' | 'indep' (FCL GJK); gjk_tolerance: FCL's GJK
        stopping tolerance (absolute). max_deflection: joint limit in (0, pi/2].
        """
    def __repr__(self) -> str:
        ...
    def collides(self, obstacle: typing.Any) -> bool:
        """
        True when the body touches or overlaps the obstacle.
        """
    def distance(self, obstacle: typing.Any) -> Distance3:
        """
        Signed distance to one Sphere / Cylinder / Box / Mesh (Distance3).
        """
    def part_points(self, i: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        vertices of cover part i, (N, 3) world (2 rows: a segment)
        """
    @property
    def alpha(self) -> float:
        """
        deflection (rad)
        """
    @property
    def cover_points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        cover polygon O, E1(1), ..., E1(0), shape (K+2, 3), world (2 points for alpha = 0)
        """
    @property
    def error_bound(self) -> float:
        """
        Hausdorff excess of the cover over the region
        """
    @property
    def frame(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 3]"]:
        """
        corner frame rows: origin (the node), x (incoming), y (in-plane, towards the outgoing), normal; (4, 3)
        """
    @property
    def half_width(self) -> float:
        """
        d_w
        """
    @property
    def link_length(self) -> float:
        """
        L
        """
    @property
    def part_count(self) -> int:
        """
        number of cover parts (1, or 2 lobes)
        """
    @property
    def partial(self) -> bool:
        """
        True unless [t_from, t_to] = [0, 1]
        """
    @property
    def t_from(self) -> float:
        """
        start of the covered slide (t = theta/alpha)
        """
    @property
    def t_to(self) -> float:
        """
        end of the covered slide
        """
class CollisionWorld3:
    """
    Obstacles prepared once (FCL dynamic AABB tree broad phase) for nearest-obstacle queries.
    Obstacle order (the indices results report): scene.obstacles, then `obstacles`, then the
    rows of spheres, boxes, cylinders.
    """
    def __init__(self, scene: typing.Any = None, *, obstacles: typing.Any = None, spheres: typing.Any = None, boxes: typing.Any = None, cylinders: typing.Any = None) -> None:
        """
        scene: a Scene3 (mesh files are read). obstacles: list of Sphere/Cylinder/Box/Mesh.
        spheres: (M, 4) [x, y, z, radius]; boxes: (M, 6) [center, size] (axis-aligned) or (M, 15)
        [center, size, rotation 3x3 row-major]; cylinders: (M, 8) [center, axis, radius, length].
        """
    def __len__(self) -> int:
        ...
    def collides(self, corner: CornerVolume3) -> bool:
        """
        True when the body touches or overlaps any obstacle.
        """
    def distances(self, corner: CornerVolume3) -> dict:
        """
        Distances to every obstacle: dict of arrays distance (M,), index (M,), on_body (M, 3),
        on_obstacle (M, 3), exact (M,).
        """
    def nearest(self, corner: CornerVolume3) -> Distance3:
        """
        Nearest obstacle to the corner's body (broad phase).
        """
    def nearest_naive(self, corner: CornerVolume3) -> Distance3:
        """
        Same by the loop over all obstacles.
        """
    def nearest_point(self, points: typing.Any, cutoff: typing.SupportsFloat | typing.SupportsIndex = ...) -> dict:
        """
        Nearest obstacle to each point, exactly (C++ nearest_point): dict of arrays distance (N,)
        (signed for solids, unsigned for open meshes; +inf with index -1 when nothing is nearer than
        cutoff), index (N,), on_body (N, 3) (the points), on_obstacle (N, 3), exact (N,).
        """
    @property
    def size(self) -> int:
        """
        number of obstacles
        """
class MotionSweep3:
    """
    The set swept by all links of a 3-D follow-the-leader motion (node chain `path`, tip from
    path[links] to the last node, or the arcs [tip_from, tip_to] from path[0]) as conservative
    cover pieces: corners (in their plane), partial-corner lobes, straddle hulls, segments.
    Distances are never larger than the true clearance of the moving capsules and at most
    error_bound + guard smaller (guard only on GJK answers).
    """
    def __init__(self, path: typing.Any, links: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, *, tip_from: typing.SupportsFloat | typing.SupportsIndex = ..., tip_to: typing.SupportsFloat | typing.SupportsIndex = ..., tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, method: str = 'automatic', solver: str = 'libccd', gjk_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> None:
        """
        path: (K, 3) node chain (the start backbone's links+1 points, then the tip's nodes; any spacing).
        half_width: link radius d_w. tip_from, tip_to: tip arcs from path[0] (NaN: the whole motion).
        tolerance: cover excess (<= 0: 1e-4 link_length). method/solver/gjk_tolerance as CornerVolume3.
        """
    def distance(self, obstacle: typing.Any) -> dict:
        """
        Signed distance to one obstacle: dict distance, obstacle (-1), piece, on_body, on_obstacle, exact.
        """
    def piece_kind(self, i: typing.SupportsInt | typing.SupportsIndex) -> str:
        """
        'corner' | 'lobe' | 'hull' | 'segment'
        """
    def piece_node(self, i: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        node of a corner or lobe piece, else -1
        """
    def piece_points(self, i: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        vertices of piece i, (N, 3) world
        """
    @property
    def error_bound(self) -> float:
        """
        largest piece excess over the true sweep
        """
    @property
    def guard(self) -> float:
        """
        subtracted from every GJK answer
        """
    @property
    def half_width(self) -> float:
        """
        d_w
        """
    @property
    def piece_count(self) -> int:
        """
        number of pieces
        """
    @property
    def stats(self) -> dict:
        """
        piece counts: dict full_corners, partial_corners, segments, straddle_hulls
        """
class ReferenceResult3:
    """
    A 3-D tip reference path (see plan_reference3). Lengths in the scene's unit.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def cost(self) -> float:
        """
        cost J of the returned path
        """
    @property
    def evaluations(self) -> int:
        """
        PS-ABC cost evaluations
        """
    @property
    def floor_arc(self) -> float:
        """
        arc length from waypoints[0] where the path first leaves the base plane (length if never)
        """
    @property
    def found(self) -> bool:
        """
        a collision-free path for the tip ball obeying the base-plane rule was found
        """
    @property
    def grid_cells(self) -> int:
        """
        grid cells the search touched
        """
    @property
    def grid_cost(self) -> float:
        """
        cost J of the grid path (0 if none)
        """
    @property
    def grid_evaluations(self) -> int:
        """
        exact clearance evaluations of cells
        """
    @property
    def iterations(self) -> int:
        """
        PS-ABC iterations run
        """
    @property
    def length(self) -> float:
        """
        path length
        """
    @property
    def max_turn_per_link(self) -> float:
        """
        largest turning within one link length of arc (rad)
        """
    @property
    def message(self) -> str:
        """
        why nothing was found, or notes
        """
    @property
    def method(self) -> str:
        """
        "grid", "psabc", "scene" or "" (nothing found)
        """
    @property
    def min_clearance(self) -> float:
        """
        min_distance - half_width
        """
    @property
    def min_distance(self) -> float:
        """
        smallest distance from the path to any obstacle (within 1e-3 link_length, refined locally)
        """
    @property
    def off_plane_budget(self) -> float:
        """
        longest off-plane end allowed (0.9 links link_length, less what the start spends)
        """
    @property
    def time_ms(self) -> float:
        """
        wall-clock time of the call (ms)
        """
    @property
    def tip_radius(self) -> float:
        """
        radius of the tip ball kept clear (half_width + margin)
        """
    @property
    def waypoints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (M, 3) waypoints: the start tip first, the target (or a free point within tolerance) last
        """
    @property
    def z0(self) -> float:
        """
        height of the base plane (start_backbone[0])
        """
class SweepRegion:
    """
    A conservative cover of a swept link centreline
    (polygons and segments) with the capsule radius. Distances against it are never larger than the true
    clearance of the moving capsules and at most error_bound (+ rounding) smaller; a contact is never
    reported as clearance > 0.
    """
    def arc_clearance(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius: typing.SupportsFloat | typing.SupportsIndex, start: typing.SupportsFloat | typing.SupportsIndex, end: typing.SupportsFloat | typing.SupportsIndex, witnesses: bool = False) -> typing.Any:
        """
        Signed clearance of an arc wall, counter-clockwise from start to end (rad) as in the scene format.
        """
    def circle_clearance(self, circles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], witnesses: bool = False) -> typing.Any:
        """
        Signed clearance of many solid discs: circles (M, 3) rows [x, y, radius] -> distances (M,)
        (negative: overlap); with witnesses=True also on_body (M, 2) and on_other (M, 2).
        """
    def polygon_clearance(self, polygon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], witnesses: bool = False) -> typing.Any:
        """
        Signed clearance of a solid simple polygon (N, 2), N >= 3.
        """
    def polyline_clearance(self, polyline: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], witnesses: bool = False) -> typing.Any:
        """
        Signed clearance of a polyline wall (N, 2), N >= 2.
        """
    @property
    def error_bound(self) -> float:
        """
        largest Hausdorff excess of the cover over the true centreline sweep
        """
    @property
    def half_width(self) -> float:
        """
        capsule radius d_w
        """
    @property
    def pieces(self) -> list:
        """
        the cover's pieces: (M_i, 2) polygons (or 2-row segments), world frame
        """
class TrajectoryLimits:
    """
    Limits of a trajectory (formats.md `limits`): each optional (None: not enforced), > 0 when given; lengths in the plan's unit per second, angles rad.
    """
    @staticmethod
    def defaults(units: str = 'mm') -> TrajectoryLimits:
        """
        The documented defaults (the paper's 0.8 m/s base; assumed joint and cable limits), in `units`.
        """
    def __init__(self, base_speed: typing.SupportsFloat | typing.SupportsIndex | None = None, base_acceleration: typing.SupportsFloat | typing.SupportsIndex | None = None, base_yaw_rate: typing.SupportsFloat | typing.SupportsIndex | None = None, tip_speed: typing.SupportsFloat | typing.SupportsIndex | None = None, tip_acceleration: typing.SupportsFloat | typing.SupportsIndex | None = None, joint_rate: typing.SupportsFloat | typing.SupportsIndex | None = None, joint_acceleration: typing.SupportsFloat | typing.SupportsIndex | None = None, cable_rate: typing.SupportsFloat | typing.SupportsIndex | None = None, control_period: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> None:
        """
        Limits; the ones not given are not enforced (TrajectoryLimits.defaults() has the documented defaults).
        """
    def __repr__(self) -> str:
        ...
    def problem(self, units: str = 'mm') -> str:
        """
        '' when valid, else the first problem.
        """
    def validate(self, units: str = 'mm') -> None:
        """
        Raises InvalidArgument when not valid.
        """
    @property
    def base_acceleration(self) -> float | None:
        """
        |u_dot| (length/s^2) or None
        """
    @base_acceleration.setter
    def base_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def base_speed(self) -> float | None:
        """
        |u| (length/s) or None
        """
    @base_speed.setter
    def base_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def base_yaw_rate(self) -> float | None:
        """
        |r| (rad/s) or None
        """
    @base_yaw_rate.setter
    def base_yaw_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def cable_rate(self) -> float | None:
        """
        every |cable rate| (length/s) or None
        """
    @cable_rate.setter
    def cable_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def control_period(self) -> float:
        """
        sample step (s)
        """
    @control_period.setter
    def control_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_acceleration(self) -> float | None:
        """
        every |arm joint acceleration| (rad/s^2) or None
        """
    @joint_acceleration.setter
    def joint_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def joint_rate(self) -> float | None:
        """
        every |arm joint rate| (rad/s) or None
        """
    @joint_rate.setter
    def joint_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def tip_acceleration(self) -> float | None:
        """
        |s_ddot| (length/s^2) or None
        """
    @tip_acceleration.setter
    def tip_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def tip_speed(self) -> float | None:
        """
        |s_dot| (length/s) or None
        """
    @tip_speed.setter
    def tip_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
class TrajectoryRecord:
    """
    A trajectory as its file holds it (hrmplan-trajectory/1): samples at the control period.
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def arrays(self) -> dict:
        """
        The samples as numpy arrays: t, s, s_dot, s_ddot (N,), base (N, 3), base_velocity (N, 2), arm_joints and arm_joint_rates (N, 2 links), cable_lengths and cable_rates (N, cables).
        """
    @property
    def duration(self) -> float:
        """
        total time (s)
        """
    @property
    def limits(self) -> TrajectoryLimits:
        """
        the limits it was made under
        """
    @property
    def robot(self) -> PlanarRobot:
        """
        the plan's robot (PlanarRobot)
        """
    @property
    def units(self) -> str:
        """
        length unit
        """
class Trajectory:
    """
    A timed plan (planning/trajectory.hpp): immutable; sample(t) at any t, samples() at the control period.
    """
    default_max_samples: typing.ClassVar[int] = 2000000
    def __repr__(self) -> str:
        ...
    def sample(self, t: typing.Any) -> dict:
        """
        The motion at time t (s; clamped to [0, duration]): a dict with t, s, s_dot, s_ddot, base [x, y, heading], base_velocity [u, r], arm_joints, arm_joint_rates, cable_lengths, cable_rates; for an array t every entry gets a leading N axis.
        """
    def samples(self, max_samples: typing.SupportsInt | typing.SupportsIndex = 2000000) -> TrajectoryRecord:
        """
        The samples at the control period (TrajectoryRecord; .arrays() gives numpy arrays). Raises InvalidArgument, naming the duration, when there would be more than max_samples.
        """
    @property
    def dimension(self) -> int:
        """
        2 for a planar plan's trajectory, 3 for a 3-D plan's
        """
    @property
    def duration(self) -> float:
        """
        total time (s)
        """
    @property
    def limits(self) -> TrajectoryLimits:
        """
        the limits it was made under
        """
    @property
    def passages(self) -> list[float]:
        """
        tip arc lengths s where a backbone point passes a node (the derivatives jump there)
        """
    @property
    def robot(self) -> PlanarRobot:
        """
        the plan's robot
        """
    @property
    def sample_count(self) -> int:
        """
        how many samples samples() gives, without making them
        """
    @property
    def sample_times(self) -> list[float]:
        """
        0, T, 2T, ... and duration (s); raises past Trajectory.default_max_samples
        """
    @property
    def units(self) -> str:
        """
        the plan's length unit
        """
class TrajectoryTable:
    """
    A Trajectory tabulated for playback (planning/trajectory_table.hpp): quintic Hermite pieces of the exact motion, each checked at its midpoint; sample(t) about 10x faster than Trajectory.sample, within `tolerance` (rad, x L for lengths).
    """
    def __init__(self, trajectory: Trajectory, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def sample(self, t: typing.Any) -> dict:
        """
        As Trajectory.sample, from the tables.
        """
    @property
    def capped_segments(self) -> int:
        """
        segments kept at the depth cap (12 halvings) still beyond the tolerance
        """
    @property
    def duration(self) -> float:
        """
        total time (s)
        """
    @property
    def max_angle_error(self) -> float:
        """
        largest midpoint deviation of an angle from Trajectory.sample (rad)
        """
    @property
    def max_length_error(self) -> float:
        """
        largest midpoint deviation of a length (plan unit)
        """
    @property
    def segments(self) -> int:
        """
        number of polynomial pieces
        """
    @property
    def tolerance(self) -> float:
        """
        the tolerance it was built with (rad, x L for lengths)
        """
    @property
    def within_tolerance(self) -> bool:
        """
        True when no segment hit the depth cap beyond the tolerance
        """
class LimitPeak:
    """
    The peak use of one limit (planning/trajectory_usage.hpp).
    """
    def __repr__(self) -> str:
        ...
    @property
    def index(self) -> int:
        """
        the joint or cable (-1 for the base and the tip)
        """
    @property
    def ratio(self) -> float:
        """
        peak |value| / limit (1 = at the limit)
        """
    @property
    def t(self) -> float:
        """
        time of the sample where it occurs (s)
        """
class TrajectoryUsage:
    """
    The peak use of every limit a trajectory record sets (None: not set): rates over the samples, accelerations as changes between consecutive samples over limit x control_period.
    """
    def as_dict(self) -> dict:
        """
        The set limits' peaks as {name: {'ratio', 't', 'index'}} (JSON-ready).
        """
    def worst(self) -> tuple[LimitPeak, str]:
        """
        (LimitPeak, name): the largest ratio of the set limits and its key (e.g. 'joint_rate'); name '' when none is set.
        """
    @property
    def base_acceleration(self) -> LimitPeak | None:
        ...
    @property
    def base_speed(self) -> LimitPeak | None:
        ...
    @property
    def base_yaw_rate(self) -> LimitPeak | None:
        ...
    @property
    def cable_rate(self) -> LimitPeak | None:
        ...
    @property
    def joint_acceleration(self) -> LimitPeak | None:
        ...
    @property
    def joint_rate(self) -> LimitPeak | None:
        ...
    @property
    def tip_acceleration(self) -> LimitPeak | None:
        ...
    @property
    def tip_speed(self) -> LimitPeak | None:
        ...
def arc_node_chain(center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius: typing.SupportsFloat | typing.SupportsIndex, start: typing.SupportsFloat | typing.SupportsIndex, span: typing.SupportsFloat | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Nodes (K, 2) of a circular arc cut into chords of one link length (Fig. 7d), from angle start over span (rad).
    """
def arm_joints_of_backbone(model: ..., backbone: typing.Any, heading: typing.SupportsFloat | typing.SupportsIndex, z0: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    The arm joints (2 links) of a world backbone ((links+1, 3)) in the base frame [Rz(heading), (x0, y0, z0)]: the model's backbone inverse.
    """
def backbone_of_arm_joints(model: ..., base: typing.Any, z0: typing.SupportsFloat | typing.SupportsIndex, arm_joints: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
    """
    The world backbone ((n+1, 3)) of arm joints from the base frame [Rz(base[2]), (base[0], base[1], z0)].
    """
def cable_jacobian(layout: CableLayout, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Analytic Jacobian J_L_q = dL/dq of the cable lengths.
    
    q: (2n,) or (N, 2n) joint angles (rad). Returns (m, 2n) or (N, m, 2n) (length unit per rad);
    entry (c, i) is 0 unless cable c crosses joint i // 2.
    """
def cable_length_rates(layout: CableLayout, q: typing.Any, q_dot: typing.Any) -> tuple:
    """
    Cable lengths at q and their rates J_L_q q_dot, crossing by crossing (no Jacobian formed).
    
    q, q_dot: (2n,) or (N, 2n) joint angles (rad) and rates (rad/s). Returns (lengths, rates), each
    (m,) or (N, m) (length unit, length unit / s).
    """
def cable_lengths(layout: CableLayout, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Cable lengths (sum of eq. (4) over the joints each cable crosses).
    
    q: (2n,) or (N, 2n) arm joint angles (rad) in Table II order; n is q.shape[-1] / 2.
    Returns (m,) or (N, m) lengths in the layout's unit. Frames and hole angles: see the README.
    """
def chain_corner_distances(nodes: typing.Any, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, world: CollisionWorld3, *, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, method: str = 'automatic', solver: str = 'libccd', gjk_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> dict:
    """
    Nearest obstacle of `world` to every interior node's corner body of the node chain `nodes` (K, 3):
    dict of arrays distance (K-2,), index (K-2,), on_body (K-2, 3), on_obstacle (K-2, 3), exact (K-2,).
    Corner k sits at node k + 1; both its segments must be >= link_length.
    """
def chain_safety_envelopes(nodes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, samples: typing.SupportsInt | typing.SupportsIndex = 200, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> numpy.typing.NDArray[numpy.float64]:
    """
    E1 (half_width = 0) or E2 of every interior node of a node chain (Fig. 7c), in the world frame:
    nodes (K, 2) -> (K - 2, samples, 2). Each node's |deflection| must be <= max_deflection. Valid as the
    motion's envelope when every segment is at least one link long; see link_sweep for any chain.
    """
def chain_swept_regions(nodes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, samples: typing.SupportsInt | typing.SupportsIndex = 200, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> list:
    """
    Every interior node's C_p polygon (list of (M_i, 2) arrays, world frame); their union is the chain's region.
    """
@typing.overload
def check_plan_matches_scene(plan: Plan, scene: Scene, plan_source: str = '<plan>') -> None:
    """
    Raises FormatError when the plan's units or robot (links, link_length, half_width) differ from the scene's.
    """
@typing.overload
def check_plan_matches_scene(plan: Plan3, scene: Scene3, plan_source: str = '<plan>') -> None:
    ...
def corner_sweep(alpha: typing.SupportsFloat | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> SweepRegion:
    """
    Swept body of one corner (paper frame) as a SweepRegion; tolerance <= 0 means 1e-4 link_length.
    """
def envelope_area(alpha: typing.SupportsFloat | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> float:
    """
    Exact area of C_p (closed form), in squared length units; 3 pi L^2 / 32 at alpha = pi/2, half_width = 0.
    """
def evaluate_reference_path(path: typing.Any, start: typing.Any, target: typing.Any, *, circles: typing.Any = None, polygons: typing.Any = None, arcs: typing.Any = None, polylines: typing.Any = None, link_length: typing.SupportsFloat | typing.SupportsIndex = 128.5, half_width: typing.SupportsFloat | typing.SupportsIndex = 25.0, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, tip_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, clearance_band: typing.SupportsFloat | typing.SupportsIndex = -1.0, w_clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05, w_excess: typing.SupportsFloat | typing.SupportsIndex = 20.0, turn_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.8) -> ReferenceCost:
    """
    The reference cost J of an (M, 2) path in the scene given as in plan_reference -> ReferenceCost (feasible: the tip disc is clear along the whole path; min_distance exact).
    """
def follow_the_leader_backbone(path: typing.Any, links: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, s: typing.Any, spacing: NodeSpacing = ..., max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Backbones of the follow-the-leader motion of `path` ((K, 2)) at tip arc lengths `s` from path[links]: (links+1, 2) for a number, (N, links+1, 2) for an (N,) array. spacing and max_deflection as in FollowTheLeader.
    """
@typing.overload
def format_plan(plan: Plan) -> str:
    """
    The JSON text of a plan.
    """
@typing.overload
def format_plan(plan: Plan3) -> str:
    """
    The JSON text of a 3-D plan.
    """
@typing.overload
def format_scene(scene: Scene) -> str:
    """
    The JSON text of a scene.
    """
@typing.overload
def format_scene(scene: Scene3) -> str:
    ...
def format_trajectory(record: TrajectoryRecord) -> str:
    """
    The JSON text of a trajectory record.
    """
def format_trajectory_csv(record: TrajectoryRecord) -> str:
    """
    CSV text: one row per sample, a header naming each column with its unit.
    """
def joints_from_cable_lengths(layout: CableLayout, lengths: typing.Any, q0: typing.Any = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 100, residual_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, initial_damping: typing.SupportsFloat | typing.SupportsIndex = 0.001, max_step: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> tuple:
    """
    Joint angles from cable lengths (damped Gauss-Newton / Levenberg-Marquardt).
    
    lengths: (m,) or (N, m) target lengths (length unit, finite, >= 0).
    q0: start, (2n,) (used for every row) or (N, 2n); default zeros with n = layout.min_universal_joints().
    residual_tolerance <= 0 picks 64 eps sqrt(m) max(1, max L*, 2 h n).
    Returns (q, report) with q (2n,) and a CableInverseReport, or (q (N, 2n), list of N reports).
    Non-convergence (unreachable lengths, start too far) is reported, not raised.
    """
def kinematics_isa() -> str:
    """
    The SIMD kernel the double kinematics uses: 'avx512', 'avx2' or 'baseline'.
    """
def link_sweep(path: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], links: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, tip_from: typing.SupportsFloat | typing.SupportsIndex | None = None, tip_to: typing.SupportsFloat | typing.SupportsIndex | None = None, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> SweepRegion:
    """
    Swept body of the whole follow-the-leader motion of a node chain path (K, 2) (base first,
    path[0..links] the start backbone), optionally only for tip arc lengths in [tip_from, tip_to], measured
    from path[0] (FollowTheLeader.start_arc + s; any node spacing after the start backbone). Correct
    for every link, including links that straddle two nodes after short segments. tolerance <= 0 means
    1e-4 link_length. Returns a SweepRegion for the clearance queries.
    """
def max_expanded_size(robot: PlanarRobot) -> float:
    """
    The maximum expanded size (L/2) tan(alpha_max/2) + d_w, alpha_max = min(joint_limit, pi/2): 89.25 for the paper's robot (scene unit).
    """
def max_incursion(alpha: typing.Any, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> typing.Any:
    """
    Deepest incursion of the body into the inner side of a corner, from the corner along the
    inner bisector: (L/2) tan(alpha/2) + half_width (89.25 for L = 128.5, d_w = 25, alpha = pi/2), or
    half_width / cos(alpha/2) when the offset lines meet beyond E2 (half_width > 1.2 L).
    
    alpha: a float or an array of any shape (radians, each in [0, max_deflection]); returns the same
    shape. Lengths in the scene's unit.
    """
def motion_clearance(sweep: MotionSweep3, world: CollisionWorld3, *, naive: bool = False) -> dict:
    """
    Nearest obstacle of `world` to the swept motion (broad phase; naive=True: loop over everything):
    dict distance (signed; +inf for an empty world), obstacle, piece, on_body (3,), on_obstacle (3,), exact.
    Stops at the first contact found.
    """
def parse_limits(text: str, source_name: str = '<limits>') -> TrajectoryLimits:
    """
    Parses limits JSON text.
    """
def parse_plan(text: str, source_name: str = '<plan>', scene: typing.Any = None) -> typing.Any:
    """
    Parses plan JSON text: a Plan or a Plan3 (told apart by the path's points).
    """
def parse_scene(text: str, source_name: str = '<scene>') -> typing.Any:
    """
    Parses scene JSON text; `source_name` names it in errors (and is where mesh paths are relative to).
    """
def parse_trajectory(text: str, source_name: str = '<trajectory>') -> TrajectoryRecord:
    """
    Parses trajectory JSON text.
    """
def plan(scene: typing.Any, *, method: str = 'dse', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex | None = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 20000, max_backtracks: typing.SupportsInt | typing.SupportsIndex = 400, max_nodes: typing.SupportsInt | typing.SupportsIndex = -1, delta_theta: typing.SupportsFloat | typing.SupportsIndex = 0.0261799387799, tries: typing.SupportsInt | typing.SupportsIndex = 60, clearance_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, joint_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0872664625997, sweep_tolerance: typing.SupportsFloat | typing.SupportsIndex = -1.0, look_ahead: bool = True, look_ahead_tries: typing.SupportsInt | typing.SupportsIndex = 6, verify: bool = True, reference_time_limit: typing.SupportsFloat | typing.SupportsIndex = -1.0, desired_clearance: typing.SupportsFloat | typing.SupportsIndex = -1.0, max_speed_gain: typing.SupportsFloat | typing.SupportsIndex = 20.0, rank_candidates: typing.SupportsInt | typing.SupportsIndex = -1, optimize_moves: typing.SupportsInt | typing.SupportsIndex = -1, optimize_run: typing.SupportsInt | typing.SupportsIndex = -1, frame_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, frames: bool = True, arm_joints: bool = True) -> typing.Any:
    """
    Plans a scene (a Scene, a Scene3 or a scene file path) and returns the Plan (hrmplan-plan/1), or the Plan3 of a 3-D scene: status, message, path, frames every frame_step of tip travel (<= 0: half a link) with per-frame arm_joints (2 per link; planar scenes: the planar angles on the arm's pitch joints; 3-D: also the cable lengths, both turned off by arm_joints=False) and stats. Never raises for a plan that cannot be found; the GIL is released while planning. Options (keyword only): method 'dse' (dynamic safety envelopes, obstacles at true size) or 'expanded' (obstacles and walls grown by the maximum expanded size, centreline checks: the paper's Fig. 11b baseline); seed (reference optimiser); time_limit (s, whole call; None: 10 s for a planar scene, 120 s for a 3-D one, as hrmplan plan); max_iterations (candidate node evaluations); max_backtracks; max_nodes (< 0: automatic); delta_theta (rad, rotation step of the next node about the tip node); tries (T, rotations each way); clearance_margin (scene unit, < 0: 0.01 link_length); joint_margin (rad, preferred room to the joint limit, the objective's; the hard floor is 1e-4); desired_clearance (scene unit, < 0: 0.15 link_length: larger clearance preferred up to it); max_speed_gain (speed gains above it penalised); rank_candidates (extra candidates ranked per node, 0: first fit, < 0: 16 planar, 8 in 3-D); optimize_moves (post-optimisation moves, 0: none, < 0: 5000 planar, 200 in 3-D); optimize_run (most nodes a run move of the post-optimisation moves together, 0: node pairs only, < 0: 3 planar, 0 in 3-D); sweep_tolerance (scene unit, < 0: 0.001 link_length); look_ahead; look_ahead_tries; verify (re-verify the whole motion before returning reached); reference_time_limit (s, an explicit budget of the reference planner, capped by what is left of time_limit; < 0, the default: automatic, the rest of time_limit).
    """
def plan_arm(robot: PlanarRobot, units: str = 'mm') -> ...:
    """
    The arm model a plan's robot block means: one universal joint per link, tip one link beyond, Table II pairs.
    """
def plan_dse(scene: typing.Any, *, method: str = 'dse', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex | None = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 20000, max_backtracks: typing.SupportsInt | typing.SupportsIndex = 400, max_nodes: typing.SupportsInt | typing.SupportsIndex = -1, delta_theta: typing.SupportsFloat | typing.SupportsIndex = 0.0261799387799, tries: typing.SupportsInt | typing.SupportsIndex = 60, clearance_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, joint_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0872664625997, sweep_tolerance: typing.SupportsFloat | typing.SupportsIndex = -1.0, look_ahead: bool = True, look_ahead_tries: typing.SupportsInt | typing.SupportsIndex = 6, verify: bool = True, reference_time_limit: typing.SupportsFloat | typing.SupportsIndex = -1.0, desired_clearance: typing.SupportsFloat | typing.SupportsIndex = -1.0, max_speed_gain: typing.SupportsFloat | typing.SupportsIndex = 20.0, rank_candidates: typing.SupportsInt | typing.SupportsIndex = -1, optimize_moves: typing.SupportsInt | typing.SupportsIndex = -1, optimize_run: typing.SupportsInt | typing.SupportsIndex = -1) -> typing.Any:
    """
    Plans a scene (a Scene, a Scene3 or a scene file path) and returns the PlannerResult, or the PlannerResult3 of a 3-D scene (node chain and diagnostics). Never raises for a plan that cannot be found (status failed, message says why and where); raises InvalidArgument / FormatError for bad input. The GIL is released while planning. Options (keyword only): method 'dse' (dynamic safety envelopes, obstacles at true size) or 'expanded' (obstacles and walls grown by the maximum expanded size, centreline checks: the paper's Fig. 11b baseline); seed (reference optimiser); time_limit (s, whole call; None: 10 s for a planar scene, 120 s for a 3-D one, as hrmplan plan); max_iterations (candidate node evaluations); max_backtracks; max_nodes (< 0: automatic); delta_theta (rad, rotation step of the next node about the tip node); tries (T, rotations each way); clearance_margin (scene unit, < 0: 0.01 link_length); joint_margin (rad, preferred room to the joint limit, the objective's; the hard floor is 1e-4); desired_clearance (scene unit, < 0: 0.15 link_length: larger clearance preferred up to it); max_speed_gain (speed gains above it penalised); rank_candidates (extra candidates ranked per node, 0: first fit, < 0: 16 planar, 8 in 3-D); optimize_moves (post-optimisation moves, 0: none, < 0: 5000 planar, 200 in 3-D); optimize_run (most nodes a run move of the post-optimisation moves together, 0: node pairs only, < 0: 3 planar, 0 in 3-D); sweep_tolerance (scene unit, < 0: 0.001 link_length); look_ahead; look_ahead_tries; verify (re-verify the whole motion before returning reached); reference_time_limit (s, an explicit budget of the reference planner, capped by what is left of time_limit; < 0, the default: automatic, the rest of time_limit).
    """
def plan_file(scene_path: os.PathLike | str | bytes, out_path: os.PathLike | str | bytes, *, method: str = 'dse', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex | None = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 20000, max_backtracks: typing.SupportsInt | typing.SupportsIndex = 400, max_nodes: typing.SupportsInt | typing.SupportsIndex = -1, delta_theta: typing.SupportsFloat | typing.SupportsIndex = 0.0261799387799, tries: typing.SupportsInt | typing.SupportsIndex = 60, clearance_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, joint_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0872664625997, sweep_tolerance: typing.SupportsFloat | typing.SupportsIndex = -1.0, look_ahead: bool = True, look_ahead_tries: typing.SupportsInt | typing.SupportsIndex = 6, verify: bool = True, reference_time_limit: typing.SupportsFloat | typing.SupportsIndex = -1.0, desired_clearance: typing.SupportsFloat | typing.SupportsIndex = -1.0, max_speed_gain: typing.SupportsFloat | typing.SupportsIndex = 20.0, rank_candidates: typing.SupportsInt | typing.SupportsIndex = -1, optimize_moves: typing.SupportsInt | typing.SupportsIndex = -1, optimize_run: typing.SupportsInt | typing.SupportsIndex = -1, frame_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, frames: bool = True, arm_joints: bool = True) -> typing.Any:
    """
    Reads a scene file (planar or 3-D), plans it (see plan()) and writes the plan file atomically (also when the plan failed: status failed and why). Returns the Plan. Bad input (unreadable file, schema error, bad option) raises FormatError / InvalidArgument before anything is written.
    """
def plan_frames(path: typing.Any, links: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, step: typing.SupportsFloat | typing.SupportsIndex = 0.0, cable_lengths: bool = False) -> typing.Any:
    """
    Frames of the motion of `path`, every `step` (default half a link) plus the end: a list of PlanFrame for a (K, 2) path, of PlanFrame3 (with arm_joints, and cable_lengths when asked) for a (K, 3) path.
    """
@typing.overload
def plan_local(scene: Scene, reference: typing.Any, *, method: str = 'dse', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex | None = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 20000, max_backtracks: typing.SupportsInt | typing.SupportsIndex = 400, max_nodes: typing.SupportsInt | typing.SupportsIndex = -1, delta_theta: typing.SupportsFloat | typing.SupportsIndex = 0.0261799387799, tries: typing.SupportsInt | typing.SupportsIndex = 60, clearance_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, joint_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0872664625997, sweep_tolerance: typing.SupportsFloat | typing.SupportsIndex = -1.0, look_ahead: bool = True, look_ahead_tries: typing.SupportsInt | typing.SupportsIndex = 6, verify: bool = True, desired_clearance: typing.SupportsFloat | typing.SupportsIndex = -1.0, max_speed_gain: typing.SupportsFloat | typing.SupportsIndex = 20.0, rank_candidates: typing.SupportsInt | typing.SupportsIndex = -1, optimize_moves: typing.SupportsInt | typing.SupportsIndex = -1, optimize_run: typing.SupportsInt | typing.SupportsIndex = -1) -> PlannerResult:
    """
    Algorithm 1 alone (prediction + update + verification) on a planar scene and a given tip reference, shape (M, 2): what bench_planner times as local planning. Returns the PlannerResult(3); never raises for a plan that cannot be found. The GIL is released. Options (keyword only): method 'dse' (dynamic safety envelopes, obstacles at true size) or 'expanded' (obstacles and walls grown by the maximum expanded size, centreline checks: the paper's Fig. 11b baseline); seed (reference optimiser); time_limit (s, whole call; None: 10 s for a planar scene, 120 s for a 3-D one, as hrmplan plan); max_iterations (candidate node evaluations); max_backtracks; max_nodes (< 0: automatic); delta_theta (rad, rotation step of the next node about the tip node); tries (T, rotations each way); clearance_margin (scene unit, < 0: 0.01 link_length); joint_margin (rad, preferred room to the joint limit, the objective's; the hard floor is 1e-4); desired_clearance (scene unit, < 0: 0.15 link_length: larger clearance preferred up to it); max_speed_gain (speed gains above it penalised); rank_candidates (extra candidates ranked per node, 0: first fit, < 0: 16 planar, 8 in 3-D); optimize_moves (post-optimisation moves, 0: none, < 0: 5000 planar, 200 in 3-D); optimize_run (most nodes a run move of the post-optimisation moves together, 0: node pairs only, < 0: 3 planar, 0 in 3-D); sweep_tolerance (scene unit, < 0: 0.001 link_length); look_ahead; look_ahead_tries; verify (re-verify the whole motion before returning reached); reference_time_limit (s, an explicit budget of the reference planner, capped by what is left of time_limit; < 0, the default: automatic, the rest of time_limit).
    """
@typing.overload
def plan_local(scene: Scene3, reference: typing.Any, *, method: str = 'dse', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex | None = None, max_iterations: typing.SupportsInt | typing.SupportsIndex = 20000, max_backtracks: typing.SupportsInt | typing.SupportsIndex = 400, max_nodes: typing.SupportsInt | typing.SupportsIndex = -1, delta_theta: typing.SupportsFloat | typing.SupportsIndex = 0.0261799387799, tries: typing.SupportsInt | typing.SupportsIndex = 60, clearance_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, joint_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0872664625997, sweep_tolerance: typing.SupportsFloat | typing.SupportsIndex = -1.0, look_ahead: bool = True, look_ahead_tries: typing.SupportsInt | typing.SupportsIndex = 6, verify: bool = True, desired_clearance: typing.SupportsFloat | typing.SupportsIndex = -1.0, max_speed_gain: typing.SupportsFloat | typing.SupportsIndex = 20.0, rank_candidates: typing.SupportsInt | typing.SupportsIndex = -1, optimize_moves: typing.SupportsInt | typing.SupportsIndex = -1, optimize_run: typing.SupportsInt | typing.SupportsIndex = -1) -> PlannerResult3:
    """
    Algorithm 1 alone in space on a 3-D scene and a given tip reference, shape (M, 3) (planning/dse_planner3.hpp: candidates turned in a cone, the base-plane rule, all 2 links arm joints). Returns the PlannerResult(3); never raises for a plan that cannot be found. The GIL is released. Options (keyword only): method 'dse' (dynamic safety envelopes, obstacles at true size) or 'expanded' (obstacles and walls grown by the maximum expanded size, centreline checks: the paper's Fig. 11b baseline); seed (reference optimiser); time_limit (s, whole call; None: 10 s for a planar scene, 120 s for a 3-D one, as hrmplan plan); max_iterations (candidate node evaluations); max_backtracks; max_nodes (< 0: automatic); delta_theta (rad, rotation step of the next node about the tip node); tries (T, rotations each way); clearance_margin (scene unit, < 0: 0.01 link_length); joint_margin (rad, preferred room to the joint limit, the objective's; the hard floor is 1e-4); desired_clearance (scene unit, < 0: 0.15 link_length: larger clearance preferred up to it); max_speed_gain (speed gains above it penalised); rank_candidates (extra candidates ranked per node, 0: first fit, < 0: 16 planar, 8 in 3-D); optimize_moves (post-optimisation moves, 0: none, < 0: 5000 planar, 200 in 3-D); optimize_run (most nodes a run move of the post-optimisation moves together, 0: node pairs only, < 0: 3 planar, 0 in 3-D); sweep_tolerance (scene unit, < 0: 0.001 link_length); look_ahead; look_ahead_tries; verify (re-verify the whole motion before returning reached); reference_time_limit (s, an explicit budget of the reference planner, capped by what is left of time_limit; < 0, the default: automatic, the rest of time_limit).
    """
@typing.overload
def plan_reference(start: typing.Any, target: typing.Any, *, circles: typing.Any = None, polygons: typing.Any = None, arcs: typing.Any = None, polylines: typing.Any = None, link_length: typing.SupportsFloat | typing.SupportsIndex = 128.5, half_width: typing.SupportsFloat | typing.SupportsIndex = 25.0, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, tolerance: typing.SupportsFloat | typing.SupportsIndex = 5.0, method: str = 'auto', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex = 10.0, max_iterations: typing.SupportsInt | typing.SupportsIndex = 60, population: typing.SupportsInt | typing.SupportsIndex = 16, waypoints: typing.SupportsInt | typing.SupportsIndex = 0, tip_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, clearance_band: typing.SupportsFloat | typing.SupportsIndex = -1.0, w_clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05, w_excess: typing.SupportsFloat | typing.SupportsIndex = 20.0, turn_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.8, grid_resolution: typing.SupportsFloat | typing.SupportsIndex = -1.0) -> ReferenceResult:
    """
    Plans the tip's reference path (C++ plan_reference_path), on the obstacles at their true size.
    
    The tip's disc (radius half_width + tip_margin) must stay clear of every obstacle and wall; the
    path leaves the start tip along the last link and ends at the target (or at a free point within
    tolerance). method "grid" is the deterministic A* fallback, "psabc" the PS-ABC optimiser (seeded
    by the grid path when there is one), "auto" the grid path refined by PS-ABC (the lower cost wins).
    "No path" is a result (found False, message says why), not an exception.
    
    Parameters (lengths in the scene's unit, angles in radians):
      start      (links+1, 2) backbone, base first, tip last, consecutive points link_length apart
      target     (2,) where the tip must go
      circles    (C, 3) solid discs [x, y, radius], or None
      polygons   list of (P, 2) solid simple polygons, or None
      arcs       (A, 5) arc walls [cx, cy, radius, start, end] (counter-clockwise start -> end), or None
      polylines  list of (P, 2) open polyline walls, or None
      link_length, half_width, joint_limit, tolerance: the robot block and the scene's tolerance
      method     "auto" | "psabc" | "grid";  seed: PS-ABC's std::mt19937_64 seed
      time_limit seconds for the whole call; max_iterations, population, waypoints (0 = automatic),
      tip_margin (< 0: 0.02 link_length), clearance_band (< 0: half_width), w_clearance, w_turn,
      w_excess, turn_allowance (fraction of joint_limit per link length), grid_resolution (< 0: auto)
    Returns a ReferenceResult (waypoints as an (M, 2) array).
    Raises hrmplan.InvalidArgument on bad shapes or values.
    """
@typing.overload
def plan_reference(scene: Scene, *, method: str = 'auto', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex = 10.0, max_iterations: typing.SupportsInt | typing.SupportsIndex = 60, population: typing.SupportsInt | typing.SupportsIndex = 16, waypoints: typing.SupportsInt | typing.SupportsIndex = 0, tip_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, clearance_band: typing.SupportsFloat | typing.SupportsIndex = -1.0, w_clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05, w_excess: typing.SupportsFloat | typing.SupportsIndex = 20.0, turn_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.8, grid_resolution: typing.SupportsFloat | typing.SupportsIndex = -1.0) -> ReferenceResult:
    """
    The same on a Scene (read_scene / parse_scene): its robot, tolerance, obstacles and walls; a reference the scene carries is ignored. Options as above.
    """
def plan_reference3(scene: Scene3, world: typing.Any = None, *, use_scene_reference: bool = False, method: str = 'auto', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex = 10.0, max_iterations: typing.SupportsInt | typing.SupportsIndex = 60, population: typing.SupportsInt | typing.SupportsIndex = 16, waypoints: typing.SupportsInt | typing.SupportsIndex = 0, tip_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, clearance_band: typing.SupportsFloat | typing.SupportsIndex = -1.0, w_clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05, w_excess: typing.SupportsFloat | typing.SupportsIndex = 20.0, turn_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.8, grid_resolution: typing.SupportsFloat | typing.SupportsIndex = -1.0, max_grid_cells: typing.SupportsInt | typing.SupportsIndex = 250000, max_evaluations: typing.SupportsInt | typing.SupportsIndex = -1) -> ReferenceResult3:
    """
    Plans the 3-D tip reference path of a Scene3 (C++ plan_reference_path; reference_for_scene with
    use_scene_reference=True), on the obstacles at their true size, under the base-plane rule: the
    path stays in the base plane z = z0 except for an end of at most 0.9 links link_length (the
    base never leaves the plane). world: the scene's CollisionWorld3 (built from the scene when None;
    pass one to reuse it). Options as in plan_reference, plus max_grid_cells (cells the lazy 3-D grid
    may touch) and max_evaluations (PS-ABC cost evaluations, a count: < 0 automatic, 336 = the
    colony of 16 and 20 iterations, so more max_iterations also need max_evaluations = 0, unbounded,
    or a larger count). "No path" is a result (found False; message starts with "no corridor", "time limit"
    or "the base-plane rule"), not an exception. Releases the GIL.
    Returns a ReferenceResult3 (waypoints as an (M, 3) array).
    """
@typing.overload
def plan_reference_path(start: typing.Any, target: typing.Any, *, circles: typing.Any = None, polygons: typing.Any = None, arcs: typing.Any = None, polylines: typing.Any = None, link_length: typing.SupportsFloat | typing.SupportsIndex = 128.5, half_width: typing.SupportsFloat | typing.SupportsIndex = 25.0, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, tolerance: typing.SupportsFloat | typing.SupportsIndex = 5.0, method: str = 'auto', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex = 10.0, max_iterations: typing.SupportsInt | typing.SupportsIndex = 60, population: typing.SupportsInt | typing.SupportsIndex = 16, waypoints: typing.SupportsInt | typing.SupportsIndex = 0, tip_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, clearance_band: typing.SupportsFloat | typing.SupportsIndex = -1.0, w_clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05, w_excess: typing.SupportsFloat | typing.SupportsIndex = 20.0, turn_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.8, grid_resolution: typing.SupportsFloat | typing.SupportsIndex = -1.0) -> ReferenceResult:
    """
    Same as plan_reference (the C++ name).
    """
@typing.overload
def plan_reference_path(scene: Scene, *, method: str = 'auto', seed: typing.SupportsInt | typing.SupportsIndex = 0, time_limit: typing.SupportsFloat | typing.SupportsIndex = 10.0, max_iterations: typing.SupportsInt | typing.SupportsIndex = 60, population: typing.SupportsInt | typing.SupportsIndex = 16, waypoints: typing.SupportsInt | typing.SupportsIndex = 0, tip_margin: typing.SupportsFloat | typing.SupportsIndex = -1.0, clearance_band: typing.SupportsFloat | typing.SupportsIndex = -1.0, w_clearance: typing.SupportsFloat | typing.SupportsIndex = 1.0, w_turn: typing.SupportsFloat | typing.SupportsIndex = 0.05, w_excess: typing.SupportsFloat | typing.SupportsIndex = 20.0, turn_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.8, grid_resolution: typing.SupportsFloat | typing.SupportsIndex = -1.0) -> ReferenceResult:
    """
    Same as plan_reference (the C++ name), on a Scene.
    """
def planar_backbone(base: typing.Any, heading: typing.SupportsFloat | typing.SupportsIndex, joints: typing.Any, link_length: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    The (links+1, 2) backbone of a base point, heading (rad) and relative joint angles (rad).
    """
def planar_joints(backbone: typing.Any, heading: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Relative joint angles (rad) of a (links+1, 2) backbone with base heading (rad).
    """
def predict_nodes(reference: typing.Any, previous: typing.Any, target: typing.Any, link_length: typing.SupportsFloat | typing.SupportsIndex, count: typing.SupportsInt | typing.SupportsIndex = 5, *, s_previous: typing.SupportsFloat | typing.SupportsIndex | None = None, rule: str = 'first_beyond') -> NodePrediction:
    """
    Configuration prediction, eq. (15): the next `count` follow-the-leader nodes on a reference.
    
    Each node is a point of the reference polyline at exactly link_length from the one before (the
    first from `previous`). rule "first_beyond" (default) takes the first intersection along the curve
    beyond the previous node's curve position; "nearest_target" (eq. 15 literally, but never
    backwards) the one nearest the target. When the reference's end is within link_length and no
    intersection lies ahead, the end is the last node (status "reached_end").
    
      reference  (M, 2) polyline, start first;  previous (2,) node G_{i-1};  target (2,)
      link_length  node spacing (> 0);  count  nodes wanted (>= 1)
      s_previous   arc length of `previous` on the reference (default: its closest point's)
    Returns a NodePrediction (nodes (k, 2), s (k,), status, message).
    """
def project_onto_polyline(polyline: typing.Any, point: typing.Any) -> tuple[float, numpy.typing.NDArray[numpy.float64], float, int]:
    """
    Closest point of an (M, 2) polyline to a (2,) point -> (s, point (2,), distance, segment index); on ties the smallest arc length s.
    """
def read_limits(path: os.PathLike | str | bytes) -> TrajectoryLimits:
    """
    Reads a limits JSON file (the keys of a trajectory's `limits`, top level or under "limits").
    """
def read_mesh(path: str) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 3]"]]:
    """
    Reads an STL (ASCII/binary) or OBJ file: (vertices (N, 3) float, triangles (F, 3) int).
    """
def read_plan(path: os.PathLike | str | bytes, scene: typing.Any = None) -> typing.Any:
    """
    Reads a plan file (hrmplan-plan/1): a Plan (2-component path) or a Plan3 (3-component path); with `scene` (Scene or Scene3), also checks units and robot against it. Raises FormatError naming the file and key path on bad input.
    """
def read_scene(path: os.PathLike | str | bytes) -> typing.Any:
    """
    Reads a scene file (hrmplan-scene/1). Returns a Scene (dimension 2) or a Scene3 (dimension 3). Raises FormatError naming the file and key path on bad input.
    """
def read_trajectory(path: os.PathLike | str | bytes) -> TrajectoryRecord:
    """
    Reads a trajectory file (hrmplan-trajectory/1); FormatError names the key path.
    """
def reference_floor_arc(path: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], z0: typing.SupportsFloat | typing.SupportsIndex, tol: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Arc length along an (M, 3) path where it first leaves the plane z = z0 (|z - z0| > tol); its length if never.
    """
def safety_envelope(alpha: typing.SupportsFloat | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, samples: typing.SupportsInt | typing.SupportsIndex = 200, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966) -> numpy.typing.NDArray[numpy.float64]:
    """
    Safety envelope of one corner (paper eqs. 8-14), as a (samples, 2) float64 array.
    
    half_width = 0 gives the centreline envelope E1 (eq. 9; the astroid at 90 degrees), half_width > 0
    the inner safety envelope E2 (E1 offset by half_width, trimmed where it meets the offset lines of
    the path). Frame: the path comes in along +x to the corner at the origin and leaves at angle alpha.
    Samples are uniform in t = theta/alpha in [0, 1] (theta: the link direction).
    
    alpha: deflection in radians, 0 <= alpha <= max_deflection <= pi/2. link_length, half_width: in the
    scene's length unit. Raises hrmplan.InvalidArgument for out-of-range or non-finite values.
    """
def swept_region(alpha: typing.SupportsFloat | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex = 0.0, samples: typing.SupportsInt | typing.SupportsIndex = 200, max_deflection: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, arc_segments: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.float64]:
    """
    The potential collision region C_p of one corner as a closed polygon (M, 2), counter-clockwise,
    last vertex not repeated: between the outer envelope E3 (the path offset on the convex side) and the
    inner envelope E2 sampled at `samples` points, closed by cross lines at the corner's span. It contains
    the exact region (E2's chords and the circumscribed corner arc lie outside it). For half_width = 0 it
    is the centreline sweep between the path and E1. The corner arc of E3 uses arc_segments circumscribed
    chords (0: 16 per 90 degrees). Same frame and units as safety_envelope.
    """
@typing.overload
def time_parameterize(plan: Plan, limits: typing.Any = None, grid_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_refinements: typing.SupportsInt | typing.SupportsIndex = 12, margin: typing.SupportsFloat | typing.SupportsIndex = 0.0001) -> Trajectory:
    """
    Times a reached planar plan's motion, time-optimally under `limits` (a TrajectoryLimits, a dict of its keyword arguments, or None: TrajectoryLimits.defaults(plan units)). Returns a Trajectory. Raises InvalidArgument for a failed plan, a plan without motion or bad limits.
    """
@typing.overload
def time_parameterize(plan: Plan3, limits: typing.Any = None, grid_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_refinements: typing.SupportsInt | typing.SupportsIndex = 12, margin: typing.SupportsFloat | typing.SupportsIndex = 0.0001) -> Trajectory:
    """
    Times a reached 3-D plan's motion (all 2 links arm joints limited; the base turns in place about +z where it passes a node while every joint keeps the backbone still). Raises InvalidArgument as for a planar plan, and for a path that lifts the base off its plane.
    """
def trajectory_usage(record: TrajectoryRecord) -> TrajectoryUsage:
    """
    How close a record comes to each of its limits (TrajectoryUsage; planning/trajectory_usage.hpp).
    """
def universal_joint_cable_length(theta_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], theta_n: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], phi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rho: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], h: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Eq. (4): distance between the hole at angle phi on disk M and the same hole on disk N.
    
    theta_m (rad) is the rotation about y_M, theta_n (rad) about the rotated x_M, phi (rad) the hole
    angle in the disk frame (from x_M towards y_M), rho the hole-circle radius and h the disk to
    joint-centre distance (length unit). Broadcasts over numpy arrays like a ufunc; 2h at zero angles.
    """
def universal_joint_transform(theta_m: typing.SupportsFloat | typing.SupportsIndex, theta_n: typing.SupportsFloat | typing.SupportsIndex, h: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    Eq. (3): T_MN, the (4, 4) pose of disk frame N in disk frame M.
    
    Rotation theta_m (rad) about y_M, then theta_n (rad) about the rotated x_M, both through the
    joint centre [0, 0, h]; at zero angles a translation by 2h along z_M.
    """
@typing.overload
def validate_plan(plan: Plan, source_name: str = '<plan>') -> None:
    """
    Checks a Plan against the format's rules; raises FormatError.
    """
@typing.overload
def validate_plan(plan: Plan3, source_name: str = '<plan>') -> None:
    """
    Checks a Plan3 against the format's rules (base plane, frames); raises FormatError.
    """
@typing.overload
def validate_scene(scene: Scene, source_name: str = '<scene>') -> None:
    """
    Checks a Scene against the format's rules; raises FormatError.
    """
@typing.overload
def validate_scene(scene: Scene3, source_name: str = '<scene>') -> None:
    ...
@typing.overload
def write_plan(path: os.PathLike | str | bytes, plan: Plan) -> None:
    """
    Writes a plan file atomically (validated first; nothing written on error).
    """
@typing.overload
def write_plan(path: os.PathLike | str | bytes, plan: Plan3) -> None:
    ...
@typing.overload
def write_scene(path: os.PathLike | str | bytes, scene: Scene) -> None:
    """
    Writes a scene file atomically (validated first; nothing written on error).
    """
@typing.overload
def write_scene(path: os.PathLike | str | bytes, scene: Scene3) -> None:
    ...
def write_trajectory(path: os.PathLike | str | bytes, record: TrajectoryRecord) -> None:
    """
    Writes a trajectory file atomically (validated first).
    """
def write_trajectory_csv(path: os.PathLike | str | bytes, record: TrajectoryRecord) -> None:
    """
    Writes the CSV form atomically.
    """
__version__: str = '0.1.0'
follow_the_leader_frames = plan_frames
