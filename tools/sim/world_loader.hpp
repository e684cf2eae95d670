// Worlds made by others: OctoMap .bt / .ot, PCD point clouds (ascii and
// binary, x y z fields), PLY point clouds and meshes, STL (ascii and binary)
// and OBJ meshes (a voxel is occupied when its closed cube meets a triangle,
// decided exactly), voxelised at a chosen resolution, with an optional
// floor and ceiling to close a walls-only scan, a world-frame transform and a
// start. Bad files (truncated, wrong header, NaNs, empty) throw WorldError
// naming the file and the line or byte offset.
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>

#include "world_grid.hpp"

namespace excov::sim {

class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LoadOptions {
  std::uint32_t voxel_size_um = 100000;
  bool add_floor = false;    // a slab one voxel below the lowest point
  bool add_ceiling = false;  // and one above the highest
  // Free space added around the geometry, metres, on every side but below a
  // floor (a ceiling goes above it): room to fly around a structure seen
  // from outside, which a scan's own box leaves none of.
  double margin_m = 0;
  double yaw_deg = 0;        // world frame: rotate about z, then translate
  std::array<double, 3> translate{};
  // Start position in metres (after the transform); default: the free voxel
  // nearest to the centre of the box at 1 m above its floor.
  std::optional<std::array<double, 3>> start;
  // Largest world box accepted, in voxels (a stray far point would otherwise
  // ask for gigabytes).
  double max_voxels = 2e9;
};

// By extension: .bt, .ot, .pcd, .ply, .stl, .obj.
WorldGrid load_world(const std::string& path, const LoadOptions& options = {});

}  // namespace excov::sim
