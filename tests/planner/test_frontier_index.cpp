// FrontierIndex (frontier_index.hpp) against near_frontier, the direct test
// it replaces: the same answer for every query, over random maps changed
// between rounds of queries (single voxels passed to invalidate() as
// one-voxel boxes, and the map's own block-sized change list), positions
// inside and outside the flight volume, on both sides of key 0 and on block
// borders, and every reach from 0 to 7. A block that kept a count across a
// change one voxel outside it (a missed neighbour) or counted a voxel
// outside the volume would answer differently.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "excov/planner/frontier_index.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/sweep.hpp"

using excov::KeyBox;
using excov::Label;
using excov::VoxelKey;

TEST(FrontierIndex, NearIsTheDirectTestAcrossMapChanges) {
  const KeyBox area{{-40, -24, -10}, {24, 40, 9}};
  std::size_t checked = 0, near = 0, kept = 0, dropped = 0;
  for (const std::uint32_t seed : excov::test::sweep_seeds(4)) {
    std::mt19937 rng(seed);
    // Frontier voxels sparse (even seeds: almost all known) and dense.
    const bool sparse = seed % 2 == 0;
    const unsigned unknown_pct = sparse ? 1 : 5 + 20 * (seed % 4);
    excov::VoxelMap m(100000);
    auto random_label = [&] {
      const unsigned r = rng() % 100;
      return r < unknown_pct ? Label::kUnknown : r < unknown_pct + 10 ? Label::kOccupied : Label::kFree;
    };
    for (int z = area.min.z; z <= area.max.z; ++z)
      for (int y = area.min.y; y <= area.max.y; ++y)
        for (int x = area.min.x; x <= area.max.x; ++x)
          if (sparse || rng() % 4 != 0) m.set_label({x, y, z}, random_label());  // else a quarter left unknown
    (void)m.take_label_changes();
    // A volume that cuts through blocks, inside the mapped area.
    const KeyBox volume{{-33, -17, -5}, {19, 29, 6}};
    excov::FrontierIndex index;
    std::vector<std::uint8_t> cells;
    auto coord = [&](const KeyBox& b, int a) {
      const int lo = a == 0 ? b.min.x : a == 1 ? b.min.y : b.min.z, hi = a == 0 ? b.max.x : a == 1 ? b.max.y : b.max.z;
      return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1));
    };
    // The same positions every round, so most answers come from kept blocks.
    std::vector<VoxelKey> pool;
    for (int i = 0; i < 400; ++i) pool.push_back({coord(area, 0), coord(area, 1), coord(area, 2)});
    for (int b = -2; b <= 2; ++b) pool.push_back({16 * b - 1, 16 * b, 16 * b + 15});  // on block borders
    for (int round = 0; round < 16; ++round) {
      for (const VoxelKey p : pool)
        for (std::int32_t reach = 0; reach <= 7; ++reach) {
          const bool want = excov::near_frontier(m, p, reach, volume, cells);
          ASSERT_EQ(index.near(m, p, reach, volume), want)
              << "seed " << seed << ", round " << round << ", p " << p.x << " " << p.y << " " << p.z << ", reach " << reach;
          ++checked;
          near += want;
        }
      // Then changes, as scans would make.
      const std::size_t before = index.blocks();
      // Few, so that most blocks keep their counts, and half of them on a
      // block's face, where a neighbour block's count reads them too.
      std::vector<VoxelKey> changed;
      for (int k = 0; k < 12; ++k) {
        VoxelKey v{coord(area, 0), coord(area, 1), coord(area, 2)};
        if (k % 2 == 0) {
          int* c = k % 3 == 0 ? &v.x : k % 3 == 1 ? &v.y : &v.z;
          *c = (*c & ~15) + (rng() % 2 ? 15 : 0);
        }
        if (!area.contains(v)) continue;
        m.set_label(v, random_label());
        changed.push_back(v);
        // And ask there and beside it (across the face, for a border voxel).
        for (const VoxelKey d : {VoxelKey{0, 0, 0}, VoxelKey{-1, 0, 0}, VoxelKey{1, 0, 0}, VoxelKey{0, -1, 0}, VoxelKey{0, 1, 0},
                                 VoxelKey{0, 0, -1}, VoxelKey{0, 0, 1}})
          pool.push_back(v + d);
      }
      if (round % 2 == 0) {
        for (const VoxelKey v : changed) index.invalidate(KeyBox{v, v});
        (void)m.take_label_changes();
      } else {
        index.invalidate(m.take_label_changes().changed);
      }
      kept += index.blocks();
      dropped += before - index.blocks();
    }
  }
  std::printf("%zu queries, %zu near a frontier voxel; over the rounds %zu blocks kept, %zu dropped\n", checked, near, kept, dropped);
  EXPECT_GT(near, checked / 10) << "both answers occur";
  EXPECT_LT(near, checked - checked / 10);
  EXPECT_GT(kept, 0u);
  EXPECT_GT(dropped, 0u);
}

TEST(FrontierIndex, AnotherVolumeStartsAfresh) {
  // One unknown voxel beside a free one: a frontier voxel only when the
  // volume holds both.
  excov::VoxelMap m(100000);
  m.set_label({0, 0, 0}, Label::kFree);
  m.set_label({-1, 0, 0}, Label::kOccupied);
  for (int y = -1; y <= 1; ++y)
    for (int z = -1; z <= 1; ++z)
      if (y != 0 || z != 0) m.set_label({0, y, z}, Label::kOccupied);
  // (1, 0, 0) stays unknown.
  excov::FrontierIndex index;
  const KeyBox wide{{-5, -5, -5}, {5, 5, 5}}, tight{{-5, -5, -5}, {0, 5, 5}};
  EXPECT_TRUE(index.near(m, {3, 0, 0}, 3, wide));
  EXPECT_FALSE(index.near(m, {3, 0, 0}, 2, wide));  // Chebyshev 3 away
  EXPECT_FALSE(index.near(m, {3, 0, 0}, 3, tight));  // the unknown neighbour is outside
  EXPECT_TRUE(index.near(m, {3, 0, 0}, 3, wide));
  EXPECT_FALSE(index.near(m, {-3, 0, 0}, 3, {{-5, -5, -5}, {-1, 5, 5}}));  // the free voxel is outside
}
