// Clearance of a ground-truth grid: per cell, the radius r of the largest
// cube of (2r+1)^3 cells centred on it that holds no occupied cell (-1 for
// an occupied cell; cells outside the grid count as free). A ray inside such
// a cube cannot hit anything before it leaves the cube, so the depth camera
// jumps over it in one step instead of cell by cell (trace_depth_voxels).
// It keeps a pointer to the grid: the grid must outlive it and not move.
#pragma once

#include <cstdint>
#include <vector>

#include "world_grid.hpp"

namespace excov::sim {

class Clearance {
 public:
  static constexpr int kMax = 126;  // radii are capped here (enough: the camera's range is ~40 voxels)

  // Exact chessboard distance transform of the grid's occupied cells (two
  // raster passes over the 26-neighbourhood), O(cells). The grid must not
  // change while this is in use.
  explicit Clearance(const WorldGrid& w);

  [[nodiscard]] const WorldGrid& grid() const { return *grid_; }
  // Precondition: grid().inside(k).
  [[nodiscard]] int radius(VoxelKey k) const { return radius_at(grid_->cell_index(k)); }
  [[nodiscard]] int radius_at(std::size_t cell) const { return static_cast<int>(dist_[cell]) - 1; }
  // By WorldGrid::cell_index: radius + 1, so 0 exactly on the occupied cells
  // (a traversal reads one array for both questions).
  [[nodiscard]] const std::uint8_t* radii_plus_one() const { return dist_.data(); }

 private:
  const WorldGrid* grid_;
  std::vector<std::uint8_t> dist_;  // chessboard distance to the nearest occupied cell, capped at kMax + 1
};

}  // namespace excov::sim
