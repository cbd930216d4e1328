#include "gears/core/format.hpp"

#include <cstdio>

namespace gears {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace gears
