// Where in its box a yaw's frustum has voxels, coarsely. I(s) reads the
// labels of the frustum's own voxels only (V_psi and its occluders), and a
// frustum fills about a third of its bounding box, so a cache of I(s) that
// drops an entry whenever a changed region meets the box drops too much.
// Each yaw's dense box is cut into kCell^3 cells, each marked when it holds
// a frustum voxel, with a summed-volume table over the marks: whether the
// frustum at a state may hold a voxel of a key box costs eight lookups.
//
// The answer is exact at the cell level and conservative at the voxel
// level: true exactly when some marked cell meets the box, so never false
// when a frustum voxel lies in the box. `reads` is the exact voxel test (a
// bit per voxel of the dense box). Standard library only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class FrustumFootprints {
 public:
  static constexpr std::int32_t kCell = 4;

  explicit FrustumFootprints(const Tables& t) {
    yaws_.reserve(t.yaw_count());
    for (std::size_t k = 0; k < t.yaw_count(); ++k) {
      const YawFrame& f = t.yaw(YawBin(static_cast<std::uint16_t>(k)));
      Yaw y;
      y.origin = f.box.min;
      y.size = {f.size_x, f.size_y, f.size_z};
      y.cells = {(f.size_x + kCell - 1) / kCell, (f.size_y + kCell - 1) / kCell, (f.size_z + kCell - 1) / kCell};
      const std::size_t sx = static_cast<std::size_t>(y.cells.x) + 1, sy = static_cast<std::size_t>(y.cells.y) + 1;
      y.sum.assign(sx * sy * (static_cast<std::size_t>(y.cells.z) + 1), 0);
      // Marks first, at the summed table's (x+1, y+1, z+1): then the sums in place.
      y.bits.assign((static_cast<std::size_t>(f.size_x) * f.size_y * f.size_z + 63) / 64, 0);
      for (const std::uint32_t i : f.dense_index) {
        y.bits[i / 64] |= std::uint64_t{1} << (i % 64);
        const std::int32_t x = static_cast<std::int32_t>(i % static_cast<std::uint32_t>(f.size_x));
        const std::int32_t r = static_cast<std::int32_t>(i / static_cast<std::uint32_t>(f.size_x));
        const std::int32_t yy = r % f.size_y, z = r / f.size_y;
        y.sum[at(sx, sy, x / kCell + 1, yy / kCell + 1, z / kCell + 1)] = 1;
      }
      for (std::size_t z = 1; z <= static_cast<std::size_t>(y.cells.z); ++z)
        for (std::size_t yy = 1; yy < sy; ++yy)
          for (std::size_t x = 1; x < sx; ++x)
            y.sum[at(sx, sy, x, yy, z)] += y.sum[at(sx, sy, x - 1, yy, z)] + y.sum[at(sx, sy, x, yy - 1, z)] +
                                           y.sum[at(sx, sy, x, yy, z - 1)] - y.sum[at(sx, sy, x - 1, yy - 1, z)] -
                                           y.sum[at(sx, sy, x - 1, yy, z - 1)] - y.sum[at(sx, sy, x, yy - 1, z - 1)] +
                                           y.sum[at(sx, sy, x - 1, yy - 1, z - 1)];
      yaws_.push_back(std::move(y));
    }
  }

  // Whether a kCell^3 cell of s's frustum box that holds a frustum voxel
  // meets `r` (world keys). Precondition: s.yaw is a yaw of the tables.
  [[nodiscard]] bool may_meet(LatticeState s, const KeyBox& r) const {
    const Yaw& y = yaws_[s.yaw.value()];
    const VoxelKey o = s.position + y.origin;
    // r in the dense box's coordinates, clipped to it.
    const std::int64_t lo[3] = {std::int64_t{r.min.x} - o.x, std::int64_t{r.min.y} - o.y, std::int64_t{r.min.z} - o.z};
    const std::int64_t hi[3] = {std::int64_t{r.max.x} - o.x, std::int64_t{r.max.y} - o.y, std::int64_t{r.max.z} - o.z};
    const std::int64_t size[3] = {y.size.x, y.size.y, y.size.z};
    std::size_t c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
      const std::int64_t l = std::max<std::int64_t>(lo[a], 0), h = std::min<std::int64_t>(hi[a], size[a] - 1);
      if (l > h) return false;
      c0[a] = static_cast<std::size_t>(l / kCell);
      c1[a] = static_cast<std::size_t>(h / kCell) + 1;
    }
    const std::size_t sx = static_cast<std::size_t>(y.cells.x) + 1, sy = static_cast<std::size_t>(y.cells.y) + 1;
    const auto S = [&](std::size_t x, std::size_t yy, std::size_t z) { return y.sum[at(sx, sy, x, yy, z)]; };
    const std::uint32_t n = S(c1[0], c1[1], c1[2]) - S(c0[0], c1[1], c1[2]) - S(c1[0], c0[1], c1[2]) - S(c1[0], c1[1], c0[2]) +
                            S(c0[0], c0[1], c1[2]) + S(c0[0], c1[1], c0[2]) + S(c1[0], c0[1], c0[2]) - S(c0[0], c0[1], c0[2]);
    return n != 0;
  }

  // Whether v (a world key) is one of s's frustum voxels (V_psi or an
  // occluder: the voxels whose labels I(s) reads).
  [[nodiscard]] bool reads(LatticeState s, VoxelKey v) const {
    const Yaw& y = yaws_[s.yaw.value()];
    const VoxelKey d = v - (s.position + y.origin);
    if (d.x < 0 || d.y < 0 || d.z < 0 || d.x >= y.size.x || d.y >= y.size.y || d.z >= y.size.z) return false;
    const std::size_t i = (static_cast<std::size_t>(d.z) * static_cast<std::size_t>(y.size.y) + static_cast<std::size_t>(d.y)) *
                              static_cast<std::size_t>(y.size.x) +
                          static_cast<std::size_t>(d.x);
    return (y.bits[i / 64] >> (i % 64) & 1u) != 0;
  }

  [[nodiscard]] std::size_t bytes() const {
    std::size_t n = yaws_.capacity() * sizeof(Yaw);
    for (const auto& y : yaws_) n += y.sum.capacity() * sizeof(std::uint32_t) + y.bits.capacity() * sizeof(std::uint64_t);
    return n;
  }

 private:
  struct Yaw {
    VoxelKey origin;  // the dense box's lowest corner, relative to the state
    VoxelKey size;    // the dense box, voxels per axis
    VoxelKey cells;   // kCell^3 cells per axis (the last ones cut short)
    // Summed marks, (cells + 1) per axis, x fastest: sum(x, y, z) counts the
    // marked cells below (x, y, z) on every axis.
    std::vector<std::uint32_t> sum;
    std::vector<std::uint64_t> bits;  // per voxel of the dense box (x fastest): a frustum voxel
  };
  static std::size_t at(std::size_t sx, std::size_t sy, std::size_t x, std::size_t y, std::size_t z) {
    return (z * sy + y) * sx + x;
  }
  std::vector<Yaw> yaws_;
};

}  // namespace excov
