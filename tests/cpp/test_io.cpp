// Scene and plan files: every kind of bad input, round trips, the start-form conversion.
#include <catch2/catch.hpp>

#include "hrmplan/core/error.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kData = HRMPLAN_TEST_DATA_DIR;
const std::string kScenePath = kData + "/two-pillars.scene.json";
const std::string kPlanPath = kData + "/two-pillars.plan.json";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json load(const std::string& path) { return json::parse(slurp(path)); }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hrmplan_test_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct BadCase {
  const char* name;
  std::function<void(json&)> edit;
  const char* message;  // substring expected in the FormatError message
};

template <class Parse>
void expect_format_error(const std::string& text, const char* expected, Parse&& parse) {
  try {
    parse(text);
    FAIL("no FormatError; expected one containing: " << expected);
  } catch (const hrmplan::FormatError& e) {
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(what.rfind("[hrmplan] ", 0) == 0);
    CHECK(what.find(expected) != std::string::npos);
  }
}

void check_scene_equal(const hrmplan::Scene& a, const hrmplan::Scene& b) {
  CHECK(a.units == b.units);
  CHECK(a.dimension == b.dimension);
  CHECK(a.robot.links == b.robot.links);
  CHECK(a.robot.link_length == b.robot.link_length);
  CHECK(a.robot.half_width == b.robot.half_width);
  CHECK(a.robot.joint_limit == b.robot.joint_limit);
  CHECK(a.start_backbone == b.start_backbone);
  CHECK(a.target == b.target);
  CHECK(a.tolerance == b.tolerance);
  REQUIRE(a.obstacles.size() == b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    REQUIRE(a.obstacles[i].index() == b.obstacles[i].index());
    if (auto* c = std::get_if<hrmplan::Circle>(&a.obstacles[i])) {
      CHECK(c->center == std::get<hrmplan::Circle>(b.obstacles[i]).center);
      CHECK(c->radius == std::get<hrmplan::Circle>(b.obstacles[i]).radius);
    } else {
      CHECK(std::get<hrmplan::Polygon>(a.obstacles[i]).points == std::get<hrmplan::Polygon>(b.obstacles[i]).points);
    }
  }
  REQUIRE(a.walls.size() == b.walls.size());
  for (std::size_t i = 0; i < a.walls.size(); ++i) {
    REQUIRE(a.walls[i].index() == b.walls[i].index());
    if (auto* w = std::get_if<hrmplan::Arc>(&a.walls[i])) {
      const auto& v = std::get<hrmplan::Arc>(b.walls[i]);
      CHECK(w->center == v.center);
      CHECK(w->radius == v.radius);
      CHECK(w->start == v.start);
      CHECK(w->end == v.end);
    } else {
      CHECK(std::get<hrmplan::Polyline>(a.walls[i]).points == std::get<hrmplan::Polyline>(b.walls[i]).points);
    }
  }
  REQUIRE(a.reference.has_value() == b.reference.has_value());
  if (a.reference) CHECK(*a.reference == *b.reference);
}

void check_plan_equal(const hrmplan::Plan& a, const hrmplan::Plan& b) {
  CHECK(a.status == b.status);
  CHECK(a.message == b.message);
  CHECK(a.units == b.units);
  CHECK(a.robot.links == b.robot.links);
  CHECK(a.robot.link_length == b.robot.link_length);
  CHECK(a.robot.half_width == b.robot.half_width);
  CHECK(a.robot.joint_limit == b.robot.joint_limit);
  CHECK(a.path == b.path);
  REQUIRE(a.frames.size() == b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    CHECK(a.frames[i].s == b.frames[i].s);
    CHECK(a.frames[i].backbone == b.frames[i].backbone);
    CHECK(a.frames[i].base == b.frames[i].base);
    CHECK(a.frames[i].joints == b.frames[i].joints);
    REQUIRE(a.frames[i].arm_joints.has_value() == b.frames[i].arm_joints.has_value());
    if (a.frames[i].arm_joints) CHECK(*a.frames[i].arm_joints == *b.frames[i].arm_joints);
  }
  CHECK(a.stats.planning_time_ms == b.stats.planning_time_ms);
  CHECK(a.stats.min_clearance == b.stats.min_clearance);
  CHECK(a.stats.iterations == b.stats.iterations);
  CHECK(a.stats.extra == b.stats.extra);
}

}  // namespace

