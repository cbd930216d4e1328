/// @file
/// @brief Atomic writes: the final file appears whole or not at all; no temp file remains.
#include "gears/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "gears/core/error.hpp"
#include "io_test_util.hpp"

using namespace gears;
using gears::test::ScratchDir;

namespace {
std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(AtomicFile, WritesAndReplaces) {
  ScratchDir dir;
  const std::string path = dir.file("out.txt");
  EXPECT_EQ(atomic_temp_path(path), path + ".tmp-" + std::to_string(::getpid()));
  write_file_atomic(path, std::string("first"));
  EXPECT_EQ(read_all(path), "first");
  {
    AtomicFile f(path);
    f.stream() << "second";
    EXPECT_TRUE(std::filesystem::exists(atomic_temp_path(path)));
    EXPECT_EQ(read_all(path), "first");  // untouched until commit
    f.commit();
  }
  EXPECT_EQ(read_all(path), "second");
  EXPECT_FALSE(std::filesystem::exists(atomic_temp_path(path)));
}

TEST(AtomicFile, UncommittedOrFailedWritesLeaveNoTrace) {
  ScratchDir dir;
  const std::string path = dir.file("out.bin");
  write_file_atomic(path, std::string("keep"));
  {
    AtomicFile f(path);
    f.stream() << "discarded";
  }
  EXPECT_EQ(read_all(path), "keep");
  EXPECT_FALSE(std::filesystem::exists(atomic_temp_path(path)));
  EXPECT_THROW(write_atomic(path,
                            [](const std::string& tmp) {
                              gears::test::write_text(tmp, "half");
                              GEARS_FAIL("writer failed");
                            }),
               Error);
  EXPECT_EQ(read_all(path), "keep");
  EXPECT_FALSE(std::filesystem::exists(atomic_temp_path(path)));
  try {
    write_file_atomic(dir.file("missing/out.bin"), std::string("x"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}
