// A procedural, half-explored office for the query benchmarks (a map alone,
// without the simulator): 20 x 15 x 3 m of 0.1 m voxels with outer walls, floor and
// ceiling, a corridor wall with doors, rooms, desks and pillars; the west
// half (x < 10 m) is mapped (free/occupied as in the ground truth, 30% of its
// occupied faces already observed), the east half unknown.
#pragma once

#include <cstdint>
#include <random>

#include "excov/runtime/voxel_map.hpp"

namespace excov::bench {

inline VoxelMap half_explored_office(std::uint32_t voxel_um, std::uint32_t seed = 1) {
  VoxelMap m(voxel_um);
  const int X = 200, Y = 150, Z = 30;
  auto solid = [&](int x, int y, int z) {
    if (x == 0 || y == 0 || x == X - 1 || y == Y - 1 || z == 0 || z == Z - 1) return true;  // shell
    if (y == 75 && !(x % 40 >= 18 && x % 40 < 26) && z < Z) return true;                     // corridor wall, doors
    if (x % 50 == 0 && y > 75 && !(y >= 100 && y < 110)) return true;                          // room walls, doors
    if (z <= 7 && z >= 1 && (x % 30) >= 10 && (x % 30) < 22 && (y % 30) >= 8 && (y % 30) < 15 && y < 75) return true;  // desks
    if ((x % 60) >= 40 && (x % 60) < 43 && (y % 40) >= 30 && (y % 40) < 33) return true;      // pillars
    return false;
  };
  std::mt19937 rng(seed);
  for (int z = 0; z < Z; ++z)
    for (int y = 0; y < Y; ++y)
      for (int x = 0; x < X / 2; ++x) {
        if (solid(x, y, z)) {
          m.set_label({x, y, z}, Label::kOccupied);
          if (rng() % 10 < 3) m.mark_faces_observed({x, y, z}, static_cast<std::uint8_t>(rng() & kAllFaces));
        } else {
          m.set_label({x, y, z}, Label::kFree);
        }
      }
  return m;
}

}  // namespace excov::bench
