// The upper bound on I(s) (gain_bound.hpp) and goal selection's use of it:
//  - B(s) equals the sum over 4^3 cells of min(unknown voxels, V_psi voxels),
//    written out here voxel by voxel from the records and map.label(), for
//    every yaw and every position phase, through a VoxelMap (gather) and a
//    label-only map alike, and B(s) >= I(s);
//  - after random label changes reported to invalidate(), it still equals
//    the written-out sum (no stale block), and it does not without the
//    report (so the test would see a missing invalidation);
//  - outside the volume it counts for, or when that volume is unbounded,
//    B(s) is |V_psi| counted from the records;
//  - lazy goal selection with the bound chooses exactly what the exhaustive
//    evaluation chooses, on random maps, for both goal rules, with fewer
//    I(s) calls than without the bound.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "excov/planner/gain_bound.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/cell_sum_bound.hpp"
#include "support/plain_map.hpp"
#include "support/tiny_lattice.hpp"

using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::VoxelKey;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

// B(s) written out (support/cell_sum_bound.hpp); with `band`, only unknown
// voxels of heights [band[0], band[1]] count.
template <class M>
std::uint32_t written_out_bound(const M& map, LatticeState s, std::optional<std::array<int, 2>> band = std::nullopt) {
  return excov::test::cell_sum_bound(fx().tables, s, [&](VoxelKey k) {
    return (!band || (k.z >= (*band)[0] && k.z <= (*band)[1])) && map.label(k) == Label::kUnknown;
  });
}

// Unknown, free and occupied voxels at random in a box around the origin
// (the rest of key space unknown).
void randomise(excov::VoxelMap& m, std::mt19937& rng, int count) {
  std::uniform_int_distribution<int> at(-20, 20), z(-8, 8), label(0, 9);
  for (int i = 0; i < count; ++i) {
    const int l = label(rng);
    m.set_label({at(rng), at(rng), z(rng)}, l < 5 ? Label::kFree : l < 7 ? Label::kOccupied : Label::kUnknown);
  }
}

// Where states_of_every_phase puts them: the bound's volume.
const KeyBox kStates{{-9, -9, -3}, {9, 9, 3}};
std::vector<LatticeState> states_of_every_phase(std::mt19937& rng) {
  std::vector<LatticeState> out;
  std::uniform_int_distribution<int> at(-9, 9);
  for (std::uint16_t k = 0; k < fx().tables.yaw_count(); ++k)
    for (int i = 0; i < 24; ++i) out.push_back({{at(rng), at(rng), at(rng) / 3}, YawBin(k)});
  return out;
}
}  // namespace

TEST(GainBound, IsTheCellSumWrittenOutAndAtLeastI) {
  const auto& t = fx().tables;
  excov::QueryScratch qs(t);
  std::mt19937 rng(7);
  std::size_t checked = 0, tight = 0;
  std::array<bool, 64> phases{};
  for (int map_no = 0; map_no < 6; ++map_no) {
    excov::VoxelMap m(t.voxel_size_um());
    randomise(m, rng, 4000 + 3000 * map_no);
    excov::GainBound fast(t, kStates), plain(t, kStates);
    const excov::test::PlainMap pm{m};
    for (const LatticeState& s : states_of_every_phase(rng)) {
      const std::uint32_t want = written_out_bound(m, s);
      ASSERT_EQ(fast.upper_bound(m, s), want) << "map " << map_no;
      ASSERT_EQ(plain.upper_bound(pm, s), want) << "map " << map_no << " (label-only map)";
      const auto i = excov::information_gain(m, t, s, qs);
      ASSERT_TRUE(i) << i.error().message;
      ASSERT_GE(want, i.value());
      tight += want == i.value();
      phases[(s.position.z & 3) * 16 + (s.position.y & 3) * 4 + (s.position.x & 3)] = true;
      ++checked;
    }
  }
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) EXPECT_TRUE(phases[z * 16 + y * 4 + x]) << "phase " << x << y << z << " never tried";
  std::printf("%zu states, %zu with B(s) = I(s)\n", checked, tight);
  EXPECT_LT(tight, checked);  // the bound is not I(s) itself on these maps
}

