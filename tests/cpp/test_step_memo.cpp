// The exact memo of the 3-D planner's step clearances (planning/detail/bit_memo.hpp): a value is
// found only for a key equal bit for bit, the memo stays within its capacity, and plans with the
// memo are the plans without it, bit for bit (the bundled 3-D scenes and the strut gate, with
// the memo taking a share of the queries).
#include <catch2/catch.hpp>

#include "hrmplan/collision/motion_sweep3.hpp"
#include "hrmplan/io/plan_io.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/planning/detail/bit_memo.hpp"
#include "hrmplan/planning/dse_planner3.hpp"
#include "hrmplan/planning/reference_path3.hpp"
#include "support/same_bits.hpp"
#include "support/random.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

using Memo = hrmplan::detail::BitMemo<3, double>;

using hrmplan::test::same_bits;
using hrmplan::test::same_double;

/// The memo switched on or off for the calls in its lifetime (back on afterwards).
struct MemoSwitch {
  explicit MemoSwitch(bool on) { hrmplan::detail::set_step_clearance_memo(on); }
  ~MemoSwitch() { hrmplan::detail::set_step_clearance_memo(true); }
};

void require_same(const hrmplan::PlannerResult3& a, const hrmplan::PlannerResult3& b) {
  REQUIRE(a.status == b.status);
  CHECK(a.message == b.message);
  CHECK(a.iterations == b.iterations);
  CHECK(a.backtracks == b.backtracks);
  CHECK(a.optimized_moves == b.optimized_moves);
  CHECK(same_bits(a.path, b.path));
  CHECK(same_double(a.min_clearance, b.min_clearance));
  CHECK(same_double(a.objective, b.objective));
  CHECK(same_double(a.objective_first, b.objective_first));
  CHECK(same_double(a.max_joint_angle, b.max_joint_angle));
}

}  // namespace

TEST_CASE("bit memo: a value comes back only for a key equal bit for bit", "[step_memo]") {
  auto rng = hrmplan::test::make_rng(4101);
  Memo memo(1 << 20);
  std::vector<Memo::Key> keys;
  for (int i = 0; i < 2000; ++i) {
    Memo::Key k{hrmplan::test::uniform(rng, -1e3, 1e3), hrmplan::test::uniform(rng, -1, 1), double(i % 7)};
    keys.push_back(k);
    memo.put(k, double(i));
  }
  REQUIRE(memo.size() == keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    const double* v = memo.find(keys[i]);
    REQUIRE(v != nullptr);
    CHECK(*v == double(i));
    // Neighbouring doubles in any coordinate are other keys.
    for (int c = 0; c < 3; ++c) {
      Memo::Key up = keys[i], down = keys[i];
      up[size_t(c)] = std::nextafter(up[size_t(c)], std::numeric_limits<double>::infinity());
      down[size_t(c)] = std::nextafter(down[size_t(c)], -std::numeric_limits<double>::infinity());
      CHECK(memo.find(up) == nullptr);
      CHECK(memo.find(down) == nullptr);
    }
  }
  // -0.0 and 0.0 compare equal but are different bits: different keys.
  memo.put({0.0, 1.0, 2.0}, 5.0);
  CHECK(memo.find({-0.0, 1.0, 2.0}) == nullptr);
  REQUIRE(memo.find({0.0, 1.0, 2.0}) != nullptr);
  CHECK(*memo.find({0.0, 1.0, 2.0}) == 5.0);
  // A NaN key finds itself (same bits), though NaN != NaN.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  memo.put({nan, 0.0, 0.0}, 6.0);
  REQUIRE(memo.find({nan, 0.0, 0.0}) != nullptr);
  // put() replaces an equal key's value.
  memo.put({0.0, 1.0, 2.0}, 7.0);
  CHECK(*memo.find({0.0, 1.0, 2.0}) == 7.0);
}

TEST_CASE("bit memo: it never holds more than its capacity, and what it finds is right", "[step_memo]") {
  auto rng = hrmplan::test::make_rng(4102);
  Memo memo(100);
  size_t largest = 0;
  int found = 0;
  for (int i = 0; i < 5000; ++i) {
    const double a = double(int(hrmplan::test::uniform(rng, 0, 300)));  // repeats
    const Memo::Key k{a, 2 * a, -a};
    if (const double* v = memo.find(k)) {
      CHECK(*v == 3 * a);
      ++found;
    } else {
      memo.put(k, 3 * a);
    }
    largest = std::max(largest, memo.size());
  }
  CHECK(largest <= 100);
  CHECK(found > 100);
  Memo none(0);  // capacity 0: stores nothing
  none.put({1, 2, 3}, 4);
  CHECK(none.size() == 0);
  CHECK(none.find({1, 2, 3}) == nullptr);
}

TEST_CASE("3-D planner: plans with the step-clearance memo are the plans without it, bit for bit", "[step_memo][planner3]") {
  const std::string scenes = HRMPLAN_SCENES_DIR;
  long long hits = 0;
  for (const char* name : {"cavity3d", "pipe3d", "cavity_extruded"}) {
    CAPTURE(name);
    const hrmplan::Scene3 scene = hrmplan::read_scene3(scenes + "/" + std::string(name) + ".scene.json");
    const hrmplan::CollisionWorld3 world(scene);
    hrmplan::ReferenceOptions ro;
    ro.seed = 1;
    const hrmplan::ReferenceResult3 ref = hrmplan::reference_for_scene(scene, world, ro);
    REQUIRE(ref);
    for (int variant = 0; variant < 2; ++variant) {
      hrmplan::PlannerOptions o;
      o.seed = 1;
      o.time_limit = 600;
      if (variant == 1) {  // the paper's Algorithm 1 alone
        o.rank_candidates = 1;
        o.optimize_moves = 0;
      }
      const long long before = hrmplan::detail::step_clearance_memo_hits();
      const hrmplan::PlannerResult3 with = hrmplan::plan_local(scene, world, ref.waypoints, o);
      hits += hrmplan::detail::step_clearance_memo_hits() - before;
      hrmplan::PlannerResult3 without;
      {
        const MemoSwitch off(false);
        without = hrmplan::plan_local(scene, world, ref.waypoints, o);
      }
      INFO(with.message);
      CHECK(with.status == hrmplan::PlanStatus::reached);
      require_same(with, without);
    }
  }
  // The memo was used (else the comparison would prove nothing).
  CHECK(hits > 100);
}
