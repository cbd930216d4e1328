/// @file
/// @brief The trainer learns a tiny problem, resumes bit-identically, and writes its run folder.
#include "gears/train/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "train/train_test_util.hpp"

using namespace gears;
namespace fs = std::filesystem;

TEST(Trainer, OverfitsATinyProblem) {
  const ModelConfig c = test::tiny_train_config();
  const Points rest = test::open_hand_rest();
  TrainOptions o;
  o.run_dir = test::temp_run("overfit");
  o.epochs = 40;
  o.threads = 2;
  Trainer trainer(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest),
                  o);
  const std::vector<EpochRecord> log = trainer.run();
  ASSERT_EQ(log.size(), 40u);
  const double first = log.front().train_mpjpe, last = log.back().train_mpjpe;
  EXPECT_LT(last, first / 10) << "MPJPE " << 1e3 * first << " mm → " << 1e3 * last << " mm";
  EXPECT_LT(log.back().val_mpjpe, log.front().val_mpjpe);
  for (const char* f : {"last.ckpt", "best.ckpt", "log.csv", "loss.svg", "state.pt"})
    EXPECT_TRUE(fs::exists(fs::path(o.run_dir) / f)) << f;
  fs::remove_all(o.run_dir);
}

TEST(Trainer, ResumeContinuesBitIdentically) {
  ModelConfig c = test::tiny_train_config();
  c.joint_init.dropout = 0.1;  // the dropout stream must resume too
  c.displacement.dropout = 0.1;
  const Points rest = test::open_hand_rest();
  auto params_after = [&](const std::string& run, int epochs, bool resume) {
    TrainOptions o;
    o.run_dir = run;
    o.epochs = epochs;
    o.resume = resume;
    o.threads = 2;
    Trainer t(c, test::tiny_set(c, rest, 3), test::tiny_set(c, rest, 1), test::to_tensor(rest), o);
    t.run();
    return torch::cat([&] {
      std::vector<torch::Tensor> flat;
      for (const auto& p : t.model()->parameters()) flat.push_back(p.detach().reshape(-1).clone());
      return flat;
    }());
  };
  const std::string straight = test::temp_run("straight"), split = test::temp_run("split");
  const torch::Tensor a = params_after(straight, 4, false);
  params_after(split, 2, false);
  const torch::Tensor b = params_after(split, 4, true);
  EXPECT_TRUE(torch::equal(a, b)) << "max difference " << (a - b).abs().max().item<float>();
  fs::remove_all(straight);
  fs::remove_all(split);
}
