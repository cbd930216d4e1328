/// @file
/// @brief Atomic file output (temporary name, then rename).
#include "gears/io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "gears/core/error.hpp"

namespace fs = std::filesystem;

namespace gears {

namespace {

void check_parent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  GEARS_CHECK(parent.empty() || fs::is_directory(parent, ec), path, ": cannot write, folder '",
              parent.string(), "' does not exist; create it first");
}

void rename_onto(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = fs::is_directory(path) ? "it is a folder" : ec.message();
    fs::remove(tmp, ec);  // (overwrites ec)
    GEARS_FAIL(path, ": cannot write (", why, ")");
  }
}

}  // namespace

std::string atomic_temp_path(const std::string& path) {
  return path + ".tmp-" + std::to_string(static_cast<long long>(::getpid()));
}

void write_atomic(const std::string& path,
                  const std::function<void(const std::string& tmp)>& writer) {
  check_parent(path);
  const std::string tmp = atomic_temp_path(path);
  try {
    writer(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  GEARS_CHECK(fs::exists(tmp, ec), path, ": the writer produced no file");
  rename_onto(tmp, path);
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
  AtomicFile f(path);
  f.stream().write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.commit();
}

void write_file_atomic(const std::string& path, const std::string& contents) {
  write_file_atomic(path, contents.data(), contents.size());
}

AtomicFile::AtomicFile(std::string path) : m_path(std::move(path)) {
  check_parent(m_path);
  m_tmp = atomic_temp_path(m_path);
  m_out.open(m_tmp, std::ios::binary | std::ios::trunc);
  GEARS_CHECK(m_out.is_open(), m_path, ": cannot open '", m_tmp,
              "' for writing: ", std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!m_committed) {
    m_out.close();
    std::error_code ec;
    fs::remove(m_tmp, ec);
  }
}

void AtomicFile::commit() {
  GEARS_CHECK(!m_committed, m_path, ": AtomicFile committed twice");
  m_out.flush();
  const bool ok = static_cast<bool>(m_out);
  m_out.close();
  if (!ok || m_out.fail()) {
    std::error_code ec;
    fs::remove(m_tmp, ec);
    m_committed = true;  // nothing left to clean up
    GEARS_FAIL(m_path, ": writing failed (disk full or file system error)");
  }
  m_committed = true;
  rename_onto(m_tmp, m_path);
}

}  // namespace gears
