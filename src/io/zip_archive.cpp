/// @file
/// @brief ZipReader over libzip.
#include "zip_archive.hpp"

#include <zip.h>

#include "gears/core/error.hpp"

namespace gears {

std::string zip_error_text(int code) {
  zip_error_t ze;
  zip_error_init_with_code(&ze, code);
  std::string s = zip_error_strerror(&ze);
  zip_error_fini(&ze);
  return s;
}

namespace {

zip_t* open_zip(const std::string& path, const std::string& what, const std::string& hint) {
  int err = 0;
  zip_t* za = zip_open(path.c_str(), ZIP_RDONLY, &err);
  GEARS_CHECK(za != nullptr, path, ": cannot read as ", what, " (", zip_error_text(err), ")",
              hint.empty() ? "" : "; ", hint);
  return za;
}

}  // namespace

ZipReader::ZipReader(const std::string& path, const std::string& what, const std::string& hint)
    : m_path(path), m_zip(open_zip(path, what, hint), [](zip_t* z) { zip_discard(z); }) {
  const zip_int64_t n = zip_get_num_entries(m_zip.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    GEARS_CHECK(zip_stat_index(m_zip.get(), static_cast<zip_uint64_t>(i), 0, &st) == 0 &&
                    (st.valid & ZIP_STAT_NAME) && (st.valid & ZIP_STAT_SIZE),
                path, ": damaged archive (entry ", i, ")");
    m_entries.push_back({st.name, st.size});
  }
}

ZipReader::EntryStream::EntryStream(std::string where, zip_file* file)
    : m_where(std::move(where)), m_file(file, zip_fclose) {}

std::size_t ZipReader::EntryStream::read(void* buffer, std::size_t n) {
  const zip_int64_t r = zip_fread(m_file.get(), buffer, n);
  GEARS_CHECK(r >= 0, m_where, ": cannot decompress (", zip_file_strerror(m_file.get()),
              "); the file is damaged");
  return static_cast<std::size_t>(r);
}

void ZipReader::EntryStream::finish() {
  char extra;
  GEARS_CHECK(read(&extra, 1) == 0, m_where, ": more data than its size says; the file is damaged");
}

ZipReader::EntryStream ZipReader::open(std::size_t index) const {
  const Entry& e = m_entries.at(index);
  zip_file_t* zf = zip_fopen_index(m_zip.get(), index, 0);
  GEARS_CHECK(zf != nullptr, m_path, ": cannot open entry '", e.name, "' (",
              zip_strerror(m_zip.get()), ")");
  return EntryStream(m_path + ": entry '" + e.name + "'", zf);
}

std::string ZipReader::read(std::size_t index) const {
  EntryStream in = open(index);
  std::string bytes(m_entries.at(index).size, '\0');
  GEARS_CHECK(in.read(bytes.data(), bytes.size()) == bytes.size(), m_path,
              ": cannot decompress entry '", m_entries[index].name, "'; the file is damaged");
  in.finish();
  return bytes;
}

}  // namespace gears
