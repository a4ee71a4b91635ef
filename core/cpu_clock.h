#pragma once

#include <time.h>

// CPU time of the calling thread, for splitting a run's cost into its stages (render,
// front-end, each estimator) independently of the machine's load: unlike wall time, it does
// not grow while the thread waits for a core. Work done on other threads (a renderer or a
// solver with threads > 1) is not counted.
namespace sirvio {

inline double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace sirvio
