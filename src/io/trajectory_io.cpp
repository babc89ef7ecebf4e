// Trajectory files: `hrmplan-trajectory/1` (formats.md) and their CSV form.
#include "hrmplan/io/trajectory_io.hpp"

#include "detail/json_io.hpp"
#include "detail/validate.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace hrmplan {

namespace {

using detail::json_io::fail;
using detail::json_io::fmt;
using detail::json_io::Node;
using detail::json_io::ojson;
using detail::json_io::to_json;

constexpr const char* kTrajectoryFormat = "hrmplan-trajectory/1";

// The optional limits, by file key, in the order of formats.md.
using LimitKey = TrajectoryLimitKey;
constexpr const auto& kLimitKeys = kTrajectoryLimitKeys;

Eigen::VectorXd numbers(const Node& n, std::size_t count, const std::string& what) {
  n.expect_array();
  if (n.size() != count) n.fail("expected " + std::to_string(count) + " " + what + ", got " + std::to_string(n.size()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) v[Eigen::Index(i)] = n[i].number();
  return v;
}

Eigen::VectorXd numbers_any(const Node& n) {
  n.expect_array();
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) v[Eigen::Index(i)] = n[i].number();
  return v;
}

void check_finite(const Eigen::VectorXd& v, const std::string& file, const std::string& path) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) fail(file, path + "[" + std::to_string(i) + "]", "must be a finite number, got " + fmt(v[i]));
}

}  // namespace

void validate_trajectory(const TrajectoryRecord& r, const std::string& file) {
  if (r.units.empty()) fail(file, "units", "must be a non-empty string");
  detail::validate_robot(r.robot, file, "robot");
  for (const LimitKey& k : kLimitKeys) {
    const auto& v = r.limits.*(k.field);
    if (v && !(std::isfinite(*v) && *v > 0)) fail(file, std::string("limits.") + k.key, "must be a finite number > 0, got " + fmt(*v));
  }
  const double T = r.limits.control_period;
  if (!(std::isfinite(T) && T > 0)) fail(file, "limits.control_period", "must be a finite number > 0 (s), got " + fmt(T));
  // The rest of TrajectoryLimits' checks (a base speed below 1 mm/s: likely m/s), named by key.
  if (const std::string p = r.limits.problem(r.units); !p.empty()) {
    const std::size_t colon = p.find(": ");
    fail(file, p.substr(0, colon), p.substr(colon + 2));
  }
  if (!(std::isfinite(r.duration) && r.duration >= 0)) fail(file, "duration", "must be a finite number >= 0 (s), got " + fmt(r.duration));
  if (r.samples.empty()) fail(file, "samples", "must hold at least one sample");
  const std::size_t nq = 2 * std::size_t(r.robot.links);
  const Eigen::Index m = r.samples[0].cable_lengths.size();
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const TrajectorySample& s = r.samples[i];
    const std::string sp = "samples[" + std::to_string(i) + "]";
    const double expect_t = i + 1 == r.samples.size() ? r.duration : double(i) * T;
    if (!std::isfinite(s.t) || std::abs(s.t - expect_t) > 1e-6 * T)
      fail(file, sp + ".t",
           "expected " + fmt(expect_t) + " (a fixed step of control_period = " + fmt(T) + ", the last sample at duration), got " + fmt(s.t));
    for (const auto& [v, key] : {std::pair<double, const char*>{s.s, "s"}, {s.s_dot, "s_dot"}})
      if (!std::isfinite(v)) fail(file, sp + "." + key, "must be a finite number, got " + fmt(v));
    if (s.s_dot < 0) fail(file, sp + ".s_dot", "must be >= 0 (s(t) is non-decreasing), got " + fmt(s.s_dot));
    if (i > 0 && s.s < r.samples[i - 1].s) fail(file, sp + ".s", "must not decrease, got " + fmt(s.s) + " after " + fmt(r.samples[i - 1].s));
    check_finite(s.base, file, sp + ".base");
    check_finite(s.base_velocity, file, sp + ".base_velocity");
    auto sized = [&](const Eigen::VectorXd& v, std::size_t n, const char* key, const char* what) {
      if (std::size_t(v.size()) != n)
        fail(file, sp + "." + key, "expected " + std::to_string(n) + " " + what + ", got " + std::to_string(v.size()));
      check_finite(v, file, sp + "." + key);
    };
    sized(s.arm_joints, nq, "arm_joints", "angles (2 x links)");
    sized(s.arm_joint_rates, nq, "arm_joint_rates", "rates (2 x links)");
    sized(s.cable_lengths, std::size_t(m), "cable_lengths", "lengths (as samples[0])");
    sized(s.cable_rates, std::size_t(m), "cable_rates", "rates (as cable_lengths)");
  }
}

