// Thread safety (issue 5, part 5): models, scenes and prepared worlds are immutable after
// construction and shareable for const use. Planning many scenes on 4 threads at once gives the
// node chains of one-by-one planning bit for bit (only iteration limits stop these runs, so they
// are deterministic), and concurrent const queries on one shared CollisionWorld3, PreparedScene
// and Hrmd equal the sequential answers.
#include "hrmplan/collision/scene_clearance.hpp"
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/envelope/link_sweep.hpp"
#include "hrmplan/io/scene_io.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"
#include "hrmplan/planning/dse_planner.hpp"
#include "hrmplan/planning/follow_the_leader.hpp"

#include "support/random.hpp"
#include "support/reference_scenes.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

using namespace hrmplan;

namespace {

constexpr int kThreads = 4;

std::string scene_file(const std::string& name) { return std::string(HRMPLAN_SCENES_DIR) + "/" + name + ".scene.json"; }

/// Runs job(i) for i in [0, n) on `threads` threads (work shared through an atomic counter), all
/// released at once so that they really overlap.
template <class F>
void parallel_for(int n, int threads, F&& job) {
  std::atomic<int> next{0};
  std::atomic<int> ready{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      ready.fetch_add(1);
      while (ready.load() < threads) std::this_thread::yield();
      for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) job(i);
    });
  for (auto& th : pool) th.join();
}

struct Job {
  const Scene* scene;
  PlannerOptions options;
};

/// Options whose runs end by iteration limits only (time limits far away): deterministic.
PlannerOptions deterministic(PlannerMethod method, std::uint64_t seed) {
  PlannerOptions o;
  o.method = method;
  o.seed = seed;
  o.time_limit = 600.0;
  o.reference.time_limit = 600.0;
  o.max_iterations = test::kSanitized ? 3000 : 20000;
  // Run moves and all, but not the cavity's whole 5000-move budget: the test is about threads
  // giving the plans of one-by-one planning, and it runs three times (twice beside busy
  // processes in .ci/test).
  o.optimize_moves = 600;
  return o;
}

}  // namespace

TEST_CASE("threads: planning bundled scenes and seeded variants on 4 threads equals one by one", "[threads]") {
  std::vector<Scene> scenes;
  for (const char* name : {"cavity", "l_corner", "s_bend", "zigzag", "impossible_gap"}) scenes.push_back(read_scene(scene_file(name)));
  // Seeded variants: the cavity's target moved a little, the clutter field.
  scenes.push_back(test::clutter_scene());
  {
    Scene v = scenes[0];
    std::mt19937_64 rng = test::make_rng(5);
    v.target += Eigen::Vector2d(test::uniform(rng, -20, 20), test::uniform(rng, -20, 20));
    scenes.push_back(v);
  }
  std::vector<Job> jobs;
  for (const Scene& s : scenes)
    for (PlannerMethod m : {PlannerMethod::dse, PlannerMethod::expanded}) {
      if (test::kSanitized && m == PlannerMethod::expanded) continue;  // ASan: half the work
      for (std::uint64_t seed : {1ULL, 2ULL}) {
        if (test::kSanitized && seed == 2) continue;
        jobs.push_back({&s, deterministic(m, seed)});
      }
    }
  const int n = int(jobs.size());
  std::vector<PlannerResult> serial(jobs.size());
  for (int i = 0; i < n; ++i) serial[size_t(i)] = plan_dse(*jobs[size_t(i)].scene, jobs[size_t(i)].options);
  int reached = 0;
  for (const auto& r : serial) reached += bool(r);
  CHECK(reached >= 4);  // the comparison covers real plans, not just failures
  const int rounds = test::kSanitized ? 1 : 2;
  for (int round = 0; round < rounds; ++round) {
    std::vector<PlannerResult> par(jobs.size());
    parallel_for(n, kThreads, [&](int i) { par[size_t(i)] = plan_dse(*jobs[size_t(i)].scene, jobs[size_t(i)].options); });
    for (int i = 0; i < n; ++i) {
      const PlannerResult& a = serial[size_t(i)];
      const PlannerResult& b = par[size_t(i)];
      CAPTURE(round, i, a.message, b.message);
      CHECK(a.status == b.status);
      CHECK(a.message == b.message);
      CHECK(a.iterations == b.iterations);
      REQUIRE(a.path.rows() == b.path.rows());
      CHECK(a.path == b.path);  // bitwise
      REQUIRE(a.reference.rows() == b.reference.rows());
      CHECK(a.reference == b.reference);
    }
  }
}

TEST_CASE("threads: concurrent const queries on one PreparedScene equal sequential ones", "[threads]") {
  const Scene sc = test::clutter_scene();
  const PreparedScene prepared(sc);
  // Random short node chains through the field; their sweep clearance against the shared scene.
  std::mt19937_64 rng = test::make_rng(11);
  std::vector<Points2> chains;
  const int n = test::kSanitized ? 24 : 96;
  for (int i = 0; i < n; ++i) {
    Points2 p = test::straight_backbone({test::uniform(rng, 0, 1500), test::uniform(rng, -400, 400)}, test::uniform(rng, -1, 1),
                                        sc.robot.links, sc.robot.link_length);
    Points2 q(p.rows() + 2, 2);
    q.topRows(p.rows()) = p;
    Eigen::Vector2d d = (p.row(p.rows() - 1) - p.row(p.rows() - 2)).transpose().normalized();
    for (int k = 0; k < 2; ++k) {
      const double t = test::uniform(rng, -0.6, 0.6);
      d = Eigen::Vector2d(std::cos(t) * d.x() - std::sin(t) * d.y(), std::sin(t) * d.x() + std::cos(t) * d.y());
      q.row(p.rows() + k) = q.row(p.rows() + k - 1) + sc.robot.link_length * d.transpose();
    }
    chains.push_back(q);
  }
  auto query = [&](int i) { return chain_clearance(chains[size_t(i)], sc.robot, prepared, 0.0); };
  std::vector<SceneClearance> seq(static_cast<size_t>(n)), par(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) seq[size_t(i)] = query(i);
  parallel_for(n, kThreads, [&](int i) { par[size_t(i)] = query(i); });
  for (int i = 0; i < n; ++i) {
    CAPTURE(i);
    CHECK(seq[size_t(i)].distance == par[size_t(i)].distance);
    CHECK(seq[size_t(i)].index == par[size_t(i)].index);
    CHECK(seq[size_t(i)].on_body == par[size_t(i)].on_body);
  }
}

