// URDF export of an Hrm model (include/hrmplan/io/urdf.hpp).

#include "hrmplan/io/urdf.hpp"

#include <cmath>
#include <sstream>

#include "detail/json_io.hpp"
#include "hrmplan/core/error.hpp"
#include "hrmplan/core/version.hpp"

namespace hrmplan {

namespace {

using detail::json_io::fmt;  // shortest decimal that reads back the same double

std::string vec3(double x, double y, double z) { return fmt(x) + " " + fmt(y) + " " + fmt(z); }

// Axis of one joint of a pair as URDF text: z or -y (Table II).
const char* axis_text(PairOrder order, int which) {
  const bool yaw_first = order == PairOrder::yaw_pitch;
  const bool is_yaw = (which == 0) == yaw_first;
  return is_yaw ? "0 0 1" : "0 -1 0";
}

// The capsule of one link, as the exact union URDF can express (see the header).
void capsule(std::ostringstream& os, const char* element, double length, double radius) {
  constexpr double half_pi = 1.5707963267948966;
  os << "    <" << element << " name=\"capsule_cylinder\">\n"
     << "      <origin xyz=\"" << vec3(0.5 * length, 0, 0) << "\" rpy=\"" << vec3(0, half_pi, 0) << "\"/>\n"
     << "      <geometry><cylinder radius=\"" << fmt(radius) << "\" length=\"" << fmt(length) << "\"/></geometry>\n";
  if (std::string(element) == "visual") os << "      <material name=\"hrm_link\"/>\n";
  os << "    </" << element << ">\n";
  for (int end = 0; end < 2; ++end) {
    os << "    <" << element << " name=\"capsule_end_" << end << "\">\n"
       << "      <origin xyz=\"" << vec3(end * length, 0, 0) << "\" rpy=\"0 0 0\"/>\n"
       << "      <geometry><sphere radius=\"" << fmt(radius) << "\"/></geometry>\n";
    if (std::string(element) == "visual") os << "      <material name=\"hrm_link\"/>\n";
    os << "    </" << element << ">\n";
  }
}

}  // namespace

double metres_per_unit(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "dm") return 0.1;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  if (units == "um") return 1e-6;
  if (units == "in") return 0.0254;
  if (units == "ft") return 0.3048;
  return 0.0;
}

std::vector<std::string> urdf_joint_names(const Hrmd& model) {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(model.num_joints()));
  for (int i = 0; i < model.num_joints(); ++i) names.push_back("theta_" + std::to_string(i + 1));
  return names;
}

std::string urdf_text(const Hrmd& model, const UrdfOptions& options) {
  const std::string& name = options.robot_name;
  if (name.empty()) detail::raise("robot_name: must be a non-empty name, got \"\"");
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) detail::raise("robot_name: only letters, digits, '_', '-' and '.' are allowed, got \"", name, "\"");
  }
  if (!std::isfinite(options.scale) || options.scale < 0)
    detail::raise("scale: expected metres per model unit, finite and >= 0 (0 = from units), got ", options.scale);
  if (!std::isfinite(options.effort_limit) || options.effort_limit < 0)
    detail::raise("effort_limit: expected a finite value >= 0 (N m), got ", options.effort_limit);
  if (!std::isfinite(options.velocity_limit) || options.velocity_limit < 0)
    detail::raise("velocity_limit: expected a finite value >= 0 (rad/s), got ", options.velocity_limit);
  double scale = options.scale;
  if (scale == 0) {
    scale = metres_per_unit(model.parameters().units);
    if (scale == 0)
      detail::raise("units: the model's unit \"", model.parameters().units,
                    "\" has no known length in metres (known: m, dm, cm, mm, um, in, ft); give the scale "
                    "(metres per unit) explicitly");
  }

  const int n = model.universal_joints();
  const double d_l = scale * model.link_length();
  const double tip = scale * model.tip_offset();
  const double radius = scale * model.half_width();
  const double limit = model.joint_limit();
  const std::vector<std::string> joints = urdf_joint_names(model);

  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << "<!-- Written by hrmplan " << version() << " (include/hrmplan/io/urdf.hpp): " << n
     << " universal joints, d_l = " << fmt(model.link_length()) << " " << model.parameters().units
     << ", lengths in metres (x " << fmt(scale) << "). Revolute joints theta_1..theta_" << 2 * n
     << " in Table II order (hrmplan's arm_joints). base_link is the arm base frame B, driven from"
     << " outside (odom -> base_link, T_W_B = [Rz(heading), (x, y, 0)]) as ROS does for mobile bases. -->\n"
     << "<robot name=\"" << name << "\">\n"
     << "  <material name=\"hrm_link\"><color rgba=\"0.95 0.5 0.1 1\"/></material>\n"
     << "  <link name=\"base_link\"/>\n";
  for (int k = 0; k < n; ++k) {
    const PairOrder order = model.pair_order(k);
    const std::string parent = k == 0 ? "base_link" : "link_" + std::to_string(k - 1);
    const std::string cross = "pair_" + std::to_string(k) + "_cross";
    const std::string link = "link_" + std::to_string(k);
    const double length = k + 1 < n ? d_l : tip;
    for (int which = 0; which < 2; ++which) {
      os << "  <joint name=\"" << joints[static_cast<std::size_t>(2 * k + which)] << "\" type=\"revolute\">\n"
         << "    <parent link=\"" << (which == 0 ? parent : cross) << "\"/>\n"
         << "    <child link=\"" << (which == 0 ? cross : link) << "\"/>\n"
         << "    <origin xyz=\"" << vec3(which == 0 && k > 0 ? d_l : 0.0, 0, 0) << "\" rpy=\"0 0 0\"/>\n"
         << "    <axis xyz=\"" << axis_text(order, which) << "\"/>\n"
         << "    <limit lower=\"" << fmt(-limit) << "\" upper=\"" << fmt(limit) << "\" effort=\""
         << fmt(options.effort_limit) << "\" velocity=\"" << fmt(options.velocity_limit) << "\"/>\n"
         << "  </joint>\n";
      if (which == 0) os << "  <link name=\"" << cross << "\"/>\n";
    }
    os << "  <link name=\"" << link << "\">\n";
    if (options.geometry && radius > 0) {
      capsule(os, "visual", length, radius);
      capsule(os, "collision", length, radius);
    }
    os << "  </link>\n";
  }
  os << "  <joint name=\"tip_joint\" type=\"fixed\">\n"
     << "    <parent link=\"link_" << n - 1 << "\"/>\n"
     << "    <child link=\"tip\"/>\n"
     << "    <origin xyz=\"" << vec3(tip, 0, 0) << "\" rpy=\"0 0 0\"/>\n"
     << "  </joint>\n"
     << "  <link name=\"tip\"/>\n"
     << "</robot>\n";
  return os.str();
}

void write_urdf(const std::string& path, const Hrmd& model, const UrdfOptions& options) {
  const std::string text = urdf_text(model, options);  // validates before anything is written
  try {
    detail::json_io::atomic_write(path, text);
  } catch (const FormatError&) {
    throw;
  } catch (const Error& e) {
    throw FormatError(e.what());
  }
}

}  // namespace hrmplan