TrajectoryRecord parse_trajectory(const std::string& text, const std::string& file) {
  const detail::json_io::Document doc(text, file);
  const Node root(doc, file);
  root.expect_object();
  {
    const Node f = root.at("format");
    const std::string s = f.string();
    if (s != kTrajectoryFormat) f.fail(std::string("expected \"") + kTrajectoryFormat + "\", got \"" + s + "\"");
  }
  TrajectoryRecord r;
  if (auto u = root.get("units")) {
    r.units = u->string();
    if (r.units.empty()) u->fail("must be a non-empty string");
  }
  {
    const Node n = root.at("robot");
    n.expect_object();
    if (auto v = n.get("links")) {
      const long long links = v->integer();
      if (links < 2 || links > 100000) v->fail("must be an integer >= 2, got " + std::to_string(links));
      r.robot.links = int(links);
    }
    if (auto v = n.get("link_length")) r.robot.link_length = v->number();
    if (auto v = n.get("half_width")) r.robot.half_width = v->number();
    if (auto v = n.get("joint_limit")) r.robot.joint_limit = v->number();
    r.robot.joint_limit = detail::normalise_joint_limit(r.robot.joint_limit);
    detail::validate_robot(r.robot, file, "robot");
  }
  {
    const Node n = root.at("limits");
    n.expect_object();
    for (const LimitKey& k : kLimitKeys)
      if (auto v = n.get(k.key)) {
        const double x = v->number();
        if (!(x > 0)) v->fail("must be > 0, got " + fmt(x));
        r.limits.*(k.field) = x;
      }
    const Node T = n.at("control_period");
    r.limits.control_period = T.number();
    if (!(r.limits.control_period > 0)) T.fail("must be > 0 (s), got " + fmt(r.limits.control_period));
  }
  r.duration = root.at("duration").number();
  const Node ss = root.at("samples");
  ss.expect_array();
  const std::size_t nq = 2 * std::size_t(r.robot.links);
  for (std::size_t i = 0; i < ss.size(); ++i) {
    const Node sn = ss[i];
    sn.expect_object();
    TrajectorySample s;
    s.t = sn.at("t").number();
    s.s = sn.at("s").number();
    s.s_dot = sn.at("s_dot").number();
    // The format has no s_ddot (an extra key is read when a writer added one): NaN, not a made-up 0.
    if (auto a = sn.get("s_ddot")) s.s_ddot = a->number();
    else s.s_ddot = std::numeric_limits<double>::quiet_NaN();
    s.base = numbers(sn.at("base"), 3, "numbers [x, y, heading]");
    s.base_velocity = numbers(sn.at("base_velocity"), 2, "numbers [u, r]");
    s.arm_joints = numbers(sn.at("arm_joints"), nq, "angles (2 x links)");
    s.arm_joint_rates = numbers(sn.at("arm_joint_rates"), nq, "rates (2 x links)");
    s.cable_lengths = numbers_any(sn.at("cable_lengths"));
    s.cable_rates = numbers(sn.at("cable_rates"), std::size_t(s.cable_lengths.size()), "rates (as cable_lengths)");
    r.samples.push_back(std::move(s));
  }
  validate_trajectory(r, file);
  return r;
}

TrajectoryLimits parse_limits(const std::string& text, const std::string& file) {
  const detail::json_io::Document doc(text, file);
  const Node root(doc, file);
  root.expect_object();
  const std::optional<Node> nested = root.get("limits");
  const Node n = nested ? *nested : root;
  n.expect_object();
  TrajectoryLimits l;
  for (std::size_t i = 0; i < n.member_count(); ++i) {
    {
      const std::string key = n.key(i);
      bool known = key == "control_period";
      for (const LimitKey& k : kLimitKeys) known |= key == k.key;
      if (!known && !(nested == std::nullopt && (key == "format" || key == "units")))
        n.fail("unknown limit \"" + key + "\" (known: base_speed, base_acceleration, base_yaw_rate, tip_speed, "
               "tip_acceleration, joint_rate, joint_acceleration, cable_rate, control_period)");
    }
  }
  for (const LimitKey& k : kLimitKeys)
    if (auto v = n.get(k.key)) {
      const double x = v->number();
      if (!(x > 0)) v->fail("must be > 0, got " + fmt(x));
      l.*(k.field) = x;
    }
  if (auto T = n.get("control_period")) {
    l.control_period = T->number();
    if (!(l.control_period > 0)) T->fail("must be > 0 (s), got " + fmt(l.control_period));
  }
  return l;
}

