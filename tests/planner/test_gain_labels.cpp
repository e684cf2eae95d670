// The planner's dense copy of the labels I(s) reads (gain_labels.hpp):
//  - its I(s) equals information_gain_above through the same GainView, at
//    every yaw, for floors from 0 up, on random maps, for states inside the
//    flight volume, at its edges and outside it (where the query gathers);
//    the errors are the gathering query's;
//  - after random label changes reported to invalidate(), it still equals
//    it, and it does not without the report (the test sees a missing
//    invalidation);
//  - an unbounded volume makes no grid, and every answer still equals;
//  - goal selection reading it chooses as without it, with the same walks.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "excov/planner/gain_labels.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_lattice.hpp"

using excov::GainLabels;
using excov::GainView;
using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

const KeyBox kVolume{{-9, -9, -3}, {9, 9, 3}};

// Unknown, free and occupied voxels at random in a box around the volume.
void randomise(VoxelMap& m, std::mt19937& rng, int count) {
  std::uniform_int_distribution<int> at(-24, 24), z(-10, 10), label(0, 9);
  for (int i = 0; i < count; ++i) {
    const int l = label(rng);
    m.set_label({at(rng), at(rng), z(rng)}, l < 5 ? Label::kFree : l < 7 ? Label::kOccupied : Label::kUnknown);
  }
}

// Every yaw at positions inside the volume, on its faces and a little outside.
std::vector<LatticeState> states(std::mt19937& rng) {
  std::vector<LatticeState> out;
  std::uniform_int_distribution<int> in(-9, 9), out_of(-14, 14);
  for (std::uint16_t k = 0; k < fx().tables.yaw_count(); ++k) {
    for (int i = 0; i < 12; ++i) out.push_back({{in(rng), in(rng), in(rng) / 3}, YawBin(k)});
    out.push_back({{-9, 9, -3}, YawBin(k)});
    out.push_back({{9, -9, 3}, YawBin(k)});
    for (int i = 0; i < 4; ++i) out.push_back({{out_of(rng), out_of(rng), out_of(rng) / 2}, YawBin(k)});
  }
  return out;
}

// Both answers at floors 0, 1, 5, 50 and the gathering answer's own value.
template <class Check>
void each_floor(const GainView<VoxelMap>& view, LatticeState s, excov::QueryScratch& q, Check check) {
  const auto exact = excov::information_gain_above(view, fx().tables, s, 0, q);
  ASSERT_TRUE(exact.ok());
  for (const std::uint32_t floor : {0u, 1u, 5u, 50u, exact.value(), exact.value() / 2})
    check(floor, excov::information_gain_above(view, fx().tables, s, floor, q).value());
}
}  // namespace

TEST(GainLabels, AnswersAsTheGatheringQueryAtEveryYawAndFloor) {
  const auto& t = fx().tables;
  std::mt19937 rng(5);
  VoxelMap m(t.voxel_size_um());
  randomise(m, rng, 9000);
  const GainView<VoxelMap> view{m, kVolume};
  GainLabels labels(t, kVolume);
  ASSERT_TRUE(labels.dense());
  excov::QueryScratch q(t);
  std::size_t compared = 0, nonzero = 0;
  for (const LatticeState& s : states(rng))
    each_floor(view, s, q, [&](std::uint32_t floor, std::uint32_t want) {
      const auto got = labels.gain_above(view, s, floor, q);
      ASSERT_TRUE(got.ok());
      EXPECT_EQ(got.value(), want) << s.position.x << "," << s.position.y << "," << s.position.z << " yaw "
                                   << s.yaw.value() << " floor " << floor;
      ++compared;
      nonzero += want > 0;
    });
  EXPECT_GT(labels.blocks(), 0u);
  EXPECT_GT(nonzero, compared / 2);
  // A yaw the table does not have: the gathering query's error.
  const LatticeState bad{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(t.yaw_count()))};
  const auto e = labels.gain_above(view, bad, 0, q), want = excov::information_gain_above(view, t, bad, 0, q);
  ASSERT_FALSE(e.ok());
  ASSERT_FALSE(want.ok());
  EXPECT_EQ(e.error().message, want.error().message);
}

