// The picture excov-dump --png draws: the first visible layer of a yaw's
// face footprints over a synthetic scene, like the 2D buffer of Fig. 3 of the
// paper. Each pixel shows the nearest face of an occupied voxel drawn there
// (voxels in distance order, faces in dir order): good faces in a colour per
// voxel, bad faces (angle >= theta_max or < p pixels) red. The scene is a
// floor slab `floor_drop_m` below the MAV and a wall slab `wall_m` ahead of it,
// perpendicular to the heading; with `all_occupied` every frustum voxel is
// occupied instead (the first layer of the table itself).
#pragma once

#include <string>

#include "excov/format/verify.hpp"

namespace excov::dump {

// Writes the PNG; throws std::runtime_error naming the path on failure.
struct Scene {
  double floor_drop_m = 1.0;
  double wall_m = 3.0;
  bool all_occupied = false;
};

void write_footprint_png(const format::TableView& t, unsigned yaw, const std::string& path, const Scene& scene = {});

}  // namespace excov::dump