TEST(GainBound, InLevelFlightOnlyTheHeightsAFrustumReachesCount) {
  const auto& t = fx().tables;
  excov::QueryScratch qs(t);
  std::mt19937 rng(17);
  // The lowest and highest V_psi offsets of every yaw, from the records.
  int lo = 1 << 20, hi = -(1 << 20);
  for (std::uint16_t y = 0; y < t.yaw_count(); ++y)
    for (const auto& r : t.yaw(YawBin(y)).frustum->voxels.records)
      if (!(r.flags & excov::format::kVoxelOccluder)) lo = std::min<int>(lo, r.dz), hi = std::max<int>(hi, r.dz);
  ASSERT_LT(hi - lo, 14);  // the band is narrower than the random maps' heights
  std::uint64_t banded = 0, whole = 0;
  for (int map_no = 0; map_no < 3; ++map_no) {
    // Known at the heights a frustum reaches (with random labels on top),
    // unknown above and below, where cells straddle the band's edges.
    excov::VoxelMap m(t.voxel_size_um());
    for (int z = lo; z <= hi; ++z)
      for (int y = -24; y <= 24; ++y)
        for (int x = -24; x <= 24; ++x) m.set_label({x, y, z}, Label::kFree);
    randomise(m, rng, 6000);
    excov::GainBound b(t, kStates), plain(t, kStates);
    (void)b.upper_bound(m, {{0, 0, 0}, YawBin(0)});  // counted before, recounted after level_flight
    b.level_flight(0, 0);
    for (const LatticeState& s : states_of_every_phase(rng)) {
      const std::uint32_t got = b.upper_bound(m, s);
      if (s.position.z != 0) {
        const auto& rec = *t.yaw(s.yaw).frustum->record;
        ASSERT_EQ(got, rec.voxel_count - rec.occluder_count) << "a state at another height";
        continue;
      }
      ASSERT_EQ(got, written_out_bound(m, s, std::array<int, 2>{lo, hi})) << "map " << map_no;
      const auto i = excov::information_gain(m, t, s, qs);
      ASSERT_TRUE(i);
      ASSERT_GE(got, i.value());
      banded += got, whole += plain.upper_bound(m, s);
    }
    // Widened to heights -1 .. 1: those states are counted, over the wider band.
    b.level_flight(-1, 1);
    for (const LatticeState& s : states_of_every_phase(rng)) {
      if (std::abs(s.position.z) > 1) continue;
      ASSERT_EQ(b.upper_bound(m, s), written_out_bound(m, s, std::array<int, 2>{lo - 1, hi + 1})) << "map " << map_no;
    }
  }
  EXPECT_LT(banded, whole);  // the band leaves unknown voxels out
}

TEST(GainBound, InvalidatedBlocksAreRecountedAndOnlyThose) {
  const auto& t = fx().tables;
  std::mt19937 rng(11);
  excov::VoxelMap m(t.voxel_size_um());
  randomise(m, rng, 6000);
  (void)m.take_label_changes();
  excov::GainBound b(t, kStates), unaware(t, kStates);
  const auto states = states_of_every_phase(rng);
  for (const auto& s : states) {
    (void)b.upper_bound(m, s);
    (void)unaware.upper_bound(m, s);
  }
  std::size_t stale = 0;
  for (int round = 0; round < 5; ++round) {
    randomise(m, rng, 1500);
    const std::vector<KeyBox> changed = m.take_label_changes().changed;
    ASSERT_FALSE(changed.empty());
    const std::size_t kept = b.blocks();
    b.invalidate(changed);
    EXPECT_LT(b.blocks(), kept);
    for (const auto& s : states) {
      ASSERT_EQ(b.upper_bound(m, s), written_out_bound(m, s)) << "round " << round;
      stale += unaware.upper_bound(m, s) != written_out_bound(m, s);
    }
  }
  // Without the report the counts are the old map's: this test sees it.
  EXPECT_GT(stale, 0u);
  // A region larger than the stored blocks (walked block by block otherwise).
  b.invalidate(excov::kKeyRange);
  EXPECT_EQ(b.blocks(), 0u);
}

// Outside the volume it counts for, and for a volume too large to count
// (unbounded), B(s) is |V_psi|: the V_psi voxels of the records, counted
// here, which no I(s) exceeds.
TEST(GainBound, OutsideItsVolumeTheBoundIsTheFrustumsVoxelCount) {
  const auto& t = fx().tables;
  excov::QueryScratch qs(t);
  std::mt19937 rng(3);
  excov::VoxelMap m(t.voxel_size_um());
  randomise(m, rng, 8000);
  excov::GainBound counted(t, kStates), unbounded(t, excov::kKeyRange);
  EXPECT_TRUE(counted.counting());
  EXPECT_FALSE(unbounded.counting());
  EXPECT_LT(unbounded.bytes(), counted.bytes());
  std::size_t below = 0;
  for (LatticeState s : states_of_every_phase(rng)) {
    const auto& f = t.yaw(s.yaw);
    std::uint32_t voxels = 0;
    for (const auto& r : f.frustum->voxels.records) voxels += !(r.flags & excov::format::kVoxelOccluder);
    ASSERT_EQ(unbounded.upper_bound(m, s), voxels);
    below += counted.upper_bound(m, s) < voxels;
    // Far outside kStates: the frustum leaves the counted cells.
    s.position = s.position + VoxelKey{200, 0, 0};
    ASSERT_EQ(counted.upper_bound(m, s), voxels);
    ASSERT_LE(excov::information_gain(m, t, s, qs).value(), voxels);
  }
  EXPECT_GT(below, 0u) << "inside its volume the bound counts the map";
}

