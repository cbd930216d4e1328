/// @file
/// @brief Reading zip archives entry by entry (libzip), inside io: npz files and the torch
/// archives of checkpoints (file_info.cpp reads those without LibTorch).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct zip;
struct zip_file;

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
  /// One entry, decompressed as it is read.
  class EntryStream {
   public:
    /// Up to `n` bytes into `buffer`; fewer only at the entry's end. Throws gears::Error
    /// naming the file and the entry when the data is damaged.
    std::size_t read(void* buffer, std::size_t n);
    /// Reads past the entry's last byte, where libzip checks its CRC-32: damaged data that
    /// still decompresses to the right length is only caught there. Throws gears::Error
    /// naming the file and the entry when the CRC differs or bytes are left.
    void finish();

   private:
    friend class ZipReader;
    EntryStream(std::string where, zip_file* file);
    std::string m_where;
    std::unique_ptr<zip_file, int (*)(zip_file*)> m_file;
  };

  /// `what` says what the file should have been, for the error ("a gears checkpoint"), and
  /// `hint` what to do about it, if anything.
  ZipReader(const std::string& path, const std::string& what, const std::string& hint = "");
  const std::vector<Entry>& entries() const { return m_entries; }
  /// The uncompressed bytes of entry `index`.
  std::string read(std::size_t index) const;
  /// Entry `index` to be read in pieces (an npz array straight into its buffer).
  EntryStream open(std::size_t index) const;

 private:
  std::string m_path;
  std::unique_ptr<zip, void (*)(zip*)> m_zip;
  std::vector<Entry> m_entries;
};

}  // namespace gears
