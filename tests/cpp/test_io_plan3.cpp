// 3-D plan and scene files (formats.md, "3-D scenes and plans"): the example pair reads and
// round-trips; frames from plan_frames; the base-plane rule naming the segment; both start forms
// of a 3-D scene; malformed 3-D files are FormatErrors naming the key path.
#include <catch2/catch.hpp>

#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"
#include "hrmplan/planning/motion_joints.hpp"
#include "hrmplan/planning/plan.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <unistd.h>

using nlohmann::json;
namespace fs = std::filesystem;
using Catch::Contains;

namespace {

const std::string kData = HRMPLAN_TEST_DATA_DIR;
const std::string kScene3 = kData + "/strut-gate.scene.json";
const std::string kPlan3 = kData + "/strut-gate.plan.json";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string format_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const hrmplan::FormatError& e) {
    return e.what();
  }
  return "no FormatError";
}

// A 3-D plan of a straight start along +x in the plane z = z0, then nodes bent by `pitch` (rad)
// about -y from node links+1 on: the tip leaves the base plane there.
hrmplan::Plan3 lifting_plan(int links, double L, int extra, double pitch, double z0 = 3.0) {
  hrmplan::Plan3 p;
  p.status = hrmplan::PlanStatus::reached;
  p.robot.links = links;
  p.robot.link_length = L;
  p.path.resize(links + 1 + extra, 3);
  for (int i = 0; i <= links; ++i) p.path.row(i) << L * i, 0.0, z0;
  for (int i = links + 1; i < p.path.rows(); ++i)
    p.path.row(i) = p.path.row(i - 1) + L * Eigen::RowVector3d(std::cos(pitch), 0.0, std::sin(pitch));
  return p;
}

}  // namespace

