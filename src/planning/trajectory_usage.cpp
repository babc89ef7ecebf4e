// trajectory_usage(): the peak use of each limit over a record's samples.
#include "hrmplan/planning/trajectory_usage.hpp"

#include <cmath>

#include "hrmplan/core/error.hpp"

namespace hrmplan {

namespace {

// Keeps the larger of a peak and a new value (the first sample wins ties: earliest time).
void raise_peak(std::optional<LimitPeak>& peak, double ratio, double t, int index = -1) {
  if (peak && ratio > peak->ratio) *peak = LimitPeak{ratio, t, index};
}

std::optional<LimitPeak> start(const std::optional<double>& limit) {
  return limit ? std::optional<LimitPeak>(LimitPeak{}) : std::nullopt;
}

}  // namespace

std::array<std::pair<const char*, const std::optional<LimitPeak>*>, 8> TrajectoryUsage::named() const {
  return {{{"base_speed", &base_speed},
           {"base_acceleration", &base_acceleration},
           {"base_yaw_rate", &base_yaw_rate},
           {"tip_speed", &tip_speed},
           {"tip_acceleration", &tip_acceleration},
           {"joint_rate", &joint_rate},
           {"joint_acceleration", &joint_acceleration},
           {"cable_rate", &cable_rate}}};
}

std::pair<LimitPeak, std::string> TrajectoryUsage::worst() const {
  std::pair<LimitPeak, std::string> w{LimitPeak{}, ""};
  for (const auto& [name, peak] : named())
    if (*peak && (w.second.empty() || (*peak)->ratio > w.first.ratio)) w = {**peak, name};
  return w;
}

TrajectoryUsage trajectory_usage(const TrajectoryRecord& record) {
  const TrajectoryLimits& lim = record.limits;
  TrajectoryUsage u;
  u.base_speed = start(lim.base_speed);
  u.base_acceleration = start(lim.base_acceleration);
  u.base_yaw_rate = start(lim.base_yaw_rate);
  u.tip_speed = start(lim.tip_speed);
  u.tip_acceleration = start(lim.tip_acceleration);
  u.joint_rate = start(lim.joint_rate);
  u.joint_acceleration = start(lim.joint_acceleration);
  u.cable_rate = start(lim.cable_rate);
  if (record.samples.empty()) return u;
  const Eigen::Index joints = record.samples.front().arm_joint_rates.size();
  const Eigen::Index cables = record.samples.front().cable_rates.size();
  const double period = lim.control_period;
  for (std::size_t i = 0; i < record.samples.size(); ++i) {
    const TrajectorySample& x = record.samples[i];
    if (x.arm_joint_rates.size() != joints || x.cable_rates.size() != cables)
      detail::raise<InvalidArgument>("trajectory_usage: samples[", i, "] has ", x.arm_joint_rates.size(),
                                     " joint rates and ", x.cable_rates.size(), " cable rates, samples[0] ", joints,
                                     " and ", cables);
    if (lim.base_speed) raise_peak(u.base_speed, std::abs(x.base_velocity[0]) / *lim.base_speed, x.t);
    if (lim.base_yaw_rate) raise_peak(u.base_yaw_rate, std::abs(x.base_velocity[1]) / *lim.base_yaw_rate, x.t);
    if (lim.tip_speed) raise_peak(u.tip_speed, std::abs(x.s_dot) / *lim.tip_speed, x.t);
    if (lim.joint_rate)
      for (Eigen::Index j = 0; j < joints; ++j)
        raise_peak(u.joint_rate, std::abs(x.arm_joint_rates[j]) / *lim.joint_rate, x.t, int(j));
    if (lim.cable_rate)
      for (Eigen::Index c = 0; c < cables; ++c)
        raise_peak(u.cable_rate, std::abs(x.cable_rates[c]) / *lim.cable_rate, x.t, int(c));
    if (i == 0) continue;
    const TrajectorySample& p = record.samples[i - 1];
    if (lim.base_acceleration)
      raise_peak(u.base_acceleration, std::abs(x.base_velocity[0] - p.base_velocity[0]) / (*lim.base_acceleration * period), x.t);
    if (lim.tip_acceleration)
      raise_peak(u.tip_acceleration, std::abs(x.s_dot - p.s_dot) / (*lim.tip_acceleration * period), x.t);
    if (lim.joint_acceleration)
      for (Eigen::Index j = 0; j < joints; ++j)
        raise_peak(u.joint_acceleration, std::abs(x.arm_joint_rates[j] - p.arm_joint_rates[j]) / (*lim.joint_acceleration * period),
                   x.t, int(j));
  }
  return u;
}

}  // namespace hrmplan
