/// @file
/// @brief .npy parsing/serialisation and .npz archives through libzip.
#include "gears/io/npz.hpp"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/io/atomic_file.hpp"
#include "zip_archive.hpp"

namespace gears {

namespace {

// The raw byte layout is the machine's: gears reads and writes little-endian only.
bool machine_is_little_endian() {
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

const char kMagic[] = "\x93NUMPY";

// zlib level 1: float arrays hardly compress better at higher levels, and saving is several
// times faster (dataset generation writes many files).
constexpr zip_uint32_t kDeflateLevel = 1;

// A well-formed array that gears refuses (dtype, byte order, memory order). Npz::load keeps
// the other keys readable and throws this message only when the key is used.
class Unsupported : public Error {
 public:
  using Error::Error;
};

int64_t elem_size(DType d) {
  switch (d) {
    case DType::kFloat32:
    case DType::kInt32:
    case DType::kUInt32:
      return 4;
    case DType::kFloat64:
    case DType::kInt64:
      return 8;
    case DType::kUInt8:
    case DType::kBool:
      return 1;
    case DType::kUnicode:
      return 4;  // per character
  }
  return 0;
}

// ---- header parsing: a tiny reader for the Python dict literal numpy writes. ----

struct Header {
  std::string descr;
  bool fortran = false;
  std::vector<int64_t> shape;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& where) : m_s(text), m_where(where) {}

  Header parse() {
    Header h;
    bool have_descr = false, have_shape = false;
    expect('{');
    while (true) {
      skip_ws();
      if (peek() == '}') break;
      const std::string key = quoted();
      expect(':');
      skip_ws();
      if (key == "descr") {
        if (peek() != '\'' && peek() != '"') {
          throw Unsupported(detail::concat(
              m_where,
              " has a structured dtype (record array), which gears does not read; store each "
              "field as its own array"));
        }
        h.descr = quoted();
        have_descr = true;
      } else if (key == "fortran_order") {
        const std::string word = identifier();
        GEARS_CHECK(word == "True" || word == "False", m_where,
                    ": malformed .npy header (fortran_order = ", word, ")");
        h.fortran = word == "True";
      } else if (key == "shape") {
        h.shape = tuple();
        have_shape = true;
      } else {
        fail("unknown header key '" + key + "'");
      }
      skip_ws();
      if (peek() == ',') {
        ++m_i;
        continue;
      }
      skip_ws();
      if (peek() == '}') break;
      fail("expected ',' or '}'");
    }
    GEARS_CHECK(have_descr && have_shape, m_where,
                ": malformed .npy header (no 'descr' or 'shape'); is the file truncated?");
    return h;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    GEARS_FAIL(m_where, ": malformed .npy header (", what, " at character ", m_i,
               "); re-save the array with numpy.save");
  }
  char peek() const { return m_i < m_s.size() ? m_s[m_i] : '\0'; }
  void skip_ws() {
    while (m_i < m_s.size() && std::isspace(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
  }
  void expect(char c) {
    skip_ws();
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++m_i;
  }
  std::string quoted() {
    skip_ws();
    const char q = peek();
    if (q != '\'' && q != '"') fail("expected a quoted string");
    ++m_i;
    const size_t end = m_s.find(q, m_i);
    if (end == std::string::npos) fail("unterminated string");
    std::string out = m_s.substr(m_i, end - m_i);
    m_i = end + 1;
    return out;
  }
  std::string identifier() {
    skip_ws();
    const size_t start = m_i;
    while (m_i < m_s.size() && std::isalpha(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
    return m_s.substr(start, m_i - start);
  }
  std::vector<int64_t> tuple() {
    expect('(');
    std::vector<int64_t> out;
    while (true) {
      skip_ws();
      if (peek() == ')') {
        ++m_i;
        break;
      }
      const size_t start = m_i;
      while (m_i < m_s.size() && std::isdigit(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
      if (m_i == start) fail("expected a dimension");
      // numpy can write "3L" from Python 2.
      const std::string digits = m_s.substr(start, m_i - start);
      if (peek() == 'L') ++m_i;
      if (digits.size() > 15) fail("dimension too large");
      out.push_back(std::stoll(digits));
      skip_ws();
      if (peek() == ',') ++m_i;
    }
    return out;
  }

  const std::string& m_s;
  const std::string& m_where;
  size_t m_i = 0;
};

// Maps a numpy descr to our dtype, refusing what gears does not read with advice.
void parse_descr(const std::string& descr, const std::string& where, DType* dtype,
                 int64_t* itemsize) {
  GEARS_CHECK(descr.size() >= 2, where, ": malformed dtype '", descr, "'");
  const char order = descr[0];
  const char kind = descr[1];
  const std::string rest = descr.substr(2);
  auto refuse_if = [&](bool bad, auto&&... parts) {
    if (bad) throw Unsupported(detail::concat(parts...));
  };
  refuse_if(kind == 'O', where,
            " holds Python objects (dtype object), which gears does not read; store numeric "
            "arrays, or strings as np.array(value, dtype=str)");
  refuse_if(order == '>', where, " is big-endian (dtype '", descr,
            "'); convert it with arr.astype(arr.dtype.newbyteorder('<')) and save again");
  refuse_if(order != '<' && order != '|' && order != '=', where, ": unsupported dtype '", descr,
            "'");
  auto refuse = [&]() {
    refuse_if(true, where, " has dtype '", descr,
              "', which gears does not read (it reads float32, float64, int32, int64, uint8, "
              "uint32, bool and unicode strings); convert it, e.g. arr.astype(np.float32)");
  };
  if (kind == 'U') {
    int64_t n = 0;
    for (char c : rest) {
      if (!std::isdigit(static_cast<unsigned char>(c))) refuse();
      n = n * 10 + (c - '0');
      if (n > (1 << 24)) refuse();
    }
    if (rest.empty()) refuse();
    *dtype = DType::kUnicode;
    *itemsize = 4 * n;
    return;
  }
  const std::string code = std::string(1, kind) + rest;
  if (code == "f4") {
    *dtype = DType::kFloat32;
  } else if (code == "f8") {
    *dtype = DType::kFloat64;
  } else if (code == "i4") {
    *dtype = DType::kInt32;
  } else if (code == "i8") {
    *dtype = DType::kInt64;
  } else if (code == "u1") {
    *dtype = DType::kUInt8;
  } else if (code == "u4") {
    *dtype = DType::kUInt32;
  } else if (code == "b1") {
    *dtype = DType::kBool;
  } else {
    refuse();
  }
  *itemsize = elem_size(*dtype);
}

// Reads an .npy stream through `read(buf, n)` (returns bytes read).
NpyArray read_npy_stream(const std::function<size_t(void*, size_t)>& read,
                         const std::string& where) {
  GEARS_CHECK(machine_is_little_endian(), "gears reads .npy only on little-endian machines");
  uint8_t pre[8];
  GEARS_CHECK(read(pre, 8) == 8 && std::memcmp(pre, kMagic, 6) == 0, where,
              ": not a .npy array (bad magic); write it with numpy.save / numpy.savez");
  const int major = pre[6];
  GEARS_CHECK(major >= 1 && major <= 3, where, ": .npy format version ", major,
              " is not supported (1, 2 and 3 are)");
  uint32_t header_len = 0;
  if (major == 1) {
    uint8_t b[2];
    GEARS_CHECK(read(b, 2) == 2, where, ": truncated .npy header");
    header_len = static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8);
  } else {
    uint8_t b[4];
    GEARS_CHECK(read(b, 4) == 4, where, ": truncated .npy header");
    header_len = static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
                 (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
  }
  GEARS_CHECK(header_len < (1u << 24), where, ": implausible .npy header length ", header_len);
  std::string text(header_len, '\0');
  GEARS_CHECK(read(text.data(), header_len) == header_len, where, ": truncated .npy header");
  const Header h = HeaderParser(text, where).parse();

  NpyArray a;
  parse_descr(h.descr, where, &a.dtype, &a.itemsize);
  a.shape = h.shape;
  const int64_t n = a.size();
  // A 1-D or 0-d array is the same in both orders; numpy writes fortran_order False for them.
  if (h.fortran && a.ndim() > 1)
    throw Unsupported(detail::concat(where, " is stored in Fortran order (shape ",
                                     shape_str(a.shape),
                                     "); save np.ascontiguousarray(arr) instead"));
  GEARS_CHECK(a.itemsize == 0 || n <= std::numeric_limits<int64_t>::max() / a.itemsize / 2, where,
              ": shape ", shape_str(a.shape), " is too large");
  const size_t bytes = static_cast<size_t>(n * a.itemsize);
  a.data.resize(bytes);
  size_t got = 0;
  while (got < bytes) {
    const size_t r = read(a.data.data() + got, bytes - got);
    if (r == 0) break;
    got += r;
  }
  GEARS_CHECK(got == bytes, where, ": truncated data: shape ", shape_str(a.shape), " of ",
              a.descr(), " needs ", bytes, " bytes, the file has ", got,
              "; the file is damaged or was not fully written");
  return a;
}

std::string header_text(const NpyArray& a) {
  std::string shape = "(";
  for (size_t i = 0; i < a.shape.size(); ++i) {
    shape += std::to_string(a.shape[i]);
    if (a.shape.size() == 1 || i + 1 < a.shape.size()) shape += ",";
    if (i + 1 < a.shape.size()) shape += " ";
  }
  shape += ")";
  return "{'descr': '" + a.descr() + "', 'fortran_order': False, 'shape': " + shape + ", }";
}

void append_utf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

std::vector<uint32_t> decode_utf8(const std::string& s) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      len = 1;
      cp = c;
    } else if ((c >> 5) == 0x6) {
      len = 2;
      cp = c & 0x1F;
    } else if ((c >> 4) == 0xE) {
      len = 3;
      cp = c & 0x0F;
    } else if ((c >> 3) == 0x1E) {
      len = 4;
      cp = c & 0x07;
    } else {
      GEARS_FAIL("string '", s, "' is not valid UTF-8");
    }
    GEARS_CHECK(i + len <= s.size(), "string '", s, "' is not valid UTF-8 (truncated)");
    for (int k = 1; k < len; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      GEARS_CHECK((cc >> 6) == 0x2, "string '", s, "' is not valid UTF-8");
      cp = (cp << 6) | (cc & 0x3F);
    }
    out.push_back(cp);
    i += len;
  }
  return out;
}

template <typename T>
T read_elem(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// Converts a numeric array to float, the storage type of all gears geometry.
template <typename Out>
void to_float(const NpyArray& a, Out* out) {
  const int64_t n = a.size();
  for (int64_t i = 0; i < n; ++i) out[i] = static_cast<Out>(a.value(i));
}

}  // namespace

std::string dtype_name(DType dtype, int64_t itemsize) {
  switch (dtype) {
    case DType::kFloat32:
      return "float32";
    case DType::kFloat64:
      return "float64";
    case DType::kInt32:
      return "int32";
    case DType::kInt64:
      return "int64";
    case DType::kUInt8:
      return "uint8";
    case DType::kUInt32:
      return "uint32";
    case DType::kBool:
      return "bool";
    case DType::kUnicode:
      return "<U" + std::to_string(itemsize / 4);
  }
  return "?";
}

std::string shape_str(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ",";
    s += shape[i] < 0 ? std::string("*") : std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

int64_t NpyArray::size() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

bool NpyArray::is_integer() const {
  return dtype == DType::kInt32 || dtype == DType::kInt64 || dtype == DType::kUInt8 ||
         dtype == DType::kUInt32 || dtype == DType::kBool;
}

std::string NpyArray::descr() const {
  switch (dtype) {
    case DType::kFloat32:
      return "<f4";
    case DType::kFloat64:
      return "<f8";
    case DType::kInt32:
      return "<i4";
    case DType::kInt64:
      return "<i8";
    case DType::kUInt8:
      return "|u1";
    case DType::kUInt32:
      return "<u4";
    case DType::kBool:
      return "|b1";
    case DType::kUnicode:
      return "<U" + std::to_string(itemsize / 4);
  }
  return "?";
}

double NpyArray::value(int64_t i) const {
  const uint8_t* p = data.data() + i * itemsize;
  switch (dtype) {
    case DType::kFloat32:
      return read_elem<float>(p);
    case DType::kFloat64:
      return read_elem<double>(p);
    case DType::kInt32:
      return read_elem<int32_t>(p);
    case DType::kInt64:
      return static_cast<double>(read_elem<int64_t>(p));
    case DType::kUInt8:
      return *p;
    case DType::kUInt32:
      return read_elem<uint32_t>(p);
    case DType::kBool:
      return *p ? 1.0 : 0.0;
    case DType::kUnicode:
      break;
  }
  GEARS_FAIL("a string array has no numeric value");
}

std::vector<double> NpyArray::to_double() const {
  GEARS_CHECK(is_numeric(), "a string array has no numeric values");
  std::vector<double> out(static_cast<size_t>(size()));
  for (int64_t i = 0; i < size(); ++i) out[static_cast<size_t>(i)] = value(i);
  return out;
}

std::vector<std::string> NpyArray::strings() const {
  GEARS_CHECK(dtype == DType::kUnicode, "array of dtype ", dtype_name(dtype), " is not a string");
  std::vector<std::string> out;
  const int64_t chars = itemsize / 4;
  for (int64_t i = 0; i < size(); ++i) {
    std::string s;
    for (int64_t c = 0; c < chars; ++c) {
      const uint32_t cp = read_elem<uint32_t>(data.data() + i * itemsize + 4 * c);
      if (cp == 0) break;  // numpy pads with NULs
      append_utf8(cp, &s);
    }
    out.push_back(std::move(s));
  }
  return out;
}

template <typename T>
NpyArray NpyArray::make(const T* values, std::vector<int64_t> shape) {
  NpyArray a;
  if constexpr (std::is_same_v<T, float>) {
    a.dtype = DType::kFloat32;
  } else if constexpr (std::is_same_v<T, double>) {
    a.dtype = DType::kFloat64;
  } else if constexpr (std::is_same_v<T, int32_t>) {
    a.dtype = DType::kInt32;
  } else if constexpr (std::is_same_v<T, int64_t>) {
    a.dtype = DType::kInt64;
  } else if constexpr (std::is_same_v<T, uint8_t>) {
    a.dtype = DType::kUInt8;
  } else if constexpr (std::is_same_v<T, uint32_t>) {
    a.dtype = DType::kUInt32;
  } else {
    static_assert(std::is_same_v<T, bool>, "unsupported element type");
    a.dtype = DType::kBool;
  }
  for (int64_t d : shape) GEARS_CHECK(d >= 0, "negative dimension in shape ", shape_str(shape));
  a.shape = std::move(shape);
  a.itemsize = elem_size(a.dtype);
  const int64_t n = a.size();
  a.data.resize(static_cast<size_t>(n * a.itemsize));
  if constexpr (std::is_same_v<T, bool>) {
    for (int64_t i = 0; i < n; ++i) a.data[static_cast<size_t>(i)] = values[i] ? 1 : 0;
  } else if (n > 0) {
    std::memcpy(a.data.data(), values, a.data.size());
  }
  return a;
}

template NpyArray NpyArray::make<float>(const float*, std::vector<int64_t>);
template NpyArray NpyArray::make<double>(const double*, std::vector<int64_t>);
template NpyArray NpyArray::make<int32_t>(const int32_t*, std::vector<int64_t>);
template NpyArray NpyArray::make<int64_t>(const int64_t*, std::vector<int64_t>);
template NpyArray NpyArray::make<uint8_t>(const uint8_t*, std::vector<int64_t>);
template NpyArray NpyArray::make<uint32_t>(const uint32_t*, std::vector<int64_t>);
template NpyArray NpyArray::make<bool>(const bool*, std::vector<int64_t>);

NpyArray NpyArray::make_strings(const std::vector<std::string>& values,
                                std::vector<int64_t> shape) {
  NpyArray a;
  a.dtype = DType::kUnicode;
  a.shape = std::move(shape);
  GEARS_CHECK(a.size() == static_cast<int64_t>(values.size()), "make_strings: ", values.size(),
              " strings for shape ", shape_str(a.shape));
  std::vector<std::vector<uint32_t>> cps;
  size_t width = 1;  // numpy's np.array('') is '<U1'
  for (const std::string& s : values) {
    cps.push_back(decode_utf8(s));
    width = std::max(width, cps.back().size());
  }
  a.itemsize = static_cast<int64_t>(4 * width);
  a.data.assign(values.size() * 4 * width, 0);
  for (size_t i = 0; i < cps.size(); ++i) {
    std::memcpy(a.data.data() + i * 4 * width, cps[i].data(), 4 * cps[i].size());
  }
  return a;
}

NpyArray parse_npy(const uint8_t* bytes, size_t size, const std::string& where) {
  size_t pos = 0;
  return read_npy_stream(
      [&](void* buf, size_t n) {
        const size_t k = std::min(n, size - pos);
        std::memcpy(buf, bytes + pos, k);
        pos += k;
        return k;
      },
      where);
}

std::vector<uint8_t> serialize_npy(const NpyArray& a) {
  GEARS_CHECK(machine_is_little_endian(), "gears writes .npy only on little-endian machines");
  GEARS_CHECK(static_cast<int64_t>(a.data.size()) == a.size() * a.itemsize,
              "serialize_npy: data holds ", a.data.size(), " bytes but shape ", shape_str(a.shape),
              " of ", a.descr(), " needs ", a.size() * a.itemsize);
  std::string header = header_text(a);
  // numpy pads the header with spaces and a final '\n' so the data starts 64-byte aligned.
  size_t prefix = 10;
  if (header.size() + 1 + prefix > 65535) prefix = 12;  // format 2.0: 4-byte header length
  const size_t total = ((prefix + header.size() + 1 + 63) / 64) * 64;
  header.append(total - prefix - header.size() - 1, ' ');
  header.push_back('\n');
  const auto len = static_cast<uint32_t>(header.size());
  std::vector<uint8_t> out(total + a.data.size(), 0);
  std::memcpy(out.data(), kMagic, 6);
  out[6] = prefix == 10 ? 1 : 2;  // format version major.minor
  out[7] = 0;
  for (size_t b = 0; b + 8 < prefix; ++b)
    out[8 + b] = static_cast<uint8_t>((len >> (8 * b)) & 0xFF);
  std::memcpy(out.data() + prefix, header.data(), header.size());
  if (!a.data.empty()) std::memcpy(out.data() + total, a.data.data(), a.data.size());
  return out;
}

NpyArray load_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  GEARS_CHECK(in.is_open(), path, ": cannot open (", std::strerror(errno), "); check the path");
  return read_npy_stream(
      [&](void* buf, size_t n) {
        in.read(static_cast<char*>(buf), static_cast<std::streamsize>(n));
        return static_cast<size_t>(in.gcount());
      },
      path);
}

void save_npy(const std::string& path, const NpyArray& array) {
  const std::vector<uint8_t> bytes = serialize_npy(array);
  write_file_atomic(path, bytes.data(), bytes.size());
}

// ---------------------------------------------------------------------------------------------
// Npz

Npz Npz::load(const std::string& path) {
  std::error_code ec;
  GEARS_CHECK(std::filesystem::exists(path, ec), path, ": no such file; check the path");
  GEARS_CHECK(!std::filesystem::is_directory(path, ec), path, ": is a folder, not an .npz file");
  {
    std::ifstream probe(path, std::ios::binary);
    char magic[6] = {};
    probe.read(magic, 6);
    GEARS_CHECK(!(probe.gcount() == 6 && std::memcmp(magic, kMagic, 6) == 0), path,
                ": is a single .npy array, not an .npz archive; load it with load_npy");
  }
  const ZipReader zip(path, ".npz", "write it with numpy.savez or numpy.savez_compressed");
  Npz npz;
  npz.m_source = path;
  for (std::size_t i = 0; i < zip.entries().size(); ++i) {
    const std::string& name = zip.entries()[i].name;
    if (!name.empty() && name.back() == '/') continue;  // folder entry
    if (name.size() < 4 || name.compare(name.size() - 4, 4, ".npy") != 0) {
      log_warn(path + ": skipping entry '" + name + "', which is not an .npy array");
      continue;
    }
    const std::string key = name.substr(0, name.size() - 4);
    const std::string where = path + ": key '" + key + "'";
    ZipReader::EntryStream in = zip.open(i);
    try {
      NpyArray a = read_npy_stream(
          [&in](void* buf, size_t want) -> size_t { return in.read(buf, want); }, where);
      in.finish();
      npz.set(key, std::move(a));
    } catch (const Unsupported& e) {
      npz.m_unsupported.emplace_back(key, e.what());
    }
  }
  return npz;
}

void Npz::save(const std::string& path, bool compress) const {
  if (m_entries.empty()) {
    // libzip writes nothing for an empty archive; numpy writes the bare end-of-directory record.
    const char eocd[22] = {'P', 'K', 5, 6};
    write_file_atomic(path, eocd, sizeof(eocd));
    return;
  }
  write_atomic(path, [&](const std::string& tmp) {
    int err = 0;
    zip_t* za = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    GEARS_CHECK(za != nullptr, path, ": cannot create (", zip_error_text(err), ")");
    std::vector<std::vector<uint8_t>> buffers;  // must live until zip_close
    buffers.reserve(m_entries.size());
    try {
      for (const auto& [key, array] : m_entries) {
        buffers.push_back(serialize_npy(array));
        const std::vector<uint8_t>& b = buffers.back();
        zip_source_t* src = zip_source_buffer(za, b.data(), b.size(), 0);
        GEARS_CHECK(src != nullptr, path, ": ", zip_strerror(za));
        const std::string name = key + ".npy";
        const zip_int64_t idx = zip_file_add(za, name.c_str(), src, ZIP_FL_ENC_UTF_8);
        if (idx < 0) {
          zip_source_free(src);
          GEARS_FAIL(path, ": cannot add key '", key, "' (", zip_strerror(za), ")");
        }
        const auto uidx = static_cast<zip_uint64_t>(idx);
        GEARS_CHECK(zip_set_file_compression(za, uidx, compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE,
                                             kDeflateLevel) == 0,
                    path, ": ", zip_strerror(za));
        // A fixed time stamp makes equal content give equal bytes (reproducible datasets).
        zip_file_set_mtime(za, uidx, 315662400 /* 1980-01-02 */, 0);
      }
    } catch (...) {
      zip_discard(za);
      throw;
    }
    if (zip_close(za) != 0) {
      const std::string what = zip_strerror(za);
      zip_discard(za);
      GEARS_FAIL(path, ": writing failed (", what, ")");
    }
  });
}

const NpyArray* Npz::find(const std::string& key) const {
  for (const auto& e : m_entries) {
    if (e.first == key) return &e.second;
  }
  return nullptr;
}

std::string Npz::where(const std::string& key) const {
  return m_source + ": key '" + key + "'";
}

bool Npz::has(const std::string& key) const {
  if (find(key) != nullptr) return true;
  for (const auto& u : m_unsupported) {
    if (u.first == key) return true;
  }
  return false;
}

std::vector<std::string> Npz::keys() const {
  std::vector<std::string> out;
  for (const auto& e : m_entries) out.push_back(e.first);
  for (const auto& u : m_unsupported) out.push_back(u.first);
  return out;
}

const NpyArray& Npz::array(const std::string& key) const {
  const NpyArray* a = find(key);
  if (a == nullptr) {
    for (const auto& u : m_unsupported) {
      if (u.first == key) throw Error(u.second);
    }
    std::string present;
    for (const auto& e : m_entries) present += (present.empty() ? "" : ", ") + e.first;
    GEARS_FAIL(m_source, ": key '", key,
               "' is missing (keys present: ", present.empty() ? "none" : present,
               "); add it to the file");
  }
  return *a;
}

void Npz::check_shape(const std::string& key, const std::vector<int64_t>& expected) const {
  const NpyArray& a = array(key);
  bool ok = a.ndim() == static_cast<int>(expected.size());
  for (size_t i = 0; ok && i < expected.size(); ++i) {
    ok = expected[i] < 0 || expected[i] == a.shape[i];
  }
  GEARS_CHECK(ok, where(key), " has shape ", shape_str(a.shape), ", expected ",
              shape_str(expected));
}

namespace {

void require_numeric(const NpyArray& a, const std::string& where) {
  GEARS_CHECK(a.is_numeric(), where, " is a string array (", a.descr(), "), expected numbers");
}

}  // namespace

Points Npz::points(const std::string& key, int64_t rows) const {
  check_shape(key, {rows, 3});
  const NpyArray& a = array(key);
  require_numeric(a, where(key));
  Points p(a.shape[0], 3);
  to_float(a, p.data());
  return p;
}

MatrixXfR Npz::matrix(const std::string& key, int64_t rows, int64_t cols) const {
  const NpyArray& a = array(key);
  require_numeric(a, where(key));
  GEARS_CHECK(a.ndim() >= 2, where(key), " has shape ", shape_str(a.shape), ", expected a matrix ",
              shape_str({rows, cols}));
  const int64_t r = a.shape[0];
  const int64_t c = r == 0 ? 0 : a.size() / r;
  int64_t rest = 1;
  for (int i = 1; i < a.ndim(); ++i) rest *= a.shape[i];
  GEARS_CHECK((rows < 0 || rows == r) && (cols < 0 || cols == rest), where(key), " has shape ",
              shape_str(a.shape), ", expected ", shape_str({rows, cols}),
              a.ndim() > 2 ? " (trailing dimensions flattened)" : "");
  MatrixXfR m(r, r == 0 ? rest : c);
  to_float(a, m.data());
  return m;
}

Eigen::VectorXf Npz::vector(const std::string& key, int64_t size) const {
  check_shape(key, {size});
  const NpyArray& a = array(key);
  require_numeric(a, where(key));
  Eigen::VectorXf v(a.shape[0]);
  to_float(a, v.data());
  return v;
}

namespace {

void to_int32(const NpyArray& a, int32_t* out, const std::string& where) {
  GEARS_CHECK(a.is_integer(), where, " has dtype ", dtype_name(a.dtype, a.itemsize),
              ", expected integers; store it with arr.astype(np.int32)");
  for (int64_t i = 0; i < a.size(); ++i) {
    const uint8_t* p = a.data.data() + i * a.itemsize;
    int64_t v = 0;
    switch (a.dtype) {
      case DType::kInt32:
        v = read_elem<int32_t>(p);
        break;
      case DType::kInt64:
        v = read_elem<int64_t>(p);
        break;
      case DType::kUInt32:
        v = read_elem<uint32_t>(p);
        break;
      default:
        v = *p;  // uint8, bool
    }
    GEARS_CHECK(
        v >= std::numeric_limits<int32_t>::min() && v <= std::numeric_limits<int32_t>::max(), where,
        ": value ", v, " at element ", i, " does not fit int32");
    out[i] = static_cast<int32_t>(v);
  }
}

}  // namespace

Eigen::VectorXi Npz::ivector(const std::string& key, int64_t size) const {
  check_shape(key, {size});
  const NpyArray& a = array(key);
  Eigen::VectorXi v(a.shape[0]);
  to_int32(a, v.data(), where(key));
  return v;
}

MatrixXiR Npz::imatrix(const std::string& key, int64_t rows, int64_t cols) const {
  const NpyArray& a = array(key);
  GEARS_CHECK(a.ndim() >= 2, where(key), " has shape ", shape_str(a.shape), ", expected a matrix ",
              shape_str({rows, cols}));
  const int64_t r = a.shape[0];
  int64_t rest = 1;
  for (int i = 1; i < a.ndim(); ++i) rest *= a.shape[i];
  GEARS_CHECK((rows < 0 || rows == r) && (cols < 0 || cols == rest), where(key), " has shape ",
              shape_str(a.shape), ", expected ", shape_str({rows, cols}));
  MatrixXiR m(r, rest);
  to_int32(a, m.data(), where(key));
  return m;
}

Faces Npz::faces(const std::string& key) const {
  check_shape(key, {-1, 3});
  const NpyArray& a = array(key);
  Faces f(a.shape[0], 3);
  to_int32(a, f.data(), where(key));
  return f;
}

std::string Npz::str(const std::string& key) const {
  const NpyArray& a = array(key);
  GEARS_CHECK(a.dtype == DType::kUnicode, where(key), " has dtype ",
              dtype_name(a.dtype, a.itemsize), ", expected a string (np.array('text'))");
  GEARS_CHECK(a.size() == 1, where(key), " has shape ", shape_str(a.shape),
              ", expected a single string ()");
  return a.strings()[0];
}

double Npz::scalar(const std::string& key) const {
  const NpyArray& a = array(key);
  require_numeric(a, where(key));
  GEARS_CHECK(a.size() == 1, where(key), " has shape ", shape_str(a.shape),
              ", expected a single number ()");
  return a.value(0);
}

std::string Npz::unsupported_reason(const std::string& key) const {
  for (const auto& u : m_unsupported) {
    if (u.first == key) return u.second;
  }
  return "";
}

void Npz::set(const std::string& key, NpyArray array) {
  GEARS_CHECK(!key.empty(), "Npz::set: empty key");
  m_unsupported.erase(std::remove_if(m_unsupported.begin(), m_unsupported.end(),
                                     [&](const auto& u) { return u.first == key; }),
                      m_unsupported.end());
  for (auto& e : m_entries) {
    if (e.first == key) {
      e.second = std::move(array);
      return;
    }
  }
  m_entries.emplace_back(key, std::move(array));
}

void Npz::set(const std::string& key, const Points& points) {
  set(key, NpyArray::make(points.data(), {points.rows(), 3}));
}

void Npz::set(const std::string& key, const MatrixXfR& m) {
  set(key, NpyArray::make(m.data(), {m.rows(), m.cols()}));
}

void Npz::set(const std::string& key, const MatrixXfR& m, std::vector<int64_t> shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  GEARS_CHECK(n == m.size(), "Npz::set('", key, "'): shape ", shape_str(shape), " holds ", n,
              " values but the matrix has ", m.rows(), "×", m.cols());
  set(key, NpyArray::make(m.data(), std::move(shape)));
}

void Npz::set(const std::string& key, const Eigen::VectorXf& v) {
  set(key, NpyArray::make(v.data(), {v.size()}));
}

void Npz::set(const std::string& key, const Faces& faces) {
  set(key, NpyArray::make(faces.data(), {faces.rows(), 3}));
}

void Npz::set_int(const std::string& key, const Eigen::VectorXi& v) {
  set(key, NpyArray::make<int32_t>(v.data(), {v.size()}));
}

void Npz::set_int(const std::string& key, const std::vector<int64_t>& values,
                  std::vector<int64_t> shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  GEARS_CHECK(n == static_cast<int64_t>(values.size()), "Npz::set_int('", key, "'): shape ",
              shape_str(shape), " holds ", n, " values, got ", values.size());
  set(key, NpyArray::make(values.data(), std::move(shape)));
}

void Npz::set_string(const std::string& key, const std::string& value) {
  set(key, NpyArray::make_strings({value}, {}));
}

void Npz::set_scalar(const std::string& key, double value) {
  set(key, NpyArray::make(&value, {}));
}

void Npz::remove(const std::string& key) {
  m_entries.erase(std::remove_if(m_entries.begin(), m_entries.end(),
                                 [&](const auto& e) { return e.first == key; }),
                  m_entries.end());
  m_unsupported.erase(std::remove_if(m_unsupported.begin(), m_unsupported.end(),
                                     [&](const auto& u) { return u.first == key; }),
                      m_unsupported.end());
}

}  // namespace gears
