#include "world_grid.hpp"

#include <algorithm>

namespace excov::sim {

WorldGrid::WorldGrid(std::uint32_t voxel_size_um, VoxelKey min, std::int32_t nx, std::int32_t ny, std::int32_t nz)
    : voxel_um_(voxel_size_um), min_(min), nx_(nx), ny_(ny), nz_(nz),
      cells_(static_cast<std::size_t>(nx) * ny * nz, 0) {}

void WorldGrid::fill(VoxelKey a, VoxelKey b, bool occ) {
  const VoxelKey hi = max();
  for (std::int32_t z = std::max(a.z, min_.z); z <= std::min(b.z, hi.z); ++z)
    for (std::int32_t y = std::max(a.y, min_.y); y <= std::min(b.y, hi.y); ++y)
      for (std::int32_t x = std::max(a.x, min_.x); x <= std::min(b.x, hi.x); ++x) cells_[cell_index({x, y, z})] = occ ? 1 : 0;
}

std::size_t WorldGrid::occupied_count() const {
  return static_cast<std::size_t>(std::count(cells_.begin(), cells_.end(), std::uint8_t{1}));
}

std::uint64_t WorldGrid::fingerprint() const {
  std::uint64_t h = 0xcbf29ce484222325ull;
  auto mix = [&](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) h = (h ^ ((v >> (8 * i)) & 0xFF)) * 0x100000001b3ull;
  };
  mix(voxel_um_);
  mix(static_cast<std::uint32_t>(min_.x)), mix(static_cast<std::uint32_t>(min_.y)), mix(static_cast<std::uint32_t>(min_.z));
  mix(static_cast<std::uint64_t>(nx_)), mix(static_cast<std::uint64_t>(ny_)), mix(static_cast<std::uint64_t>(nz_));
  for (std::uint8_t c : cells_) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

}  // namespace excov::sim