TEST_CASE("the example scene reads with its values", "[io]") {
  const hrmplan::Scene sc = hrmplan::read_scene(kScenePath);
  CHECK(sc.units == "mm");
  CHECK(sc.robot.links == 8);
  CHECK(sc.robot.link_length == 128.5);
  CHECK(sc.robot.half_width == 25.0);
  // 1.5708 is pi/2 rounded; it is read as pi/2 exactly.
  CHECK(sc.robot.joint_limit == Approx(M_PI / 2).margin(1e-15));
  CHECK(sc.start_backbone.rows() == 9);
  CHECK(sc.start_backbone(8, 0) == 1028.0);
  CHECK(sc.target == Eigen::Vector2d(1750, 420));
  REQUIRE(sc.obstacles.size() == 2);
  CHECK(std::get<hrmplan::Circle>(sc.obstacles[0]).radius == 60.0);
  CHECK(std::get<hrmplan::Polygon>(sc.obstacles[1]).points.rows() == 4);
  REQUIRE(sc.walls.size() == 2);
  CHECK(std::get<hrmplan::Arc>(sc.walls[1]).end == 1.4);
  CHECK_FALSE(sc.reference.has_value());
}

TEST_CASE("defaults apply to a minimal scene and extra keys are ignored", "[io]") {
  const std::string text = R"({"format": "hrmplan-scene/1", "comment": {"any": [1, 2]},
    "start": {"base": [0, 0], "heading": 0, "joints": [0, 0, 0, 0, 0, 0, 0, 0]}, "target": [900, 100]})";
  const hrmplan::Scene sc = hrmplan::parse_scene(text, "min.json");
  CHECK(sc.units == "mm");
  CHECK(sc.dimension == 2);
  CHECK(sc.robot.links == 8);
  CHECK(sc.robot.link_length == 128.5);
  CHECK(sc.robot.half_width == 25.0);
  CHECK(sc.robot.joint_limit == Approx(M_PI / 2));
  CHECK(sc.tolerance == 5.0);
  CHECK(sc.obstacles.empty());
  CHECK(sc.walls.empty());
  CHECK_FALSE(sc.reference.has_value());
  CHECK(sc.start_backbone.row(8).isApprox(Eigen::RowVector2d(8 * 128.5, 0)));
}

