/// @file
/// @brief gears::Error and the GEARS_CHECK macro for user-facing failures.
#pragma once

#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace gears {

/// A user-facing failure: the message says what was wrong, where (file, key, frame) and what
/// to do. The CLI prints it and exits with code 2.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Runs a program's body the way gears' programs end: returns `body`'s exit code; a
/// gears::Error (bad input) is printed to stderr as "error: …" and gives 2, any other exception
/// "internal error: …" and 3. For the `main` of a program that uses gears (examples/cpp).
int run_reporting_errors(const std::function<int()>& body);

namespace detail {
template <typename... Args>
std::string concat(Args&&... args) {
  std::ostringstream out;
  (out << ... << std::forward<Args>(args));
  return out.str();
}
}  // namespace detail

}  // namespace gears

/// Throws gears::Error with the streamed arguments when cond is false, e.g.
/// GEARS_CHECK(n > 0, file, ": key 'joints' is empty; write at least one frame").
#define GEARS_CHECK(cond, ...)                                               \
  do {                                                                       \
    if (!(cond)) throw ::gears::Error(::gears::detail::concat(__VA_ARGS__)); \
  } while (0)

/// Throws gears::Error unconditionally with the streamed arguments.
#define GEARS_FAIL(...) throw ::gears::Error(::gears::detail::concat(__VA_ARGS__))
