// Kinematics microbenchmarks: the obvious hand-written Eigen POE (the baseline of
// toolchain-notes.md) against hrmplan's Hrm<double>, with the ratios printed at the end of the
// same run. Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "hrmplan/kinematics/hrm_model.hpp"

namespace {

using hrmplan::Hrmd;

// ---- the baseline: 16 Rodrigues exponentials, 16 4x4 products, 9 frames + tip ----
struct NaivePoe {
  std::vector<Eigen::Matrix<double, 6, 1>> screws;  // [v; omega]
  std::vector<Eigen::Matrix4d> homes;               // frame of pair k at home
  Eigen::Matrix4d M;
  NaivePoe() {
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d q(k * 128.5, 0, 0), z(0, 0, 1), my(0, -1, 0);
      const Eigen::Vector3d a[2] = {k % 2 == 0 ? z : my, k % 2 == 0 ? my : z};
      for (const auto& w : a) {
        Eigen::Matrix<double, 6, 1> s;
        s << -w.cross(q), w;
        screws.push_back(s);
      }
      Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
      H(0, 3) = k * 128.5;
      homes.push_back(H);
    }
    M = Eigen::Matrix4d::Identity();
    M(0, 3) = 8 * 128.5;
  }
  static Eigen::Matrix4d exp(const Eigen::Matrix<double, 6, 1>& s, double th) {
    const Eigen::Vector3d w = s.tail<3>(), v = s.head<3>();
    Eigen::Matrix3d W;
    W << 0, -w(2), w(1), w(2), 0, -w(0), -w(1), w(0), 0;
    const double st = std::sin(th), ct = std::cos(th);
    const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() + st * W + (1 - ct) * W * W;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = (Eigen::Matrix3d::Identity() - R) * w.cross(v) + w * w.dot(v) * th;
    return T;
  }
  void fk(const double* q, Eigen::Matrix4d* frames) const {  // 9 frames, the last = tip
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int k = 0; k < 8; ++k) {
      T = T * exp(screws[2 * k], q[2 * k]);
      T = T * exp(screws[2 * k + 1], q[2 * k + 1]);
      frames[k] = T * homes[k];
    }
    frames[8] = T * M;
  }
};

std::vector<double> random_q(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<double> q(std::size_t(n) * 16);
  for (auto& x : q) x = u(rng);
  return q;
}

constexpr int kConfigs = 1024;  // cycled through in the single-configuration benchmarks

