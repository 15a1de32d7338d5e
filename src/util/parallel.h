/*
 * The CPU threads of a rebuild (the flattening and the members' grid): a fixed count of
 * threads, each given its index, joined before the call returns.
 *
 *   const int threads = raymarch::util::threadsFor(requested);  // 0: the machine's, at most 8
 *   raymarch::util::inParallel(threads, [&](int c) { work on part c of threads; });
 */
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace raymarch::util {

// `requested` where it is positive, else the machine's hardware threads, at most 8.
inline int threadsFor(int requested) {
  return requested > 0 ? requested : std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
}

// work(c) for c in [0, threads): c = 0 on the calling thread, each other on a thread of its own.
template <typename Work>
void inParallel(int threads, const Work& work) {
  std::vector<std::thread> pool;
  for (int c = 1; c < threads; ++c) pool.emplace_back(work, c);
  work(0);
  for (std::thread& thread : pool) thread.join();
}

}  // namespace raymarch::util
