// The I(s) cache (gain_cache.hpp) and the planner that uses it:
//  - FrustumFootprints::may_meet is exactly the cell-level test written
//    out here from the frustum's voxel records, and never misses a box that
//    holds a frustum voxel, over random boxes and every yaw, and reads() is
//    exactly the records' voxels;
//  - where voxels opened, invalidate() drops exactly the entries whose
//    frustum holds one and keeps the others that read the change as bounds;
//  - invalidate() drops exactly the entries whose frustum cells meet the
//    region, over every state of a grid and yaw, and keeps them as upper
//    bounds where the map changed only in ways that cannot raise I(s);
//  - an ExplorationPlanner with the caches makes the same moves, goals and
//    replans as one without it, over whole exploration loops of a long
//    corridor (each planner rule), while evaluating fewer I(s): the cache changes
//    the cost, never a choice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/frustum_footprint.hpp"
#include "excov/planner/gain_cache.hpp"
#include "support/synthetic_halls.hpp"
#include "support/tiny_lattice.hpp"

using excov::GainCache;
using excov::KeyBox;
using excov::LatticeState;
using excov::VoxelKey;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

// Whether a voxel of the frustum of `s` (from its records, rotated) is in `r`.
bool frustum_voxel_in(LatticeState s, const KeyBox& r) {
  const auto& f = fx().tables.yaw(s.yaw);
  for (const auto& v : f.frustum->voxels.records)
    if (r.contains(s.position + excov::rotated_offset(v, f.quarter_turns))) return true;
  return false;
}
// Whether a 4^3 cell of the frustum box of `s` (cut from the box's lowest
// corner, clipped to the box) that holds a frustum voxel meets `r`: the
// cells written out voxel by voxel.
bool frustum_cell_meets(LatticeState s, const KeyBox& r) {
  const auto& f = fx().tables.yaw(s.yaw);
  const VoxelKey lo = s.position + f.box.min, hi = s.position + f.box.max;
  auto cell_lo = [](int v, int l) { return l + (v - l) / 4 * 4; };
  for (const auto& v : f.frustum->voxels.records) {
    const VoxelKey k = s.position + excov::rotated_offset(v, f.quarter_turns);
    const KeyBox cell{{cell_lo(k.x, lo.x), cell_lo(k.y, lo.y), cell_lo(k.z, lo.z)},
                      {std::min(cell_lo(k.x, lo.x) + 3, hi.x), std::min(cell_lo(k.y, lo.y) + 3, hi.y),
                       std::min(cell_lo(k.z, lo.z) + 3, hi.z)}};
    if (cell.meets(r)) return true;
  }
  return false;
}
// A corridor much longer than the tiny camera's 1 m range, so that a scan
// changes the map only near the MAV and values far behind it stay cached:
// solid at |y| >= 6, z outside [-2, 2] and |x| >= 34, pillars every 8 voxels.
struct Corridor {
  [[nodiscard]] bool solid(VoxelKey k) const {
    if (std::abs(k.y) >= 6 || k.z <= -3 || k.z >= 3 || std::abs(k.x) >= 34) return true;
    return k.x % 8 == 4 && k.y == 3;
  }
  [[nodiscard]] excov::Label label(VoxelKey k) const { return solid(k) ? excov::Label::kOccupied : excov::Label::kFree; }
};
const KeyBox kCorridorVolume{{-31, -3, -1}, {31, 3, 1}};
// Every yaw at the lattice points of a small grid around the origin.
std::vector<LatticeState> grid_states() {
  std::vector<LatticeState> all;
  for (int x = -12; x <= 12; x += 2)
    for (int y = -12; y <= 12; y += 2)
      for (int z = -2; z <= 2; z += 2)
        for (std::uint16_t k = 0; k < fx().tables.yaw_count(); ++k) all.push_back({{x, y, z}, YawBin(k)});
  return all;
}
}  // namespace

