#pragma once
// Wall and thread-CPU clocks for the per-step times of the trackers' and the VIO's diagnostics.
#include <chrono>
#include <ctime>

namespace metroloc::vision {

using StepClock = std::chrono::steady_clock;

// Milliseconds of wall time since t0.
inline double msSince(StepClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(StepClock::now() - t0).count();
}

// The calling thread's CPU time, ms (what a loaded machine does not inflate).
inline double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace metroloc::vision
