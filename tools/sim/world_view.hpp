// Looking at a world: a top-view PNG (occupied voxels per column, darker
// is taller; floor and ceiling slabs left out so walls and furniture show;
// the start in red) and an ASCII PLY of the occupied voxel centres.
#pragma once

#include <string>

#include "world_grid.hpp"

namespace excov::sim {

// Throws std::runtime_error naming the path on failure.
void write_top_view_png(const WorldGrid& w, const std::string& path, int pixels_per_voxel = 3);
void write_ply(const WorldGrid& w, const std::string& path);

}  // namespace excov::sim
