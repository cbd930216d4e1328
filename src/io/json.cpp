/// @file
/// @brief JSON loading, saving and typed access with messages that name file and key.
#include "gears/io/json.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "gears/core/format.hpp"
#include "gears/io/atomic_file.hpp"

namespace gears {

namespace {

/// An nlohmann exception's message without its "[json.exception.parse_error.101] " prefix.
std::string message_of(const nlohmann::json::exception& e) {
  const std::string what = e.what();
  const size_t pos = what.find("] ");
  return pos == std::string::npos ? what : what.substr(pos + 2);
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& where) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // "parse error at line 3, column 7: ...". NaN and Infinity are not JSON (Python's json.dump
    // writes them unless allow_nan=False); the parser stops at their first letter: "...; last
    // read: '1, N'".
    const std::string what = message_of(e);
    const size_t last = what.rfind("last read: '");
    const std::string read = last == std::string::npos ? "" : what.substr(last + 12);
    const bool nan = read.size() >= 2 && read.back() == '\'' &&
                     (read[read.size() - 2] == 'N' || read[read.size() - 2] == 'I');
    GEARS_FAIL(
        where, ": invalid JSON, ", what,
        nan ? "; JSON has no NaN or Infinity: fix or drop the values that are not finite" : "");
  } catch (const nlohmann::json::out_of_range& e) {  // "number overflow parsing '1e400'"
    GEARS_FAIL(where, ": invalid JSON, ", message_of(e), "; numbers must fit a double");
  }
}

nlohmann::json load_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  GEARS_CHECK(in.is_open(), path, ": cannot open (", std::strerror(errno), "); check the path");
  std::stringstream text;
  text << in.rdbuf();
  return parse_json(text.str(), path);
}

void save_json(const std::string& path, const nlohmann::json& j, int indent) {
  write_file_atomic(path, j.dump(indent) + "\n");
}

void check_known_keys(const nlohmann::json& j, const std::vector<std::string>& known,
                      const std::string& where) {
  GEARS_CHECK(j.is_object(), where, ": expected a JSON object, got ", j.type_name());
  for (const auto& item : j.items()) {
    bool ok = false;
    for (const std::string& k : known) ok = ok || k == item.key();
    if (ok) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    GEARS_FAIL(where, ": unknown key '", item.key(), "'", did_you_mean(item.key(), known),
               "; the known keys are ", list);
  }
}

std::array<double, 3> json_triple(const nlohmann::json& v, const std::string& path,
                                  const std::string& where) {
  if (!v.is_array() || v.size() != 3) {
    std::string shown = v.dump();
    if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
    GEARS_FAIL(where, ": key '", path, "' must be 3 numbers [x, y, z], got ", shown);
  }
  std::array<double, 3> out{};
  for (size_t c = 0; c < 3; ++c)
    out[c] = detail::json_convert<double>(v[c], path + "[" + std::to_string(c) + "]", where);
  return out;
}

namespace detail {

void json_type_fail(const nlohmann::json& v, const std::string& path, const std::string& expected,
                    const std::string& where) {
  std::string shown = v.dump();
  if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
  GEARS_FAIL(where, ": key '", path, "' must be ", expected, ", got ",
             v.is_null() ? std::string("null") : std::string(v.type_name()) + " " + shown);
}

const nlohmann::json* json_find(const nlohmann::json& j, const std::string& key,
                                const std::string& where) {
  const nlohmann::json* cur = &j;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!cur->is_object()) {
      const std::string parent = start == 0 ? std::string("(top level)") : key.substr(0, start - 1);
      GEARS_FAIL(where, ": key '", parent, "' must be an object holding '", part, "', got ",
                 cur->type_name());
    }
    const auto it = cur->find(part);
    if (it == cur->end()) return nullptr;
    cur = &*it;
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
}

}  // namespace detail

}  // namespace gears
