// The I(s) and edge caches (gain_cache.hpp, edge_cache.hpp) and the planner
// that uses them:
//  - a cached edge is usable exactly when the swath check says so, over
//    random maps changed between the queries (the body exemption included);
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

#include "excov/planner/detail/flat_state_map.hpp"
#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/edge_cache.hpp"
#include "excov/planner/frustum_footprint.hpp"
#include "excov/planner/gain_cache.hpp"
#include "support/synthetic_halls.hpp"
#include "support/tiny_lattice.hpp"

using excov::EdgeCache;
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
  GainCache c(t);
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

TEST(GainCache, PlannerWithTheCacheChoosesExactlyAsWithout) {
  const auto& lat = fx().lattice;
  std::size_t all_cached = 0, all_plain = 0;
  for (auto [rule, path] : {std::pair{excov::GoalRule::kUtility, excov::PathRule::kShortest},
                            std::pair{excov::GoalRule::kNearest, excov::PathRule::kShortest},
                            std::pair{excov::GoalRule::kUtility, excov::PathRule::kCoverage}})
    {
      const std::uint32_t seed = 1;
      SCOPED_TRACE("rule " + std::to_string(static_cast<int>(rule)) + ", path " + std::to_string(static_cast<int>(path)));
      const Corridor h;
      excov::PlannerOptions po;
      po.volume = kCorridorVolume;
      po.goal.rule = rule;
      po.path = path;
      po.coverage.seed = seed;
      po.coverage.samples = 12;
      po.finish_samples = 0;
      excov::PlannerOptions plain = po;
      plain.cache_gains = false;
      plain.cache_edges = false;
      plain.bound_gains = false;
      plain.cache_frontier = false;
      excov::ExplorationPlanner cached(lat, po), uncached(lat, plain);
      // Two maps built by the same scans: the planners write S into theirs.
      excov::VoxelMap m1(fx().tables.voxel_size_um()), m2(fx().tables.voxel_size_um());
      LatticeState s{{-28, 0, 0}, YawBin(0)};
      for (const auto& b : lat.body())
        for (auto* m : {&m1, &m2}) m->set_label(s.position + VoxelKey{b.dx, b.dy, b.dz}, excov::Label::kFree);
      std::vector<std::uint8_t> hidden;
      std::size_t steps = 0, queries_cached = 0, queries_plain = 0, lookups = 0;
      for (; steps < 1000; ++steps) {
        excov::test::scan(m1, h, s, hidden);
        excov::test::scan(m2, h, s, hidden);
        cached.observe(m1, s);
        uncached.observe(m2, s);
        const auto a = cached.next(std::as_const(m1), s), b = uncached.next(std::as_const(m2), s);
        ASSERT_EQ(a, b) << "step " << steps;
        ASSERT_EQ(cached.goal(), uncached.goal()) << "step " << steps;
        ASSERT_EQ(cached.replans(), uncached.replans()) << "step " << steps;
        const auto& c = cached.last_choice();
        if (c.gain_queries + c.gain_lookups + c.gain_skipped != uncached.last_choice().gain_queries)
          FAIL() << "the two searches evaluated different candidates at step " << steps;
        if (!a) break;
        s = lat.apply(s, *a);
      }
      queries_cached = cached.gain_queries_total();
      queries_plain = uncached.gain_queries_total();
      lookups = cached.gain_lookups_total();
      const std::size_t skipped = cached.gain_skipped_total();
      std::printf("%zu steps, %zu replans: I(s) evaluated %zu times with the caches and the bound (%zu looked up, %zu "
                  "ruled out by the bound), %zu without\n",
                  steps, cached.replans(), queries_cached, lookups, skipped, queries_plain);
      EXPECT_LT(steps, 1000u) << "the loop ends by itself";
      EXPECT_EQ(queries_cached + lookups + skipped, queries_plain);
      all_cached += queries_cached;
      all_plain += queries_plain;
    }
  // The savings are the office's (docs/benchmarks.md); this world is a few
  // map blocks long, so most scans change every block a candidate reads.
  EXPECT_LT(all_cached, all_plain);
}

