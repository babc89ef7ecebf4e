#pragma once
// TrajectoryTable against Trajectory::sample (test_trajectory.cpp, test_trajectory3.cpp).

#include "hrmplan/core/error.hpp"
#include "hrmplan/planning/trajectory.hpp"
#include "hrmplan/planning/trajectory_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace hrmplan::test {

/// The largest differences of a table's samples from the exact ones.
struct TableDeviation {
  double time = 0, angle = 0, length = 0, angle_rate = 0, length_rate = 0, base_rate = 0;
};

/// At 20000 random times, at every piece's start (where the derivatives jump) and outside
/// [0, duration] (clamped); a NaN time is refused by both. A random time whose s is within 1e-8 L of a passage
/// (but not on it) is skipped: there Trajectory::sample takes the derivatives after the passage
/// (side +1 within the motion's 1e-9 L node tolerance) and the table those before it.
inline TableDeviation table_deviation(const Trajectory& tr, const TrajectoryTable& table, unsigned seed) {
  auto max_abs = [](const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; };
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> times;
  for (int k = 0; k < 20000; ++k) times.push_back(u(rng) * tr.duration());
  const std::size_t random_times = times.size();
  for (const auto& p : tr.pieces()) times.push_back(p.t0);
  times.insert(times.end(), {-1.0, 0.0, tr.duration(), tr.duration() + 1});
  TableDeviation d;
  TrajectorySample e, a;
  bool refused = false;
  try {
    table.sample(std::nan(""), a);
  } catch (const InvalidArgument&) {
    refused = true;
  }
  if (!refused) d.time = std::numeric_limits<double>::infinity();  // fails every caller's tolerance
  const double L = tr.robot().link_length;
  const std::vector<double>& ps = tr.passages();
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    tr.sample(t, e);
    if (i < random_times) {
      auto it = std::lower_bound(ps.begin(), ps.end(), e.s - 1e-8 * L);
      if (it != ps.end() && *it <= e.s + 1e-8 * L && *it != e.s) continue;
    }
    table.sample(t, a);
    d.time = std::max({d.time, std::abs(a.t - e.t), std::abs(a.s - e.s), std::abs(a.s_dot - e.s_dot),
                       std::abs(a.s_ddot - e.s_ddot)});
    d.length = std::max({d.length, std::abs(a.base[0] - e.base[0]), std::abs(a.base[1] - e.base[1]),
                         max_abs(a.cable_lengths - e.cable_lengths)});
    d.angle = std::max({d.angle, std::abs(std::remainder(a.base[2] - e.base[2], 2 * M_PI)),
                        max_abs(a.arm_joints - e.arm_joints)});
    d.angle_rate = std::max({d.angle_rate, max_abs(a.arm_joint_rates - e.arm_joint_rates),
                             std::abs(a.base_velocity[1] - e.base_velocity[1])});
    d.length_rate = std::max(d.length_rate, max_abs(a.cable_rates - e.cable_rates));
    d.base_rate = std::max(d.base_rate, std::abs(a.base_velocity[0] - e.base_velocity[0]));
  }
  return d;
}

}  // namespace hrmplan::test
