// Goal selection (goal_selection.hpp): the lazy U1 against the exhaustive
// evaluation over random maps, finishing goals as the best sampled C(s|S)
// reusing U1's search, far goals seen through a gap the body does not pass,
// the stop when nothing is left to explore, and the tour's cluster
// viewpoints against brute force; on the tiny table.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/free_space.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/lattice_search.hpp"
#include "excov/planner/tour_goals.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/lattice_reference.hpp"
#include "support/sweep.hpp"
#include "support/tiny_lattice.hpp"

using excov::FreeSpace;
using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::PrimitiveId;
using excov::SearchNode;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }
using excov::test::fixed_point;
using excov::test::random_map;

// Explored near the start (a square of 7 to 15 voxels, a few occupied ones
// away from the start), unknown further out, by seed.
VoxelMap explored_near_start(std::uint32_t seed) {
  VoxelMap m(fx().tables.voxel_size_um());
  std::mt19937 rng(seed);
  const int r = 3 + static_cast<int>(seed % 5);
  for (int z = -2; z <= 3; ++z)
    for (int y = -10; y <= 10; ++y)
      for (int x = -10; x <= 10; ++x)
        if (std::max(std::abs(x), std::abs(y)) <= r)
          m.set_label({x, y, z}, rng() % 20 == 0 && std::abs(x) + std::abs(y) > 3 ? Label::kOccupied : Label::kFree);
  return m;
}
}  // namespace

TEST(GoalSelection, LazyU1EqualsExhaustiveEvaluation) {
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  const KeyBox volume{{-10, -10, -2}, {10, 10, 3}};
  excov::SearchScratch sc;
  excov::QueryScratch qs(t);
  std::size_t lazy_queries[2] = {0, 0}, full_queries[2] = {0, 0}, found[2] = {0, 0}, floored[2] = {0, 0};  // [far, frontier]
  for (const std::uint32_t seed : excov::test::sweep_seeds(30)) {
    const VoxelMap m = explored_near_start(seed);
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    // The paper's frontier candidates, then every reachable state (the
    // planner's far goals, with a gain threshold).
    for (const bool frontier_candidates : {true, false}) {
      excov::GoalOptions o;
      o.lambda_per_s = 0.1 + 0.1 * (seed % 7);
      o.frontier_candidates = frontier_candidates;
      if (!frontier_candidates) o.min_gain = seed % 3 * 20;
      const FreeSpace<VoxelMap> space{m, volume, lat, true, a.position};
      const auto lazy = excov::select_goal(space, a, o, sc, qs);
      const auto full = excov::select_goal_exhaustive(space, a, o, sc, qs);
      ASSERT_EQ(lazy.goal.has_value(), full.goal.has_value()) << "seed " << seed << (frontier_candidates ? "" : ", far");
      if (lazy.goal) {
        EXPECT_EQ(*lazy.goal, *full.goal) << "seed " << seed << (frontier_candidates ? "" : ", far");
        EXPECT_EQ(lazy.utility, full.utility);
        EXPECT_EQ(lazy.gain, full.gain);
        EXPECT_EQ(lazy.cost_ms, full.cost_ms);
        EXPECT_GT(lazy.gain, o.min_gain);
        // The chosen goal is a candidate: near a frontier voxel.
        std::vector<std::uint8_t> cells;
        if (frontier_candidates) {
          EXPECT_TRUE(excov::near_frontier(m, lazy.goal->position, excov::candidate_reach(lat), volume, cells));
        }
        ++found[frontier_candidates];
      }
      EXPECT_LE(lazy.gain_queries, full.gain_queries);
      EXPECT_EQ(full.gain_floored, 0u) << "the reference evaluates every I(s) to the end";
      floored[frontier_candidates] += lazy.gain_floored;
      lazy_queries[frontier_candidates] += lazy.gain_queries;
      full_queries[frontier_candidates] += full.gain_queries;
    }
  }
  // At least 25 of 30 maps have a goal (pro rata for a reduced sweep), either way.
  EXPECT_GE(found[1] * 30, 25u * excov::test::sweep(30));
  EXPECT_GE(found[0] * 30, 25u * excov::test::sweep(30));
  EXPECT_LT(lazy_queries[1], full_queries[1]);  // lazy evaluation saves queries
  EXPECT_LT(lazy_queries[0], full_queries[0]);
  // Some of the lazy evaluations stop at their floor (and still choose alike).
  EXPECT_GT(floored[1] + floored[0], 0u);
  RecordProperty("lazy_gain_queries", static_cast<int>(lazy_queries[1]));
  RecordProperty("exhaustive_gain_queries", static_cast<int>(full_queries[1]));
  std::printf("I(s) queries over %u maps: lazy %zu (%zu stopped at their floor), exhaustive %zu; far goals: lazy %zu (%zu), "
              "exhaustive %zu\n",
              excov::test::sweep(30), lazy_queries[1], floored[1], full_queries[1], lazy_queries[0], floored[0], full_queries[0]);
}

