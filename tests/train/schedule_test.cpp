/// @file
/// @brief Learning-rate schedule and training log round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "gears/train/schedule.hpp"
#include "gears/train/training_log.hpp"

using namespace gears;

TEST(Schedule, CosineWarmRestartsKnownValues) {
  EXPECT_NEAR(cosine_warm_restart_lr(0, 5e-4, 5e-5, 50), 5e-4, 1e-15);
  EXPECT_NEAR(cosine_warm_restart_lr(25, 5e-4, 5e-5, 50), 0.5 * (5e-4 + 5e-5), 1e-12);
  EXPECT_NEAR(cosine_warm_restart_lr(49.999999, 5e-4, 5e-5, 50), 5e-5, 1e-10);
  EXPECT_NEAR(cosine_warm_restart_lr(50, 5e-4, 5e-5, 50), 5e-4, 1e-15);  // restart
  double prev = 1;
  for (double e = 0; e < 50; e += 0.5) {
    const double lr = cosine_warm_restart_lr(e, 5e-4, 5e-5, 50);
    EXPECT_LT(lr, prev);
    prev = lr;
  }
}

TEST(TrainingLog, CsvRoundTripAndSvg) {
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("gears_training_log_test." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<EpochRecord> rs;
  for (int e = 0; e < 5; ++e) {
    EpochRecord r;
    r.epoch = e, r.step = 100 * e, r.lr = 1e-4 * (e + 1), r.train_loss = 1.0 / (e + 1);
    r.train_mpjpe = 0.02 / (e + 1), r.val_mpjpe = 0.03 / (e + 1), r.val_init_mpjpe = 0.04;
    r.windows_per_second = 25.5, r.seconds = 3.25;
    rs.push_back(r);
  }
  write_training_csv(dir + "/log.csv", rs);
  const std::vector<EpochRecord> back = read_training_csv(dir + "/log.csv");
  ASSERT_EQ(back.size(), rs.size());
  for (size_t i = 0; i < rs.size(); ++i) {
    EXPECT_EQ(back[i].step, rs[i].step);
    EXPECT_NEAR(back[i].val_mpjpe, rs[i].val_mpjpe, 1e-9);
    EXPECT_NEAR(back[i].lr, rs[i].lr, 1e-12);
  }
  write_loss_curve_svg(dir + "/loss.svg", rs);
  std::ifstream svg(dir + "/loss.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n') > 5, true);
  EXPECT_NE(text.find("polyline"), std::string::npos);
  std::filesystem::remove_all(dir);
}