TEST_CASE("start as base, heading and joints becomes the backbone", "[io]") {
  json j = load(kScenePath);
  const Eigen::Vector2d base(-20.0, 35.0);
  const double heading = 0.4;
  Eigen::VectorXd q(8);
  q << 0.1, -0.3, 0.25, 0.0, -0.5, 0.7, -0.2, 0.05;
  j["start"] = {{"base", {base.x(), base.y()}}, {"heading", heading}, {"joints", std::vector<double>(q.data(), q.data() + 8)}};
  const hrmplan::Scene sc = hrmplan::parse_scene(j.dump(), "pose.json");
  REQUIRE(sc.start_backbone.rows() == 9);
  // Independent forward computation of the chain.
  double theta = heading;
  Eigen::Vector2d p = base;
  CHECK((sc.start_backbone.row(0).transpose() - p).norm() < 1e-12);
  for (int k = 0; k < 8; ++k) {
    theta += q[k];
    p += 128.5 * Eigen::Vector2d(std::cos(theta), std::sin(theta));
    CHECK((sc.start_backbone.row(k + 1).transpose() - p).norm() < 1e-9);
  }
  // And back: the relative angles of the backbone are the joints.
  const Eigen::VectorXd back = hrmplan::planar_joints<double>(sc.start_backbone, heading);
  CHECK((back - q).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("every kind of bad scene is a FormatError naming the file and key path", "[io]") {
  const json good = load(kScenePath);
  const std::vector<BadCase> cases = {
      {"missing format", [](json& j) { j.erase("format"); }, "bad.json: format: required key is missing"},
      {"unknown format", [](json& j) { j["format"] = "hrmplan-scene/2"; }, "format: expected \"hrmplan-scene/1\", got \"hrmplan-scene/2\""},
      {"plan given as scene", [](json& j) { j["format"] = "hrmplan-plan/1"; }, "format: expected \"hrmplan-scene/1\""},
      {"top level not object", [](json& j) { j = json::array({1, 2}); }, "bad.json: expected an object, got array"},
      {"missing start", [](json& j) { j.erase("start"); }, "start: required key is missing"},
      {"missing target", [](json& j) { j.erase("target"); }, "target: required key is missing"},
      {"null target", [](json& j) { j["target"] = nullptr; }, "target: required key is missing"},
      {"target wrong type", [](json& j) { j["target"] = "here"; }, "target: expected a point [x, y], got string"},
      {"target wrong size", [](json& j) { j["target"] = {1.0}; }, "target: expected 2 numbers, got 1"},
      {"target element type", [](json& j) { j["target"] = {1.0, true}; }, "target[1]: expected a number, got boolean"},
      {"dimension 4", [](json& j) { j["dimension"] = 4; }, "dimension: must be 2 or 3, got 4"},
      {"units empty", [](json& j) { j["units"] = ""; }, "units: must be a non-empty string"},
      {"units number", [](json& j) { j["units"] = 1; }, "units: expected a string, got number"},
      {"robot not object", [](json& j) { j["robot"] = 3; }, "robot: expected an object, got number"},
      {"links 1", [](json& j) { j["robot"]["links"] = 1; }, "robot.links: must be an integer >= 2, got 1"},
      {"links fractional", [](json& j) { j["robot"]["links"] = 8.5; }, "robot.links: expected an integer, got 8.5"},
      {"links string", [](json& j) { j["robot"]["links"] = "8"; }, "robot.links: expected a number, got string"},
      {"link_length negative", [](json& j) { j["robot"]["link_length"] = -1; }, "robot.link_length: must be > 0, got -1"},
      {"half_width negative", [](json& j) { j["robot"]["half_width"] = -0.5; }, "robot.half_width: must be >= 0, got -0.5"},
      {"joint_limit above pi/2", [](json& j) { j["robot"]["joint_limit"] = 2.0; }, "robot.joint_limit: must be in (0, pi/2]"},
      {"joint_limit zero", [](json& j) { j["robot"]["joint_limit"] = 0; }, "robot.joint_limit: must be in (0, pi/2]"},
      {"tolerance zero", [](json& j) { j["tolerance"] = 0; }, "tolerance: must be > 0, got 0"},
      {"negative radius", [](json& j) { j["obstacles"][0]["radius"] = -2; }, "bad.json: obstacles[0].radius: must be > 0, got -2"},
      {"zero radius", [](json& j) { j["obstacles"][0]["radius"] = 0; }, "obstacles[0].radius: must be > 0, got 0"},
      {"missing center", [](json& j) { j["obstacles"][0].erase("center"); }, "obstacles[0].center: required key is missing"},
      {"missing type", [](json& j) { j["obstacles"][1].erase("type"); }, "obstacles[1].type: required key is missing"},
      {"unknown obstacle type", [](json& j) { j["obstacles"][1]["type"] = "blob"; }, "obstacles[1].type: unknown obstacle type \"blob\""},
      {"3-D type in planar scene", [](json& j) { j["obstacles"][0]["type"] = "sphere"; }, "obstacles[0].type: \"sphere\" needs \"dimension\": 3"},
      {"obstacles not array", [](json& j) { j["obstacles"] = json::object(); }, "obstacles: expected an array, got object"},
      {"obstacle not object", [](json& j) { j["obstacles"][1] = 5; }, "obstacles[1]: expected an object, got number"},
      {"polygon two points", [](json& j) { j["obstacles"][1]["points"] = {{0, 0}, {1, 0}}; }, "obstacles[1].points: a polygon needs at least 3 points, got 2"},
      {"polygon self-intersecting", [](json& j) { j["obstacles"][1]["points"] = {{0, 0}, {10, 10}, {12, 0}, {0, 6}}; }, "obstacles[1].points: polygon is self-intersecting"},
      {"polygon fold-back", [](json& j) { j["obstacles"][1]["points"] = {{0, 0}, {10, 0}, {5, 0}, {5, 5}}; }, "obstacles[1].points: polygon is self-intersecting"},
      {"polygon zero area", [](json& j) { j["obstacles"][1]["points"] = {{0, 0}, {10, 0}, {20, 0}}; }, "obstacles[1].points: polygon has zero area"},
      {"polygon repeated point", [](json& j) { j["obstacles"][1]["points"] = {{0, 0}, {10, 0}, {10, 0}, {0, 10}}; }, "obstacles[1].points: polygon points [1] and [2] coincide"},
      {"polygon point of 3", [](json& j) { j["obstacles"][1]["points"][2] = {1, 2, 3}; }, "obstacles[1].points[2]: expected 2 numbers, got 3"},
      {"arc start = end", [](json& j) { j["walls"][1]["end"] = -0.2; }, "walls[1]: arc start = end = -0.2"},
      {"arc empty by wrap", [](json& j) { j["walls"][1]["start"] = 2 * M_PI; j["walls"][1]["end"] = 0.0; }, "walls[1]: arc end 0 is start"},
      {"arc negative radius", [](json& j) { j["walls"][1]["radius"] = -900; }, "walls[1].radius: must be > 0, got -900"},
      {"arc missing end", [](json& j) { j["walls"][1].erase("end"); }, "walls[1].end: required key is missing"},
      {"polyline one point", [](json& j) { j["walls"][0]["points"] = {{0, 0}}; }, "walls[0].points: a polyline needs at least 2 points, got 1"},
      {"unknown wall type", [](json& j) { j["walls"][0]["type"] = "circle"; }, "walls[0].type: unknown wall type \"circle\""},
      {"backbone too short", [](json& j) { j["start"]["backbone"].erase(8); }, "start.backbone: expected links+1 = 9 points (robot.links = 8), got 8"},
      {"backbone spacing", [](json& j) { j["start"]["backbone"][8] = {1030, 0}; }, "start.backbone[8]: must be link_length = 128.5 from start.backbone[7]"},
      {"backbone spacing just over 1e-6", [](json& j) { j["start"]["backbone"][8] = {1028 + 128.5 * 2e-6, 0}; }, "start.backbone[8]: must be link_length"},
      {"start neither form", [](json& j) { j["start"] = {{"shape", 1}}; }, "start: expected \"backbone\" (links+1 points) or \"base\""},
      {"start joints count", [](json& j) { j["start"] = {{"base", {0, 0}}, {"heading", 0}, {"joints", {0, 0}}}; }, "start.joints: expected 8 angles (robot.links), got 2"},
      {"start heading missing", [](json& j) { j["start"] = {{"base", {0, 0}}, {"joints", std::vector<double>(8, 0.0)}}; }, "start.heading: required key is missing"},
      {"reference empty", [](json& j) { j["reference"] = json::array(); }, "reference: needs at least 1 points, got 0"},
      {"reference bad point", [](json& j) { j["reference"] = {{0, 0}, {1}}; }, "reference[1]: expected 2 numbers, got 1"},
  };
  for (const auto& c : cases) {
    json j = good;
    c.edit(j);
    INFO("case: " << c.name);
    expect_format_error(j.dump(), c.message, [](const std::string& t) { return hrmplan::parse_scene(t, "bad.json"); });
  }
}

TEST_CASE("JSON syntax errors name the file, line and column", "[io]") {
  expect_format_error("{\n  \"format\": \"hrmplan-scene/1\",\n  \"target\": [1, NaN]\n}", "s.json: invalid JSON at line 3",
                      [](const std::string& t) { return hrmplan::parse_scene(t, "s.json"); });
  expect_format_error("", "s.json: invalid JSON", [](const std::string& t) { return hrmplan::parse_scene(t, "s.json"); });
  // A literal too large for a double is a non-finite number, named by its key.
  expect_format_error(R"({"format": "hrmplan-scene/1", "start": {"base": [0, 0], "heading": 0, "joints": [0,0,0,0,0,0,0,0]}, "target": [1e999, 0]})",
                      "s.json: number 1e999 at line 1, column 112 is not finite", [](const std::string& t) { return hrmplan::parse_scene(t, "s.json"); });
  // Non-finite values built in code are named by key path.
  {
    hrmplan::Scene sc = hrmplan::read_scene(kScenePath);
    std::get<hrmplan::Circle>(sc.obstacles[0]).radius = INFINITY;
    CHECK_THROWS_WITH(hrmplan::validate_scene(sc, "v.json"), Catch::Contains("v.json: obstacles[0].radius: must be a finite number, got inf"));
    hrmplan::Plan p = hrmplan::read_plan(kPlanPath);
    p.frames[2].joints[1] = NAN;
    CHECK_THROWS_WITH(hrmplan::validate_plan(p, "v.json"), Catch::Contains("v.json: frames[2].joints[1]: must be an angle in (-pi, pi], got nan"));
  }
  // Non-finite numbers anywhere (JSON cannot spell inf; a huge literal overflows to it).
  {
    std::string t = load(kScenePath).dump();
    t.replace(t.find("\"radius\":60"), 11, "\"radius\":-1e999");
    expect_format_error(t, "s.json: number -1e999 at line 1",
                        [](const std::string& x) { return hrmplan::parse_scene(x, "s.json"); });
    std::string u = load(kPlanPath).dump();
    u.replace(u.find("[0.0,0.0]"), 9, "[0.0,1e999]");
    expect_format_error(u, "p.json: number 1e999 at line 1",
                        [](const std::string& x) { return hrmplan::parse_plan(x, "p.json"); });
  }
  CHECK_THROWS_AS(hrmplan::read_scene(kData + "/no-such-file.json"), hrmplan::FormatError);
  CHECK_THROWS_WITH(hrmplan::read_scene(kData + "/no-such-file.json"), Catch::Contains("no-such-file.json: cannot open file"));
}

TEST_CASE("scene and plan files round-trip exactly", "[io]") {
  const fs::path dir = temp_dir("roundtrip");
  const hrmplan::Scene sc = hrmplan::read_scene(kScenePath);
  hrmplan::write_scene((dir / "s.json").string(), sc);
  check_scene_equal(sc, hrmplan::read_scene((dir / "s.json").string()));

  const hrmplan::Plan p = hrmplan::read_plan(kPlanPath, sc);
  hrmplan::write_plan((dir / "p.json").string(), p);
  check_plan_equal(p, hrmplan::read_plan((dir / "p.json").string()));

  // A scene with a reference, awkward doubles and a plan with every optional field.
  hrmplan::Scene s2 = sc;
  s2.reference = hrmplan::Points2(3, 2);
  *s2.reference << 0.1, 0.2, 1.0 / 3.0, 2e-9, 1234.5678901234567, -0.0;
  s2.units = "m";
  hrmplan::write_scene((dir / "s2.json").string(), s2);
  check_scene_equal(s2, hrmplan::read_scene((dir / "s2.json").string()));

  hrmplan::Plan p2 = p;
  p2.status = hrmplan::PlanStatus::failed;
  p2.message = "stuck at node 12 \"near\" obstacle 1";
  p2.units.reset();
  p2.stats.planning_time_ms = 1.7;
  p2.stats.iterations = 41;
  p2.stats.extra["tries"] = 3;
  p2.frames[3].arm_joints = Eigen::VectorXd::LinSpaced(16, -1.0, 1.0);
  hrmplan::write_plan((dir / "p2.json").string(), p2);
  check_plan_equal(p2, hrmplan::read_plan((dir / "p2.json").string()));
  fs::remove_all(dir);
}

TEST_CASE("writers validate first and never clobber on failure", "[io]") {
  const fs::path dir = temp_dir("atomic");
  const std::string target = (dir / "s.json").string();
  const hrmplan::Scene sc = hrmplan::read_scene(kScenePath);
  hrmplan::write_scene(target, sc);
  const std::string before = slurp(target);
  hrmplan::Scene bad = sc;
  std::get<hrmplan::Circle>(bad.obstacles[0]).radius = -1;
  CHECK_THROWS_WITH(hrmplan::write_scene(target, bad), Catch::Contains("obstacles[0].radius: must be > 0, got -1"));
  CHECK(slurp(target) == before);
  hrmplan::Plan p = hrmplan::read_plan(kPlanPath);
  p.path(12, 0) += 5.0;
  CHECK_THROWS_AS(hrmplan::write_plan((dir / "p.json").string(), p), hrmplan::FormatError);
  CHECK_FALSE(fs::exists(dir / "p.json"));
  // Writing into a missing directory fails cleanly.
  CHECK_THROWS_AS(hrmplan::write_scene((dir / "missing" / "s.json").string(), sc), hrmplan::Error);
  // No temporaries are left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("every kind of bad plan is a FormatError naming the file and key path", "[io]") {
  const json good = load(kPlanPath);
  const std::vector<BadCase> cases = {
      {"missing format", [](json& j) { j.erase("format"); }, "plan.json: format: required key is missing"},
      {"scene given as plan", [](json& j) { j["format"] = "hrmplan-scene/1"; }, "format: expected \"hrmplan-plan/1\", got \"hrmplan-scene/1\""},
      {"missing status", [](json& j) { j.erase("status"); }, "status: required key is missing"},
      {"bad status", [](json& j) { j["status"] = "done"; }, "status: expected \"reached\" or \"failed\", got \"done\""},
      {"missing robot", [](json& j) { j.erase("robot"); }, "robot: required key is missing"},
      {"missing path", [](json& j) { j.erase("path"); }, "path: required key is missing"},
      {"message type", [](json& j) { j["message"] = 3; }, "message: expected a string, got number"},
      {"robot links", [](json& j) { j["robot"]["links"] = 0; }, "robot.links: must be an integer >= 2, got 0"},
      {"path too short", [](json& j) { j["path"] = {{0, 0}, {128.5, 0}}; }, "path: needs at least links+1 = 9 points (the start backbone), got 2"},
      {"path spacing", [](json& j) { j["path"][12][0] = 1440.0; }, "path[12]: must be link_length = 128.5 from path[11]"},
      {"path last zero", [](json& j) { j["path"][15] = j["path"][14]; }, "path[15]: the last node coincides"},
      {"path last longer", [](json& j) { j["path"][15] = {1679.613889115 + 130.0, 401.680686721}; }, "path[15]: the last segment may be shorter than link_length"},
      {"path point 3-D", [](json& j) { j["path"][3] = {1, 2, 3}; }, "path[3]: expected 2 numbers, got 3"},
      {"frames not array", [](json& j) { j["frames"] = 1; }, "frames: expected an array, got number"},
      {"frame missing s", [](json& j) { j["frames"][2].erase("s"); }, "frames[2].s: required key is missing"},
      {"frame s out of range", [](json& j) { j["frames"][2]["s"] = 5000.0; }, "frames[2].s: must be in [0, "},
      {"frame backbone count", [](json& j) { j["frames"][1]["backbone"].erase(0); }, "frames[1].backbone: expected links+1 = 9 points, got 8"},
      {"frame backbone spacing", [](json& j) { j["frames"][1]["backbone"][0][0] = 0.0; }, "frames[1].backbone[1]: must be link_length"},
      {"frame base size", [](json& j) { j["frames"][1]["base"] = {0, 0}; }, "frames[1].base: expected 3 numbers [x, y, heading], got 2"},
      {"frame joints count", [](json& j) { j["frames"][1]["joints"].erase(0); }, "frames[1].joints: expected 8 angles (robot.links), got 7"},
      {"frame joint range", [](json& j) { j["frames"][1]["joints"][3] = 4.0; }, "frames[1].joints[3]: must be an angle in (-pi, pi], got 4"},
      {"frame arm_joints count", [](json& j) { j["frames"][1]["arm_joints"] = {0, 0}; }, "frames[1].arm_joints: expected 16 angles (2 x links), got 2"},
      {"stats not object", [](json& j) { j["stats"] = {1}; }, "stats: expected an object, got array"},
      {"stats iterations", [](json& j) { j["stats"]["iterations"] = -1; }, "stats.iterations: must be an integer >= 0, got -1"},
      {"stats time type", [](json& j) { j["stats"]["planning_time_ms"] = "fast"; }, "stats.planning_time_ms: expected a number, got string"},
      {"stats time negative", [](json& j) { j["stats"]["planning_time_ms"] = -1.0; }, "stats.planning_time_ms: must be a finite number >= 0"},
  };
  for (const auto& c : cases) {
    json j = good;
    c.edit(j);
    INFO("case: " << c.name);
    expect_format_error(j.dump(), c.message, [](const std::string& t) { return hrmplan::parse_plan(t, "plan.json"); });
  }
}

TEST_CASE("a plan must match its scene", "[io]") {
  const hrmplan::Scene sc = hrmplan::read_scene(kScenePath);
  json j = load(kPlanPath);
  j["units"] = "m";
  const hrmplan::Plan p = hrmplan::parse_plan(j.dump(), "plan.json");
  CHECK_THROWS_WITH(hrmplan::check_plan_matches_scene(p, sc, "plan.json"),
                    Catch::Contains("plan.json: units: \"m\" does not match the scene's \"mm\""));
  j = load(kPlanPath);
  j["robot"]["half_width"] = 20.0;
  CHECK_THROWS_WITH(hrmplan::check_plan_matches_scene(hrmplan::parse_plan(j.dump(), "plan.json"), sc, "plan.json"),
                    Catch::Contains("robot.half_width: 20 does not match the scene's 25"));
  j = load(kPlanPath);
  j.erase("units");  // absent units are not a mismatch
  CHECK_NOTHROW(hrmplan::check_plan_matches_scene(hrmplan::parse_plan(j.dump(), "plan.json"), sc, "plan.json"));
}

TEST_CASE("plan status: explicit bool and string form", "[io]") {
  hrmplan::PlanStatus s = hrmplan::PlanStatus::reached;
  CHECK(static_cast<bool>(s));
  CHECK(hrmplan::to_string(s) == "reached");
  s = hrmplan::PlanStatus::failed;
  CHECK_FALSE(static_cast<bool>(s));
  CHECK(std::string(s.str()) == "failed");
  CHECK(hrmplan::PlanStatus::from_string("reached") == hrmplan::PlanStatus(hrmplan::PlanStatus::reached));
  CHECK_FALSE(hrmplan::PlanStatus::from_string("Reached").has_value());
  static_assert(!std::is_convertible_v<hrmplan::PlanStatus, bool>, "the bool conversion must be explicit");
}

TEST_CASE("3-D scenes: sphere, cylinder, box with rotation, mesh relative to the file", "[io]") {
  const fs::path dir = temp_dir("scene3");
  fs::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "rock.stl") << "solid rock\nendsolid rock\n";
  const double c = std::cos(0.3), s = std::sin(0.3);
  json j = {{"format", "hrmplan-scene/1"},
            {"dimension", 3},
            {"units", "mm"},
            {"robot", {{"links", 3}, {"link_length", 100.0}, {"half_width", 10.0}, {"joint_limit", 1.0}}},
            {"start", {{"backbone", {{0, 0, 0}, {100, 0, 0}, {200, 0, 0}, {300, 0, 0}}}}},
            {"target", {500, 100, 50}},
            {"obstacles",
             {{{"type", "sphere"}, {"center", {400, 0, 0}}, {"radius", 30}},
              {{"type", "cylinder"}, {"center", {400, 200, 0}}, {"axis", {0, 0, 2}}, {"radius", 20}, {"length", 300}},
              {{"type", "box"}, {"center", {250, -150, 0}}, {"size", {40, 50, 60}}, {"rotation", {{c, -s, 0}, {s, c, 0}, {0, 0, 1}}}},
              {{"type", "box"}, {"center", {250, 150, 0}}, {"size", {40, 50, 60}}},
              {{"type", "mesh"}, {"file", "meshes/rock.stl"}}}},
            {"reference", {{300, 0, 0}, {500, 100, 50}}}};
  const std::string path = (dir / "scene3.json").string();
  std::ofstream(path) << j.dump(2);
  const hrmplan::AnyScene any = hrmplan::read_any_scene(path);
  REQUIRE(std::holds_alternative<hrmplan::Scene3>(any));
  const hrmplan::Scene3 sc = hrmplan::read_scene3(path);
  REQUIRE(sc.obstacles.size() == 5);
  CHECK(std::get<hrmplan::Sphere>(sc.obstacles[0]).radius == 30);
  CHECK(std::get<hrmplan::Cylinder>(sc.obstacles[1]).axis == Eigen::Vector3d(0, 0, 2));
  CHECK(std::get<hrmplan::Box>(sc.obstacles[2]).rotation(1, 0) == s);
  CHECK(std::get<hrmplan::Box>(sc.obstacles[3]).rotation == hrmplan::Matrix3r::Identity());
  const auto& mesh = std::get<hrmplan::Mesh>(sc.obstacles[4]);
  CHECK(mesh.file == "meshes/rock.stl");
  CHECK(fs::equivalent(mesh.resolved_path, dir / "meshes" / "rock.stl"));
  CHECK(sc.reference->rows() == 2);
  CHECK_THROWS_WITH(hrmplan::read_scene(path), Catch::Contains("dimension: this is a dimension 3 scene"));

  // Written elsewhere, the mesh path is rewritten so that it still reaches the file.
  fs::create_directories(dir / "out");
  hrmplan::write_scene((dir / "out" / "copy.json").string(), sc);
  const hrmplan::Scene3 back = hrmplan::read_scene3((dir / "out" / "copy.json").string());
  CHECK(std::get<hrmplan::Mesh>(back.obstacles[4]).file == "../meshes/rock.stl");
  CHECK(std::get<hrmplan::Box>(back.obstacles[2]).rotation == std::get<hrmplan::Box>(sc.obstacles[2]).rotation);
  CHECK(back.start_backbone == sc.start_backbone);

  const std::vector<BadCase> cases = {
      {"circle in 3-D", [](json& x) { x["obstacles"][0]["type"] = "circle"; }, "obstacles[0].type: \"circle\" is planar"},
      {"2-D point in 3-D", [](json& x) { x["target"] = {1, 2}; }, "target: expected 3 numbers, got 2"},
      {"sphere radius", [](json& x) { x["obstacles"][0]["radius"] = -1; }, "obstacles[0].radius: must be > 0, got -1"},
      {"cylinder axis zero", [](json& x) { x["obstacles"][1]["axis"] = {0, 0, 0}; }, "obstacles[1].axis: must be a non-zero vector"},
      {"cylinder length", [](json& x) { x["obstacles"][1]["length"] = 0; }, "obstacles[1].length: must be > 0, got 0"},
      {"cylinder missing axis", [](json& x) { x["obstacles"][1].erase("axis"); }, "obstacles[1].axis: required key is missing"},
      {"box size", [](json& x) { x["obstacles"][2]["size"][1] = -5; }, "obstacles[2].size[1]: must be > 0, got -5"},
      {"box rotation not orthonormal", [](json& x) { x["obstacles"][2]["rotation"][0][0] = 2.0; }, "obstacles[2].rotation: must be orthonormal"},
      {"box rotation reflection", [](json& x) { x["obstacles"][2]["rotation"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}; }, "obstacles[2].rotation: must be a proper rotation"},
      {"box rotation shape", [](json& x) { x["obstacles"][2]["rotation"] = {1, 0, 0, 1}; }, "obstacles[2].rotation: expected a 3x3 row-major matrix"},
      {"mesh missing file", [](json& x) { x["obstacles"][4]["file"] = "meshes/none.stl"; }, "obstacles[4].file: no such file \"meshes/none.stl\""},
      {"mesh extension", [](json& x) { x["obstacles"][4]["file"] = "meshes/rock.ply"; }, "obstacles[4].file: expected an .stl or .obj file"},
      {"walls in 3-D", [](json& x) { x["walls"] = {{{"type", "polyline"}, {"points", {{0, 0, 0}, {1, 0, 0}}}}}; }, "walls: a dimension 3 scene takes no walls"},
      {"start pose form in 3-D", [](json& x) { x["start"] = {{"base", {0, 0, 0}}, {"heading", 0}, {"joints", {0, 0, 0}}}; }, "start: \"joints\" and \"heading\" belong to the planar start form"},
      {"backbone spacing 3-D", [](json& x) { x["start"]["backbone"][3] = {300, 0, 1}; }, "start.backbone[3]: must be link_length = 100"},
  };
  for (const auto& bc : cases) {
    json x = j;
    bc.edit(x);
    INFO("case: " << bc.name);
    expect_format_error(x.dump(), bc.message, [&](const std::string& t) { return hrmplan::parse_scene3(t, path); });
  }
  fs::remove_all(dir);
}
