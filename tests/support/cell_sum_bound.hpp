// GainBound's B(s) written out: over the map's 4^3 cells, the sum of
// min(voxels that count as unknown in the cell, V_psi(s) voxels in it),
// from the table's records one by one. `unknown(k)` says whether voxel k
// counts (the map's label, less whatever a variant of the bound leaves out).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>

#include "excov/runtime/lattice_state.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov::test {

inline int floor4(int v) { return v >= 0 ? v / 4 : -((-v + 3) / 4); }

template <class Unknown>
std::uint32_t cell_sum_bound(const Tables& t, LatticeState s, Unknown unknown) {
  const auto& f = t.yaw(s.yaw);
  std::map<std::array<int, 3>, std::uint32_t> in_cell;
  for (std::size_t i = 0; i < f.frustum->voxels.records.size(); ++i) {
    if (f.frustum->voxels.records[i].flags & format::kVoxelOccluder) continue;
    const VoxelKey k = s.position + rotated_offset(f.frustum->voxels.records[i], f.quarter_turns);
    ++in_cell[{floor4(k.x), floor4(k.y), floor4(k.z)}];
  }
  std::uint32_t sum = 0;
  for (const auto& [c, n] : in_cell) {
    std::uint32_t count = 0;
    for (int z = 0; z < 4; ++z)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) count += unknown(VoxelKey{4 * c[0] + x, 4 * c[1] + y, 4 * c[2] + z}) ? 1u : 0u;
    sum += std::min(count, n);
  }
  return sum;
}

}  // namespace excov::test