TEST(GoalSelection, FarGoalsOverTheU1SearchAreTheFarGoalsOfAFreshSearch) {
  // The planner's far goals after U1 found none visit the states U1's
  // whole search settled (select_goal_among) instead of searching again:
  // the same goal, value, walks and states as a search of their own.
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  const KeyBox volume{{-10, -10, -2}, {10, 10, 3}};
  excov::SearchScratch sc, fresh;
  excov::QueryScratch qs(t);
  std::size_t compared = 0, goals = 0;
  for (const std::uint32_t seed : excov::test::sweep_seeds(30)) {
    const VoxelMap m = explored_near_start(seed);
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    const FreeSpace<VoxelMap> space{m, volume, lat, true, a.position};
    excov::GoalOptions o;
    o.lambda_per_s = seed % 2 ? 0.0 : 0.3;  // 0: the lazy stop never ends U1's search early
    if (seed % 3 == 0) o.max_cost_ms = 20000;
    const auto u1 = excov::select_goal(space, a, o, sc, qs);
    if (!u1.search_complete) continue;
    excov::GoalOptions fo = o;
    fo.frontier_candidates = false;
    fo.min_gain = 10 + seed % 3 * 20;
    const auto among = excov::select_goal_among(space, a, fo, sc, qs);
    const auto own = excov::select_goal(space, a, fo, fresh, qs);
    ASSERT_EQ(among.goal.has_value(), own.goal.has_value()) << "seed " << seed;
    if (own.goal) {
      EXPECT_EQ(*among.goal, *own.goal) << "seed " << seed;
      ++goals;
    }
    EXPECT_EQ(among.utility, own.utility) << "seed " << seed;
    EXPECT_EQ(among.gain, own.gain);
    EXPECT_EQ(among.cost_ms, own.cost_ms);
    EXPECT_EQ(among.states_settled, own.states_settled);
    EXPECT_EQ(among.gain_queries, own.gain_queries);
    EXPECT_EQ(among.search_complete, own.search_complete);
    ++compared;
  }
  EXPECT_GE(compared * 30, 12u * excov::test::sweep(30));
  EXPECT_GT(goals, 0u);
}

