// VoxelMap's change lists (take_label_changes), what every planner cache is
// invalidated by: the blocks whose labels changed, and the 4^3 cells where
// voxels left free or became free, against the labels before and after.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "excov/runtime/voxel_map.hpp"

using excov::KeyBox;
using excov::VoxelKey;

// The 4^3 cells VoxelMap lists as left free and as freed, against the
// labels before and after random changes (set and integrated, across
// blocks), cell by cell: a cell is listed exactly when one of its voxels
// went from free to something else (left free) or from something else to
// free (freed), each cell once.
TEST(VoxelMap, ListsTheCellsWhereVoxelsLeftOrBecameFree) {
  excov::VoxelMap m(100000);
  std::mt19937 rng(23);
  const KeyBox area{{-20, -12, -6}, {19, 11, 9}};
  const auto coord = [&](int axis) {
    const int lo = axis == 0 ? area.min.x : axis == 1 ? area.min.y : area.min.z;
    const int hi = axis == 0 ? area.max.x : axis == 1 ? area.max.y : area.max.z;
    return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1));
  };
  const auto cell_of = [](VoxelKey k) { return VoxelKey{k.x >> 2, k.y >> 2, k.z >> 2}; };
  // The cells of a list of boxes, each box whole cells; a cell twice counts twice.
  const auto cells_of = [&](const std::vector<KeyBox>& boxes) {
    std::vector<VoxelKey> out;
    for (const KeyBox& b : boxes) {
      EXPECT_TRUE((b.min.x & 3) == 0 && (b.min.y & 3) == 0 && (b.min.z & 3) == 0 && (b.max.x & 3) == 3 && (b.max.y & 3) == 3 &&
                  (b.max.z & 3) == 3);
      for (int z = b.min.z >> 2; z <= b.max.z >> 2; ++z)
        for (int y = b.min.y >> 2; y <= b.max.y >> 2; ++y)
          for (int x = b.min.x >> 2; x <= b.max.x >> 2; ++x) out.push_back({x, y, z});
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  std::size_t left_cells = 0, freed_cells = 0;
  for (int round = 0; round < 30; ++round) {
    // Each change's label before and after it: a voxel changed back and
    // forth within a round did leave free (and become free) on the way.
    std::vector<VoxelKey> left, freed;
    for (int k = 0; k < 40 + round * 10; ++k) {
      const VoxelKey v{coord(0), coord(1), coord(2)};
      const excov::Label was = m.label(v);
      if (rng() % 2) m.set_label(v, static_cast<excov::Label>(rng() % 3));
      else m.integrate(v, static_cast<std::int16_t>(static_cast<int>(rng() % 1200) - 600));
      const excov::Label now = m.label(v);
      if (was == excov::Label::kFree && now != excov::Label::kFree) left.push_back(cell_of(v));
      if (was != excov::Label::kFree && now == excov::Label::kFree) freed.push_back(cell_of(v));
    }
    for (auto* v : {&left, &freed}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    const excov::LabelChanges c = m.take_label_changes();
    EXPECT_EQ(cells_of(c.left_free), left) << "round " << round;
    EXPECT_EQ(cells_of(c.freed), freed) << "round " << round;
    left_cells += left.size();
    freed_cells += freed.size();
    const auto got_left = cells_of(c.left_free);
    // Every cell listed lies within a changed block.
    for (const VoxelKey& cell : got_left) {
      const VoxelKey k{cell.x * 4, cell.y * 4, cell.z * 4};
      EXPECT_TRUE(std::any_of(c.changed.begin(), c.changed.end(), [&](const KeyBox& b) { return b.contains(k); }));
    }
  }
  EXPECT_GT(left_cells, 100u);
  EXPECT_GT(freed_cells, 100u);
}

TEST(VoxelMap, ListsEachBlockWhoseLabelsChangedOnce) {
  excov::VoxelMap m(100000);
  EXPECT_TRUE(m.take_label_changes().changed.empty());
  m.set_label({1, 2, 3}, excov::Label::kFree);      // block (0, 0, 0)
  m.set_label({15, 0, 0}, excov::Label::kOccupied);  // the same block
  m.integrate({-1, 0, 0}, -100);                     // block (-1, 0, 0): unknown -> free
  m.mark_faces_observed({40, 0, 0}, 1);              // faces are no labels
  auto c = m.take_label_changes();
  ASSERT_EQ(c.changed.size(), 2u);
  const KeyBox b0{{0, 0, 0}, {15, 15, 15}}, b1{{-16, 0, 0}, {-1, 15, 15}};
  EXPECT_EQ(c.changed[0].min, b0.min);
  EXPECT_EQ(c.changed[0].max, b0.max);
  EXPECT_EQ(c.changed[1].min, b1.min);
  EXPECT_EQ(c.changed[1].max, b1.max);
  EXPECT_TRUE(c.left_free.empty()) << "no voxel was free before";
  // Freed is listed per 4^3 cell: the cells of (1, 2, 3) and (-1, 0, 0), not
  // that of (15, 0, 0) (unknown -> occupied).
  ASSERT_EQ(c.freed.size(), 2u);
  EXPECT_EQ(c.freed[0].min, (VoxelKey{0, 0, 0}));
  EXPECT_EQ(c.freed[0].max, (VoxelKey{3, 3, 3}));
  EXPECT_EQ(c.freed[1].min, (VoxelKey{-4, 0, 0}));
  EXPECT_EQ(c.freed[1].max, (VoxelKey{-1, 3, 3}));
  EXPECT_TRUE(m.take_label_changes().changed.empty()) << "taken once";
  m.set_label({1, 2, 3}, excov::Label::kFree);  // no change of label
  m.integrate({-1, 0, 0}, -100);               // free stays free
  EXPECT_TRUE(m.take_label_changes().changed.empty());
  m.integrate({-1, 0, 0}, 2000);  // free -> occupied
  m.set_label({15, 0, 0}, excov::Label::kFree);  // occupied -> free: changed, nothing left free
  c = m.take_label_changes();
  ASSERT_EQ(c.changed.size(), 2u);
  EXPECT_EQ(c.changed[0].min, b1.min);
  EXPECT_EQ(c.changed[1].min, b0.min);
  // Left free and freed are listed per 4^3 cell: that of (-1, 0, 0) in b1,
  // that of (15, 0, 0) in b0.
  const KeyBox cell15{{12, 0, 0}, {15, 3, 3}}, cell_1{{-4, 0, 0}, {-1, 3, 3}};
  ASSERT_EQ(c.left_free.size(), 1u);
  EXPECT_EQ(c.left_free[0], cell_1);
  // Opened lists the voxels.
  EXPECT_EQ(c.opened, (std::vector<VoxelKey>{{15, 0, 0}})) << "only the occupied voxel set free opens";
  ASSERT_EQ(c.freed.size(), 1u) << "and only it became free";
  EXPECT_EQ(c.freed[0].min, cell15.min);
  EXPECT_EQ(c.freed[0].max, cell15.max);
  m.set_label({15, 0, 0}, excov::Label::kUnknown);  // free -> unknown leaves free too, and opens
  c = m.take_label_changes();
  ASSERT_EQ(c.left_free.size(), 1u);
  EXPECT_EQ(c.left_free[0], cell15);
  EXPECT_EQ(c.opened, (std::vector<VoxelKey>{{15, 0, 0}}));
  EXPECT_TRUE(m.take_label_changes().left_free.empty()) << "taken once";
  m.integrate({-1, 0, 0}, -4000);  // occupied -> free by integration opens too
  c = m.take_label_changes();
  EXPECT_EQ(c.opened, (std::vector<VoxelKey>{{-1, 0, 0}}));
  EXPECT_TRUE(m.take_label_changes().opened.empty()) << "taken once";
  // Several voxels, one of them opened twice: each once, in key order.
  const std::vector<VoxelKey> opened{{0, 0, 0}, {5, 1, 2}, {6, 3, 3}, {13, 2, 1}, {9, 9, 9}, {2, 14, 15}};
  for (const VoxelKey& k : opened) m.set_label(k, excov::Label::kOccupied);
  EXPECT_TRUE(m.take_label_changes().opened.empty()) << "unknown or free to occupied opens nothing";
  for (const VoxelKey& k : opened) m.set_label(k, excov::Label::kUnknown);
  m.set_label({5, 1, 2}, excov::Label::kOccupied);
  m.set_label({5, 1, 2}, excov::Label::kUnknown);
  c = m.take_label_changes();
  std::vector<VoxelKey> sorted = opened;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(c.opened, sorted);
  EXPECT_TRUE(c.freed.empty()) << "occupied -> unknown frees nothing";
  // Several cells of one block: a run along x is one box, other rows and
  // gaps make their own; every voxel set free is inside one of them.
  const std::vector<KeyBox> want{{{0, 0, 0}, {7, 3, 3}},       // cells x 0 and 1: one run
                                 {{12, 0, 0}, {15, 3, 3}},     // x cell 3 of the same row, after a gap
                                 {{8, 8, 8}, {11, 11, 11}},    // another row
                                 {{0, 12, 12}, {3, 15, 15}}};  // and another
  for (const VoxelKey& k : opened) m.set_label(k, excov::Label::kFree);
  c = m.take_label_changes();
  ASSERT_EQ(c.freed.size(), 4u);
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(c.freed[i].min, want[i].min) << i;
    EXPECT_EQ(c.freed[i].max, want[i].max) << i;
  }
  for (const VoxelKey& k : opened)
    EXPECT_TRUE(std::any_of(c.freed.begin(), c.freed.end(), [&](const KeyBox& b) { return b.contains(k); }));
  EXPECT_EQ(c.opened.size(), 0u) << "unknown -> free opens nothing";
}

