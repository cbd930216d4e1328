/// @file
/// @brief JSON files (nlohmann::json): loading with good errors, atomic saving, typed getters
/// that name the file, the key path and the expected type.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "gears/core/error.hpp"

namespace gears {

/// Parses a JSON file. Throws gears::Error naming the file and, for a syntax error, the line,
/// column and what was wrong.
nlohmann::json load_json(const std::string& path);
/// Parses JSON text; `where` names its source in messages.
nlohmann::json parse_json(const std::string& text, const std::string& where);
/// Writes `j` (pretty-printed with `indent`, newline-terminated) atomically.
void save_json(const std::string& path, const nlohmann::json& j, int indent = 2);

/// Throws gears::Error when `j` (an object) has a key outside `known`, listing the known ones:
/// catches misspelt configuration keys that would otherwise be silently ignored.
void check_known_keys(const nlohmann::json& j, const std::vector<std::string>& known,
                      const std::string& where);

namespace detail {

/// What a C++ type is called in messages ("an integer", "a list of numbers").
template <typename T>
std::string json_expected() {
  if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
    return "a non-negative integer";
  } else if constexpr (std::is_integral_v<T>) {
    return "an integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "a number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "a string";
  } else {
    return "a value of another type";
  }
}

[[noreturn]] void json_type_fail(const nlohmann::json& v, const std::string& path,
                                 const std::string& expected, const std::string& where);

template <typename T>
struct JsonIsVector : std::false_type {};
template <typename E>
struct JsonIsVector<std::vector<E>> : std::true_type {};

/// Converts `v` to T strictly (no silent float → int truncation, no bool ↔ number).
template <typename T>
T json_convert(const nlohmann::json& v, const std::string& path, const std::string& where) {
  if constexpr (std::is_same_v<T, nlohmann::json>) {
    return v;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) json_type_fail(v, path, json_expected<T>(), where);
    return v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (v.is_number_integer()) {
      if (v.is_number_unsigned()) {
        const auto u = v.get<uint64_t>();
        if (u <= static_cast<uint64_t>(std::numeric_limits<T>::max())) return static_cast<T>(u);
      } else {
        const auto s = v.get<int64_t>();
        if (s >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
            (s < 0 ||
             static_cast<uint64_t>(s) <= static_cast<uint64_t>(std::numeric_limits<T>::max())))
          return static_cast<T>(s);
      }
    }
    json_type_fail(v, path, json_expected<T>() + " in range", where);
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) json_type_fail(v, path, json_expected<T>(), where);
    return v.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) json_type_fail(v, path, json_expected<T>(), where);
    return v.get<std::string>();
  } else if constexpr (JsonIsVector<T>::value) {
    using E = typename T::value_type;
    if (!v.is_array()) json_type_fail(v, path, "a list of " + json_expected<E>(), where);
    T out;
    for (size_t i = 0; i < v.size(); ++i) {
      out.push_back(json_convert<E>(v[i], path + "[" + std::to_string(i) + "]", where));
    }
    return out;
  } else {
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception& e) {
      json_type_fail(v, path, std::string("a different value (") + e.what() + ")", where);
    }
  }
}

/// The value at dotted `key` ("model.encoder.dims"), or nullptr when a level is absent.
const nlohmann::json* json_find(const nlohmann::json& j, const std::string& key,
                                const std::string& where);

}  // namespace detail

/// The value at `key` converted to T; a '.' in `key` descends into nested objects
/// ("train.lr"). Throws gears::Error naming `where` (the file), the key path, the expected
/// type and the value found, e.g. `paper.json: key 'train.lr' must be a number, got string "x"`.
/// T: bool, integers (range-checked, no truncation of 2.5), floating point, std::string,
/// std::vector of these, or nlohmann::json.
template <typename T>
T get_required(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const nlohmann::json* v = detail::json_find(j, key, where);
  GEARS_CHECK(v != nullptr && !v->is_null(), where, ": required key '", key,
              "' is missing; add it (", detail::json_expected<T>(), ")");
  return detail::json_convert<T>(*v, key, where);
}

/// `v` as the three numbers of a row [x, y, z] (a position, an axis-angle); throws gears::Error
/// naming `where` and `path` ("stdin line 2: key 'wrist_pos' must be 3 numbers [x, y, z], got
/// [0,0]"), and for an element that is no number, that element ("wrist_pos[10][0]").
std::array<double, 3> json_triple(const nlohmann::json& v, const std::string& path,
                                  const std::string& where);

/// Like get_required, but returns `def` when the key (or a level above it) is absent or null.
template <typename T>
T get_or(const nlohmann::json& j, const std::string& key, T def, const std::string& where) {
  const nlohmann::json* v = detail::json_find(j, key, where);
  if (v == nullptr || v->is_null()) return def;
  return detail::json_convert<T>(*v, key, where);
}

}  // namespace gears
