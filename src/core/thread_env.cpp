/// @file
/// @brief set_quiet_thread_pool_environment, restart_with_quiet_thread_pools.
#include "gears/core/thread_env.hpp"

#include <unistd.h>

#include <cstdlib>

namespace gears {

bool set_quiet_thread_pool_environment() {
  bool changed = false;
  // GOMP_SPINCOUNT is libgomp's finer knob; a caller who set it chose a policy already.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && std::getenv("GOMP_SPINCOUNT") == nullptr) {
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    changed = true;
  }
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
    ::setenv("OPENBLAS_NUM_THREADS", "1", 1);
    changed = true;
  }
  return changed;
}

void restart_with_quiet_thread_pools(char** argv) {
  if (set_quiet_thread_pool_environment())
    ::execv("/proc/self/exe", argv);  // returns only on failure: carry on as we are
}

}  // namespace gears
