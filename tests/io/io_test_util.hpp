/// @file
/// @brief Shared test helpers: a per-test scratch folder, running numpy, and running the gears
/// CLI with its output captured.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "gears/core/error.hpp"

namespace gears::test {

/// A fresh folder under the system temp dir, removed at destruction.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    m_path =
        std::filesystem::temp_directory_path() /
        ("gears_io_" + std::string(info ? info->name() : "x") + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(m_path);
    std::filesystem::create_directories(m_path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  std::string file(const std::string& name) const { return (m_path / name).string(); }
  const std::filesystem::path& path() const { return m_path; }

 private:
  std::filesystem::path m_path;
};

/// The project's shared folder (../shared beside the source tree, or $GEARS_SHARED_DIR).
inline std::string shared_dir() {
  if (const char* env = std::getenv("GEARS_SHARED_DIR")) return env;
  return std::string(GEARS_SOURCE_DIR) + "/../shared";
}

/// The path of a YCB scan in the shared data (e.g. "025_mug"), or "" when it is not there (the
/// caller skips).
inline std::string ycb_mesh(const std::string& object) {
  const std::string path = shared_dir() + "/data/ycb/" + object + "/textured.obj";
  return std::filesystem::exists(path) ? path : std::string();
}

/// The message of the gears::Error that fn throws, or "" when it throws none.
inline std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const gears::Error& e) {
    return e.what();
  }
  return "";
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// Copies an OBJ file with every vertex position multiplied by `scale` (a mesh in other units).
inline void write_scaled_obj(const std::filesystem::path& from, const std::filesystem::path& to,
                             double scale) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream v(line.substr(2));
      double x = 0, y = 0, z = 0;
      v >> x >> y >> z;
      out << "v " << x * scale << ' ' << y * scale << ' ' << z * scale << '\n';
    } else {
      out << line << '\n';
    }
  }
}

/// True when /usr/bin/python3 with numpy is available (the tests that need it skip otherwise).
inline bool have_numpy() {
  static const bool ok = std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0;
  return ok;
}

/// A file's bytes ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// What one run of a command printed and returned.
struct CliRun {
  int code = -1;  ///< exit code; −1 when it did not exit normally
  std::string out, err;
};

/// Runs a shell command with stdout and stderr captured in `dir`.
inline CliRun run_captured(const ScratchDir& dir, const std::string& command) {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const int status = std::system((command + " >'" + out + "' 2>'" + err + "'").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
}

/// Runs `gears ARGS` (the built CLI, GEARS_CLI) with stdout and stderr captured in `dir`.
inline CliRun run_gears_cli(const ScratchDir& dir, const std::string& args) {
  return run_captured(dir, std::string("'") + GEARS_CLI + "' " + args);
}

/// Runs a Python script (numpy imported as np) with /usr/bin/python3; returns its exit status.
/// Assertions inside the script fail the exit status, so the caller checks it for 0.
inline int run_python(const ScratchDir& dir, const std::string& script) {
  const std::string path = dir.file("script.py");
  write_text(path, "import numpy as np\nimport sys\n" + script + "\n");
  return std::system(("/usr/bin/python3 '" + path + "'").c_str());
}

}  // namespace gears::test

#define GEARS_REQUIRE_NUMPY()                                                          \
  do {                                                                                 \
    if (!::gears::test::have_numpy()) GTEST_SKIP() << "/usr/bin/python3 has no numpy"; \
  } while (0)