TEST(GoalSelection, FinishingGoalIsTheBestSampledCoverageAndReusesTheU1Search) {
  // Fully known maps (no frontier, so U1 finds no goal and its search runs
  // whole). The finishing goal maximises C(s|S) exp(-lambda l) over the
  // sampled reachable states: with every state sampled, it is the brute-force
  // argmax over the naive fixed point's states (ties: lower cost, then key
  // order); with a few sampled, select_coverage_goal_among on the U1 search
  // equals a fresh select_coverage_goal.
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  const KeyBox volume{{-6, -6, -1}, {6, 6, 2}};
  const KeyBox map_box{{-12, -12, -5}, {12, 12, 6}};
  excov::SearchScratch sc, fresh_sc;
  excov::QueryScratch qs(t);
  std::size_t goals = 0;
  const auto seeds = excov::test::sweep_seeds(6);
  for (const std::uint32_t seed : seeds) {
    // Free, with random full-height pillars (none within 2 voxels of the
    // start, so that it can move), inside a shell of random occupied voxels
    // beyond the volume: faces to see, and detours around the pillars.
    VoxelMap m(t.voxel_size_um());
    std::mt19937 rng(seed);
    std::vector<bool> pillar(static_cast<std::size_t>(map_box.max.x - map_box.min.x + 1) * (map_box.max.y - map_box.min.y + 1));
    for (int y = map_box.min.y; y <= map_box.max.y; ++y)
      for (int x = map_box.min.x; x <= map_box.max.x; ++x)
        pillar[static_cast<std::size_t>(y - map_box.min.y) * (map_box.max.x - map_box.min.x + 1) + (x - map_box.min.x)] =
            std::max(std::abs(x), std::abs(y)) > 2 && rng() % 100 < 4 + seed;
    for (int z = map_box.min.z; z <= map_box.max.z; ++z)
      for (int y = map_box.min.y; y <= map_box.max.y; ++y)
        for (int x = map_box.min.x; x <= map_box.max.x; ++x) {
          const bool inside = std::abs(x) <= 8 && std::abs(y) <= 8 && z >= -2 && z <= 3;
          const bool solid = inside ? pillar[static_cast<std::size_t>(y - map_box.min.y) * (map_box.max.x - map_box.min.x + 1) + (x - map_box.min.x)]
                                    : rng() % 100 < 30;
          m.set_label({x, y, z}, solid ? Label::kOccupied : Label::kFree);
        }
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    excov::GoalOptions o;
    o.lambda_per_s = 0.1 + 0.05 * seed;
    const std::uint32_t min_faces = seed % 3;
    const FreeSpace<VoxelMap> space{m, volume, lat};
    const auto u1 = excov::select_goal(space, a, o, sc, qs);
    ASSERT_FALSE(u1.goal) << "seed " << seed;
    ASSERT_TRUE(u1.search_complete);
    // The reference: every reachable state but a, by the naive costs.
    const auto ref = fixed_point(m, volume, a);
    const auto all = excov::select_coverage_goal_among(space, o, static_cast<std::uint32_t>(ref.size()), min_faces, seed, sc, qs);
    std::optional<LatticeState> best;
    double best_u = 0;
    std::uint64_t best_cost = 0;
    for (const auto& [s, c] : ref) {  // key order
      if (s == a) continue;
      const auto cov = excov::coverage_gain(m, t, s, qs);
      if (!cov || cov.value() < min_faces || cov.value() == 0) continue;
      const double u = cov.value() * std::exp(-o.lambda_per_s * static_cast<double>(c) / 1000.0);
      if (!best || u > best_u || (u == best_u && c < best_cost)) best = s, best_u = u, best_cost = c;
    }
    ASSERT_EQ(all.goal.has_value(), best.has_value()) << "seed " << seed;
    if (best) {
      EXPECT_EQ(*all.goal, *best) << "seed " << seed;
      EXPECT_EQ(all.utility, best_u);
      EXPECT_EQ(all.cost_ms, best_cost);
      ++goals;
    }
    EXPECT_EQ(all.states_settled, ref.size());
    // A few sampled: the same draw from the reused search as from a fresh one.
    for (const std::uint32_t samples : {1u, 5u, 40u}) {
      const auto reused = excov::select_coverage_goal_among(space, o, samples, min_faces, seed + samples, sc, qs);
      const auto again = excov::select_coverage_goal(space, a, o, samples, min_faces, seed + samples, fresh_sc, qs);
      ASSERT_EQ(reused.goal.has_value(), again.goal.has_value()) << "seed " << seed << " samples " << samples;
      if (reused.goal) {
        EXPECT_EQ(*reused.goal, *again.goal);
        EXPECT_EQ(reused.utility, again.utility);
        EXPECT_EQ(reused.gain, again.gain);
      }
      EXPECT_EQ(reused.gain_queries, std::min<std::size_t>(samples, ref.size() - 1));
    }
  }
  EXPECT_EQ(goals, seeds.size());  // every map has faces to see: the comparison is not of empty choices
}

