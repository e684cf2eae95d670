#include "world_grid.hpp"

#include <algorithm>
#include <cstdio>

#include "tool_errors.hpp"

namespace excov::sim {

void check_world_box(double nx, double ny, double nz, double voxel_m, double max_bytes, const std::string& what) {
  const double cells = nx * ny * nz, bytes = cells * kRunBytesPerCell;
  if (nx >= 1 && ny >= 1 && nz >= 1 && bytes <= max_bytes) return;
  char b[400];
  std::snprintf(b, sizeof b,
                "%s: its box is %s x %s x %s voxels of %g m (%s voxels, about %s for a run), over the limit of %s: "
                "a coarser voxel or a smaller world, or --max-memory GIB to raise the limit",
                what.c_str(), tools::human_count(nx).c_str(), tools::human_count(ny).c_str(), tools::human_count(nz).c_str(), voxel_m,
                tools::human_count(cells).c_str(), tools::human_bytes(bytes).c_str(), tools::human_bytes(max_bytes).c_str());
  throw tools::LimitError(b);
}

WorldGrid::WorldGrid(std::uint32_t voxel_size_um, VoxelKey min, std::int32_t nx, std::int32_t ny, std::int32_t nz, double max_bytes)
    : voxel_um_(voxel_size_um), min_(min), nx_(nx), ny_(ny), nz_(nz),
      cells_((check_world_box(nx, ny, nz, voxel_size_um / 1e6, max_bytes, "world"), static_cast<std::size_t>(nx) * ny * nz), 0) {}

void WorldGrid::set_start(const std::array<double, 3>& m) {
  const double s = voxel_size();
  char at[160];
  std::snprintf(at, sizeof at, "--start (%g, %g, %g) m", m[0], m[1], m[2]);
  // Checked: a huge or non-finite start must not reach an int conversion.
  const auto k = VoxelGrid(voxel_um_).key(m[0], m[1], m[2]);
  if (!k || !inside(*k)) {
    const VoxelKey hi = max();
    char b[400];
    std::snprintf(b, sizeof b, "%s is outside the world's box, (%g, %g, %g) to (%g, %g, %g) m", at, min_.x * s, min_.y * s, min_.z * s,
                  (hi.x + 1) * s, (hi.y + 1) * s, (hi.z + 1) * s);
    throw StartError(b);
  }
  if (occupied(*k)) {
    char b[400];
    std::snprintf(b, sizeof b, "%s is in an occupied voxel of the world, (%d, %d, %d)", at, k->x, k->y, k->z);
    throw StartError(b);
  }
  start = *k;
}

void WorldGrid::fill(VoxelKey a, VoxelKey b, bool occ) {
  const VoxelKey hi = max();
  for (std::int32_t z = std::max(a.z, min_.z); z <= std::min(b.z, hi.z); ++z)
    for (std::int32_t y = std::max(a.y, min_.y); y <= std::min(b.y, hi.y); ++y)
      for (std::int32_t x = std::max(a.x, min_.x); x <= std::min(b.x, hi.x); ++x) cells_[cell_index({x, y, z})] = occ ? 1 : 0;
}

void WorldGrid::fill_shell(std::int32_t wall) {
  const VoxelKey a = min_, b = max();
  fill(a, {b.x, b.y, a.z});
  fill({a.x, a.y, b.z}, b);
  fill(a, {a.x + wall - 1, b.y, b.z});
  fill({b.x - wall + 1, a.y, a.z}, b);
  fill(a, {b.x, a.y + wall - 1, b.z});
  fill({a.x, b.y - wall + 1, a.z}, b);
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
