/// @file
/// @brief Geometry micro-benchmarks: joint-local ball query (PointIndex vs brute force), surface
/// sampling throughput, closest-point and inside-test throughput.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/point_index.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/geometry/sample_surface.hpp"
#include "gears/geometry/sdf_grid.hpp"
#include "gears/geometry/triangle_mesh.hpp"

using namespace gears;

namespace {

/// The YCB mug (about 12 × 9 × 8 cm) when the shared data is there, else a 10 cm icosphere.
const TriangleMesh& object() {
  static const TriangleMesh mesh = [] {
    const std::string path =
        std::string(GEARS_SOURCE_DIR) + "/../shared/data/ycb/025_mug/textured.obj";
    if (std::filesystem::exists(path)) return TriangleMesh::load(path);
    std::fprintf(stderr, "geometry_bench: %s not found, using an icosphere\n", path.c_str());
    return icosphere(0.05f, 4);
  }();
  return mesh;
}

/// The joint-local sensor's setting (DESIGN §5): 4000 surface samples, 21 joints near the
/// surface, r = 2.5 cm, K = 300.
struct BallQuerySetup {
  Points samples;
  Points joints;
  static constexpr float kRadius = 0.025f;
  static constexpr int kMaxK = 300;
  BallQuerySetup() {
    samples = sample_surface(object(), 4000, 1).points;
    // Joints hover up to 1.5 cm off the surface, as fingers near a grasp do.
    const SurfaceSamples at = sample_surface(object(), 21, 2);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 0.015f);
    joints = at.points;
    for (int j = 0; j < 21; ++j) joints.row(j) += u(rng) * at.normals.row(j);
  }
};

const BallQuerySetup& ball_setup() {
  static const BallQuerySetup s;
  return s;
}

/// The straightforward alternative: every distance, filter by r, partial sort to K.
int brute_ball_query(const Points& samples, const Vec3& q, float r, int k,
                     std::vector<std::pair<float, int>>& buf) {
  buf.clear();
  const float r2 = r * r;
  for (int i = 0; i < samples.rows(); ++i) {
    const float d = (samples.row(i) - q.transpose()).squaredNorm();
    if (d <= r2) buf.emplace_back(d, i);
  }
  const size_t n = std::min(buf.size(), static_cast<size_t>(k));
  std::partial_sort(buf.begin(), buf.begin() + static_cast<long>(n), buf.end());
  return static_cast<int>(n);
}

void BM_BallQuery_PointIndex(benchmark::State& state) {
  const BallQuerySetup& s = ball_setup();
  const PointIndex index(s.samples);
  long found = 0;
  for (auto _ : state) {
    const NeighbourTable t =
        index.radius_query_batch(s.joints, BallQuerySetup::kRadius, BallQuerySetup::kMaxK);
    found += t.counts.sum();
    benchmark::DoNotOptimize(t.indices.data());
  }
  state.counters["neighbours_per_joint"] =
      static_cast<double>(found) / (21.0 * static_cast<double>(state.iterations()));
  state.SetItemsProcessed(state.iterations() * 21);
}
BENCHMARK(BM_BallQuery_PointIndex)->Unit(benchmark::kMicrosecond);