TEST(GoalSelection, FarGoalsSeeUnknownSpaceThroughAGapTheBodyDoesNotPass) {
  // A known room closed by occupied walls but for a tunnel of one voxel
  // through its +x wall, three voxels long; beyond it, unknown space inside
  // the flight volume. The tunnel's last voxel is the only frontier voxel,
  // and no position the body fits in is within candidate_reach of it: the
  // paper's candidates are none. Every reachable state as a candidate (far
  // goals) finds the states that look down the tunnel: the choice is the
  // brute-force argmax of I(s) exp(-lambda l) over the naive fixed point's
  // states (ties: lower cost, then key order), and a threshold above the
  // best gain leaves no goal.
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  const std::int32_t reach = excov::candidate_reach(lat);
  const KeyBox volume{{-8, -8, -4}, {14, 8, 4}};
  VoxelMap m(t.voxel_size_um());
  for (int z = -4; z <= 4; ++z)
    for (int y = -8; y <= 8; ++y)
      for (int x = -8; x <= 6; ++x) {
        const bool room = x >= -5 && x <= 3 && std::abs(y) <= 5 && std::abs(z) <= 2;
        const bool tunnel = x >= 4 && y == 0 && z == 0;
        m.set_label({x, y, z}, room || tunnel ? Label::kFree : Label::kOccupied);
      }
  // x >= 7 stays unknown.
  const LatticeState a{{-2, 0, 0}, YawBin(4)};
  const FreeSpace<VoxelMap> space{m, volume, lat, true, a.position};
  excov::SearchScratch sc;
  excov::QueryScratch qs(t);
  excov::GoalOptions o;
  o.lambda_per_s = 0.2;
  const auto ref = fixed_point(m, volume, a);
  // No reachable position is near the frontier voxel (6, 0, 0).
  std::int32_t nearest = 1 << 30;
  for (const auto& [s, c] : ref) nearest = std::min(nearest, std::max({6 - s.position.x, std::abs(s.position.y), std::abs(s.position.z)}));
  ASSERT_GT(nearest, reach);
  const auto paper = excov::select_goal(space, a, o, sc, qs);
  EXPECT_FALSE(paper.goal);
  EXPECT_EQ(paper.candidates_seen, 0u);
  o.frontier_candidates = false;
  const auto far = excov::select_goal(space, a, o, sc, qs);
  std::optional<LatticeState> best;
  double best_u = 0;
  std::uint64_t best_cost = 0;
  std::uint32_t best_gain = 0, max_gain = 0;
  std::size_t seeing = 0;
  const excov::GainView<VoxelMap> in_volume{m, volume};  // I(s) counts unknown space inside the volume only
  for (const auto& [s, c] : ref) {  // key order
    if (s == a) continue;
    const auto g = excov::information_gain(in_volume, t, s, qs);
    if (!g || g.value() == 0) continue;
    ++seeing;
    max_gain = std::max(max_gain, g.value());
    const double u = g.value() * std::exp(-o.lambda_per_s * static_cast<double>(c) / 1000.0);
    if (!best || u > best_u || (u == best_u && c < best_cost)) best = s, best_u = u, best_cost = c, best_gain = g.value();
  }
  ASSERT_TRUE(best);  // some state looks down the tunnel
  ASSERT_TRUE(far.goal);
  EXPECT_EQ(*far.goal, *best);
  EXPECT_EQ(far.utility, best_u);
  EXPECT_EQ(far.gain, best_gain);
  EXPECT_EQ(far.cost_ms, best_cost);
  std::printf("far goals: %zu of %zu reachable states see unknown space, the best %u voxels\n", seeing, ref.size(), max_gain);
  o.min_gain = max_gain;  // a goal needs more than the best there is
  const auto none = excov::select_goal(space, a, o, sc, qs);
  EXPECT_FALSE(none.goal);
  EXPECT_TRUE(none.search_complete);
  EXPECT_EQ(none.states_settled, ref.size());
  // The coverage planner: without far goals it stops at once; with them it
  // flies toward the same goal (its caches change no choice), and the
  // replan says so.
  excov::PlannerOptions po;
  po.goal.lambda_per_s = o.lambda_per_s;
  po.path = excov::PathRule::kCoverage;
  po.volume = volume;
  po.finish_samples = 0;
  po.far_min_gain = 0;
  po.far_goals = false;
  excov::ExplorationPlanner without(lat, po);
  EXPECT_FALSE(without.next(m, a));
  EXPECT_EQ(without.stop().text, "no reachable candidate goal has I(s) > 0");
  po.far_goals = true;
  excov::ExplorationPlanner with(lat, po);
  ASSERT_TRUE(with.next(m, a));
  ASSERT_TRUE(with.goal());
  EXPECT_EQ(*with.goal(), *best);
  const std::string solver = with.timings().back().solver;
  EXPECT_EQ(solver.substr(solver.size() - 6), " (far)");
  EXPECT_GT(with.timings().back().far_ms, 0);
  po.far_min_gain = max_gain;
  excov::ExplorationPlanner above(lat, po);
  EXPECT_FALSE(above.next(m, a));
  EXPECT_EQ(above.stop().text, "no reachable candidate goal has I(s) > 0, no reachable state has I(s) > " + std::to_string(max_gain));
  // Unknown space outside the flight volume is nothing to learn: with the
  // volume ending at the tunnel's mouth, the states that look down the
  // tunnel see only unknown voxels outside it (the map itself still calls
  // them unknown), so there is no far goal and the planner stops.
  const KeyBox to_mouth{volume.min, {6, volume.max.y, volume.max.z}};
  ASSERT_GT(excov::information_gain(m, t, *best, qs).value(), 0u);
  EXPECT_EQ(excov::information_gain(excov::GainView<VoxelMap>{m, to_mouth}, t, *best, qs).value(), 0u);
  o.min_gain = 0;
  const auto outside = excov::select_goal(FreeSpace<VoxelMap>{m, to_mouth, lat, true, a.position}, a, o, sc, qs);
  EXPECT_FALSE(outside.goal);
  EXPECT_EQ(outside.states_settled, ref.size());  // the same reachable states: the volume cut only unknown space
  po.volume = to_mouth;
  po.far_min_gain = 0;
  excov::ExplorationPlanner inside(lat, po);
  EXPECT_FALSE(inside.next(m, a));
  EXPECT_EQ(inside.stop().text, "no reachable candidate goal has I(s) > 0, no reachable state has I(s) > 0");
}

