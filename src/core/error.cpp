/// @file
/// @brief How a program reports gears::Error and other exceptions.
#include "gears/core/error.hpp"

#include <cstdio>
#include <exception>

namespace gears {

int run_reporting_errors(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 3;
  }
}

}  // namespace gears
