// A small procedural world for quick runs and the test suite: two rooms
// joined by a 1.2 m door, 10 x 4 x 2 m. The east room reaches 7 m beyond the
// door, farther than the reference camera's 4 m, so it cannot be explored
// from the west room: a planner has to fly through the door.
#pragma once

#include <cstdint>

#include "world_grid.hpp"

namespace excov::sim {

// At `voxel_size_um` (the geometry is in metres, rounded to voxels).
WorldGrid make_two_rooms(std::uint32_t voxel_size_um = 100000, double max_bytes = kDefaultMaxWorldBytes);

}  // namespace excov::sim
