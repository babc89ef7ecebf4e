// Fuzzes the robot JSON reader parse_robot_json on arbitrary text. Oracles: parameters that read
// are valid and build an Hrm; their text reads back to the same text; the model's forward
// kinematics at q = 0 is the straight arm, and joints_from_backbone inverts it.
#include "fuzz_common.hpp"

#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hrmplan::HrmParameters p;
  if (!FUZZ_TRY(p = hrmplan::parse_robot_json(text, "fuzz.robot.json"))) return 0;

  // The text of a big arm (up to 100000 joints is valid) takes seconds to write and read back
  // under the sanitizers; its round trip is the same code as for 1024 joints.
  if (p.universal_joints > 1024) return 0;
  std::string t1, t2;
  FUZZ_NOTHROW(t1 = hrmplan::robot_json_text(p));
  hrmplan::HrmParameters again;
  FUZZ_NOTHROW(again = hrmplan::parse_robot_json(t1, "written.robot.json"));
  FUZZ_NOTHROW(t2 = hrmplan::robot_json_text(again));
  FUZZ_CHECK(t1 == t2, "robot_json_text(parse(text)) is not a fixed point");

  if (p.universal_joints > 64) return 0;  // keep executions fast
  std::optional<hrmplan::Hrmd> arm;
  FUZZ_NOTHROW(arm.emplace(p));
  const hrmplan::Hrmd::JointVector q0 = hrmplan::Hrmd::JointVector::Zero(arm->num_joints());
  hrmplan::Hrmd::Points bb;
  FUZZ_NOTHROW(bb = arm->backbone(q0));
  FUZZ_CHECK(bb.allFinite(), "non-finite backbone at q = 0");
  FUZZ_CHECK(std::abs(bb(bb.rows() - 1, 0) - arm->home_pose()(0, 3)) <= 1e-9 * std::abs(arm->home_pose()(0, 3)),
             "tip at q = 0 is not the home pose");
  hrmplan::Hrmd::JointVector q;
  FUZZ_NOTHROW(q = arm->joints_from_backbone(bb));
  FUZZ_CHECK(q.allFinite() && q.cwiseAbs().maxCoeff() <= 1e-9, "joints_from_backbone(backbone(0)) != 0");
  if (p.cables.cables() > 0) {
    std::optional<hrmplan::CableKinematicsd> ck;
    if (FUZZ_TRY(ck.emplace(p.cables, p.universal_joints))) {
      hrmplan::CableKinematicsd::Vector len;
      FUZZ_NOTHROW(len = ck->lengths(q0));
      for (int c = 0; c < ck->cables(); ++c)
        FUZZ_CHECK(std::abs(len[c] - 2 * p.cables.h * (p.cables.end_joint[std::size_t(c)] + 1)) <=
                       1e-9 * std::abs(p.cables.h) * (p.cables.end_joint[std::size_t(c)] + 1),
                   "cable length at q = 0 is not 2h (end_joint + 1)");
    }
  }
  return 0;
}
