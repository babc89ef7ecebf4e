#pragma once
// Value checks shared by the scene and plan readers/writers (private).

#include "json_io.hpp"
#include "hrmplan/scene/scene.hpp"

#include <cmath>
#include <string>

namespace hrmplan::detail {

constexpr double kHalfPi = 1.57079632679489661923;
// Files commonly write pi/2 rounded (the bundled scene has 1.5708, 3.7e-6 above pi/2): values up
// to this much above pi/2 are read as pi/2 exactly.
constexpr double kJointLimitSlack = 1e-4;

inline double normalise_joint_limit(double v) {
  return (v > kHalfPi && v <= kHalfPi + kJointLimitSlack) ? kHalfPi : v;
}

inline void validate_robot(const PlanarRobot& r, const std::string& file, const std::string& path) {
  using json_io::fail;
  using json_io::fmt;
  auto key = [&](const char* k) { return path.empty() ? std::string(k) : path + "." + k; };
  if (r.links < 2) fail(file, key("links"), "must be an integer >= 2, got " + std::to_string(r.links));
  if (!std::isfinite(r.link_length) || !(r.link_length > 0))
    fail(file, key("link_length"), "must be > 0, got " + fmt(r.link_length));
  if (!std::isfinite(r.half_width) || !(r.half_width >= 0))
    fail(file, key("half_width"), "must be >= 0, got " + fmt(r.half_width));
  if (!std::isfinite(r.joint_limit) || !(r.joint_limit > 0) || r.joint_limit > kHalfPi + kJointLimitSlack)
    fail(file, key("joint_limit"),
         "must be in (0, pi/2] (above 90 degrees the follow-the-leader motion is not continuous), got " +
             fmt(r.joint_limit));
}

/// links+1 finite points, consecutive ones link_length apart within `rel_tol` relative.
template <class Points>
void validate_backbone(const Points& bb, const PlanarRobot& r, double rel_tol, const std::string& file,
                       const std::string& path) {
  using json_io::fail;
  using json_io::fmt;
  if (bb.rows() != r.links + 1)
    fail(file, path, "expected links+1 = " + std::to_string(r.links + 1) + " points, got " + std::to_string(bb.rows()));
  for (Eigen::Index i = 0; i < bb.rows(); ++i)
    for (Eigen::Index k = 0; k < bb.cols(); ++k)
      if (!std::isfinite(bb(i, k)))
        fail(file, path + "[" + std::to_string(i) + "][" + std::to_string(k) + "]",
             "must be a finite number, got " + fmt(bb(i, k)));
  for (Eigen::Index i = 0; i + 1 < bb.rows(); ++i) {
    const double d = (bb.row(i + 1) - bb.row(i)).norm();
    if (std::abs(d - r.link_length) > rel_tol * r.link_length)
      fail(file, path + "[" + std::to_string(i + 1) + "]",
           "must be link_length = " + fmt(r.link_length) + " from " + path + "[" + std::to_string(i) + "] (within " +
               fmt(rel_tol) + " relative), got " + fmt(d));
  }
}

}  // namespace hrmplan::detail
