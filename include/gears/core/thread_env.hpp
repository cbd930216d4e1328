/// @file
/// @brief Start-up settings of the thread pools LibTorch brings (OpenMP, OpenBLAS), which are
/// read once when the libraries load: set them, then restart the program once (or have the
/// `gears` launcher set them before it starts the program, apps/gears/launcher).
#pragma once

namespace gears {

/// Unless the caller chose otherwise, sets OMP_WAIT_POLICY=PASSIVE and OPENBLAS_NUM_THREADS=1 in
/// this process's environment (why: restart_with_quiet_thread_pools). Returns whether it
/// changed anything. Has no effect on libraries already loaded.
bool set_quiet_thread_pool_environment();

/// Unless the caller chose otherwise, sets OMP_WAIT_POLICY=PASSIVE and OPENBLAS_NUM_THREADS=1
/// and re-executes /proc/self/exe with `argv` (once; returns when nothing needed changing, or
/// when the restart failed). Why, measured on the 2-core target machine:
/// - OpenMP workers spin-wait between ops by default: on a busy machine that spinning took
///   ~70 % of the time (a paper-size window 3.4 s → 0.34 s with passive waiting).
/// - OpenBLAS keeps its own pool that yields in a loop while idle, competing with the OpenMP
///   workers LibTorch and gears' kernels run on: 35 % of a paper-size window's samples were
///   in the kernel's scheduler; with one OpenBLAS thread 7 %, CPU time 215 → 140 ms, and
///   training speed unchanged (LibTorch parallelises around the BLAS calls itself).
void restart_with_quiet_thread_pools(char** argv);

}  // namespace gears