// GainCache's table (detail/flat_state_map.hpp) against std::map: random
// assignments (new and existing states, clustered as candidates are),
// lookups of present and absent states, and passes that erase entries
// while iterating (as an invalidation does), through rebuilds that grow the
// table and ones that only clear its tombstones. The same contents after
// every step; an iteration visits each live entry once.
TEST(GainCache, FlatStateMapHoldsWhatAnOrderedMapHolds) {
  excov::detail::FlatStateMap flat;
  std::map<LatticeState, std::uint32_t> ref;
  std::mt19937 rng(31);
  const auto state = [&](int spread) {
    return LatticeState{{static_cast<int>(rng() % spread) - spread / 2, static_cast<int>(rng() % spread) - spread / 2,
                         static_cast<int>(rng() % 8)},
                        YawBin(static_cast<std::uint16_t>(rng() % 16))};
  };
  std::size_t erased = 0, assigned = 0, max_size = 0;
  for (int round = 0; round < 40; ++round) {
    const int spread = round < 20 ? 24 + round * 4 : 40;
    for (int k = 0; k < 3000; ++k, ++assigned) {
      const LatticeState s = state(spread);
      const auto v = static_cast<std::uint32_t>(rng() % 50000) | (rng() % 2 ? 1u << 31 : 0u);
      flat.assign(s, v);
      ref[s] = v;
    }
    max_size = std::max(max_size, ref.size());
    // Erase about half (later rounds) while iterating, and change some values in place.
    const unsigned drop = round < 20 ? 4 : 2;
    for (auto it = flat.begin(); it != flat.end();) {
      if (rng() % drop == 0) {
        ASSERT_EQ(ref.erase(it->first), 1u);
        it = flat.erase(it);
        ++erased;
      } else {
        it->second ^= 1u;
        ref[it->first] ^= 1u;
        ++it;
      }
    }
    ASSERT_EQ(flat.size(), ref.size()) << "round " << round;
    std::map<LatticeState, std::uint32_t> seen;
    for (const auto& e : flat) ASSERT_TRUE(seen.emplace(e.first, e.second).second) << "an entry twice";
    ASSERT_EQ(seen, ref) << "round " << round;
    for (int k = 0; k < 2000; ++k) {
      const LatticeState s = state(spread + 20);
      const auto* e = flat.find(s);
      const auto r = ref.find(s);
      ASSERT_EQ(e != nullptr, r != ref.end());
      if (e) {
        ASSERT_EQ(e->second, r->second);
      }
    }
  }
  EXPECT_GT(erased, 30000u);
  EXPECT_GT(max_size, 8000u);  // past several rebuilds (the table starts at 4,096 slots)
  flat.clear();
  EXPECT_TRUE(flat.empty());
  EXPECT_EQ(flat.find(LatticeState{{0, 0, 0}, YawBin(0)}), nullptr);
}

