// The procedural worlds' one source of randomness: uniform integers in
// [lo, hi] from a seeded std::mt19937, the same on every platform
// (std::uniform_int_distribution is not), so a world is the same voxel for
// voxel wherever it is built.
#pragma once

#include <cstdint>
#include <random>

namespace excov::sim {

class SeededPick {
 public:
  explicit SeededPick(std::uint32_t seed) : rng_(seed) {}
  std::int32_t operator()(std::int32_t lo, std::int32_t hi) {
    return lo + static_cast<std::int32_t>(rng_() % static_cast<std::uint32_t>(hi - lo + 1));
  }

 private:
  std::mt19937 rng_;
};

}  // namespace excov::sim
