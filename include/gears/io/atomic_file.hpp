/// @file
/// @brief Atomic file output: write to "<path>.tmp-<pid>" in the same folder, then rename.
#pragma once

#include <fstream>
#include <functional>
#include <string>

namespace gears {

/// The temporary name used while writing `path`: "<path>.tmp-<pid>". It lives in the same
/// folder so that the final rename stays on one file system (and is therefore atomic).
std::string atomic_temp_path(const std::string& path);

/// Calls `writer(tmp)` to create the temporary file, then renames it onto `path`. If the writer
/// throws, or the rename fails, the temporary file is removed and nothing at `path` changes.
/// Throws gears::Error naming `path` when its folder does not exist or the rename fails.
void write_atomic(const std::string& path,
                  const std::function<void(const std::string& tmp)>& writer);

/// Writes `size` bytes atomically to `path`.
void write_file_atomic(const std::string& path, const void* data, size_t size);
/// Writes a string atomically to `path`.
void write_file_atomic(const std::string& path, const std::string& contents);

/// A stream-style atomic writer:
/// @code
///   AtomicFile f(path);
///   f.stream() << "hello\n";
///   f.commit();  // flush, check, rename; without it the destructor discards the temp file
/// @endcode
class AtomicFile {
 public:
  /// Opens "<path>.tmp-<pid>" for writing (binary). Throws gears::Error when it cannot.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return m_out; }
  const std::string& path() const { return m_path; }
  /// Closes the stream, checks that every write succeeded and renames onto the final path.
  void commit();

 private:
  std::string m_path;
  std::string m_tmp;
  std::ofstream m_out;
  bool m_committed = false;
};

}  // namespace gears
