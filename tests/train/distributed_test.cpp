/// @file
/// @brief Data parallel training (issue 5): two processes on 127.0.0.1, each with half of every
/// batch, end with the same parameters as one process with the combined batch.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "train/train_test_util.hpp"

extern char** environ;

using namespace gears;
namespace fs = std::filesystem;

namespace {

constexpr int kSteps = 3;

/// The tiny problem without dropout (ranks draw their own dropout masks) and with a batch
/// the two ranks split evenly.
ModelConfig ddp_config() {
  ModelConfig c = test::tiny_train_config();
  c.joint_init.dropout = 0;
  c.displacement.dropout = 0;
  c.train.batch = 4;
  return c;
}

/// All parameters after kSteps optimiser steps, trained with `distributed`.
torch::Tensor train_params(const DistributedOptions& distributed, const std::string& run) {
  const ModelConfig c = ddp_config();
  const Points rest = test::open_hand_rest();
  TrainOptions o;
  o.run_dir = run;
  o.epochs = 1;
  o.max_batches = kSteps;
  o.threads = 1;
  o.distributed = distributed;
  Trainer t(c, test::tiny_set(c, rest, 4), TrainingSet{}, test::to_tensor(rest), o);
  t.train_epoch(0);
  std::vector<torch::Tensor> flat;
  for (const auto& p : t.model()->parameters()) flat.push_back(p.detach().reshape(-1).clone());
  return torch::cat(flat);
}

/// A TCP port that was free a moment ago.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    return 29517;
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

/// Starts this test executable as rank `rank` of 2, running only the worker test below.
pid_t spawn_rank(int rank, int port, const std::string& out_dir) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
  env.push_back("RANK=" + std::to_string(rank));
  env.push_back("WORLD_SIZE=2");
  env.push_back("MASTER_ADDR=127.0.0.1");
  env.push_back("MASTER_PORT=" + std::to_string(port));
  env.push_back("GEARS_DDP_WORKER_OUT=" + out_dir);
  std::vector<char*> envp;
  for (std::string& s : env) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string exe = "/proc/self/exe", filter = "--gtest_filter=DistributedWorker.*",
              disabled = "--gtest_also_run_disabled_tests";
  char* argv[] = {exe.data(), filter.data(), disabled.data(), nullptr};
  pid_t pid = -1;
  if (::posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv, envp.data()) != 0) return -1;
  return pid;
}

}  // namespace

// One rank of the two-process run, started only by the test below (disabled otherwise, so
// test runners neither run nor list it as skipped).
TEST(DistributedWorker, DISABLED_TrainsItsHalfOfEveryBatch) {
  const char* out = std::getenv("GEARS_DDP_WORKER_OUT");
  if (out == nullptr) GTEST_SKIP() << "started only as a rank of Distributed.TwoProcesses…";
  const DistributedOptions d = DistributedOptions::from_env();
  const torch::Tensor p =
      train_params(d, (fs::path(out) / ("run" + std::to_string(d.rank))).string());
  torch::save(p, (fs::path(out) / ("params" + std::to_string(d.rank) + ".pt")).string());
}

TEST(Distributed, TwoProcessesMatchOneWithTheCombinedBatch) {
  if (std::getenv("GEARS_DDP_WORKER_OUT") != nullptr) GTEST_SKIP() << "inside a worker";
  const std::string dir = test::temp_run("ddp");
  fs::create_directories(dir);
  const int port = free_port();
  const pid_t a = spawn_rank(0, port, dir), b = spawn_rank(1, port, dir);
  ASSERT_GT(a, 0);
  ASSERT_GT(b, 0);
  int status_a = 0, status_b = 0;
  ::waitpid(a, &status_a, 0);
  ::waitpid(b, &status_b, 0);
  ASSERT_TRUE(WIFEXITED(status_a) && WEXITSTATUS(status_a) == 0) << "rank 0 failed";
  ASSERT_TRUE(WIFEXITED(status_b) && WEXITSTATUS(status_b) == 0) << "rank 1 failed";

  const torch::Tensor single = train_params(DistributedOptions{}, dir + "/single");
  const auto lr = static_cast<float>(ddp_config().train.lr);
  for (int rank : {0, 1}) {
    torch::Tensor p;
    torch::load(p, dir + "/params" + std::to_string(rank) + ".pt");
    ASSERT_EQ(p.sizes(), single.sizes());
    // Adam's step is about ±lr per parameter whatever the gradient's size, so the float
    // summation order of the split batch (~1e-7 relative) shows up where a gradient nearly
    // cancels: measured 3e-5 at most, in 63 of 81k parameters. A rank that trained on the
    // wrong half, or gradients not averaged, differ by ~lr.
    const float diff = (p - single).abs().max().item<float>();
    EXPECT_LT(diff, 0.02f * lr) << "rank " << rank << " differs from one process by " << diff;
  }
  // The steps moved the parameters: a run that did nothing would also agree.
  const torch::Tensor initial = [&] {
    torch::manual_seed(ddp_config().train.seed);
    GearsModel m(ddp_config());
    std::vector<torch::Tensor> flat;
    for (const auto& q : m->parameters()) flat.push_back(q.detach().reshape(-1).clone());
    return torch::cat(flat);
  }();
  EXPECT_GT((single - initial).abs().max().item<float>(), 0.5f * lr);
  fs::remove_all(dir);
}
