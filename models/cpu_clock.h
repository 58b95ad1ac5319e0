// The calling thread's CPU time, the one clock murk's per-update costs
// (controller, estimator) are measured on: unlike wall time it does not
// count the renderer or another process sharing the core.
#pragma once

#include <time.h>

namespace murk {

/// CPU time used by the calling thread so far, ms.
inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace murk
