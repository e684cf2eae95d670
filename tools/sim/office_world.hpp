// The procedural office, the shipped default world: outer walls, floor and
// ceiling, a corridor along x with rooms on both sides, doors, desks, shelves
// and pillars. Deterministic per seed (std::mt19937 draws, integer geometry).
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
  double max_bytes = kDefaultMaxWorldBytes;  // WorldGrid's size check
};

// Start: the corridor centre at 1 m (the paper's flight height).
WorldGrid make_office(const OfficeParams& p);

}  // namespace excov::sim
