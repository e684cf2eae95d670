// Worlds made by others: OctoMap .bt / .ot, PCD point clouds (ascii and
// binary, x y z fields), PLY point clouds and meshes, STL (ascii and binary)
// and OBJ meshes (a voxel is occupied when its closed cube meets a triangle,
// decided exactly), voxelised at a chosen resolution, with an optional
// floor and ceiling to close a walls-only scan, a world-frame transform and a
// start. Bad files (truncated, wrong header, NaNs, empty) throw WorldError
// naming the file and the line or byte offset (exit 4); a file that cannot
// be opened or is not a regular file throws tools::IoError (exit 3); one
// that asks for more memory than LoadOptions::max_bytes (points, octree
// leaves, the world's box) throws tools::LimitError before allocating it.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "world_grid.hpp"
#include "world_transform.hpp"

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
  WorldTransform transform;  // file coordinates to the world frame
  // Start position in metres (after the transform); default: the free voxel
  // nearest to the centre of the box at 1 m above its floor.
  std::optional<std::array<double, 3>> start;
  // The most memory a world may ask for: its points and voxels while
  // loading, and its box at kRunBytesPerCell for the run (a stray far point
  // or a wrong unit would otherwise ask for terabytes).
  double max_bytes = kDefaultMaxWorldBytes;
  // Told once about a world whose size suggests another unit (unit_hint).
  std::function<void(const std::string&)> warn;
};

// By extension: .bt, .ot, .pcd, .ply, .stl, .obj.
WorldGrid load_world(const std::string& path, const LoadOptions& options = {});

}  // namespace excov::sim