TEST(GoalSelection, NothingLeftToExploreStops) {
  // A closed, fully known room: no frontier voxel, so no goal.
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  VoxelMap m(t.voxel_size_um());
  for (int z = -4; z <= 4; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x)
        m.set_label({x, y, z}, std::max({std::abs(x), std::abs(y), std::abs(z)}) >= 4 ? Label::kOccupied : Label::kFree);
  excov::SearchScratch sc;
  excov::QueryScratch qs(t);
  const LatticeState a{{0, 0, 0}, YawBin(0)};
  const auto g = excov::select_goal(FreeSpace<VoxelMap>{m, {{-6, -6, -4}, {6, 6, 4}}, lat, true, a.position}, a, {}, sc, qs);
  EXPECT_FALSE(g.goal);
  EXPECT_EQ(g.candidates_seen, 0u);
  // Unknown space outside the flight volume is no frontier either: a known
  // free box whose unknown surroundings lie outside the volume has no goal;
  // widen the volume by one voxel and its -x side becomes a frontier.
  VoxelMap open(t.voxel_size_um());
  for (int z = -2; z <= 2; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x) open.set_label({x, y, z}, Label::kFree);
  const KeyBox tight{{-6, -6, -2}, {6, 6, 2}};
  EXPECT_FALSE(excov::select_goal(FreeSpace<VoxelMap>{open, tight, lat, true, a.position}, a, {}, sc, qs).goal);
  const KeyBox wider{{-7, -6, -2}, {6, 6, 2}};
  const auto g2 = excov::select_goal(FreeSpace<VoxelMap>{open, wider, lat, true, a.position}, a, {}, sc, qs);
  ASSERT_TRUE(g2.goal);
  EXPECT_GT(g2.gain, 0u);
}

