/// @file
/// @brief Hand benchmarks: batched posing (Eigen loop vs LibTorch), IK, fitting 120 frames,
/// building the open hand.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cstdlib>
#include <random>

#include "gears/core/paths.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/fit_hand.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/open_hand.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/hand/torch_hand.hpp"
#include "gears/hand/torch_ik.hpp"

namespace {

using namespace gears;

/// Intra-op threads: 2 (this machine's cores) unless GEARS_BENCH_THREADS says otherwise.
void set_threads() {
  const char* env = std::getenv("GEARS_BENCH_THREADS");
  torch::set_num_threads(env ? std::atoi(env) : 2);
}

const HandModel& hand() {
  static const HandModel m = HandModel::load(asset_path("hands/open_right.npz"));
  return m;
}

std::vector<HandPose> random_poses(int B, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.4f);
  std::vector<HandPose> poses(B);
  for (auto& p : poses) {
    p.betas = Eigen::VectorXf::Zero(hand().num_betas());
    for (int s = 0; s < p.betas.size(); ++s) p.betas[s] = n(rng);
    for (int i = 0; i < p.theta.size(); ++i) p.theta.data()[i] = n(rng);
    p.transl = Vec3(n(rng), n(rng), n(rng)) * 0.1f;
  }
  return poses;
}

void BM_PoseEigenLoop(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const auto poses = random_poses(B, 1);
  for (auto _ : state)
    for (const auto& p : poses) benchmark::DoNotOptimize(pose_hand(hand(), p).verts.data());
  state.SetItemsProcessed(state.iterations() * B);
}
BENCHMARK(BM_PoseEigenLoop)->Arg(64)->Unit(benchmark::kMillisecond);

void BM_PoseTorch(benchmark::State& state) {
  set_threads();
  torch::NoGradGuard no_grad;
  const int B = static_cast<int>(state.range(0));
  TorchHand th(hand());
  const auto betas = 0.4 * torch::randn({B, hand().num_betas()});
  const auto theta = 0.4 * torch::randn({B, 16, 3});
  const auto transl = 0.1 * torch::randn({B, 3});
  for (auto _ : state) benchmark::DoNotOptimize(th->forward(betas, theta, transl).verts);
  state.SetItemsProcessed(state.iterations() * B);
}
BENCHMARK(BM_PoseTorch)->Arg(64)->Unit(benchmark::kMillisecond);

/// Forward + backward of `output(hand, betas, theta, transl)` over a batch of random poses.
template <typename Output>
void forward_backward(benchmark::State& state, Output output) {
  set_threads();
  const int B = static_cast<int>(state.range(0));
  TorchHand th(hand());
  const auto betas = (0.4 * torch::randn({B, hand().num_betas()})).requires_grad_();
  const auto theta = (0.4 * torch::randn({B, 16, 3})).requires_grad_();
  const auto transl = (0.1 * torch::randn({B, 3})).requires_grad_();
  for (auto _ : state) output(th, betas, theta, transl).sum().backward();
  state.SetItemsProcessed(state.iterations() * B);
}

void BM_PoseTorchForwardBackward(benchmark::State& state) {
  forward_backward(state, [](TorchHand& th, const auto& b, const auto& t, const auto& x) {
    return th->forward(b, t, x).verts;
  });
}
BENCHMARK(BM_PoseTorchForwardBackward)->Arg(64)->Unit(benchmark::kMillisecond);

void BM_JointsTorchForwardBackward(benchmark::State& state) {
  forward_backward(state, [](TorchHand& th, const auto& b, const auto& t, const auto& x) {
    return th->joints(b, t, x);
  });
}
BENCHMARK(BM_JointsTorchForwardBackward)->Arg(120)->Unit(benchmark::kMillisecond);

Points posed_joints(const HandPose& p) {
  return pose_hand(hand(), p).joints;
}

void BM_IkEigen(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const auto poses = random_poses(B, 2);
  std::vector<Points> joints;
  for (const auto& p : poses) joints.push_back(posed_joints(p));
  const Points rest = rest_skeleton(hand(), Eigen::VectorXf());
  for (auto _ : state)
    for (int b = 0; b < B; ++b) benchmark::DoNotOptimize(solve_ik(joints[b], rest, b).frames[0]);
  state.SetItemsProcessed(state.iterations() * B);
}
BENCHMARK(BM_IkEigen)->Arg(480)->Unit(benchmark::kMillisecond);

void BM_IkTorch(benchmark::State& state) {
  set_threads();
  const int B = static_cast<int>(state.range(0));
  const auto poses = random_poses(B, 2);
  auto joints = torch::zeros({B, 21, 3});
  for (int b = 0; b < B; ++b) {
    Points j = posed_joints(poses[b]);
    joints[b] = torch::from_blob(j.data(), {21, 3}).clone();
  }
  Points rest = rest_skeleton(hand(), Eigen::VectorXf());
  const auto rest_t = torch::from_blob(rest.data(), {21, 3}).clone();
  const auto backend = state.range(1) ? IkBackend::kEigen : IkBackend::kTensor;
  for (auto _ : state) benchmark::DoNotOptimize(solve_ik_batched(joints, rest_t, backend).frames);
  state.SetItemsProcessed(state.iterations() * B);
}
// Second argument: 0 = tensor ops, 1 = the Eigen per-frame loop (the CPU default).
BENCHMARK(BM_IkTorch)->Args({480, 0})->Args({480, 1})->Unit(benchmark::kMillisecond);

void BM_Fit120(benchmark::State& state) {
  set_threads();
  const int T = 120;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  const auto poses = random_poses(2, 4);
  MatrixXfR joints(T, 63);
  for (int t = 0; t < T; ++t) {
    const float s = static_cast<float>(t) / (T - 1);
    HandPose p = poses[0];
    p.theta = poses[0].theta + s * (poses[1].theta - poses[0].theta);
    p.transl = poses[0].transl + Vec3(0.1f * s, 0, 0);
    const Points j = posed_joints(p);
    for (int i = 0; i < 63; ++i) joints(t, i) = j.data()[i] + noise(rng);
  }
  FitOptions options;
  if (state.range(0)) {
    // The penetration term, with a 4 cm ball on the middle fingertip's mean position: the fit
    // then poses every vertex and reads the ball's SDF at each (compare with Arg 0).
    Vec3 c = Vec3::Zero();
    for (int t = 0; t < T; ++t) c += joints.block<1, 3>(t, 3 * 18).transpose() / T;
    options.w_penetration = 1.0f;
    options.penetration_vertices = state.range(0) == 2 ? 500 : 0;
    options = with_object(options, penetration_field(icosphere(0.02f, 3)),
                          std::vector<RigidTransform>(T, {Mat3d::Identity(), c.cast<double>()}));
  }
  for (auto _ : state) benchmark::DoNotOptimize(fit_hand(hand(), joints, options).loss);
}
// Argument: 0 = the paper's fit, 1 = with the penetration term on every vertex, 2 = on 500.
BENCHMARK(BM_Fit120)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Building the open hand from its recipe (what `gears hand make` and the asset test run).
void BM_MakeOpenHand(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(make_open_hand().num_betas());
}
BENCHMARK(BM_MakeOpenHand)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
