/// @file
/// @brief numpy .npy and .npz files: read and write (C order, little-endian), typed access.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gears/core/types.hpp"

namespace gears {

/// Row-major dynamic int32 matrix (e.g. MANO's kintree_table).
using MatrixXiR = Eigen::Matrix<int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Element types gears reads and writes (numpy descr in brackets).
enum class DType {
  kFloat32,  ///< '<f4'
  kFloat64,  ///< '<f8'
  kInt32,    ///< '<i4'
  kInt64,    ///< '<i8'
  kUInt8,    ///< '|u1'
  kUInt32,   ///< '<u4' (read for MANO-converted face arrays)
  kBool,     ///< '|b1'
  kUnicode,  ///< '<U<n>': fixed-width UCS-4 strings, n characters each
};

/// numpy's name for a dtype, e.g. "float32", "<U5" for unicode.
std::string dtype_name(DType dtype, int64_t itemsize = 0);

/// One n-dimensional array, C order, raw little-endian bytes.
struct NpyArray {
  DType dtype = DType::kFloat32;
  std::vector<int64_t> shape;  ///< empty for a 0-d array (one element)
  int64_t itemsize = 4;        ///< bytes per element (4 × characters for kUnicode)
  std::vector<uint8_t> data;   ///< size() × itemsize bytes

  /// Number of elements: the product of shape (1 for a 0-d array).
  int64_t size() const;
  int ndim() const { return static_cast<int>(shape.size()); }
  /// numpy descr, e.g. "<f4".
  std::string descr() const;
  bool is_numeric() const { return dtype != DType::kUnicode; }
  bool is_integer() const;

  /// Element i converted to double (numeric dtypes only).
  double value(int64_t i) const;
  /// Every element converted to double (numeric dtypes only), C order.
  std::vector<double> to_double() const;
  /// Every element of a kUnicode array as UTF-8, trailing NULs removed.
  std::vector<std::string> strings() const;

  /// Makes an array of the given dtype and shape from `values` (C order, size() elements);
  /// T is float, double, int32_t, int64_t, uint8_t, uint32_t or bool and must match dtype.
  template <typename T>
  static NpyArray make(const T* values, std::vector<int64_t> shape);
  /// A 0-d or n-d unicode array; the width is the longest string's character count (min 1).
  static NpyArray make_strings(const std::vector<std::string>& values, std::vector<int64_t> shape);
};

/// "(2, 21, 3)"-style text of a shape, for messages.
std::string shape_str(const std::vector<int64_t>& shape);

/// Parses a whole .npy byte stream; `where` names the source (file, key) for messages.
NpyArray parse_npy(const uint8_t* bytes, size_t size, const std::string& where);
/// Serialises to .npy bytes (format 1.0, or 2.0 when the header needs it).
std::vector<uint8_t> serialize_npy(const NpyArray& array);
/// Reads a .npy file.
NpyArray load_npy(const std::string& path);
/// Writes a .npy file atomically.
void save_npy(const std::string& path, const NpyArray& array);

/// A .npz archive in memory: an ordered map key → NpyArray (keys without ".npy").
/// Typed getters check shape and convert the dtype, and throw gears::Error naming the file,
/// the key, and the expected and actual shapes.
///
/// Entries gears refuses (Fortran order, object arrays, big-endian, other dtypes) do not stop
/// the load: the other keys stay readable, and using a refused key throws the reason.
class Npz {
 public:
  Npz() = default;
  /// Reads every entry of a .npz (stored or deflated). `path` is kept for messages.
  /// Throws gears::Error when the file is missing, not a zip archive, or damaged.
  static Npz load(const std::string& path);
  /// Writes atomically (temporary file in the same folder, then rename); entries are deflated
  /// when `compress` (like numpy.savez_compressed), else stored (like numpy.savez).
  void save(const std::string& path, bool compress = true) const;

  /// Where the archive came from (for messages); "<memory>" when built in code.
  const std::string& source() const { return m_source; }
  void set_source(std::string s) { m_source = std::move(s); }

  bool has(const std::string& key) const;
  /// Keys in insertion (file) order; refused entries (see unsupported_reason) come last.
  std::vector<std::string> keys() const;
  size_t size() const { return m_entries.size(); }
  bool empty() const { return m_entries.empty(); }
  /// The raw array; throws naming the file, the key and the keys present when missing.
  const NpyArray& array(const std::string& key) const;
  const std::vector<int64_t>& shape(const std::string& key) const { return array(key).shape; }
  /// Why a key present in the file cannot be read ("" if it can, or is absent).
  std::string unsupported_reason(const std::string& key) const;
  /// Throws unless the shape matches `expected`, where -1 matches any length.
  void check_shape(const std::string& key, const std::vector<int64_t>& expected) const;

  /// #N by 3 float points from a 2-D (N,3) numeric array; rows = -1 accepts any N.
  Points points(const std::string& key, int64_t rows = -1) const;
  /// A 2-D numeric array, or an N-D one flattened to shape[0] × (product of the rest);
  /// rows / cols = -1 accept any size.
  MatrixXfR matrix(const std::string& key, int64_t rows = -1, int64_t cols = -1) const;
  /// #N float vector from a 1-D numeric array; size = -1 accepts any N.
  Eigen::VectorXf vector(const std::string& key, int64_t size = -1) const;
  /// #N int vector from a 1-D integer or bool array (floats are refused).
  Eigen::VectorXi ivector(const std::string& key, int64_t size = -1) const;
  /// A 2-D integer or bool array (N-D flattened like matrix()); values must fit int32.
  MatrixXiR imatrix(const std::string& key, int64_t rows = -1, int64_t cols = -1) const;
  /// #F by 3 triangle indices from a 2-D (F,3) integer array (values must fit int32).
  Faces faces(const std::string& key) const;
  /// The string of a 0-d (or one-element) unicode array, UTF-8.
  std::string str(const std::string& key) const;
  /// The value of a 0-d (or one-element) numeric array.
  double scalar(const std::string& key) const;

  /// Stores (replacing an existing key, keeping its position) the raw array.
  void set(const std::string& key, NpyArray array);
  /// #N by 3 points as float32 (N,3).
  void set(const std::string& key, const Points& points);
  /// A float32 2-D array (rows, cols).
  void set(const std::string& key, const MatrixXfR& m);
  /// A float32 N-D array with an explicit shape whose product is m.size(), e.g. joints
  /// (T,63) stored as (T,21,3).
  void set(const std::string& key, const MatrixXfR& m, std::vector<int64_t> shape);
  /// A float32 1-D array.
  void set(const std::string& key, const Eigen::VectorXf& v);
  /// Faces as int32 (F,3).
  void set(const std::string& key, const Faces& faces);
  /// An int32 1-D array.
  void set_int(const std::string& key, const Eigen::VectorXi& v);
  /// An int64 N-D array (e.g. MANO's kintree_table (2,16)).
  void set_int(const std::string& key, const std::vector<int64_t>& values,
               std::vector<int64_t> shape);
  /// A 0-d unicode string, like np.array('right').
  void set_string(const std::string& key, const std::string& value);
  /// A 0-d float64 scalar, like np.array(30.0).
  void set_scalar(const std::string& key, double value);
  /// Removes a key (no-op when absent).
  void remove(const std::string& key);

 private:
  const NpyArray* find(const std::string& key) const;
  std::string where(const std::string& key) const;

  std::string m_source = "<memory>";
  std::vector<std::pair<std::string, NpyArray>> m_entries;
  std::vector<std::pair<std::string, std::string>> m_unsupported;  ///< key → reason
};

}  // namespace gears
