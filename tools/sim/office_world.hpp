// The procedural office, the shipped default world: outer walls, floor and
// ceiling, a corridor along x with rooms on both sides, doors, desks, shelves
// and pillars. Deterministic per seed (std::mt19937 draws, integer geometry).
#pragma once

#include <cstdint>

#include "world_grid.hpp"

namespace excov::sim {

struct OfficeParams {
  double length_m = 20, width_m = 15, height_m = 3;
  std::uint32_t voxel_size_um = 100000;
  std::uint32_t seed = 1;
};

// Start: the corridor centre at 1 m (the paper's flight height).
WorldGrid make_office(const OfficeParams& p);

}  // namespace excov::sim
