/// @file
/// @brief Shared helpers of the io tests: a per-test scratch folder and running numpy.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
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

/// True when /usr/bin/python3 with numpy is available (the tests that need it skip otherwise).
inline bool have_numpy() {
  static const bool ok = std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0;
  return ok;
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
