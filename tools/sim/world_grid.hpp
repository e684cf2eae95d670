// The simulator's ground truth: a dense occupancy grid (occupied / free)
// over a box of voxel keys, with a start voxel. Voxel (x,y,z) of size s
// covers [x s, (x+1) s) like everywhere in excov. Outside the box is free
// space that no one can reach (worlds are closed by their walls).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "excov/runtime/voxel_key.hpp"

namespace excov::sim {

// The memory a run holds per truth cell (the grid, its clearance, the
// metric's reachability, the upper bound's bookkeeping): what the size
// check estimates a world's box at.
inline constexpr double kRunBytesPerCell = 4;
// The default limit on that estimate (excov-sim --max-memory).
inline constexpr double kDefaultMaxWorldBytes = 8.0 * 1024 * 1024 * 1024;

// Throws tools::LimitError when a box of nx x ny x nz cells of `voxel_m`
// would need more than `max_bytes` (kRunBytesPerCell a cell): the message
// names `what`, the box, the estimate and how to raise the limit.
void check_world_box(double nx, double ny, double nz, double voxel_m, double max_bytes, const std::string& what);

// A start that cannot be used: the message names the position and why (exit 4).
struct StartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class WorldGrid {
 public:
  WorldGrid() = default;
  // Throws tools::LimitError (check_world_box) for a box over `max_bytes`.
  WorldGrid(std::uint32_t voxel_size_um, VoxelKey min, std::int32_t nx, std::int32_t ny, std::int32_t nz,
            double max_bytes = kDefaultMaxWorldBytes);

  [[nodiscard]] std::uint32_t voxel_size_um() const { return voxel_um_; }
  [[nodiscard]] double voxel_size() const { return voxel_um_ / 1e6; }  // nearest double to the size
  [[nodiscard]] VoxelKey min() const { return min_; }
  [[nodiscard]] VoxelKey max() const { return {min_.x + nx_ - 1, min_.y + ny_ - 1, min_.z + nz_ - 1}; }
  [[nodiscard]] std::int32_t size_x() const { return nx_; }
  [[nodiscard]] std::int32_t size_y() const { return ny_; }
  [[nodiscard]] std::int32_t size_z() const { return nz_; }
  [[nodiscard]] bool inside(VoxelKey k) const {
    return k.x >= min_.x && k.y >= min_.y && k.z >= min_.z && k.x < min_.x + nx_ && k.y < min_.y + ny_ && k.z < min_.z + nz_;
  }
  [[nodiscard]] bool occupied(VoxelKey k) const { return inside(k) && cells_[cell_index(k)] != 0; }
  void set_occupied(VoxelKey k, bool occ = true) {
    if (inside(k)) cells_[cell_index(k)] = occ ? 1 : 0;
  }
  // Fills the inclusive key box (clipped to the grid).
  void fill(VoxelKey a, VoxelKey b, bool occ = true);
  // The closed box of a building: the bottom and top layers of voxels
  // (floor and ceiling) and outer walls `wall` voxels thick.
  void fill_shell(std::int32_t wall);
  [[nodiscard]] std::size_t occupied_count() const;

  VoxelKey start{};  // a free voxel the MAV starts in
  std::string name;

  // Dense index of a cell (x fastest), for per-cell arrays beside the grid.
  // Precondition: inside(k).
  [[nodiscard]] std::size_t cell_index(VoxelKey k) const {
    return (static_cast<std::size_t>(k.z - min_.z) * ny_ + (k.y - min_.y)) * nx_ + (k.x - min_.x);
  }
  [[nodiscard]] std::size_t cell_count() const { return static_cast<std::size_t>(nx_) * ny_ * nz_; }

  // Sets the start to the voxel holding `metres` (the --start option, in the
  // world frame), or throws StartError saying whether it lies outside the
  // world's box (and where that is) or in an occupied voxel.
  void set_start(const std::array<double, 3>& metres);

  // FNV-1a of the dimensions and cells: equal for equal worlds.
  [[nodiscard]] std::uint64_t fingerprint() const;

 private:
  std::uint32_t voxel_um_ = 0;
  VoxelKey min_{};
  std::int32_t nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint8_t> cells_;
};

}  // namespace excov::sim
