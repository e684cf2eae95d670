// One harness for every planner of the registry (planner_registry.hpp), in
// the way of OMPL's PlannerTest: each case runs for each planner, so a new
// planner is checked by being registered. On the tiny table, over the two
// synthetic halls (support/synthetic_halls.hpp) scanned with the table's
// own visibility:
//  - the exploration loop ends by itself, flying usable moves only, and
//    the planner says why it stopped;
//  - the caches change nothing: a planner with every cache and one with
//    none fly lock-step (the same move, goal, path and replans at every
//    step), and the cached one evaluates no more I(s);
//  - a run is deterministic for a seed;
//  - a start outside the flight volume, or at a yaw the table lacks, is
//    refused: no move, the reason kBadStart.
// (Whole explorations of a simulated world per planner are
// tests/sim/test_planners_in_sim.cpp.)
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "excov/planner/planner_registry.hpp"
#include "support/synthetic_halls.hpp"
#include "support/tiny_lattice.hpp"

using excov::LatticeState;
using excov::PlannerSettings;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {

excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

PlannerSettings settings(std::uint32_t seed, bool caches) {
  PlannerSettings s;
  s.volume = excov::test::kVolume;
  s.seed = seed;
  s.exploration.coverage.samples = 12;
  s.exploration.finish_samples = 20;
  auto& po = s.exploration;
  po.cache_gains = po.cache_edges = po.bound_gains = po.cache_frontier = po.dense_labels = caches;
  return s;
}

// What one step of a run is: the move, and the planner's plan after it.
struct Step {
  std::optional<excov::PrimitiveId> move;
  std::optional<LatticeState> goal;
  std::vector<excov::PrimitiveId> path;
  std::size_t replans;
  bool operator==(const Step&) const = default;
};

// Flies `planner` over the halls from (-5, 0, 0) until it stops (or
// `limit` steps), the map built by the halls' scans.
struct Flight {
  std::vector<Step> steps;
  excov::Stop stop;
  excov::GainWork work;
};
Flight fly(excov::Planner& planner, std::uint32_t halls_seed, std::size_t limit = 800) {
  const auto& lat = fx().lattice;
  const excov::test::Halls h(halls_seed);
  VoxelMap m(fx().tables.voxel_size_um());
  LatticeState s{{-5, 0, 0}, YawBin(0)};
  for (const auto& b : lat.body()) m.set_label(s.position + VoxelKey{b.dx, b.dy, b.dz}, excov::Label::kFree);
  std::vector<std::uint8_t> hidden;
  Flight f;
  for (std::size_t k = 0; k < limit; ++k) {
    excov::test::scan(m, h, s, hidden);
    planner.observe(m, s);
    const auto move = planner.next(std::as_const(m), s);
    f.steps.push_back({move, planner.goal(), planner.path(), planner.replans()});
    if (!move) break;
    // Only usable moves: the swath known free in the map the planner sees.
    const excov::FreeSpace<VoxelMap> space{m, excov::test::kVolume, lat, true, s.position};
    EXPECT_TRUE(space.usable(s, *move)) << "step " << k;
    s = lat.apply(s, *move);
  }
  f.stop = planner.stop();
  f.work = planner.gain_work();
  return f;
}

class Planners : public testing::TestWithParam<std::string> {
 protected:
  const excov::PlannerInfo& info() const { return *excov::find_planner(GetParam()); }
  std::unique_ptr<excov::Planner> make(std::uint32_t seed, bool caches = true) const {
    return info().make(fx().lattice, settings(seed, caches));
  }
};

std::vector<std::string> registered() { return excov::planner_names(); }

}  // namespace

TEST_P(Planners, ExploresTheHallsUntilItStopsByItselfAndSaysWhy) {
  for (std::uint32_t halls = 1; halls <= 2; ++halls) {
    SCOPED_TRACE("halls " + std::to_string(halls));
    auto p = make(1);
    const Flight f = fly(*p, halls);
    ASSERT_FALSE(f.steps.back().move) << "no stop within 800 steps";
    EXPECT_GT(f.steps.size(), 10u) << "it went somewhere first";
    EXPECT_NE(f.stop.reason, excov::StopReason::kNotStopped);
    EXPECT_NE(f.stop.reason, excov::StopReason::kInternal) << f.stop.text;
    EXPECT_NE(f.stop.reason, excov::StopReason::kBadStart) << f.stop.text;
    EXPECT_FALSE(f.stop.text.empty());
    std::printf("%s, halls %u: %zu steps, %zu replans: %s (%s)\n", GetParam().c_str(), halls, f.steps.size(), p->replans(),
                std::string(excov::to_string(f.stop.reason)).c_str(), f.stop.text.c_str());
  }
}

TEST_P(Planners, CachesChangeNoChoiceLockStep) {
  for (std::uint32_t seed = 1; seed <= 2; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    auto cached = make(seed, true), plain = make(seed, false);
    const Flight a = fly(*cached, seed), b = fly(*plain, seed);
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (std::size_t k = 0; k < a.steps.size(); ++k) ASSERT_EQ(a.steps[k], b.steps[k]) << "step " << k;
    EXPECT_EQ(a.stop.reason, b.stop.reason);
    EXPECT_EQ(a.stop.text, b.stop.text);
    // The same candidates, some looked up or ruled out by a bound instead.
    EXPECT_EQ(a.work.queries + a.work.lookups + a.work.skipped, b.work.queries);
    EXPECT_EQ(b.work.lookups + b.work.skipped, 0u);
    EXPECT_LT(a.work.queries, b.work.queries) << "the caches save I(s) evaluations";
  }
}

TEST_P(Planners, DeterministicForASeed) {
  auto p = make(3), q = make(3);
  const Flight a = fly(*p, 1), b = fly(*q, 1);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t k = 0; k < a.steps.size(); ++k) ASSERT_EQ(a.steps[k], b.steps[k]) << "step " << k;
}

TEST_P(Planners, RefusesAStartOutsideTheFlightVolumeOrAtAYawTheTableLacks) {
  const auto& lat = fx().lattice;
  VoxelMap m(fx().tables.voxel_size_um());
  for (const auto& [state, what] :
       {std::pair{LatticeState{{40, 0, 0}, YawBin(0)}, "outside the flight volume"},
        std::pair{LatticeState{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(lat.yaw_count()))}, "not a yaw of the table"}}) {
    auto p = make(1);
    for (const auto& b : lat.body()) m.set_label(state.position + VoxelKey{b.dx, b.dy, b.dz}, excov::Label::kFree);
    EXPECT_FALSE(p->next(std::as_const(m), state));
    EXPECT_EQ(p->stop().reason, excov::StopReason::kBadStart);
    EXPECT_NE(p->stop().text.find(what), std::string::npos) << p->stop().text;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, Planners, testing::ValuesIn(registered()),
                         [](const testing::TestParamInfo<std::string>& i) { return i.param; });
