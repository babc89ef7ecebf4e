// URDF export (io/urdf.hpp): the written joint chain, read back and composed as a URDF reader
// does (origin, then a rotation about the axis), gives the model's frames F_k and T_B_E.
// (The Python suite cross-checks the same files with Pinocchio's URDF reader.)
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hrmplan/core/error.hpp"
#include "hrmplan/io/urdf.hpp"
#include "support/random.hpp"

using namespace hrmplan;

namespace {

struct UrdfJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::Zero();
  double lower = 0, upper = 0;
};

Eigen::Vector3d vec(const std::string& text) {
  std::istringstream is(text);
  Eigen::Vector3d v;
  is >> v.x() >> v.y() >> v.z();
  return v;
}

std::string attr(const std::string& element, const std::string& tag, const std::string& key) {
  const std::regex re("<" + tag + "[^>]*\\b" + key + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(element, m, re) ? m[1].str() : std::string();
}

std::vector<UrdfJoint> joints_of(const std::string& urdf) {
  std::vector<UrdfJoint> out;
  const std::regex re("<joint [\\s\\S]*?</joint>");
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string e = it->str();
    UrdfJoint j;
    j.name = attr(e, "joint", "name");
    j.type = attr(e, "joint", "type");
    j.parent = attr(e, "parent", "link");
    j.child = attr(e, "child", "link");
    j.origin = vec(attr(e, "origin", "xyz"));
    REQUIRE(attr(e, "origin", "rpy") == "0 0 0");
    if (j.type == "revolute") {
      j.axis = vec(attr(e, "axis", "xyz"));
      j.lower = std::stod(attr(e, "limit", "lower"));
      j.upper = std::stod(attr(e, "limit", "upper"));
    }
    out.push_back(j);
  }
  return out;
}

// The chain of a URDF: link placements in base_link for joint values q (in joint order).
std::vector<Eigen::Isometry3d> compose(const std::vector<UrdfJoint>& joints, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> child;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  int i = 0;
  for (const UrdfJoint& j : joints) {
    T = T * Eigen::Translation3d(j.origin);
    if (j.type == "revolute") T = T * Eigen::AngleAxisd(q(i++), j.axis);
    child.push_back(T);
  }
  return child;
}

}  // namespace

TEST_CASE("URDF joints, axes, limits and frames reproduce the model", "[io][urdf]") {
  HrmParameters custom;
  custom.universal_joints = 5;
  custom.link_length = 0.31;
  custom.tip_offset = 0.17;
  custom.units = "m";
  custom.joint_limit = 1.2;
  custom.half_width = 0.04;
  custom.pair_orders = {PairOrder::pitch_yaw, PairOrder::pitch_yaw, PairOrder::yaw_pitch, PairOrder::pitch_yaw,
                        PairOrder::yaw_pitch};
  for (const Hrmd& arm : {Hrmd::paper(), Hrmd(custom)}) {
    const double scale = metres_per_unit(arm.parameters().units);
    const std::string text = urdf_text(arm);
    const std::vector<UrdfJoint> joints = joints_of(text);
    const int n = arm.universal_joints();
    REQUIRE(joints.size() == static_cast<std::size_t>(2 * n + 1));
    const std::vector<std::string> names = urdf_joint_names(arm);
    const auto J0 = arm.space_jacobian(Eigen::VectorXd::Zero(2 * n));  // screw axes at home
    for (int i = 0; i < 2 * n; ++i) {
      CHECK(joints[i].name == names[i]);
      CHECK(names[i] == "theta_" + std::to_string(i + 1));
      CHECK(joints[i].type == "revolute");
      CHECK(joints[i].axis == J0.col(i).tail<3>());
      CHECK(joints[i].lower == -arm.joint_limit());
      CHECK(joints[i].upper == arm.joint_limit());
    }
    CHECK(joints.back().type == "fixed");
    CHECK(joints.back().child == "tip");
    CHECK(joints.front().parent == "base_link");
    auto rng = test::make_rng(41);
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::VectorXd q(2 * n);
      for (int i = 0; i < 2 * n; ++i) q(i) = test::uniform(rng, -arm.joint_limit(), arm.joint_limit());
      const auto placements = compose(joints, q);
      const Hrmd::Poses F = arm.frames(q);
      for (int k = 0; k <= n; ++k) {
        // link_k is the child of joint 2k+1 (0-based 2k+1); the tip of the last, fixed joint.
        const Eigen::Isometry3d& P = placements[k < n ? 2 * k + 1 : 2 * n];
        Eigen::Matrix4d want = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(F.row(k).data());
        want.block<3, 1>(0, 3) *= scale;
        CHECK((P.matrix() - want).cwiseAbs().maxCoeff() <= 1e-12 * (1 + want.block<3, 1>(0, 3).norm()));
      }
    }
  }
}

TEST_CASE("URDF geometry, options and bad options", "[io][urdf]") {
  const Hrmd arm = Hrmd::paper();
  const std::string text = urdf_text(arm);
  // A capsule per link: 8 links x (cylinder + 2 spheres) x (visual + collision), in metres.
  const std::regex cyl("<cylinder radius=\"([^\"]*)\" length=\"([^\"]*)\"/>");
  int cylinders = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), cyl); it != std::sregex_iterator(); ++it) {
    ++cylinders;
    CHECK(std::stod((*it)[1].str()) == Approx(0.025).epsilon(1e-15));
    CHECK(std::stod((*it)[2].str()) == Approx(0.1285).epsilon(1e-15));
  }
  CHECK(cylinders == 16);
  const std::regex sph("<sphere radius=\"([^\"]*)\"/>");
  CHECK(std::distance(std::sregex_iterator(text.begin(), text.end(), sph), std::sregex_iterator()) == 32);
  UrdfOptions o;
  o.geometry = false;
  CHECK(urdf_text(arm, o).find("<geometry>") == std::string::npos);
  o = {};
  o.robot_name = "bad name";
  CHECK_THROWS_WITH(urdf_text(arm, o), Catch::Contains("robot_name"));
  o = {};
  o.scale = -1;
  CHECK_THROWS_WITH(urdf_text(arm, o), Catch::Contains("scale"));
  o = {};
  o.velocity_limit = std::nan("");
  CHECK_THROWS_AS(urdf_text(arm, o), InvalidArgument);
  HrmParameters p = HrmParameters::paper();
  p.units = "furlong";
  CHECK_THROWS_WITH(urdf_text(Hrmd(p)), Catch::Contains("\"furlong\" has no known length in metres"));
  // Writing: atomic, and nothing is written on a bad option.
  const std::string path = "hrmplan_test_urdf.urdf";
  std::remove(path.c_str());
  CHECK_THROWS_AS(write_urdf(path, Hrmd(p)), InvalidArgument);
  CHECK_FALSE(std::ifstream(path).good());
  write_urdf(path, arm);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str() == text);
  std::remove(path.c_str());
  CHECK_THROWS_AS(write_urdf("/nonexistent-dir/x.urdf", arm), FormatError);
}
