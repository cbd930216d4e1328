/// @brief End to end through a real browser: a sequence written here → `gears export` → the
/// Khronos validator → `gears view` + the viewer in headless Chromium (the timeline moves the
/// hand by the known amount; screenshots are not blank and differ) → `gears render`.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

int run(const std::string& cmd) {
  return std::system(cmd.c_str());
}

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

class ViewerE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    if (run("node --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "node not installed";
    const char* env = std::getenv("GEARS_CHROMIUM");
    const std::string chromium = env && *env ? env : "/usr/bin/chromium";
    if (::access(chromium.c_str(), X_OK) != 0) GTEST_SKIP() << "chromium not installed";
    if (run("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "/usr/bin/python3 has no numpy (scripts/setup installs python3-numpy)";
    m_viewer = fs::path(GEARS_SOURCE_DIR) / "viewer";
    ASSERT_TRUE(fs::exists(m_viewer / "dist" / "index.html") &&
                fs::exists(m_viewer / "node_modules" / "playwright-core"))
        << "the viewer is not built: run scripts/setup-viewer";
    // A folder per test: CTest runs the two tests of this fixture side by side.
    m_dir = fs::path(GEARS_BINARY_DIR) / "test-output" / "viewer_e2e" /
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override {
    if (m_view_pid > 0) ::kill(m_view_pid, SIGTERM);
  }

  void export_and_view(const std::string& export_flags);

  fs::path m_viewer, m_dir;
  pid_t m_view_pid = -1;
};

// The clip: a box carried along x, the open hand translated by (3, 0, 1) mm per frame with a
// fixed pose, so every hand vertex moves by exactly that between frames.
constexpr int kFrames = 20;
const char* kMakeSequence = R"PY(
import numpy as np, sys
T = 20
t = np.arange(T, dtype=np.float32)
box = np.array([[x, y, z] for z in (-.03, .03) for y in (-.04, .04) for x in (-.05, .05)], np.float32)
faces = np.array([[0,2,1],[1,2,3],[4,5,6],[5,7,6],[0,1,4],[1,5,4],[2,6,3],[3,6,7],[0,4,2],[2,4,6],[1,3,5],[3,7,5]], np.int32)
hand_transl = np.stack([0.003 * t, 0 * t, 0.001 * t + 0.1], 1).astype(np.float32)
pose = np.zeros((T, 45), np.float32); pose[:, 2::3] = 0.3  # fingers flexed a little
joints = (hand_transl[:, None, :] + 0.01 * np.arange(21, dtype=np.float32)[None, :, None]).astype(np.float32)
np.savez(sys.argv[1], fps=np.float32(30), side=np.array('right'),
         obj_verts=box, obj_faces=faces,
         obj_transl=np.stack([0.002 * t, 0 * t, 0 * t], 1).astype(np.float32),
         obj_orient=np.stack([0 * t, 0 * t, 0.02 * t], 1).astype(np.float32),
         wrist_pos=hand_transl, wrist_orient=np.zeros((T, 3), np.float32),
         hand_betas=np.zeros(10, np.float32), hand_orient=np.zeros((T, 3), np.float32),
         hand_pose=pose, hand_transl=hand_transl, joints=joints)
)PY";

/// Exports the clip (`export_flags`: "" for a morph-target hand, "--rig" for a skinned rig),
/// serves it with `gears view` and drives the page in Chromium: the known motion must come out.
void ViewerE2E::export_and_view(const std::string& export_flags) {
  // 1. Sequence → .glb.
  std::ofstream(m_dir / "make.py") << kMakeSequence;
  const fs::path seq = m_dir / "clip.npz", glb = m_dir / "clip.glb";
  ASSERT_EQ(run("/usr/bin/python3 " + q(m_dir / "make.py") + " " + q(seq)), 0);
  ASSERT_EQ(run(std::string("'") + GEARS_CLI + "' export " + q(seq) + " -o " + q(glb) + " " +
                export_flags + " > " + q(m_dir / "export.log") + " 2>&1"),
            0)
      << slurp(m_dir / "export.log");

  // 2. The Khronos validator accepts it.
  EXPECT_EQ(run("node " + q(m_viewer / "scripts" / "validate.mjs") + " " + q(glb) + " > " +
                q(m_dir / "validate.json") + " 2>&1"),
            0)
      << slurp(m_dir / "validate.json");

  // 3. `gears view` serves it; the browser test drives the page.
  const fs::path view_log = m_dir / "view.log", pid_file = m_dir / "view.pid";
  ASSERT_EQ(run(std::string("'") + GEARS_CLI + "' view " + q(glb) + " --port 0 --seconds 120 > " +
                q(view_log) + " 2>&1 & echo $! > " + q(pid_file)),
            0);
  m_view_pid = std::stoi(slurp(pid_file));
  std::smatch m;
  std::string log;
  const std::regex url_re(R"((http://127\.0\.0\.1:\d+/\?file=/model\.glb))");
  for (int i = 0; i < 100 && !std::regex_search(log, m, url_re); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    log = slurp(view_log);
  }
  ASSERT_TRUE(std::regex_search(log, m, url_re)) << log;
  const std::string url = m[1];

  const fs::path report_file = m_dir / "browser.json";
  const int rc =
      run("node " + q(m_viewer / "scripts" / "browser_test.mjs") + " --url '" + url +
          "' --out-dir " + q(m_dir) + " > " + q(report_file) + " 2> " + q(m_dir / "browser.err"));
  ASSERT_EQ(rc, 0) << slurp(report_file) << slurp(m_dir / "browser.err");
  const auto r = nlohmann::json::parse(slurp(report_file));
  EXPECT_EQ(r["numFrames"], kFrames);
  EXPECT_EQ(r["fps"], 30);
  ASSERT_EQ(r["hands"].size(), 1u);
  EXPECT_EQ(r["hands"][0], "clip");
  EXPECT_EQ(r["markers"][0], "clip joints");
  EXPECT_EQ(r["figures"].size(), 1u);
  // Known motion: (3, 0, 1) mm per frame in z-up, i.e. (3, 1, 0) mm in the viewer's y-up world.
  const double dx = r["last"]["vertex0"][0].get<double>() - r["first"]["vertex0"][0].get<double>();
  const double dy = r["last"]["vertex0"][1].get<double>() - r["first"]["vertex0"][1].get<double>();
  const double dz = r["last"]["vertex0"][2].get<double>() - r["first"]["vertex0"][2].get<double>();
  EXPECT_NEAR(dx, 0.003 * (kFrames - 1), 1e-5);
  EXPECT_NEAR(dy, 0.001 * (kFrames - 1), 1e-5);
  EXPECT_NEAR(dz, 0.0, 1e-5);
  // The box is carried 2 mm along x per frame, up to the last frame (which the mixer must not
  // wrap to the first).
  EXPECT_NEAR(r["last"]["object"][0].get<double>() - r["first"]["object"][0].get<double>(),
              0.002 * (kFrames - 1), 1e-6);
  EXPECT_GT(r["foreground"][0].get<double>(), 0.002);
  EXPECT_GT(r["difference"].get<double>(), 0.0005);
}

TEST_F(ViewerE2E, ExportViewAndRenderInChromium) {
  export_and_view("");
  if (HasFatalFailure()) return;
  const fs::path glb = m_dir / "clip.glb";

  // 4. `gears render`: two frames as one strip of two 320×240 pictures.
  const fs::path png = m_dir / "strip.png";
  ASSERT_EQ(run(std::string("'") + GEARS_CLI + "' render " + q(glb) + " -o " + q(png) +
                " --frames 0,19 --size 320x240 > " + q(m_dir / "render.log") + " 2>&1"),
            0)
      << slurp(m_dir / "render.log");
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  auto be32 = [&](size_t off) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<uint8_t>(bytes[off + i]);
    return v;
  };
  EXPECT_EQ(be32(16), 640u);
  EXPECT_EQ(be32(20), 240u);
  // --view close: the same frames as close-ups, another picture of the same size.
  const fs::path close = m_dir / "close.png";
  ASSERT_EQ(
      run(std::string("'") + GEARS_CLI + "' render " + q(glb) + " -o " + q(close) +
          " --frames 0,19 --size 320x240 --view close > " + q(m_dir / "render.log") + " 2>&1"),
      0)
      << slurp(m_dir / "render.log");
  const std::string close_bytes = slurp(close);
  ASSERT_GT(close_bytes.size(), 24u);
  EXPECT_EQ(close_bytes.substr(16, 8), bytes.substr(16, 8));  // width and height
  EXPECT_NE(close_bytes, bytes);
  // A frame past the end is refused, with a message.
  EXPECT_NE(run(std::string("'") + GEARS_CLI + "' render " + q(glb) + " -o " +
                q(m_dir / "bad.png") + " --frames 99 > /dev/null 2>&1"),
            0);
  EXPECT_FALSE(fs::exists(m_dir / "bad.png"));
}

// The same clip with the hand as a skinned rig: three skins it from the animated joints, and
// the hand moves as the morph-target hand does.
TEST_F(ViewerE2E, ARigPlaysInChromium) {
  export_and_view("--rig");
  EXPECT_NE(slurp(m_dir / "export.log").find("as a rig of 16 joints"), std::string::npos)
      << slurp(m_dir / "export.log");
  // The same hand as BVH: the skeleton from the wrist, one line of channels per frame.
  const fs::path bvh = m_dir / "clip.bvh";
  ASSERT_EQ(run(std::string("'") + GEARS_CLI + "' export " + q(m_dir / "clip.npz") + " -o " +
                q(bvh) + " > " + q(m_dir / "bvh.log") + " 2>&1"),
            0)
      << slurp(m_dir / "bvh.log");
  const std::string text = slurp(bvh);
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT wrist\n", 0), 0u) << text.substr(0, 200);
  EXPECT_NE(text.find("\nFrames: 20\nFrame Time: 0.03333333\n"), std::string::npos);
}

}  // namespace