// The 4^3 cells VoxelMap lists as left free and as freed, against the
// labels before and after random changes (set and integrated, across
// blocks), cell by cell: a cell is listed exactly when one of its voxels
// went from free to something else (left free) or from something else to
// free (freed), each cell once.
TEST(GainCache, VoxelMapListsTheCellsWhereVoxelsLeftOrBecameFree) {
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

TEST(GainCache, VoxelMapListsEachBlockWhoseLabelsChangedOnce) {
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

// Where voxels opened, the cache drops exactly the entries whose frustum
// holds one of them (V_psi or an occluder, from the records), and keeps
// every other entry that may read the changed region as an upper bound.
TEST(GainCache, OpenedVoxelsDropExactlyTheStatesWhoseFrustumHoldsOne) {
  const auto& t = fx().tables;
  std::mt19937 rng(9);
  std::size_t dropped = 0, demoted = 0, cell_only = 0;
  for (int trial = 0; trial < 12; ++trial) {
    GainCache c(t);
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
  GainCache cache(t), unaware(t);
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

TEST(EdgeCache, AgreesWithTheSwathCheckAcrossMapChanges) {
  const auto& lat = fx().lattice;
  std::mt19937 rng(7);
  excov::VoxelMap m(fx().tables.voxel_size_um());
  // Larger than the body exemption's reach around the MAV, so most states are cached.
  const KeyBox area{{-28, -28, -6}, {28, 28, 6}}, volume{{-22, -22, -2}, {22, 22, 2}};
  auto random_label = [&] {
    const auto r = rng() % 100;
    return r < 97 ? excov::Label::kFree : r < 99 ? excov::Label::kUnknown : excov::Label::kOccupied;
  };
  for (int z = area.min.z; z <= area.max.z; ++z)
    for (int y = area.min.y; y <= area.max.y; ++y)
      for (int x = area.min.x; x <= area.max.x; ++x) m.set_label({x, y, z}, random_label());
  (void)m.take_label_changes();
  EdgeCache cache(lat);
  auto coord = [&](const KeyBox& b, int a) {
    const int lo = a == 0 ? b.min.x : a == 1 ? b.min.y : b.min.z, hi = a == 0 ? b.max.x : a == 1 ? b.max.y : b.max.z;
    return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1));
  };
  // The same states every round, so most answers come from the cache and a
  // stale entry would show.
  std::vector<LatticeState> pool;
  for (int i = 0; i < 300; ++i)
    pool.push_back({{coord(volume, 0), coord(volume, 1), coord(volume, 2)}, YawBin(static_cast<std::uint16_t>(rng() % fx().tables.yaw_count()))});
  std::size_t checked = 0, usable = 0, kept = 0, dropped = 0, kept_beyond_full_drop = 0, kept_beyond_blocks = 0;
  for (int round = 0; round < 20; ++round) {
    const VoxelKey mav{coord(volume, 0), coord(volume, 1), coord(volume, 2)};
    const excov::FreeSpace<excov::VoxelMap> cached{m, volume, lat, true, mav, &cache}, plain{m, volume, lat, true, mav};
    for (int q = 0; q < 600; ++q) {
      const LatticeState s = pool[rng() % pool.size()];
      const auto [first, last] = lat.moves_from(s.yaw);
      const excov::PrimitiveId p(first.value() + static_cast<std::uint32_t>(rng() % (last.value() - first.value())));
      const bool want = plain.usable(s, p);
      ASSERT_EQ(cached.usable(s, p), want) << "round " << round << ", query " << q;
      ++checked;
      usable += want;
      // All moves at once (what the searches ask) give the same answers.
      const LatticeState u = pool[rng() % pool.size()];
      std::vector<excov::PrimitiveId> all_cached, all_plain;
      cached.for_each_usable(u, [&](excov::PrimitiveId m) { all_cached.push_back(m); });
      for (std::uint32_t m = lat.moves_from(u.yaw).first.value(); m < lat.moves_from(u.yaw).second.value(); ++m)
        if (plain.usable(u, excov::PrimitiveId(m))) all_plain.push_back(excov::PrimitiveId(m));
      ASSERT_EQ(all_cached, all_plain) << "round " << round << ", query " << q;
    }
    // Between rounds the map changes in a few places, as a scan would: any
    // way (round 0 mod 3); only by unknown or occupied voxels becoming free
    // (1 mod 3: most of a scan), where the cache keeps what it knew usable
    // and must learn which unusable edges opened, in the freed 4^3 cells
    // only; or only by unknown voxels becoming occupied (2 mod 3), which
    // changes no answer: the cache keeps everything.
    const int kind = round % 3;
    // Unknown voxels are few: the last kind draws until 20 of them are occupied.
    for (int k = 0, occupied = 0; kind == 2 ? occupied < 20 && k < 100000 : k < 200; ++k) {
      const VoxelKey v{coord(area, 0), coord(area, 1), coord(area, 2)};
      const excov::Label now = m.label(v);
      if (kind == 0) {
        m.set_label(v, random_label());
      } else if (kind == 1 && now != excov::Label::kFree) {
        m.set_label(v, excov::Label::kFree);
      } else if (kind == 2 && now == excov::Label::kUnknown) {
        m.set_label(v, excov::Label::kOccupied);
        ++occupied;
      }
    }
    const std::size_t before = cache.size(), moves_before = cache.known_moves();
    const excov::LabelChanges changes = m.take_label_changes();
    ASSERT_FALSE(changes.changed.empty()) << "round " << round;
    EXPECT_EQ(kind != 0, changes.left_free.empty()) << "round " << round;
    EXPECT_EQ(kind == 2, changes.freed.empty()) << "round " << round;
    if (kind == 1) {  // what dropping everything near the changes would keep, and the unusable moves of their blocks
      EdgeCache full = cache, blockwise = cache;
      full.invalidate(std::span<const KeyBox>(changes.changed));
      blockwise.invalidate(changes.left_free, changes.changed);
      cache.invalidate(changes);
      ASSERT_GE(cache.size(), full.size());
      ASSERT_GE(cache.known_moves(), blockwise.known_moves());
      kept_beyond_full_drop += cache.size() - full.size();
      kept_beyond_blocks += cache.known_moves() - blockwise.known_moves();
    } else {
      cache.invalidate(changes);
    }
    if (kind == 2) {
      EXPECT_EQ(cache.known_moves(), moves_before) << "round " << round;
    }
    kept += cache.size();
    dropped += before - cache.size();
  }
  std::printf("%zu edge checks, %zu usable; over the rounds %zu cache entries kept and %zu dropped by map changes, %zu kept "
              "by the freeing rounds that a full drop would forget, %zu moves they kept that dropping the unusable moves of "
              "the changed blocks would forget\n",
              checked, usable, kept, dropped, kept_beyond_full_drop, kept_beyond_blocks);
  EXPECT_GT(kept, 0u);
  EXPECT_GT(dropped, 0u);
  EXPECT_GT(kept_beyond_full_drop, 0u) << "the freeing rounds kept usable edges a full drop forgets (checked by the next round)";
  EXPECT_GT(kept_beyond_blocks, 0u) << "and unusable ones outside the freed cells";
  EXPECT_GT(usable, checked / 20) << "the maps leave some edges usable";
  EXPECT_LT(usable, checked) << "and some not";
  EXPECT_GT(cache.size(), 0u);
}

// Per move, not per state: a change forgets the answers of the moves whose
// swath's box meets a changed box (all of them where a voxel left free, the
// unusable ones where one became free) and keeps the other moves of the
// same state. Each trial caches every move of one state, changes one voxel
// near it, and counts the moves the cache still knows against that rule
// worked out here from the swaths; and against the rule by the box of all
// the yaw's swaths, which forgets more.
TEST(EdgeCache, AChangeForgetsOnlyTheMovesWhoseSwathBoxMeetsIt) {
  const auto& lat = fx().lattice;
  std::mt19937 rng(17);
  const KeyBox area{{-20, -20, -6}, {20, 20, 6}}, volume{{-16, -16, -3}, {16, 16, 3}};
  auto coord = [&](int lo, int hi) { return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1)); };
  auto box_of = [&](LatticeState s, excov::PrimitiveId p) {
    KeyBox b{s.position, s.position};
    for (const auto& v : lat.swath(p)) b = b.hull(s.position + VoxelKey{v.dx, v.dy, v.dz});
    return b;
  };
  std::size_t trials = 0, kept_by_move = 0, kept_by_yaw = 0;
  for (int trial = 0; trial < 300; ++trial) {
    excov::VoxelMap m(fx().tables.voxel_size_um());
    for (int z = area.min.z; z <= area.max.z; ++z)
      for (int y = area.min.y; y <= area.max.y; ++y)
        for (int x = area.min.x; x <= area.max.x; ++x)
          m.set_label({x, y, z}, rng() % 100 < 95 ? excov::Label::kFree : excov::Label::kOccupied);
    const LatticeState s{{coord(-6, 6), coord(-6, 6), coord(-1, 1)}, YawBin(static_cast<std::uint16_t>(rng() % lat.yaw_count()))};
    const excov::FreeSpace<excov::VoxelMap> space{m, volume, lat, false, {}, nullptr};
    EdgeCache cache(lat);
    const excov::FreeSpace<excov::VoxelMap> cached{m, volume, lat, false, {}, &cache};
    cached.for_each_usable(s, [](excov::PrimitiveId) {});
    const auto [first, last] = lat.moves_from(s.yaw);
    ASSERT_EQ(cache.known_moves(), last.value() - first.value());
    std::vector<bool> was_usable;
    for (std::uint32_t p = first.value(); p < last.value(); ++p) was_usable.push_back(space.usable(s, excov::PrimitiveId(p)));
    (void)m.take_label_changes();
    // One voxel near s: freed (odd trials) or made occupied where it was free.
    const VoxelKey v = s.position + VoxelKey{coord(-6, 6), coord(-6, 6), coord(-3, 3)};
    const bool freeing = trial % 2 == 1;
    if (freeing == (m.label(v) == excov::Label::kFree)) continue;
    m.set_label(v, freeing ? excov::Label::kFree : excov::Label::kOccupied);
    const excov::LabelChanges c = m.take_label_changes();
    const std::vector<KeyBox>& boxes = freeing ? c.freed : c.left_free;
    ASSERT_FALSE(boxes.empty());
    cache.invalidate(c);
    KeyBox yaw_box = box_of(s, first);
    for (std::uint32_t p = first.value(); p < last.value(); ++p) yaw_box = yaw_box.hull(box_of(s, excov::PrimitiveId(p)));
    std::size_t want = 0, by_yaw = 0;
    for (std::uint32_t p = first.value(); p < last.value(); ++p) {
      const bool may_forget = !freeing || !was_usable[p - first.value()];
      bool meets = false, meets_yaw = false;
      for (const KeyBox& b : boxes) {
        meets = meets || box_of(s, excov::PrimitiveId(p)).meets(b);
        meets_yaw = meets_yaw || yaw_box.meets(b);
      }
      want += !(may_forget && meets);
      by_yaw += !(may_forget && meets_yaw);
    }
    ASSERT_EQ(cache.known_moves(), want) << "trial " << trial;
    // And what it keeps is right.
    for (std::uint32_t p = first.value(); p < last.value(); ++p)
      ASSERT_EQ(cached.usable(s, excov::PrimitiveId(p)), space.usable(s, excov::PrimitiveId(p))) << "trial " << trial;
    ++trials;
    kept_by_move += want;
    kept_by_yaw += by_yaw;
  }
  std::printf("%zu trials: %zu moves kept, %zu by the yaw's box\n", trials, kept_by_move, kept_by_yaw);
  EXPECT_GT(trials, 100u);
  EXPECT_GT(kept_by_move, kept_by_yaw) << "the per-move rule keeps moves the yaw's box would forget";
}