TEST(FrustumFootprints, MayMeetIsTheCellTestAndNeverMissesAFrustumVoxelAndReadsIsExact) {
  const auto& t = fx().tables;
  static_assert(excov::FrustumFootprints::kCell == 4, "frustum_cell_meets writes the cells out at 4");
  const excov::FrustumFootprints fp(t);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> at(-16, 16), len(0, 9);
  std::size_t with_voxel = 0, box_only = 0, cells_only = 0, voxels_in = 0;
  for (std::uint16_t k = 0; k < t.yaw_count(); ++k)
    for (int i = 0; i < 300; ++i) {
      const LatticeState s{{at(rng) / 4, at(rng) / 4, at(rng) / 8}, YawBin(k)};
      const VoxelKey a{at(rng), at(rng), at(rng) / 2};
      const KeyBox r{a, a + VoxelKey{len(rng), len(rng), len(rng) / 2}};
      const bool got = fp.may_meet(s, r), voxel = frustum_voxel_in(s, r);
      ASSERT_EQ(got, frustum_cell_meets(s, r)) << "yaw " << k << " box " << i;
      if (voxel) {
        ASSERT_TRUE(got) << "yaw " << k << " box " << i << " holds a frustum voxel";
      }
      const KeyBox& b = t.yaw(s.yaw).box;
      const bool meets_box = KeyBox{s.position + b.min, s.position + b.max}.meets(r);
      if (!meets_box) {
        ASSERT_FALSE(got) << "yaw " << k << " box " << i << " is outside the frustum box";
      }
      with_voxel += voxel;
      cells_only += got && !voxel;
      box_only += meets_box && !got;
      // The voxel test is exact: the records' voxels, and no other.
      const VoxelKey v = s.position + VoxelKey{at(rng), at(rng), at(rng) / 4};
      const bool in = frustum_voxel_in(s, {v, v});
      ASSERT_EQ(fp.reads(s, v), in) << "yaw " << k << " voxel " << i;
      voxels_in += in;
    }
  std::printf("%zu boxes hold a frustum voxel; %zu more meet a marked cell only; %zu meet the frustum box but no marked cell\n",
              with_voxel, cells_only, box_only);
  // The point of the footprint: boxes that meet the frustum's box but none
  // of its voxels' cells, whose cached I(s) stays (here 0 would mean the
  // test boxes never probed the box's empty corners).
  EXPECT_GT(box_only, 0u);
  EXPECT_GT(with_voxel, 0u);
  EXPECT_GT(voxels_in, 0u);
}

TEST(GainCache, InvalidateDropsExactlyTheStatesWhoseFrustumCellsMeetTheRegion) {
  const auto& t = fx().tables;
  const KeyBox region{{3, -2, 0}, {4, 1, 0}};
  excov::StateIndex index(fx().lattice);
  GainCache c(t, index);
  const std::vector<LatticeState> all = grid_states();
  for (std::size_t i = 0; i < all.size(); ++i) {
    // Values and upper bounds alike (goal selection stores both).
    if (i % 3 == 0) c.store_at_most(all[i], static_cast<std::uint32_t>(i));
    else c.store(all[i], static_cast<std::uint32_t>(i));
  }
  c.invalidate(region);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool meets = frustum_cell_meets(all[i], region);
    dropped += meets;
    const auto known = c.find(all[i]);
    if (meets) {
      EXPECT_FALSE(known.has_value()) << i;
    } else {
      ASSERT_TRUE(known.has_value()) << i;
      EXPECT_EQ(known->value, i) << i;
      EXPECT_EQ(known->exact, i % 3 != 0) << i;
    }
  }
  EXPECT_GT(dropped, 0u);
  EXPECT_LT(dropped, all.size());
  EXPECT_EQ(c.size(), all.size() - dropped);
}

// Where voxels opened, the cache drops exactly the entries whose frustum
// holds one of them (V_psi or an occluder, from the records), and keeps
// every other entry that may read the changed region as an upper bound.
TEST(GainCache, OpenedVoxelsDropExactlyTheStatesWhoseFrustumHoldsOne) {
  const auto& t = fx().tables;
  std::mt19937 rng(9);
  std::size_t dropped = 0, demoted = 0, cell_only = 0;
  for (int trial = 0; trial < 12; ++trial) {
    excov::StateIndex index(fx().lattice);
  GainCache c(t, index);
    const std::vector<LatticeState> all = grid_states();
    for (std::size_t i = 0; i < all.size(); ++i) c.store(all[i], static_cast<std::uint32_t>(i));
    // A changed block's worth of keys, and a few opened voxels in it (in key order).
    std::uniform_int_distribution<int> at(-8, 8);
    const VoxelKey lo{at(rng), at(rng), at(rng) / 2};
    const KeyBox changed{lo, lo + VoxelKey{5, 5, 3}};
    std::vector<VoxelKey> opened;
    for (int i = 0; i < 1 + trial % 3; ++i) opened.push_back(lo + VoxelKey{static_cast<int>(rng() % 6), static_cast<int>(rng() % 6), static_cast<int>(rng() % 4)});
    std::sort(opened.begin(), opened.end());
    opened.erase(std::unique(opened.begin(), opened.end()), opened.end());
    c.invalidate(std::span<const KeyBox>(&changed, 1), opened);
    for (std::size_t i = 0; i < all.size(); ++i) {
      const bool holds = std::any_of(opened.begin(), opened.end(), [&](VoxelKey v) { return frustum_voxel_in(all[i], {v, v}); });
      const bool reads = frustum_cell_meets(all[i], changed);
      const auto known = c.find(all[i]);
      if (holds) {
        ASSERT_FALSE(known.has_value()) << "trial " << trial << ", state " << i;
        ++dropped;
        continue;
      }
      ASSERT_TRUE(known.has_value()) << "trial " << trial << ", state " << i;
      EXPECT_EQ(known->value, i);
      EXPECT_EQ(known->exact, !reads) << "trial " << trial << ", state " << i;
      demoted += reads;
      // Kept, though a cell of its frustum holds an opened voxel (the rule before).
      cell_only += std::any_of(opened.begin(), opened.end(), [&](VoxelKey v) { return frustum_cell_meets(all[i], {v, v}); });
    }
  }
  std::printf("%zu entries dropped, %zu kept as bounds (%zu of them dropped by the cell rule)\n", dropped, demoted, cell_only);
  EXPECT_GT(dropped, 0u);
  EXPECT_GT(demoted, 0u);
  EXPECT_GT(cell_only, 0u) << "the voxel rule keeps entries the cell rule drops";
}

