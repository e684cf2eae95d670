// The simulator's one way to spread independent items over threads:
// f(i, thread) for every i in [0, n), items handed out one at a time (so a
// slow item does not hold a share back), on `threads` threads of which the
// caller's is thread 0.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace excov::sim {

template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f) {
  std::atomic<std::size_t> next{0};
  auto work = [&](unsigned t) {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) f(i, t);
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::max(1u, threads); ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& t : pool) t.join();
}

}  // namespace excov::sim
