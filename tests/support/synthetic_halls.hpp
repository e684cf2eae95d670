// A synthetic truth for exploration loops on the tiny table: two halls and
// a door, and a scan with the table's own visibility. Shared by the planner
// tests (nbv, the gain cache).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_lattice.hpp"

namespace excov::test {

// The truth: two halls side by side (solid at |x| >= 11 or |y| >= 11, floor
// at z <= -3, ceiling at z >= 3), a wall at x = 0 with a door |y| <= 2, and a
// few seeded pillars. The flight volume stays clear of the walls.
inline const KeyBox kWorld{{-12, -12, -4}, {12, 12, 4}};
inline const KeyBox kVolume{{-9, -9, -1}, {9, 9, 1}};

struct Halls {
  std::set<std::pair<int, int>> pillars;
  explicit Halls(std::uint32_t seed) {
    std::mt19937 rng(seed);
    for (int i = 0; i < 6; ++i) {
      const int x = static_cast<int>(rng() % 15) - 7, y = static_cast<int>(rng() % 15) - 7;
      // Clear of the starts ((0, 0) and (-5, 0)), the body's reach around them, and the door.
      if (std::abs(x) + std::abs(y) > 4 && std::abs(x + 5) + std::abs(y) > 3 && std::abs(x) > 1) pillars.insert({x, y});
    }
  }
  [[nodiscard]] bool solid(VoxelKey k) const {
    if (std::max(std::abs(k.x), std::abs(k.y)) >= 11 || k.z <= -3 || k.z >= 3) return true;
    if (k.x == 0 && std::abs(k.y) > 2) return true;
    return pillars.count({k.x, k.y}) > 0;
  }
  [[nodiscard]] Label label(VoxelKey k) const { return solid(k) ? Label::kOccupied : Label::kFree; }
};

// A scan of the truth: Alg. 1's visibility with the table's exact
// occlusion lists (voxels in table order, nearest first; a solid one hides
// its list), every visible voxel of the frustum taking its true label.
// Truth: Halls, or anything with solid(VoxelKey) and label(VoxelKey).
template <class Truth>
void scan(VoxelMap& m, const Truth& h, LatticeState s, std::vector<std::uint8_t>& hidden) {
  const auto& y = tiny_lattice().tables.yaw(s.yaw);
  const auto& records = y.frustum->voxels.records;
  hidden.assign(records.size(), 0);
  for (std::size_t v = 0; v < records.size(); ++v) {
    if (hidden[v]) continue;
    const VoxelKey k = s.position + excov::rotated_offset(records[v], y.quarter_turns);
    m.set_label(k, h.label(k));
    if (h.solid(k))
      for (const auto u : y.frustum->occluded_by(v)) hidden[u] = 1;
  }
}

}  // namespace excov::test