TEST_CASE("3-D plan files: the example pair reads, matches its frames and round-trips", "[io][plan3]") {
  const hrmplan::Scene3 sc = hrmplan::read_scene3(kScene3);
  const hrmplan::Plan3 p = hrmplan::read_plan3(kPlan3, sc);
  REQUIRE(p.path.cols() == 3);
  REQUIRE(p.frames.size() > 2);
  REQUIRE(p.status == hrmplan::PlanStatus::reached);
  // read_any_plan tells the dimension from the path.
  const hrmplan::AnyPlan any = hrmplan::read_any_plan(kPlan3);
  REQUIRE(std::holds_alternative<hrmplan::Plan3>(any));
  REQUIRE(std::holds_alternative<hrmplan::Plan>(hrmplan::read_any_plan(kData + "/two-pillars.plan.json")));
  // The tip leaves the base plane (that is what the example shows).
  const double z0 = p.path(0, 2);
  CHECK((p.path.col(2).array() - z0).abs().maxCoeff() > 10.0);
  // Our frames at the example's s match the example's frames (an independent writer).
  const double L = p.robot.link_length;
  const hrmplan::FollowTheLeader3d m(p.path, p.robot.links, L);
  const hrmplan::Hrmd arm(hrmplan::plan_arm_parameters(p.robot));
  for (const auto& f : p.frames) {
    CAPTURE(f.s);
    CHECK((m.backbone(f.s) - f.backbone).cwiseAbs().maxCoeff() <= 1e-6 * L);
    CHECK((hrmplan::arm_joints_at(arm, m, f.s) - f.arm_joints).cwiseAbs().maxCoeff() <= 1e-6);
    CHECK(std::abs(std::remainder(m.base(f.s)[2] - f.base[2], 2 * M_PI)) <= 1e-6);
  }
  // plan_frames gives the same sampling as the example's frames and is itself a valid plan.
  hrmplan::Plan3 q = p;
  const double step = p.frames[1].s - p.frames[0].s;  // the example samples every link
  q.frames = hrmplan::plan_frames(p.path, p.robot.links, L, step, true);
  // (The example repeats its final frame: its last regular sample is the end itself, which
  // frame_s() does not sample twice.)
  REQUIRE(q.frames.size() >= p.frames.size() - 1);
  REQUIRE(q.frames.size() <= p.frames.size());
  for (std::size_t i = 0; i < q.frames.size(); ++i) CHECK(q.frames[i].s == Approx(p.frames[i].s).margin(1e-9 * L));
  CHECK(q.frames.back().s == Approx(p.frames.back().s).margin(1e-9 * L));
  REQUIRE(q.frames[0].cable_lengths);
  CHECK(q.frames[0].cable_lengths->size() == 24);
  // Round trip through the writer and reader, bitwise.
  const fs::path dir = fs::temp_directory_path() / ("hrmplan_test_plan3_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  hrmplan::write_plan((dir / "p.json").string(), q);
  const hrmplan::Plan3 r = hrmplan::read_plan3((dir / "p.json").string());
  CHECK((r.path.array() == q.path.array()).all());
  REQUIRE(r.frames.size() == q.frames.size());
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    CHECK(r.frames[i].s == q.frames[i].s);
    CHECK((r.frames[i].backbone.array() == q.frames[i].backbone.array()).all());
    CHECK((r.frames[i].base.array() == q.frames[i].base.array()).all());
    CHECK((r.frames[i].arm_joints.array() == q.frames[i].arm_joints.array()).all());
    CHECK((r.frames[i].cable_lengths->array() == q.frames[i].cable_lengths->array()).all());
  }
  CHECK(r.stats.min_clearance == q.stats.min_clearance);
  // The scene round-trips too (its mesh paths relative to the directory written to).
  hrmplan::write_scene((dir / "s.json").string(), sc);
  const std::string scene_text = slurp((dir / "s.json").string());
  CHECK(scene_text.find("\"dimension\": 3") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("3-D plans: the base-plane rule names the segment the base travels on", "[io][plan3]") {
  const double L = 100.0;
  // The tip bends up at path[3]; with 4 more nodes the base reaches segment 3 (path[3] -> path[4]).
  hrmplan::Plan3 p = lifting_plan(3, L, 4, 0.4);
  const std::string why = format_error([&] { hrmplan::validate_plan(p, "lift.json"); });
  CHECK_THAT(why, Contains("lift.json: path[4]: segment 3 (path[3] -> path[4]) leaves the base plane z = 3"));
  CHECK_THAT(why, Contains("the base point travels on it"));
  // With 3 nodes the base ends exactly on path[3]: it has not travelled segment 3 -> valid.
  hrmplan::Plan3 ok = lifting_plan(3, L, 3, 0.4);
  CHECK_NOTHROW(hrmplan::validate_plan(ok, "ok.json"));
  ok.frames = hrmplan::plan_frames(ok.path, 3, L);
  CHECK_NOTHROW(hrmplan::validate_plan(ok, "ok.json"));
  // A tiny lift within 1e-6 L is in the plane.
  hrmplan::Plan3 tiny = lifting_plan(3, L, 4, 0.0);
  tiny.path(4, 2) += 0.5e-6 * L;
  tiny.path(5, 2) += 0.5e-6 * L;
  tiny.path(6, 2) += 0.5e-6 * L;
  tiny.path(7, 2) += 0.5e-6 * L;
  CHECK_NOTHROW(hrmplan::validate_plan(tiny, "tiny.json"));
  // Through the reader: the same message from the file.
  json j = json::parse(hrmplan::format_plan(ok));
  j["path"].push_back({j["path"].back()[0].get<double>() + L * std::cos(0.4), 0.0,
                       j["path"].back()[2].get<double>() + L * std::sin(0.4)});
  j.erase("frames");
  CHECK_THAT(format_error([&] { hrmplan::parse_plan3(j.dump(), "f.json"); }), Contains("f.json: path[4]: segment 3"));
  CHECK_THAT(format_error([&] { hrmplan::parse_any_plan(j.dump(), "f.json"); }), Contains("f.json: path[4]: segment 3"));
}

TEST_CASE("3-D plans: malformed files are FormatErrors naming the key path", "[io][plan3]") {
  const json good = json::parse(slurp(kPlan3));
  struct Case {
    const char* name;
    std::function<void(json&)> edit;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"no arm_joints", [](json& j) { j["frames"][1].erase("arm_joints"); }, "frames[1].arm_joints: required key is missing"},
      {"short arm_joints", [](json& j) { j["frames"][1]["arm_joints"].erase(0); }, "frames[1].arm_joints: expected 16 angles"},
      {"nan-ish arm joint", [](json& j) { j["frames"][2]["arm_joints"][3] = "x"; }, "frames[2].arm_joints[3]"},
      {"arm joints off the backbone", [](json& j) { j["frames"][2]["arm_joints"][3] = j["frames"][2]["arm_joints"][3].get<double>() + 0.01; },
       "frames[2].arm_joints: the model's forward kinematics"},
      {"2-D backbone point", [](json& j) { j["frames"][0]["backbone"][2] = {1.0, 2.0}; }, "frames[0].backbone[2]"},
      {"backbone off the motion",
       [](json& j) {
         for (auto& pt : j["frames"][3]["backbone"]) pt[2] = pt[2].get<double>() + 0.05;
       },
       "frames[3].backbone[0]: is "},
      {"base off the backbone", [](json& j) { j["frames"][3]["base"][0] = j["frames"][3]["base"][0].get<double>() + 1.0; },
       "frames[3].base: [x, y] is "},
      {"wrong heading", [](json& j) { j["frames"][3]["base"][2] = j["frames"][3]["base"][2].get<double>() + 0.1; },
       "frames[3].base[2]: heading"},
      {"bad cable length", [](json& j) { j["frames"][0]["cable_lengths"] = {1.0, -2.0}; }, "frames[0].cable_lengths[1]: must be a finite length >= 0"},
      {"mixed dimensions", [](json& j) { j["path"][4] = {1.0, 2.0}; }, "path[4]: expected 3 numbers"},
      {"spacing", [](json& j) { j["path"][9][2] = j["path"][9][2].get<double>() + 1.0; }, "path[9]: must be link_length"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.name);
    json j = good;
    c.edit(j);
    const std::string why = format_error([&] { hrmplan::parse_plan3(j.dump(), "bad.json"); });
    CAPTURE(why);
    CHECK(why.find(std::string("bad.json: ") + c.message) != std::string::npos);
  }
  // The wrong reader names the dimension.
  CHECK_THAT(format_error([&] { hrmplan::parse_plan(good.dump(), "p3.json"); }),
             Contains("p3.json: path: has 3-component points: this is a 3-D plan"));
  CHECK_THAT(format_error([&] { hrmplan::parse_plan3(slurp(kData + "/two-pillars.plan.json"), "p2.json"); }),
             Contains("p2.json: path: has 2-component points: this is a planar plan"));
  // A reader ignores a `joints` key in a 3-D frame.
  json jj = good;
  jj["frames"][0]["joints"] = {1, 2, 3};
  CHECK_NOTHROW(hrmplan::parse_plan3(jj.dump(), "j.json"));
}

TEST_CASE("3-D scenes: both start forms, the first segment in the base plane", "[io][plan3]") {
  const json good = json::parse(slurp(kScene3));
  const hrmplan::Scene3 sc = hrmplan::parse_scene3(good.dump(), kScene3);
  const double L = sc.robot.link_length;
  const hrmplan::Hrmd arm(hrmplan::plan_arm_parameters(sc.robot));
  // The {base, height, arm_joints} form: the model's forward kinematics; pair 0's yaw bends the
  // first link within the plane (allowed), a pitch on pair 1 lifts the later links.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  q[arm.yaw_joint(0)] = 0.3;
  q[arm.pitch_joint(1)] = 0.4;
  q[arm.yaw_joint(2)] = -0.2;
  json j = good;
  j["start"] = {{"base", {100.0, 200.0, 0.7}}, {"height", -50.0}, {"arm_joints", std::vector<double>(q.data(), q.data() + 16)}};
  const hrmplan::Scene3 s2 = hrmplan::parse_scene3(j.dump(), kData + "/fk.json");
  const hrmplan::Points3 fk = hrmplan::backbone_of_arm_joints(arm, Eigen::Vector3d(100.0, 200.0, 0.7), -50.0, q);
  CHECK((s2.start_backbone - fk).cwiseAbs().maxCoeff() == 0.0);
  CHECK(s2.start_backbone(0, 2) == -50.0);
  CHECK(std::abs(s2.start_backbone(1, 2) + 50.0) <= 1e-12 * L);
  CHECK(s2.start_backbone(3, 2) > -50.0 + 1.0);
  // The motion's heading is that of the first segment: 0.7 + 0.3.
  const hrmplan::FollowTheLeader3d m(s2.start_backbone, 8, L);
  CHECK(m.base(0.0)[2] == Approx(1.0).epsilon(1e-12));
  // Round-trip of the arm joints from that backbone with the motion's heading: pair 0's yaw is 0.
  const Eigen::VectorXd back = hrmplan::arm_joints_at(arm, m, 0.0);
  CHECK(std::abs(back[arm.yaw_joint(0)]) <= 1e-12);
  // Pair 0 pitched: the first segment leaves the base plane.
  q[arm.pitch_joint(0)] = 0.2;
  j["start"]["arm_joints"] = std::vector<double>(q.data(), q.data() + 16);
  CHECK_THAT(format_error([&] { hrmplan::parse_scene3(j.dump(), kData + "/fk.json"); }),
             Contains("fk.json: start.arm_joints: the backbone they give leaves the base plane on its first segment"));
  j["start"]["arm_joints"] = {0.0, 0.1};
  CHECK_THAT(format_error([&] { hrmplan::parse_scene3(j.dump(), kData + "/fk.json"); }), Contains("fk.json: start.arm_joints: expected 2 x links = 16 angles"));
  j["start"] = {{"base", {100.0, 200.0, 0.7}}, {"arm_joints", std::vector<double>(16, 0.0)}};
  CHECK_THAT(format_error([&] { hrmplan::parse_scene3(j.dump(), kData + "/fk.json"); }), Contains("fk.json: start.height: required key is missing"));
  j["start"] = {{"base", {100.0, 200.0}}, {"heading", 0.1}, {"joints", std::vector<double>(8, 0.0)}};
  CHECK_THAT(format_error([&] { hrmplan::parse_scene3(j.dump(), kData + "/fk.json"); }), Contains("fk.json: start: \"joints\" and \"heading\" belong to the planar start form"));
  // The backbone form: its first segment in the base plane.
  json b = good;
  b["start"]["backbone"][1][2] = b["start"]["backbone"][1][2].get<double>() + 1e-3;
  b["start"]["backbone"][1][0] = b["start"]["backbone"][1][0].get<double>();
  const std::string why = format_error([&] { hrmplan::parse_scene3(b.dump(), kData + "/bb.json"); });
  CAPTURE(why);
  CHECK((why.find("bb.json: start.backbone[1]") != std::string::npos));
}
