// ExplorationPlanner (exploration_planner.hpp): when it replans (the goal
// reached, the path blocked, the goal's gain dropped) and when it does not,
// on the tiny table. (What every planner keeps, stopping by itself, the
// caches changing nothing, determinism, bad starts, is the harness:
// test_planners.cpp.)
#include <gtest/gtest.h>

#include <utility>

#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/free_space.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/room_map.hpp"
#include "support/tiny_lattice.hpp"

using excov::FreeSpace;
using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }
const KeyBox kVolume = excov::test::kRoomVolume;
using excov::test::room;
}  // namespace

TEST(ExplorationPlanner, ReplansWhenTheGoalIsReachedThePathIsBlockedOrTheGoalGainDrops) {
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  for (const auto rule : {excov::PathRule::kShortest, excov::PathRule::kCoverage}) {
    SCOPED_TRACE(rule == excov::PathRule::kShortest ? "shortest" : "coverage");
    // Known around the start, unknown beyond: goals at the edge.
    VoxelMap m = room(3, 6);
    excov::PlannerOptions po;
    po.volume = kVolume;
    po.path = rule;
    po.coverage.samples = 8;
    excov::ExplorationPlanner planner(lat, po);
    LatticeState s{{0, 0, 0}, YawBin(0)};
    planner.observe(m, s);
    auto step = planner.next(std::as_const(m), s);
    ASSERT_TRUE(step);
    ASSERT_EQ(planner.replans(), 1u);
    const auto goal = *planner.goal();
    auto path = planner.path();
    ASSERT_GE(path.size(), 2u);
    s = lat.apply(s, *step);
    {
      // Flying on: no replan while nothing changes. Asked of a twin on its
      // own map, the same choices, so that this planner still has path[1]
      // ahead of it.
      VoxelMap m2 = room(3, 6);
      excov::ExplorationPlanner twin(lat, po);
      LatticeState t{{0, 0, 0}, YawBin(0)};
      twin.observe(m2, t);
      const auto first = twin.next(std::as_const(m2), t);
      ASSERT_TRUE(first);
      EXPECT_EQ(twin.path(), path);
      t = lat.apply(t, *first);
      const auto second = twin.next(std::as_const(m2), t);
      ASSERT_TRUE(second);
      EXPECT_EQ(twin.replans(), 1u);
      EXPECT_EQ(*second, path[1]);
    }
    // A step ahead is no longer known free: replan, around it. The voxel
    // blocked: on the swath of a step not flown yet, outside the body where
    // the MAV stands (which counts as free).
    auto in_body = [&](VoxelKey k) {
      return std::any_of(lat.body().begin(), lat.body().end(),
                         [&](const auto& b) { return s.position + VoxelKey{b.dx, b.dy, b.dz} == k; });
    };
    std::optional<VoxelKey> blocked_at;
    LatticeState q0 = s;
    for (std::size_t i = 1; i < path.size() && !blocked_at; ++i) {
      for (const auto& v : lat.swath(path[i])) {
        const VoxelKey k = q0.position + VoxelKey{v.dx, v.dy, v.dz};
        if (!in_body(k)) {
          blocked_at = k;
          break;
        }
      }
      q0 = lat.apply(q0, path[i]);
    }
    ASSERT_TRUE(blocked_at) << "the path stays next to the MAV";
    const VoxelKey blocked = *blocked_at;
    m.set_label(blocked, Label::kOccupied);
    planner.map_changed({blocked, blocked});  // the caches' contract: every change is reported
    const auto before = planner.replans();
    step = planner.next(std::as_const(m), s);
    EXPECT_EQ(planner.replans(), before + 1);
    if (step) {
      const FreeSpace<VoxelMap> space{m, kVolume, lat, true, s.position};
      LatticeState q = s;
      for (const auto p : planner.path()) {
        EXPECT_TRUE(space.usable(q, p));
        q = lat.apply(q, p);
      }
      EXPECT_EQ(q, *planner.goal());
    }
    // The goal's I(s) drops: everything it would see becomes known.
    m.set_label(blocked, Label::kFree);
    planner.map_changed({blocked, blocked});
    step = planner.next(std::as_const(m), s);  // replans (the path changed back)
    ASSERT_TRUE(step);
    const auto g = *planner.goal();
    const auto n = planner.replans();
    const auto& y = t.yaw(g.yaw);
    for (const auto& vr : y.frustum->voxels.records) {
      const VoxelKey k = g.position + excov::rotated_offset(vr, y.quarter_turns);
      if (m.label(k) == Label::kUnknown) m.set_label(k, Label::kFree);
    }
    planner.map_changed({g.position + y.box.min, g.position + y.box.max});
    (void)planner.next(std::as_const(m), s);
    EXPECT_EQ(planner.replans(), n + 1);
    EXPECT_NE(planner.goal(), std::optional<LatticeState>(g));
    (void)goal;
    // The goal reached: the next call replans from there.
    VoxelMap m2 = room(3, 6);
    excov::ExplorationPlanner p2(lat, po);
    LatticeState s2{{0, 0, 0}, YawBin(0)};
    std::size_t flown = 0;
    auto mv = p2.next(std::as_const(m2), s2);
    while (mv && p2.replans() == 1 && flown < 200) {
      s2 = lat.apply(s2, *mv);
      ++flown;
      const bool at_goal = s2 == *p2.goal();
      mv = p2.next(std::as_const(m2), s2);
      if (at_goal) {
        EXPECT_EQ(p2.replans(), 2u);
        break;
      }
      EXPECT_EQ(p2.replans(), 1u);
    }
    EXPECT_EQ(p2.replans(), 2u);
  }
}
