#pragma once

// Timing helper shared by the benchmarks: the same-run baseline that their
// ratios are against.

#include <chrono>
#include <functional>

namespace rovio {

// Mean seconds per call of `call` over `calls` calls, after one warm-up call
// (allocations, OpenCV's lazily built tables).
inline double SecondsPerCall(const std::function<void()>& call, int calls) {
  call();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i) call();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / calls;
}

}  // namespace rovio
