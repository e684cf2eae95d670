// The procedural office, the shipped default world: outer walls, floor and
// ceiling, a corridor along x with rooms on both sides, doors, desks, shelves
// and pillars. Deterministic per seed (std::mt19937 draws, integer geometry).
// With `rooms_x` x `rooms_y` set, a larger office of the same parts: rows of
// rooms along x, two rows to a corridor, the corridors joined by one along
// y at each end (so the floor has loops), and some rooms joined to their
// neighbour by a second door.
#pragma once

#include <cstdint>

#include "world_grid.hpp"

namespace excov::sim {

struct OfficeParams {
  double length_m = 20, width_m = 15, height_m = 3;
  // 1.2 m: the reference body (0.6 m) on the 0.2 m lattice passes a door
  // only where the map knows enough of it free (docs/sim.md, "What a planner
  // needs to pass"); 0.9 m doors left most rooms unentered, measured with an
  // older sensor model that marked the voxel in front of each frame occupied.
  double door_width_m = 1.2;
  std::uint32_t voxel_size_um = 100000;
  std::uint32_t seed = 1;
  // 0 x 0: the classic office above (20 x 15 m, its layout unchanged).
  // Otherwise rooms of 4-8 x 6.5 m (6 m on average along x), rooms_x along
  // x and rooms_y rows: 6 x 4 rooms are 40 x 31 m; length_m and width_m
  // are not used.
  std::uint32_t rooms_x = 0, rooms_y = 0;
  double max_bytes = kDefaultMaxWorldBytes;  // WorldGrid's size check
};

// Start: the corridor centre at 1 m (the paper's flight height); in the
// larger office, where the first corridor meets the west one. Throws
// tools::InputError for rooms_x or rooms_y of 0 alone, or over 50.
WorldGrid make_office(const OfficeParams& p);


}  // namespace excov::sim
