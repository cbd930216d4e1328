/// @file
/// @brief Reading zip archives entry by entry (libzip), inside io: npz files and the torch
/// archives of checkpoints (file_info.cpp reads those without LibTorch).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct zip;

namespace gears {

/// libzip's message for one of its error codes.
std::string zip_error_text(int code);

/// An archive opened for reading. Throws gears::Error naming the file when it cannot be read.
class ZipReader {
 public:
  struct Entry {
    std::string name;
    std::uint64_t size = 0;  ///< uncompressed bytes
  };
  /// `what` says what the file should have been, for the error ("a gears checkpoint").
  ZipReader(const std::string& path, const std::string& what);
  const std::vector<Entry>& entries() const { return m_entries; }
  /// The uncompressed bytes of entry `index`.
  std::string read(std::size_t index) const;

 private:
  std::string m_path;
  std::unique_ptr<zip, void (*)(zip*)> m_zip;
  std::vector<Entry> m_entries;
};

}  // namespace gears
