#pragma once
/// \file
/// How close a recorded trajectory comes to each of its limits: the quality report of a timing.
///
/// time_parameterize() enforces every limit at (1 - margin) of its value and makes one of them
/// tight at every instant, so a good trajectory uses its binding limits to about 1 - margin and
/// none beyond 1. This measures that on the samples a controller plays back, independently of how
/// the timing was computed:
/// - a rate limit (base speed |u|, base yaw rate |r|, tip speed |s_dot|, every joint rate, every
///   cable rate): the peak over the samples of |rate| / limit;
/// - an acceleration limit (base, tip, joints): the peak over consecutive samples of
///   |change of the rate| / (limit x control_period), formats.md's rule for rate changes between
///   consecutive samples (so a rate jump at a node passage counts as it is played back).
/// Each peak keeps the time of its sample (the later one of a pair for accelerations) and, for
/// joints and cables, the index of the worst one. Limits the record does not set are absent.
///
/// Units: ratios are dimensionless (1 = at the limit), times in s.

#include "hrmplan/planning/trajectory.hpp"

#include <array>
#include <optional>
#include <string>
#include <utility>

namespace hrmplan {

/// The peak use of one limit.
struct LimitPeak {
  double ratio = 0.0;  ///< peak |value| / limit (1 = at the limit)
  double t = 0.0;      ///< time of the sample where it occurs (s)
  int index = -1;      ///< the joint or cable (-1 for the base and the tip)
};

/// The peak use of every limit a record sets (trajectory_usage.hpp).
struct TrajectoryUsage {
  std::optional<LimitPeak> base_speed, base_acceleration, base_yaw_rate, tip_speed, tip_acceleration,
      joint_rate, joint_acceleration, cable_rate;

  /// Every limit's peak (null when not set) with its formats.md key, in TrajectoryLimits' order.
  std::array<std::pair<const char*, const std::optional<LimitPeak>*>, 8> named() const;

  /// The largest ratio of all the set limits, and its name (formats.md's key, e.g. "joint_rate");
  /// {0, ""} when the record sets no limit.
  std::pair<LimitPeak, std::string> worst() const;
};

/// Measures `record` against its own limits (record.limits, record.limits.control_period).
/// Records of fewer than two samples have no acceleration peaks (ratio 0).
/// \throws InvalidArgument when a sample's joint or cable vectors differ in size from the first's.
TrajectoryUsage trajectory_usage(const TrajectoryRecord& record);

}  // namespace hrmplan