TEST(GainLabels, InvalidatedBlocksAreCopiedAgainAndAMissingReportIsSeen) {
  const auto& t = fx().tables;
  std::mt19937 rng(7);
  VoxelMap m(t.voxel_size_um());
  randomise(m, rng, 9000);
  (void)m.take_label_changes();
  const GainView<VoxelMap> view{m, kVolume};
  GainLabels labels(t, kVolume), unaware(t, kVolume);
  excov::QueryScratch q(t);
  const auto all = states(rng);
  for (const LatticeState& s : all) {
    (void)labels.gain_above(view, s, 0, q);
    (void)unaware.gain_above(view, s, 0, q);
  }
  std::size_t stale = 0;
  for (int round = 0; round < 4; ++round) {
    randomise(m, rng, 2000);
    const std::vector<KeyBox> changed = m.take_label_changes().changed;
    ASSERT_FALSE(changed.empty());
    const std::size_t kept = labels.blocks();
    labels.invalidate(changed);
    EXPECT_LT(labels.blocks(), kept);
    for (const LatticeState& s : all) {
      const std::uint32_t want = excov::information_gain_above(view, t, s, 0, q).value();
      ASSERT_EQ(labels.gain_above(view, s, 0, q).value(), want) << "round " << round;
      stale += unaware.gain_above(view, s, 0, q).value() != want;
    }
  }
  EXPECT_GT(stale, 0u);
  labels.invalidate(excov::kKeyRange);
  EXPECT_EQ(labels.blocks(), 0u);
}

TEST(GainLabels, AnUnboundedVolumeMakesNoGridAndStillAnswers) {
  const auto& t = fx().tables;
  std::mt19937 rng(9);
  VoxelMap m(t.voxel_size_um());
  randomise(m, rng, 6000);
  const GainView<VoxelMap> view{m, excov::kKeyRange};
  GainLabels labels(t, excov::kKeyRange);
  EXPECT_FALSE(labels.dense());
  EXPECT_LT(labels.bytes(), 1024u);
  excov::QueryScratch q(t);
  for (const LatticeState& s : states(rng))
    each_floor(view, s, q, [&](std::uint32_t floor, std::uint32_t want) {
      EXPECT_EQ(labels.gain_above(view, s, floor, q).value(), want);
    });
}

TEST(GainLabels, GoalSelectionReadingItChoosesAsWithout) {
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  std::mt19937 rng(13);
  for (int trial = 0; trial < 6; ++trial) {
    VoxelMap m(t.voxel_size_um());
    // Free around the start, the rest at random.
    for (int z = -3; z <= 3; ++z)
      for (int y = -9; y <= 9; ++y)
        for (int x = -9; x <= 9; ++x) m.set_label({x, y, z}, Label::kFree);
    randomise(m, rng, 3000);
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) m.set_label({x, y, z}, Label::kFree);
    const excov::FreeSpace<VoxelMap> space{m, kVolume, lat};
    GainLabels labels(t, kVolume);
    excov::SearchScratch search;
    excov::QueryScratch q(t);
    for (const excov::GoalRule rule : {excov::GoalRule::kUtility, excov::GoalRule::kNearest}) {
      excov::GoalOptions o;
      o.rule = rule;
      o.frontier_candidates = false;
      const auto without = excov::select_goal(space, {{0, 0, 0}, YawBin(0)}, o, search, q);
      o.labels = &labels;
      const auto with = excov::select_goal(space, {{0, 0, 0}, YawBin(0)}, o, search, q);
      ASSERT_EQ(with.goal.has_value(), without.goal.has_value()) << "trial " << trial;
      if (without.goal) EXPECT_EQ(*with.goal, *without.goal) << "trial " << trial;
      EXPECT_EQ(with.gain, without.gain);
      EXPECT_EQ(with.utility, without.utility);
      EXPECT_EQ(with.gain_queries, without.gain_queries);
    }
  }
}
