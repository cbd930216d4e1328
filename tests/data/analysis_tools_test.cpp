/// @file
/// @brief tools/analysis/reach_floor.py rebuilds sequence synthesis's reach: from a noise-free
/// start its oracle is the ground truth (so the floor it reports is the start noise alone).
/// tools/analysis/error_directions.py splits each joint error into parts along and across the
/// surface normal that add up as the sides of a right triangle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace gears {
namespace {

const std::string kPython = "/usr/bin/python3";

int run(const std::string& cmd, const fs::path& log) {
  return std::system(
             ("OMP_WAIT_POLICY=PASSIVE " + cmd + " > '" + log.string() + "' 2>&1").c_str()) >>
         8;
}

std::string text(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The floor (mm) the tool prints on its first line.
double floor_of(const std::string& out) {
  const std::string key = "reach-noise floor ";
  const size_t at = out.find(key);
  return at == std::string::npos ? -1.0 : std::stod(out.substr(at + key.size()));
}

TEST(AnalysisTools, ReachFloorIsZeroWithoutStartNoiseAndPositiveWithIt) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  if (std::system((kPython + " -c 'import numpy' > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "no numpy for " << kPython;
  const fs::path dir = fs::path(GEARS_BINARY_DIR) / "tmp_data_tests" / "analysis_tools";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cli = std::string("'") + GEARS_CLI + "' -q ";
  const fs::path grasps = dir / "ball.npz", log = dir / "log.txt";
  ASSERT_EQ(run(cli + "grasp --kind sphere --size 0.07 --count 2 --batch 8 --max-batches 2 -o '" +
                    grasps.string() + "'",
                log),
            0)
      << text(log);
  const std::string tool = kPython + " '" + GEARS_SOURCE_DIR +
                           "/tools/analysis/reach_floor.py' --gears '" + GEARS_CLI + "' ";
  double floors[2] = {-1, -1};
  const char* noise[2] = {"0", "0.1"};
  for (int i = 0; i < 2; ++i) {
    const fs::path data = dir / ("data" + std::to_string(i));
    ASSERT_EQ(
        run(cli + "make-data -o '" + data.string() + "' --static-grasps '" + grasps.string() +
                "' --no-left --carry-frames 3 --frames 12 --pose-noise " + noise[i] + " --seed 3",
            log),
        0)
        << text(log);
    ASSERT_EQ(run(tool + "'" + data.string() + "' --split train", log), 0) << text(log);
    floors[i] = floor_of(text(log));
    ASSERT_GE(floors[i], 0.0) << text(log);
  }
  EXPECT_LT(floors[0], 0.01);  // float round-off of the quaternion slerp only
  EXPECT_GT(floors[1], 0.5);   // σ = 0.1 rad moves the fingertips by millimetres

  // The error split on the noisy clips, with the shipped model.
  const std::string split_tool = kPython + " '" + GEARS_SOURCE_DIR +
                                 "/tools/analysis/error_directions.py' --gears '" + GEARS_CLI +
                                 "' --split train --from-frame 0 --cache '" +
                                 (dir / "cache").string() + "' '" + (dir / "data1").string() + "'";
  ASSERT_EQ(run(split_tool, log), 0) << text(log);
  const std::string out = text(log);
  for (const std::string method : {"JointInitNet alone", "gears"}) {
    // "| method | MPJPE | ratio | normal removed | ratio |", then "| method | joints | error |
    // along | across |".
    std::vector<std::vector<double>> rows;
    for (size_t at = out.find("| " + method + " |"); at != std::string::npos;
         at = out.find("| " + method + " |", at + 1)) {
      const size_t begin = at + method.size() + 4;
      std::istringstream line(out.substr(begin, out.find('\n', at) - begin));
      std::vector<double> v;
      std::string cell;
      while (std::getline(line, cell, '|'))
        if (cell.find_first_not_of(' ') != std::string::npos) v.push_back(std::stod(cell));
      rows.push_back(v);
    }
    ASSERT_EQ(rows.size(), 2u) << out;
    ASSERT_EQ(rows[0].size(), 4u) << out;
    ASSERT_EQ(rows[1].size(), 4u) << out;
    EXPECT_GT(rows[0][0], 0) << out;
    EXPECT_LE(rows[0][2], rows[0][0] + 0.01) << out;  // taking a part out cannot add error
    const double error = rows[1][1], along = rows[1][2], across = rows[1][3];
    EXPECT_GT(rows[1][0], 0) << out;  // joints near the surface were found
    // |e|² = along² + across² per joint: each part at most the whole, the whole at most both.
    EXPECT_LE(std::max(along, across), error + 0.01) << out;
    EXPECT_LE(error, along + across + 0.01) << out;
    EXPECT_GT(along, 0.05 * error) << out;  // neither part is empty on a closing hand
    EXPECT_GT(across, 0.05 * error) << out;
  }
}

}  // namespace
}  // namespace gears
