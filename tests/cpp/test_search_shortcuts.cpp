// The search's exact shortcuts (planning/dse_planner.hpp, detail::set_search_shortcuts): the
// post-optimisation re-checks a move's rule and corner queries first and drops a move whose
// clearance terms alone cannot win, and the look-ahead tries the turn that passed last right
// after its first try. Plans with the shortcuts must be the plans without them (each step
// re-checked in order, the look-ahead's plain order), bit for bit, in the plane and in space,
// with the shortcuts dropping a share of the moves (else the comparison would prove nothing).
#include <catch2/catch.hpp>

#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/dse_planner3.hpp"
#include "hrmplan/planning/reference_path.hpp"
#include "hrmplan/planning/reference_path3.hpp"
#include "support/same_bits.hpp"

#include <cstring>
#include <string>

namespace {

using hrmplan::test::same_bits;
using hrmplan::test::same_double;

/// The shortcuts switched on or off for the calls in its lifetime (back on afterwards).
struct ShortcutSwitch {
  explicit ShortcutSwitch(bool on) { hrmplan::detail::set_search_shortcuts(on); }
  ~ShortcutSwitch() { hrmplan::detail::set_search_shortcuts(true); }
};

template <class Result>
void require_same(const Result& a, const Result& b) {
  REQUIRE(a.status == b.status);
  CHECK(a.message == b.message);
  CHECK(a.iterations == b.iterations);
  CHECK(a.backtracks == b.backtracks);
  CHECK(a.rotations == b.rotations);
  CHECK(a.second_choices == b.second_choices);
  CHECK(a.optimized_moves == b.optimized_moves);
  CHECK(same_bits(a.path, b.path));
  CHECK(same_double(a.min_clearance, b.min_clearance));
  CHECK(same_double(a.objective, b.objective));
  CHECK(same_double(a.objective_first, b.objective_first));
  CHECK(same_double(a.max_joint_angle, b.max_joint_angle));
  CHECK(same_double(a.max_speed_gain, b.max_speed_gain));
}

}  // namespace

TEST_CASE("3-D planner: plans with the search's shortcuts are the plans without them, bit for bit",
          "[search_shortcuts][planner3]") {
  const std::string scenes = HRMPLAN_SCENES_DIR;
  const long long before = hrmplan::detail::search_shortcut_count();
  for (const char* name : {"cavity3d", "pipe3d", "cavity_extruded"}) {
    CAPTURE(name);
    const hrmplan::Scene3 scene = hrmplan::read_scene3(scenes + "/" + std::string(name) + ".scene.json");
    const hrmplan::CollisionWorld3 world(scene);
    hrmplan::ReferenceOptions ro;
    ro.seed = 1;
    const hrmplan::ReferenceResult3 ref = hrmplan::reference_for_scene(scene, world, ro);
    REQUIRE(ref);
    for (int variant = 0; variant < 2; ++variant) {
      CAPTURE(variant);
      hrmplan::PlannerOptions o;
      o.seed = 1;
      o.time_limit = 600;
      if (variant == 1) o.optimize_moves = 400;  // a longer post-optimisation, finer steps
      const hrmplan::PlannerResult3 with = hrmplan::plan_local(scene, world, ref.waypoints, o);
      hrmplan::PlannerResult3 without;
      {
        const ShortcutSwitch off(false);
        without = hrmplan::plan_local(scene, world, ref.waypoints, o);
      }
      INFO(with.message);
      CHECK(with.status == hrmplan::PlanStatus::reached);
      require_same(with, without);
    }
  }
  CHECK(hrmplan::detail::search_shortcut_count() - before > 100);
}

TEST_CASE("planar planner: plans with the search's shortcuts are the plans without them, bit for bit",
          "[search_shortcuts][planner]") {
  const std::string scenes = HRMPLAN_SCENES_DIR;
  const long long before = hrmplan::detail::search_shortcut_count();
  for (const char* name : {"cavity", "l_corner", "s_bend", "zigzag"}) {
    CAPTURE(name);
    const hrmplan::Scene scene = hrmplan::read_scene(scenes + "/" + std::string(name) + ".scene.json");
    for (int seed = 1; seed <= 2; ++seed) {
      CAPTURE(seed);
      hrmplan::PlannerOptions o;
      o.seed = seed;
      o.time_limit = 600;
      const hrmplan::PlannerResult with = hrmplan::plan_dse(scene, o);
      hrmplan::PlannerResult without;
      {
        const ShortcutSwitch off(false);
        without = hrmplan::plan_dse(scene, o);
      }
      INFO(with.message);
      require_same(with, without);
    }
  }
  CHECK(hrmplan::detail::search_shortcut_count() - before > 100);
}
