#pragma once
/// \file
/// Reading and writing trajectory files (`"format": "hrmplan-trajectory/1"`, formats.md) and
/// their CSV form.
///
/// Same rules as io/plan_io.hpp: extra keys ignored, every bad input a FormatError naming the
/// file and key path (`samples[3].arm_joints: expected 16 angles (2 x links), got 15`), atomic
/// writes, no JSON types in this header. The reader checks the format: the limits (> 0), sample
/// sizes, finite numbers, the fixed step of `control_period` (the last sample at `duration`)
/// and s non-decreasing.

#include "hrmplan/planning/trajectory.hpp"

#include <string>

namespace hrmplan {

/// Reads a trajectory file.
TrajectoryRecord read_trajectory(const std::string& path);
/// Parses trajectory text; `source_name` is the file name used in messages.
TrajectoryRecord parse_trajectory(const std::string& text, const std::string& source_name = "<trajectory>");
/// Checks a record against every rule the reader enforces; throws FormatError.
void validate_trajectory(const TrajectoryRecord& record, const std::string& source_name = "<trajectory>");
/// The JSON text of a record (validated first).
std::string format_trajectory(const TrajectoryRecord& record);
/// Writes a trajectory file atomically (validates first; nothing is written on error).
void write_trajectory(const std::string& path, const TrajectoryRecord& record);

/// Reads a limits file: a JSON object with the keys of a trajectory's `limits` block
/// (formats.md; each optional, > 0; `control_period` defaults to 0.001 s), at the top level or
/// under "limits". Unknown keys are a FormatError (a misspelt limit would silently not apply).
TrajectoryLimits read_limits(const std::string& path);
/// Parses limits text (see read_limits()).
TrajectoryLimits parse_limits(const std::string& text, const std::string& source_name = "<limits>");

/// The CSV text of a record: one row per sample, a header naming each column with its unit:
/// `t [s], s [mm], s_dot [mm/s], base_x [mm], base_y [mm], base_heading [rad], base_u [mm/s],
/// base_r [rad/s], q0 [rad] ... , q0_rate [rad/s] ..., cable0 [mm] ..., cable0_rate [mm/s] ...`.
std::string format_trajectory_csv(const TrajectoryRecord& record);
/// Writes the CSV form atomically.
void write_trajectory_csv(const std::string& path, const TrajectoryRecord& record);

}  // namespace hrmplan
