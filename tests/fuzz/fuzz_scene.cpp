// Fuzzes the scene readers: parse_scene, parse_scene3 and parse_any_scene on arbitrary text.
// Oracle: a scene that reads is valid (validate_scene) and its written text reads back to the
// same text (format -> parse -> format is the identity). A 3-D scene's start backbone has its
// first segment in the base plane, and (when it is a valid chain) is the 3-D motion at s = 0,
// whose arm joints give it back through the model's forward kinematics.
#include "fuzz_common.hpp"

#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"

#include <cmath>
#include <optional>

#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

namespace {
// A directory that does not exist, so that mesh files never resolve (no file system effects).
const std::string kSource = "/nonexistent-hrmplan-fuzz/scene.json";

template <class SceneT>
void round_trip(const SceneT& sc) {
  std::string text1, text2;
  FUZZ_NOTHROW(hrmplan::validate_scene(sc, kSource));
  FUZZ_NOTHROW(text1 = hrmplan::format_scene(sc));
  hrmplan::AnyScene again;
  FUZZ_NOTHROW(again = hrmplan::parse_any_scene(text1, kSource));
  FUZZ_CHECK(std::holds_alternative<SceneT>(again), "dimension changed in a round trip");
  FUZZ_NOTHROW(text2 = hrmplan::format_scene(std::get<SceneT>(again)));
  FUZZ_CHECK(text1 == text2, "format(parse(format(scene))) != format(scene):\n" + text1 + "\n---\n" + text2);
}
void start3(const hrmplan::Scene3& sc) {
  const auto& bb = sc.start_backbone;
  const double L = sc.robot.link_length;
  FUZZ_CHECK(std::abs(bb(1, 2) - bb(0, 2)) <= 1e-6 * L, "3-D start: first segment off the base plane");
  if (sc.robot.links > 32 || !hrmplan::FollowTheLeader3d::check_path(bb, sc.robot.links, L).empty()) return;
  const hrmplan::FollowTheLeader3d m(bb, sc.robot.links, L);
  hrmplan::Points3 at0;
  FUZZ_NOTHROW(at0 = m.backbone(0.0));
  const double scale = L + bb.cwiseAbs().maxCoeff();
  FUZZ_CHECK((at0 - bb).cwiseAbs().maxCoeff() <= 1e-9 * scale, "3-D start: the motion at s = 0 is not the start backbone");
  std::optional<hrmplan::Hrmd> arm;
  if (!FUZZ_TRY(arm.emplace(hrmplan::plan_arm_parameters(sc.robot)))) return;
  Eigen::VectorXd q;
  if (!FUZZ_TRY(q = hrmplan::arm_joints_at(*arm, m, 0.0))) return;  // a start link not L long within 1e-6
  const hrmplan::Points3 back = hrmplan::backbone_of_arm_joints(*arm, m.base(0.0), bb(0, 2), q);
  FUZZ_CHECK((back - at0).cwiseAbs().maxCoeff() <= 1e-6 * L + 1e-12 * scale,
             "3-D start: arm_joints do not give the backbone back");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hrmplan::AnyScene any;
  const bool any_ok = FUZZ_TRY(any = hrmplan::parse_any_scene(text, kSource));
  hrmplan::Scene s2;
  const bool ok2 = FUZZ_TRY(s2 = hrmplan::parse_scene(text, kSource));
  hrmplan::Scene3 s3;
  const bool ok3 = FUZZ_TRY(s3 = hrmplan::parse_scene3(text, kSource));
  // The three readers agree: parse_any_scene succeeds exactly when one of the others does.
  FUZZ_CHECK(any_ok == (ok2 || ok3), "parse_any_scene disagrees with parse_scene/parse_scene3");
  FUZZ_CHECK(!(ok2 && ok3), "a text read both as a planar and as a 3-D scene");
  if (ok2) round_trip(s2);
  if (ok3) {
    round_trip(s3);
    start3(s3);
  }
  return 0;
}