TEST_CASE("threads: concurrent const queries on one CollisionWorld3 equal sequential ones", "[threads]") {
  // Spheres and boxes (closed forms) plus cylinders and a convex mesh (FCL GJK on shared objects).
  std::mt19937_64 rng = test::make_rng(12);
  std::vector<Shape3> shapes;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d c(test::uniform(rng, -600, 1400), test::uniform(rng, -600, 600), test::uniform(rng, -300, 300));
    switch (k % 4) {
      case 0: shapes.push_back(Sphere{c, test::uniform(rng, 20, 80)}); break;
      case 1: {
        Box b;
        b.center = c;
        b.size = Eigen::Vector3d(test::uniform(rng, 30, 120), test::uniform(rng, 30, 120), test::uniform(rng, 30, 120));
        shapes.push_back(b);
        break;
      }
      case 2: shapes.push_back(Cylinder{c, Eigen::Vector3d(test::uniform(rng, -1, 1), 1.0, 0.3), test::uniform(rng, 15, 60), 150.0}); break;
      default: {
        ConvexMesh m;
        m.vertices.resize(8, 3);
        // A box as a convex mesh (vertex bits: x, y, z), outward triangles: FCL's GJK path.
        for (int v = 0; v < 8; ++v)
          m.vertices.row(v) = (c + Eigen::Vector3d((v & 1 ? 40 : -40), (v & 2 ? 30 : -30), (v & 4 ? 50 : -50))).transpose();
        m.faces.resize(12, 3);
        m.faces << 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5;
        shapes.push_back(m);
      }
    }
  }
  const CollisionWorld3 world(shapes);
  std::vector<CornerVolume3> corners;
  const int n = test::kSanitized ? 16 : 64;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d g(test::uniform(rng, -300, 1100), test::uniform(rng, -300, 300), test::uniform(rng, -200, 200));
    const double a = test::uniform(rng, 0.0, 1.4), b = test::uniform(rng, -3, 3);
    const Eigen::Vector3d u(1, 0, 0), w(std::cos(a), std::sin(a) * std::cos(b), std::sin(a) * std::sin(b));
    corners.emplace_back(g - 140.0 * u, g, g + 140.0 * w, 128.5, 25.0);
  }
  struct Answer {
    Distance3 nearest;
    std::vector<Distance3> all;
    bool collides = false;
  };
  auto query = [&](int i) {
    Answer a;
    a.nearest = world.nearest(corners[size_t(i)]);
    a.all = world.distances(corners[size_t(i)]);
    a.collides = world.collides(corners[size_t(i)]);
    return a;
  };
  std::vector<Answer> seq(static_cast<size_t>(n)), par(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) seq[size_t(i)] = query(i);
  for (int round = 0; round < 2; ++round) {
    parallel_for(n, kThreads, [&](int i) { par[size_t(i)] = query(i); });
    for (int i = 0; i < n; ++i) {
      CAPTURE(round, i);
      CHECK(seq[size_t(i)].nearest.distance == par[size_t(i)].nearest.distance);
      CHECK(seq[size_t(i)].nearest.index == par[size_t(i)].nearest.index);
      CHECK(seq[size_t(i)].collides == par[size_t(i)].collides);
      REQUIRE(seq[size_t(i)].all.size() == par[size_t(i)].all.size());
      for (size_t k = 0; k < seq[size_t(i)].all.size(); ++k) {
        CHECK(seq[size_t(i)].all[k].distance == par[size_t(i)].all[k].distance);
        CHECK(seq[size_t(i)].all[k].on_body == par[size_t(i)].all[k].on_body);
      }
    }
  }
}

TEST_CASE("threads: concurrent batch forward kinematics on one Hrmd equals sequential", "[threads]") {
  const Hrmd arm = Hrmd::paper();
  std::mt19937_64 rng = test::make_rng(13);
  const int per = test::kSanitized ? 64 : 512;
  Hrmd::Rows Q(per * kThreads, arm.num_joints());
  for (Eigen::Index i = 0; i < Q.rows(); ++i)
    for (Eigen::Index j = 0; j < Q.cols(); ++j) Q(i, j) = test::uniform(rng, -1.2, 1.2);
  Hrmd::Rows seq(Q.rows(), 3 * arm.num_points()), par(Q.rows(), 3 * arm.num_points());
  arm.backbone_batch(Q, seq);
  Hrmd::Rows fseq(Q.rows(), 16 * arm.num_points()), fpar(Q.rows(), 16 * arm.num_points());
  arm.frames_batch(Q, fseq);
  parallel_for(kThreads, kThreads, [&](int t) {
    const Eigen::Index r0 = Eigen::Index(t) * per;
    arm.backbone_batch(Q.middleRows(r0, per), par.middleRows(r0, per));
    arm.frames_batch(Q.middleRows(r0, per), fpar.middleRows(r0, per));
  });
  CHECK(seq == par);
  CHECK(fseq == fpar);
}