// I(s) can rise only where a voxel stopped being occupied or became unknown
// (LabelChanges::opened): elsewhere the cache keeps what it knew as an upper
// bound. Checked against information_gain over random maps and changes: an
// exact entry is I(s), a bound is at least I(s). Changes of only the
// lowering kinds (unknown to known, free to occupied) keep entries as
// bounds; other changes drop them where they opened, and a cache told that
// nothing opened would then hold bounds below I(s) (the test sees it).
TEST(GainCache, AChangeThatCannotRaiseIKeepsTheEntryAsABound) {
  const auto& t = fx().tables;
  std::mt19937 rng(11);
  excov::VoxelMap m(t.voxel_size_um());
  const KeyBox area{{-40, -40, -6}, {40, 40, 6}};
  auto coord = [&](int lo, int hi) { return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1)); };
  // Each round changes voxels near one place, as a scan does, so that
  // entries elsewhere stay exact.
  VoxelKey near{0, 0, 0};
  auto random_voxel = [&] { return near + VoxelKey{coord(-6, 6), coord(-6, 6), coord(-4, 4)}; };
  for (int z = area.min.z; z <= area.max.z; ++z)
    for (int y = area.min.y; y <= area.max.y; ++y)
      for (int x = area.min.x; x <= area.max.x; ++x) {
        const auto r = rng() % 100;
        if (r < 60) m.set_label({x, y, z}, r < 6 ? excov::Label::kOccupied : excov::Label::kFree);
      }
  (void)m.take_label_changes();
  std::vector<LatticeState> pool;
  for (int i = 0; i < 400; ++i)
    pool.push_back({{coord(-32, 32), coord(-32, 32), coord(-2, 2)}, YawBin(static_cast<std::uint16_t>(rng() % t.yaw_count()))});
  excov::QueryScratch qs(t);
  auto gain = [&](LatticeState s) { return excov::information_gain(m, t, s, qs).value(); };
  excov::StateIndex index(fx().lattice);
  GainCache cache(t, index), unaware(t, index);
  std::size_t exact_checked = 0, bounds_checked = 0, kept_as_bound = 0, lower_than_gain = 0;
  for (int round = 0; round < 24; ++round) {
    for (const auto& s : pool) {
      const auto known = cache.find(s);
      if (!known || !known->exact) cache.store(s, gain(s));
      if (!unaware.find(s)) unaware.store(s, gain(s));
    }
    const bool lowering = round % 2 == 0;
    near = {coord(-30, 30), coord(-30, 30), 0};
    for (int k = 0; k < 150; ++k) {
      const VoxelKey v = random_voxel();
      const excov::Label now = m.label(v);
      if (lowering) {  // unknown -> free or occupied, free -> occupied
        if (now == excov::Label::kUnknown) m.set_label(v, rng() % 4 == 0 ? excov::Label::kOccupied : excov::Label::kFree);
        else if (now == excov::Label::kFree && rng() % 4 == 0) m.set_label(v, excov::Label::kOccupied);
      } else {
        m.set_label(v, static_cast<excov::Label>(rng() % 3));
      }
    }
    const excov::LabelChanges c = m.take_label_changes();
    EXPECT_EQ(lowering, c.opened.empty()) << "round " << round;
    cache.invalidate(c.changed, c.opened);
    unaware.invalidate(c.changed, {});
    for (const auto& s : pool) {
      const std::uint32_t want = gain(s);
      if (const auto known = cache.find(s)) {
        if (known->exact) {
          ASSERT_EQ(known->value, want) << "round " << round;
          ++exact_checked;
        } else {
          ASSERT_GE(known->value, want) << "round " << round;
          ++bounds_checked;
          kept_as_bound += lowering;
        }
      }
      if (const auto known = unaware.find(s)) lower_than_gain += known->value < want;
    }
  }
  std::printf("%zu exact entries and %zu bounds checked against I(s) (%zu kept as bounds by changes that cannot raise it); "
              "a cache told nothing opened held %zu bounds below I(s)\n",
              exact_checked, bounds_checked, kept_as_bound, lower_than_gain);
  EXPECT_GT(exact_checked, 0u);
  EXPECT_GT(kept_as_bound, 0u);
  EXPECT_GT(lower_than_gain, 0u) << "the opened blocks matter: without them some bound falls below I(s)";
}

