// splitmix64 (Steele, Lea, Flood 2014): the planner's one random generator.
// Tiny, seedable, and the same sequence on every platform and standard
// library (std distributions differ between them, and plans must replay).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace excov::detail {

// splitmix64's finalizer: every input bit reaches every output bit.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct SplitMix64 {
  std::uint64_t s;
  std::uint64_t next() { return mix64(s += 0x9E3779B97F4A7C15ull); }
  // [0, n), n > 0; the modulo bias (< n / 2^64) does not matter here.
  std::uint64_t below(std::uint64_t n) { return next() % n; }
  // [0, 1) with 53 random bits.
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

// Keeps k elements of `pool` drawn uniformly without replacement (a partial
// Fisher-Yates shuffle), in the order drawn.
template <class T>
void sample_without_replacement(std::vector<T>& pool, std::size_t k, std::uint64_t seed) {
  SplitMix64 rng{seed};
  k = k < pool.size() ? k : pool.size();
  for (std::size_t i = 0; i < k; ++i) std::swap(pool[i], pool[i + rng.below(pool.size() - i)]);
  pool.resize(k);
}

}  // namespace excov::detail