TEST(TourGoals, EachClusterViewpointIsTheBruteForceBestOfItsCubeAndTheTourVisitsEveryGoalOnce) {
  // The tour's exploration goals against brute force: every frontier
  // candidate of the full search evaluated exactly, grouped by cube, the
  // best I(s) of each (above the thresholds; ties to the state settled
  // first). With the fraction filter, the goals kept are exactly those of
  // at least that fraction of the best.
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  const KeyBox volume{{-10, -10, -2}, {10, 10, 3}};
  excov::SearchScratch sc, far_sc, ref;
  excov::QueryScratch qs(t);
  std::size_t clusters = 0, multi = 0;
  for (const std::uint32_t seed : excov::test::sweep_seeds(20)) {
    const VoxelMap m = explored_near_start(seed);
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    const FreeSpace<VoxelMap> space{m, volume, lat, true, a.position};
    excov::GoalOptions o;
    o.min_gain = seed % 3 * 10;
    for (const double fraction : {0.0, 0.5}) {
      excov::TourGoalOptions to;
      to.cluster_voxels = 2 + static_cast<std::int32_t>(seed % 3);
      to.explore_min_gain = seed % 2 * 15;
      to.explore_fraction = fraction;
      to.far_goals = false;
      excov::TourMemory memory;
      const excov::TourChoice c = excov::select_tour_goal(space, a, o, to, seed, memory, sc, far_sc, qs);
      // The reference.
      excov::dijkstra(space, a, o.max_cost_ms, ref);
      struct Best {
        LatticeState s;
        std::uint32_t gain;
        std::uint64_t cost;
      };
      std::map<std::uint64_t, Best> best;
      std::vector<std::uint8_t> cells;
      const excov::GainView<VoxelMap> view{m, volume};
      const std::uint32_t floor = std::max(o.min_gain, to.explore_min_gain);
      for (const std::uint32_t n : ref.settled_order()) {
        const SearchNode& node = ref.node(n);
        if (node.parent == SearchNode::kNoParent) continue;
        if (!excov::near_frontier(m, node.state.position, excov::candidate_reach(lat), volume, cells)) continue;
        const auto g = excov::information_gain(view, t, node.state, qs);
        ASSERT_TRUE(g);
        if (g.value() <= floor) continue;
        const auto key = excov::detail::cluster_key(node.state.position, to.cluster_voxels, excov::TourGoalKind::kExplore);
        const auto it = best.find(key);
        if (it == best.end() || g.value() > it->second.gain) best[key] = {node.state, g.value(), node.cost};
      }
      // The coarse distances between goals: stopping once the targets are
      // settled changes none of theirs.
      const excov::detail::CoarseDistances coarse(ref, lat);
      std::vector<std::uint32_t> targets;
      for (const auto& [k, b] : best) targets.push_back(coarse.cube_of(b.s.position));
      for (const auto& [k, b] : best) {
        const auto all = coarse.from(b.s.position), some = coarse.from(b.s.position, targets);
        for (const std::uint32_t c : targets) EXPECT_EQ(coarse.at(some, c), coarse.at(all, c)) << "seed " << seed;
      }
      std::uint32_t top = 0;
      for (const auto& [k, b] : best) top = std::max(top, b.gain);
      std::erase_if(best, [&](const auto& kv) { return kv.second.gain < fraction * top; });
      // Without exploration goals the tour would turn to coverage goals.
      std::size_t explore_goals = 0;
      std::set<std::uint64_t> seen;
      for (const excov::TourGoal& g : c.goals) {
        EXPECT_TRUE(seen.insert(g.cluster).second) << "seed " << seed << ": a cluster twice";
        if (g.kind != excov::TourGoalKind::kExplore) continue;
        ++explore_goals;
        const auto it = best.find(g.cluster);
        ASSERT_NE(it, best.end()) << "seed " << seed << ": a cluster the reference does not keep";
        EXPECT_EQ(g.state, it->second.s) << "seed " << seed;
        EXPECT_EQ(g.value, it->second.gain) << "seed " << seed;
        EXPECT_EQ(g.cost_ms, it->second.cost) << "seed " << seed;
      }
      EXPECT_EQ(explore_goals, best.size()) << "seed " << seed << ", fraction " << fraction;
      if (!c.goals.empty()) {
        EXPECT_EQ(*c.choice.goal, c.goals.front().state);
        EXPECT_EQ(c.choice.cost_ms, c.goals.front().cost_ms);
        // The memory holds the order just flown.
        ASSERT_EQ(memory.order.size(), c.goals.size());
        for (std::size_t k = 0; k < c.goals.size(); ++k) EXPECT_EQ(memory.order[k], c.goals[k].cluster);
      }
      clusters += best.size();
      multi += best.size() > 1;
    }
  }
  // Enough happened to mean something: maps with several clusters to order.
  EXPECT_GE(multi * 2, excov::test::sweep(20));
  std::printf("tour goals: %zu clusters, %zu choices among several\n", clusters, multi);
}