TEST(GainBound, LazySelectionWithItChoosesAsTheExhaustiveOneWithFewerQueries) {
  const auto& t = fx().tables;
  const auto& lat = fx().lattice;
  excov::SearchScratch ss;
  excov::QueryScratch qs(t);
  std::mt19937 rng(5);
  std::size_t with_bound = 0, without = 0, skipped = 0, goals = 0, reach_best = 0, walked_best = 0;
  for (int map_no = 0; map_no < 6; ++map_no) {
    excov::VoxelMap m(t.voxel_size_um());
    // Mostly known free space with unknown pockets, so that both the goals
    // and the candidates the bound rules out exist.
    for (int z = -4; z <= 4; ++z)
      for (int y = -10; y <= 10; ++y)
        for (int x = -10; x <= 10; ++x) m.set_label({x, y, z}, Label::kFree);
    std::uniform_int_distribution<int> at(-10, 10), zz(-4, 4), len(0, 4);
    for (int p = 0; p < 8; ++p) {
      const VoxelKey a{at(rng), at(rng), zz(rng)};
      const int l = len(rng);
      const Label fill = p % 3 == 0 ? Label::kOccupied : Label::kUnknown;
      for (int z = 0; z <= l / 2; ++z)
        for (int y = 0; y <= l; ++y)
          for (int x = 0; x <= l; ++x) m.set_label(a + VoxelKey{x, y, z}, fill);
    }
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(map_no % t.yaw_count()))};
    for (const auto& b : lat.body()) m.set_label(a.position + VoxelKey{b.dx, b.dy, b.dz}, Label::kFree);
    const KeyBox volume{{-9, -9, -3}, {9, 9, 3}};
    const excov::FreeSpace<excov::VoxelMap> space{m, volume, lat, true, a.position};
    for (const auto rule : {excov::GoalRule::kUtility, excov::GoalRule::kNearest}) {
      excov::GoalOptions o;
      o.rule = rule;
      o.lambda_per_s = 0.5;
      const excov::GoalChoice all = excov::select_goal_exhaustive(space, a, o, ss, qs);
      const excov::GoalChoice lazy = excov::select_goal(space, a, o, ss, qs);
      excov::GainBound bound(t, volume);
      o.bound = &bound;
      const excov::GoalChoice pruned = excov::select_goal(space, a, o, ss, qs);
      ASSERT_EQ(pruned.goal, all.goal) << "map " << map_no;
      ASSERT_EQ(pruned.utility, all.utility) << "map " << map_no;
      ASSERT_EQ(pruned.goal, lazy.goal) << "map " << map_no;
      ASSERT_EQ(pruned.gain_queries + pruned.gain_skipped, lazy.gain_queries) << "map " << map_no;
      if (rule == excov::GoalRule::kUtility && all.goal) {
        // The walks go in the order of bound * discount: every candidate
        // walked had a bound that could reach the chosen U1. Counted by
        // hand over the exhaustive pass's candidates, with a fresh bound.
        std::vector<excov::CandidateScore> every;
        excov::GoalOptions traced = o;
        traced.bound = nullptr;
        traced.trace = &every;
        (void)excov::select_goal_exhaustive(space, a, traced, ss, qs);
        excov::GainBound fresh(t, volume);
        const excov::GainView<excov::VoxelMap> view{m, volume};
        std::size_t could = 0;
        for (const auto& c : every) {
          const double discount = std::exp(-o.lambda_per_s * static_cast<double>(c.cost_ms) / 1000.0);
          const double b = excov::detail::frustum_in_range(view, t, c.state)
                               ? std::min<double>(fresh.upper_bound(view, c.state), t.max_frustum_voxels())
                               : t.max_frustum_voxels();
          could += b * discount >= all.utility;
        }
        EXPECT_LE(pruned.gain_queries, could) << "map " << map_no;
        reach_best += could;
        walked_best += pruned.gain_queries;
      }
      with_bound += pruned.gain_queries;
      without += lazy.gain_queries;
      skipped += pruned.gain_skipped;
      goals += all.goal.has_value();
    }
  }
  std::printf("I(s) queries: %zu with the bound (%zu skipped), %zu without, over 6 maps and 2 rules (%zu goals); U1: %zu "
              "walked, %zu candidates whose bound reaches the chosen U1\n",
              with_bound, skipped, without, goals, walked_best, reach_best);
  EXPECT_GT(goals, 6u);
  EXPECT_LT(with_bound, without);
}
