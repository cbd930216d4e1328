/// @file
/// @brief tools/mano_to_npz.py: a pickle in MANO's structure (chumpy and scipy.sparse objects)
/// written from the open hand converts, without those packages, to a file HandModel loads.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gears/hand/hand_model.hpp"
#include "gears/io/npz.hpp"
#include "io/io_test_util.hpp"

namespace gears {
namespace {

namespace fs = std::filesystem;

const std::string kPython = "/usr/bin/python3";

std::string source(const std::string& rel) {
  return std::string(GEARS_SOURCE_DIR) + "/" + rel;
}

// Runs the converter with chumpy and scipy made unimportable, so it cannot lean on them.
int convert(const std::string& pkl, const std::string& out, const std::string& extra) {
  const std::string code =
      "import sys, runpy; sys.modules['chumpy'] = None; sys.modules['scipy'] = None; "
      "sys.argv = ['mano_to_npz.py'] + sys.argv[1:]; "
      "runpy.run_path('" +
      source("tools/mano_to_npz.py") + "', run_name='__main__')";
  const std::string cmd = kPython + " -c \"" + code + "\" '" + pkl + "' -o '" + out + "' " + extra +
                          " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class ManoConvert : public ::testing::Test {
 protected:
  void SetUp() override {
    GEARS_REQUIRE_NUMPY();
    m_hand = source("assets/hands/open_right.npz");
    ASSERT_TRUE(fs::exists(m_hand));
  }
  std::string path(const std::string& name) const { return m_dir.file(name); }
  void write_fake(const std::string& pkl) const {
    const std::string cmd = kPython + " '" + source("tests/hand/fake_mano_pickle.py") + "' '" +
                            m_hand + "' '" + pkl + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }

  test::ScratchDir m_dir;
  std::string m_hand;
};

TEST_F(ManoConvert, FakeManoPickleRoundTripsToTheOpenHand) {
  const HandModel open = HandModel::load(m_hand);
  const std::string pkl = path("MANO_RIGHT.pkl"), out = path("mano_right.npz");
  write_fake(pkl);
  std::string tips;
  for (int id : open.tip_vertex_ids) tips += " " + std::to_string(id);
  ASSERT_EQ(convert(pkl, out, "--tip-ids" + tips), 0);

  const HandModel m = HandModel::load(out);
  EXPECT_EQ(m.side, "right");
  EXPECT_EQ(m.faces, open.faces);
  EXPECT_EQ(m.parents, open.parents);  // MANO's uint32-max root parent became −1
  EXPECT_EQ(m.tip_vertex_ids, open.tip_vertex_ids);
  // float32 → float64 in the pickle → float32: exact.
  EXPECT_EQ(m.v_template, open.v_template);
  EXPECT_EQ(m.J_regressor, open.J_regressor);  // from the sparse matrix, densified
  EXPECT_EQ(m.weights, open.weights);
  EXPECT_EQ(m.shapedirs, open.shapedirs);  // from chumpy's state
  EXPECT_EQ(m.posedirs, open.posedirs);
  ASSERT_TRUE(m.has_pca());
  const NpyArray q = load_npy(path("MANO_RIGHT.pkl.components.npy"));
  const std::vector<double> qv = q.to_double();
  ASSERT_EQ(qv.size(), 45u * 45u);
  for (int i = 0; i < 45 * 45; ++i)
    ASSERT_EQ(m.hands_components(i / 45, i % 45), static_cast<float>(qv[i])) << i;
  EXPECT_EQ(m.hands_mean.size(), 45);
}

TEST_F(ManoConvert, SideFollowsTheFileNameAndMissingKeysFail) {
  const HandModel open = HandModel::load(m_hand);
  const std::string pkl = path("MANO_LEFT.pkl"), out = path("mano_left.npz");
  write_fake(pkl);
  std::string tips;
  for (int id : open.tip_vertex_ids) tips += " " + std::to_string(id);
  ASSERT_EQ(convert(pkl, out, "--tip-ids" + tips), 0);
  EXPECT_EQ(HandModel::load(out).side, "left");
  // Not a MANO pickle: a clear failure (exit 2), no output file.
  const std::string bad = path("bad.pkl"), bad_out = path("bad.npz");
  ASSERT_EQ(std::system((kPython + " -c \"import pickle; pickle.dump({'v_template': 1}, open('" +
                         bad + "', 'wb'))\"")
                            .c_str()),
            0);
  EXPECT_EQ(convert(bad, bad_out, ""), 2);
  EXPECT_FALSE(fs::exists(bad_out));
  // Default (MANO's) tip vertex ids are checked against the vertex count.
  EXPECT_EQ(convert(pkl, path("tips.npz"), "--tip-ids 0 1 2 3 99999"), 2);
}

}  // namespace
}  // namespace gears
