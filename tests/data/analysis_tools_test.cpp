/// @file
/// @brief tools/analysis/reach_floor.py rebuilds sequence synthesis's reach: from a noise-free
/// start its oracle is the ground truth (so the floor it reports is the start noise alone).
/// tools/analysis/error_directions.py splits each joint error into parts along and across the
/// surface normal that add up as the sides of a right triangle.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace gears {
namespace {

const std::string kPython = "/usr/bin/python3";

/// The floor (mm) the tool prints on its first line.
double floor_of(const std::string& out) {
  const std::string key = "reach-noise floor ";
  const size_t at = out.find(key);
  return at == std::string::npos ? -1.0 : std::stod(out.substr(at + key.size()));
}

TEST(AnalysisTools, ReachFloorIsZeroWithoutStartNoiseAndPositiveWithIt) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  GEARS_REQUIRE_NUMPY();
  const test::ScratchDir scratch;
  const fs::path& dir = scratch.path();
  const fs::path grasps = dir / "ball.npz";
  const test::CliRun made = test::run_gears_cli(
      scratch, "-q grasp --kind sphere --size 0.07 --count 2 --batch 8 --max-batches 2 -o '" +
                   grasps.string() + "'");
  ASSERT_EQ(made.code, 0) << made.err;
  const std::string tool = kPython + " '" + GEARS_SOURCE_DIR +
                           "/tools/analysis/reach_floor.py' --gears '" + GEARS_CLI + "' ";
  double floors[2] = {-1, -1};
  const char* noise[2] = {"0", "0.1"};
  for (int i = 0; i < 2; ++i) {
    const fs::path data = dir / ("data" + std::to_string(i));
    const test::CliRun data_made = test::run_gears_cli(
        scratch, "-q make-data -o '" + data.string() + "' --static-grasps '" + grasps.string() +
                     "' --no-left --carry-frames 3 --frames 12 --pose-noise " + noise[i] +
                     " --seed 3");
    ASSERT_EQ(data_made.code, 0) << data_made.err;
    const test::CliRun floor =
        test::run_captured(scratch, tool + "'" + data.string() + "' --split train");
    ASSERT_EQ(floor.code, 0) << floor.out << floor.err;
    floors[i] = floor_of(floor.out);
    ASSERT_GE(floors[i], 0.0) << floor.out;
  }
  EXPECT_LT(floors[0], 0.01);  // float round-off of the quaternion slerp only
  EXPECT_GT(floors[1], 0.5);   // σ = 0.1 rad moves the fingertips by millimetres

  // The error split on the noisy clips, with the shipped model.
  const std::string split_tool = kPython + " '" + GEARS_SOURCE_DIR +
                                 "/tools/analysis/error_directions.py' --gears '" + GEARS_CLI +
                                 "' --split train --from-frame 0 --cache '" +
                                 (dir / "cache").string() + "' '" + (dir / "data1").string() + "'";
  const test::CliRun split = test::run_captured(scratch, split_tool);
  ASSERT_EQ(split.code, 0) << split.out << split.err;
  const std::string& out = split.out;
  for (const std::string method : {"JointInitNet alone", "gears"}) {
    // "| method | MPJPE | ratio | normal removed | ratio |", then "| method | joints | error |
    // along | across |", then a "| method | finger | frames | error | sideways | reach | sweep |"
    // row per finger.
    std::vector<std::vector<std::string>> rows;
    for (size_t at = out.find("| " + method + " |"); at != std::string::npos;
         at = out.find("| " + method + " |", at + 1)) {
      const size_t begin = at + method.size() + 4;
      std::istringstream line(out.substr(begin, out.find('\n', at) - begin));
      std::vector<std::string> v;
      std::string cell;
      while (std::getline(line, cell, '|'))
        if (cell.find_first_not_of(' ') != std::string::npos) v.push_back(cell);
      rows.push_back(v);
    }
    ASSERT_EQ(rows.size(), 2u + 5u) << out;
    const auto number = [&](int row, int col) { return std::stod(rows[row][col]); };
    ASSERT_EQ(rows[0].size(), 4u) << out;
    ASSERT_EQ(rows[1].size(), 4u) << out;
    EXPECT_GT(number(0, 0), 0) << out;
    EXPECT_LE(number(0, 2), number(0, 0) + 0.01) << out;  // taking a part out cannot add error
    const double error = number(1, 1), along = number(1, 2), across = number(1, 3);
    EXPECT_GT(number(1, 0), 0) << out;  // joints near the surface were found
    // |e|² = along² + across² per joint: each part at most the whole, the whole at most both.
    EXPECT_LE(std::max(along, across), error + 0.01) << out;
    EXPECT_LE(error, along + across + 0.01) << out;
    EXPECT_GT(along, 0.05 * error) << out;  // neither part is empty on a closing hand
    EXPECT_GT(across, 0.05 * error) << out;
    // The fingertips on their fingers' axes: three orthogonal parts of each error, so each
    // at most the whole and the whole at most their sum; the closing fingers bend in every clip.
    double sideways = 0;
    for (int f = 2; f < 7; ++f) {
      ASSERT_EQ(rows[f].size(), 6u) << out;
      EXPECT_GT(number(f, 1), 0) << rows[f][0] << out;
      const double tip = number(f, 2), side = number(f, 3), reach = number(f, 4),
                   sweep = number(f, 5);
      EXPECT_LE(std::max({side, reach, sweep}), tip + 0.01) << rows[f][0] << out;
      EXPECT_LE(tip, side + reach + sweep + 0.01) << rows[f][0] << out;
      sideways += side;
    }
    EXPECT_GT(sideways, 0) << out;
  }
}

}  // namespace
}  // namespace gears
