// A room on the tiny table's voxels, known around its centre and unknown
// beyond, for the coverage path and planner tests.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <random>

#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_lattice.hpp"

namespace excov::test {

// The flight volume: inside the room, a few layers high (small enough that
// the full-lattice references stay quick under qemu and the sanitizers).
inline const KeyBox kRoomVolume{{-8, -8, -1}, {8, 8, 1}};

// A room of the flight volume: walls and a ceiling far enough out to be
// seen, free inside with scattered obstacles (seeded), unknown beyond
// `known` (Chebyshev, voxels) from the centre.
inline VoxelMap room(std::uint32_t seed, int known = 10) {
  VoxelMap m(tiny_lattice().tables.voxel_size_um());
  std::mt19937 rng(seed);
  for (int z = -4; z <= 5; ++z)
    for (int y = -12; y <= 12; ++y)
      for (int x = -12; x <= 12; ++x) {
        if (std::max(std::abs(x), std::abs(y)) > known) continue;
        const bool wall = std::max(std::abs(x), std::abs(y)) >= 11 || z <= -3 || z >= 4;
        const bool block = !wall && std::abs(x) + std::abs(y) > 4 && rng() % 40 == 0;
        m.set_label({x, y, z}, wall || block ? Label::kOccupied : Label::kFree);
      }
  return m;
}

}  // namespace excov::test