void BM_baseline_eigen_poe_frames(benchmark::State& st) {
  const NaivePoe poe;
  const auto q = random_q(kConfigs, 1);
  Eigen::Matrix4d frames[9];
  int i = 0;
  for (auto _ : st) {
    poe.fk(&q[std::size_t(i) * 16], frames);
    benchmark::DoNotOptimize(frames);
    benchmark::ClobberMemory();
    i = (i + 1) & (kConfigs - 1);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_hrm_frames(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const auto qv = random_q(kConfigs, 1);
  Hrmd::Poses F(9, 16);
  int i = 0;
  for (auto _ : st) {
    m.frames(Eigen::Map<const Eigen::VectorXd>(&qv[std::size_t(i) * 16], 16), F);
    benchmark::DoNotOptimize(F.data());
    benchmark::ClobberMemory();
    i = (i + 1) & (kConfigs - 1);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_hrm_tip_pose(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const auto qv = random_q(kConfigs, 1);
  int i = 0;
  for (auto _ : st) {
    Eigen::Matrix4d T = m.tip_pose(Eigen::Map<const Eigen::VectorXd>(&qv[std::size_t(i) * 16], 16));
    benchmark::DoNotOptimize(T.data());
    i = (i + 1) & (kConfigs - 1);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_hrm_backbone(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const auto qv = random_q(kConfigs, 1);
  Hrmd::Points P(9, 3);
  int i = 0;
  for (auto _ : st) {
    m.backbone(Eigen::Map<const Eigen::VectorXd>(&qv[std::size_t(i) * 16], 16), P);
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
    i = (i + 1) & (kConfigs - 1);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_hrm_space_jacobian(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const auto qv = random_q(kConfigs, 1);
  int i = 0;
  for (auto _ : st) {
    auto J = m.space_jacobian(Eigen::Map<const Eigen::VectorXd>(&qv[std::size_t(i) * 16], 16));
    benchmark::DoNotOptimize(J.data());
    i = (i + 1) & (kConfigs - 1);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_hrm_joints_from_backbone(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const auto qv = random_q(kConfigs, 1);
  Hrmd::Rows Q = Eigen::Map<const Hrmd::Rows>(qv.data(), kConfigs, 16), P(kConfigs, 27);
  m.backbone_batch(Q, P);
  Eigen::VectorXd q(16);
  int i = 0;
  for (auto _ : st) {
    m.joints_from_backbone(Eigen::Map<const Hrmd::Points>(P.row(i).data(), 9, 3), q);
    benchmark::DoNotOptimize(q.data());
    i = (i + 1) & (kConfigs - 1);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_hrm_joints_from_backbone_batch(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const long N = st.range(0);
  const auto qv = random_q(int(N), 3);
  const Eigen::Map<const Hrmd::Rows> Q(qv.data(), N, 16);
  Hrmd::Rows P(N, 27), out(N, 16);
  m.backbone_batch(Q, P);
  for (auto _ : st) {
    m.joints_from_backbone_batch(P, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * N);
}

// Batched: N configurations per call; time reported per configuration via items.
template <int What>
void BM_hrm_batch(benchmark::State& st) {
  const Hrmd m = Hrmd::paper();
  const long N = st.range(0);
  const auto qv = random_q(int(N), 2);
  const Eigen::Map<const Hrmd::Rows> Q(qv.data(), N, 16);
  Hrmd::Rows out(N, What == 0 ? 144 : What == 1 ? 27 : What == 2 ? 16 : 96);
  for (auto _ : st) {
    if (What == 0) m.frames_batch(Q, out);
    if (What == 1) m.backbone_batch(Q, out);
    if (What == 2) m.tip_pose_batch(Q, out);
    if (What == 3) m.space_jacobian_batch(Q, out);
    if (What == 4) m.body_jacobian_batch(Q, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * N);
}

void BM_baseline_eigen_poe_frames_batch(benchmark::State& st) {
  const NaivePoe poe;
  const long N = st.range(0);
  const auto q = random_q(int(N), 2);
  std::vector<Eigen::Matrix4d> frames(std::size_t(N) * 9);
  for (auto _ : st) {
    for (long c = 0; c < N; ++c) poe.fk(&q[std::size_t(c) * 16], &frames[std::size_t(c) * 9]);
    benchmark::DoNotOptimize(frames.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * N);
}

// Collects the per-item times (median aggregate if present) to print ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
public:
  std::map<std::string, double> ns_per_item;
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      const auto it = r.counters.find("items_per_second");
      if (it == r.counters.end()) continue;
      std::string name = r.run_name.str();
      ns_per_item[name] = 1e9 / double(it->second);
    }
  }
};

}  // namespace

BENCHMARK(BM_baseline_eigen_poe_frames);
BENCHMARK(BM_hrm_frames);
BENCHMARK(BM_hrm_backbone);
BENCHMARK(BM_hrm_tip_pose);
BENCHMARK(BM_hrm_space_jacobian);
BENCHMARK(BM_hrm_joints_from_backbone);
BENCHMARK(BM_baseline_eigen_poe_frames_batch)->Arg(1024);
BENCHMARK_TEMPLATE(BM_hrm_batch, 0)->Name("BM_hrm_frames_batch")->Arg(1024)->Arg(10000);
BENCHMARK_TEMPLATE(BM_hrm_batch, 1)->Name("BM_hrm_backbone_batch")->Arg(1024)->Arg(10000);
BENCHMARK_TEMPLATE(BM_hrm_batch, 2)->Name("BM_hrm_tip_pose_batch")->Arg(1024)->Arg(10000);
BENCHMARK_TEMPLATE(BM_hrm_batch, 3)->Name("BM_hrm_space_jacobian_batch")->Arg(1024)->Arg(10000);
BENCHMARK_TEMPLATE(BM_hrm_batch, 4)->Name("BM_hrm_body_jacobian_batch")->Arg(1024);
BENCHMARK(BM_hrm_joints_from_backbone_batch)->Arg(1024);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::printf("hrmplan kinematics kernel: %s\n", hrmplan::detail::kinematics_isa());
  RatioReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  const auto& t = rep.ns_per_item;
  const auto base = t.find("BM_baseline_eigen_poe_frames");
  if (base != t.end()) {
    std::printf("\nns per configuration and speed-up over the Eigen POE baseline (%.1f ns), same run:\n", base->second);
    for (const auto& [name, ns] : t) std::printf("  %-45s %9.1f ns  %6.1fx\n", name.c_str(), ns, base->second / ns);
  }
  benchmark::Shutdown();
  return 0;
}
