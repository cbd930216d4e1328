/// @brief StaticGrasp helpers.
#include "gears/data/static_grasp.hpp"

#include <bitset>

namespace gears {

int StaticGrasp::num_contact_fingers() const {
  return static_cast<int>(std::bitset<8>(contact_fingers & 31u).count());
}

}  // namespace gears
