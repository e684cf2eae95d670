// How many cases a random sweep runs. All of them in the normal suite; a
// quarter (at least one) in the builds where every case costs 4-20 times
// more, the sanitized runtime tests and the aarch64 tests under qemu, which
// are there to run the same code paths under another checker or another
// CPU rather than more inputs (tests/CMakeLists.txt defines
// EXCOV_REDUCED_SWEEPS for them). A sweep's aggregate checks scale with
// the count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace excov::test {

#ifdef EXCOV_REDUCED_SWEEPS
inline constexpr bool kReducedSweeps = true;
#else
inline constexpr bool kReducedSweeps = false;
#endif

constexpr unsigned sweep(unsigned full) { return kReducedSweeps ? std::max(1u, full / 4) : full; }

// The seeds 1..full of a sweep, or every fourth of them (4, 8, ...): spread
// over the range and with its last seeds, since sweeps often make their
// cases harder with the seed (the first ones may all be trivial).
inline std::vector<std::uint32_t> sweep_seeds(std::uint32_t full) {
  std::vector<std::uint32_t> seeds;
  const std::uint32_t stride = full / sweep(full);
  for (std::uint32_t s = stride; s <= full && seeds.size() < sweep(full); s += stride) seeds.push_back(s);
  return seeds;
}

}  // namespace excov::test
