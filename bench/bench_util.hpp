// Timing helper shared by the benchmarks: best wall time of several repeats.
#pragma once

#include <algorithm>
#include <chrono>

namespace flapfsi::bench {

template <typename F>
double best_of(int repeats, F f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace flapfsi::bench