TrajectoryLimits read_limits(const std::string& path) { return parse_limits(detail::json_io::read_file(path), path); }

TrajectoryRecord read_trajectory(const std::string& path) { return parse_trajectory(detail::json_io::read_file(path), path); }

std::string format_trajectory(const TrajectoryRecord& r) {
  validate_trajectory(r, "<trajectory being written>");
  ojson j = ojson::object();
  j["format"] = kTrajectoryFormat;
  j["units"] = r.units;
  j["robot"] = ojson{{"links", r.robot.links},
                     {"link_length", r.robot.link_length},
                     {"half_width", r.robot.half_width},
                     {"joint_limit", r.robot.joint_limit}};
  ojson lim = ojson::object();
  for (const LimitKey& k : kLimitKeys)
    if (const auto& v = r.limits.*(k.field)) lim[k.key] = *v;
  lim["control_period"] = r.limits.control_period;
  j["limits"] = lim;
  j["duration"] = r.duration;
  ojson samples = ojson::array();
  for (const TrajectorySample& s : r.samples) {
    ojson o = ojson::object();
    o["t"] = s.t;
    o["s"] = s.s;
    o["s_dot"] = s.s_dot;
    o["base"] = to_json(Eigen::VectorXd(s.base));
    o["base_velocity"] = to_json(Eigen::VectorXd(s.base_velocity));
    o["arm_joints"] = to_json(s.arm_joints);
    o["arm_joint_rates"] = to_json(s.arm_joint_rates);
    o["cable_lengths"] = to_json(s.cable_lengths);
    o["cable_rates"] = to_json(s.cable_rates);
    samples.push_back(std::move(o));
  }
  j["samples"] = std::move(samples);
  return detail::json_io::dump(j);
}

void write_trajectory(const std::string& path, const TrajectoryRecord& r) {
  detail::json_io::atomic_write(path, format_trajectory(r));
}

std::string format_trajectory_csv(const TrajectoryRecord& r) {
  validate_trajectory(r, "<trajectory being written>");
  const std::string& u = r.units;
  std::ostringstream os;
  os.precision(17);
  os << "t [s],s [" << u << "],s_dot [" << u << "/s],base_x [" << u << "],base_y [" << u << "],base_heading [rad],base_u ["
     << u << "/s],base_r [rad/s]";
  const Eigen::Index nq = 2 * r.robot.links;
  const Eigen::Index m = r.samples.front().cable_lengths.size();
  for (Eigen::Index i = 0; i < nq; ++i) os << ",q" << i << " [rad]";
  for (Eigen::Index i = 0; i < nq; ++i) os << ",q" << i << "_rate [rad/s]";
  for (Eigen::Index c = 0; c < m; ++c) os << ",cable" << c << " [" << u << "]";
  for (Eigen::Index c = 0; c < m; ++c) os << ",cable" << c << "_rate [" << u << "/s]";
  os << "\n";
  for (const TrajectorySample& s : r.samples) {
    os << s.t << ',' << s.s << ',' << s.s_dot << ',' << s.base[0] << ',' << s.base[1] << ',' << s.base[2] << ','
       << s.base_velocity[0] << ',' << s.base_velocity[1];
    for (const Eigen::VectorXd* v : {&s.arm_joints, &s.arm_joint_rates, &s.cable_lengths, &s.cable_rates})
      for (Eigen::Index i = 0; i < v->size(); ++i) os << ',' << (*v)[i];
    os << "\n";
  }
  return os.str();
}

void write_trajectory_csv(const std::string& path, const TrajectoryRecord& r) {
  detail::json_io::atomic_write(path, format_trajectory_csv(r));
}

}  // namespace hrmplan