void BM_BallQuery_PointIndexWithBuild(benchmark::State& state) {
  const BallQuerySetup& s = ball_setup();
  for (auto _ : state) {
    const PointIndex index(s.samples);  // per-frame rebuild, if samples were in world frame
    const NeighbourTable t =
        index.radius_query_batch(s.joints, BallQuerySetup::kRadius, BallQuerySetup::kMaxK);
    benchmark::DoNotOptimize(t.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * 21);
}
BENCHMARK(BM_BallQuery_PointIndexWithBuild)->Unit(benchmark::kMicrosecond);

void BM_BallQuery_BruteForce(benchmark::State& state) {
  const BallQuerySetup& s = ball_setup();
  std::vector<std::pair<float, int>> buf;
  buf.reserve(4000);
  for (auto _ : state) {
    int total = 0;
    for (int j = 0; j < 21; ++j) {
      total += brute_ball_query(s.samples, s.joints.row(j).transpose(), BallQuerySetup::kRadius,
                                BallQuerySetup::kMaxK, buf);
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * 21);
}
BENCHMARK(BM_BallQuery_BruteForce)->Unit(benchmark::kMicrosecond);

void BM_SampleSurface(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  uint64_t seed = 0;
  for (auto _ : state) {
    const SurfaceSamples s = sample_surface(object(), n, ++seed);
    benchmark::DoNotOptimize(s.points.data());
  }
  state.SetItemsProcessed(state.iterations() * n);  // samples/s
}
BENCHMARK(BM_SampleSurface)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);

Points points_near_object(int n, uint64_t seed) {
  const SurfaceSamples s = sample_surface(object(), n, seed);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<float> u(-0.02f, 0.02f);
  Points p = s.points;
  for (int i = 0; i < n; ++i) p.row(i) += u(rng) * s.normals.row(i);
  return p;
}

void BM_ClosestPoint(benchmark::State& state) {
  const MeshQuery q(object());
  const Points p = points_near_object(1000, 4);
  for (auto _ : state) {
    float sum = 0;
    for (int i = 0; i < p.rows(); ++i) sum += q.closest_point(Vec3(p.row(i).transpose())).distance;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * p.rows());  // queries/s, one thread
}
BENCHMARK(BM_ClosestPoint)->Unit(benchmark::kMicrosecond);

void BM_ClosestPointBatch(benchmark::State& state) {
  const MeshQuery q(object());
  const Points p = points_near_object(1000, 4);
  for (auto _ : state) {
    const ClosestPoints c = q.closest_point_batch(p);
    benchmark::DoNotOptimize(c.distances.data());
  }
  state.SetItemsProcessed(state.iterations() * p.rows());  // queries/s, up to two threads
}
BENCHMARK(BM_ClosestPointBatch)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_IsInside(benchmark::State& state) {
  const MeshQuery q(object());
  const Points p = points_near_object(1000, 5);
  for (auto _ : state) {
    int n = 0;
    for (int i = 0; i < p.rows(); ++i) n += q.is_inside(Vec3(p.row(i).transpose()));
    benchmark::DoNotOptimize(n);
  }
  state.SetItemsProcessed(state.iterations() * p.rows());
}
BENCHMARK(BM_IsInside)->Unit(benchmark::kMicrosecond);

void BM_MeshQueryBuild(benchmark::State& state) {
  for (auto _ : state) {
    const MeshQuery q(object());
    benchmark::DoNotOptimize(&q);
  }
}
BENCHMARK(BM_MeshQueryBuild)->Unit(benchmark::kMillisecond);

void BM_SdfGridBuild(benchmark::State& state) {
  const MeshQuery q(object());
  for (auto _ : state) {
    const SdfGrid g = SdfGrid::build(q, 0.004f, 0.01f);
    benchmark::DoNotOptimize(g.values().data());
    state.counters["nodes"] = static_cast<double>(g.values().size());
  }
}
BENCHMARK(BM_SdfGridBuild)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same grid exact only within 1 cm + 2 pitches outside (the fit's penetration field).
void BM_SdfGridBuildBand(benchmark::State& state) {
  const MeshQuery q(object());
  for (auto _ : state) {
    const SdfGrid g = SdfGrid::build(q, 0.004f, 0.01f, 0.018f);
    benchmark::DoNotOptimize(g.values().data());
  }
}
BENCHMARK(BM_SdfGridBuildBand)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The console report plus a closing line with the ball-query speed-up.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      // CPU time: these runs are single-threaded, and on a shared machine the wall clock also
      // counts the time other processes held the core. With repetitions, take the mean.
      const bool plain = r.run_type == Run::RT_Iteration && r.repetitions <= 1;
      const bool mean = r.run_type == Run::RT_Aggregate && r.aggregate_name == "mean";
      if (!r.error_occurred && (plain || mean)) {
        m_times[r.run_name.function_name] = r.GetAdjustedCPUTime();
        m_real[r.run_name.function_name] = r.GetAdjustedRealTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratio() const {
    const auto a = m_times.find("BM_BallQuery_BruteForce");
    const auto b = m_times.find("BM_BallQuery_PointIndex");
    if (a != m_times.end() && b != m_times.end() && b->second > 0)
      std::printf(
          "ball query (21 joints, r = 2.5 cm, K = 300, 4000 samples), CPU time: "
          "PointIndex %.1f us, brute force %.1f us, speed-up %.1fx\n",
          b->second, a->second, a->second / b->second);
    // Wall-clock time: the grid is built on every core.
    const auto exact = m_real.find("BM_SdfGridBuild");
    const auto band = m_real.find("BM_SdfGridBuildBand");
    if (exact != m_real.end() && band != m_real.end() && band->second > 0)
      std::printf("SDF grid build, exact %.1f ms, with a 1.8 cm band %.1f ms, speed-up %.2fx\n",
                  exact->second, band->second, exact->second / band->second);
  }

 private:
  std::map<std::string, double> m_times, m_real;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratio();
  benchmark::Shutdown();
  return 0;
}
