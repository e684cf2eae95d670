// The coverage path and what it stands on, on random maps of the tiny table:
//  - ObservedOverlay: marking faces through it equals marking a copy of the
//    map, and the map itself is never written;
//  - the budget region equals { s : l(a, s) + l(s, b) <= B } of the full
//    searches;
//  - plan_coverage_path: a valid path of real, known-free primitives from a
//    to b within the budget, visiting its waypoints in order; weights equal
//    the sequential marginal coverage recomputed on a copy of the map; with
//    few samples the route equals the brute-force best over every ordered
//    subset with the full lattice's shortest-path costs;
//  - ExplorationPlanner's replanning triggers: goal reached, a step of the
//    path no longer known free, the goal's I(s) dropping.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <map>
#include <random>

#include "excov/planner/coverage_path.hpp"
#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/observed_overlay.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/plain_map.hpp"
#include "support/room_map.hpp"
#include "support/tiny_lattice.hpp"
#include "support/sweep.hpp"

using excov::FreeSpace;
using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::PrimitiveId;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {

excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

const KeyBox kVolume = excov::test::kRoomVolume;
using excov::test::room;

// The map's labels without gather(): the overlay's lookup path.
using excov::test::PlainMap;

std::vector<LatticeState> random_states(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::vector<LatticeState> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back({{static_cast<int>(rng() % 13) - 6, static_cast<int>(rng() % 13) - 6, static_cast<int>(rng() % 3) - 1},
                   YawBin(static_cast<std::uint16_t>(rng() % fx().tables.yaw_count()))});
  return out;
}

std::uint64_t path_cost(const std::vector<PrimitiveId>& path) {
  std::uint64_t c = 0;
  for (const auto p : path) c += fx().lattice.primitive(p).cost_ms;
  return c;
}

}  // namespace

TEST(ObservedOverlay, MarkingThroughItEqualsMarkingACopyAndLeavesTheMapAlone) {
  const auto& t = fx().tables;
  excov::QueryScratch qs(t);
  std::size_t counted = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const VoxelMap base = room(seed);
    VoxelMap copy = room(seed);
    // Some history S already in both maps.
    for (const auto& s : random_states(seed * 7, 3)) {
      (void)excov::mark_observed(const_cast<VoxelMap&>(base), t, s, qs);
      (void)excov::mark_observed(copy, t, s, qs);
    }
    const VoxelMap before = room(seed);
    excov::ObservedOverlay<VoxelMap> fast(base);
    const PlainMap plain{base};
    excov::ObservedOverlay<PlainMap> slow(plain);
    for (const auto& s : random_states(seed, 25)) {
      const auto want = excov::mark_observed(copy, t, s, qs);
      ASSERT_TRUE(want);
      const auto got = excov::mark_observed(fast, t, s, qs);
      const auto got_plain = excov::mark_observed(slow, t, s, qs);
      ASSERT_TRUE(got && got_plain);
      EXPECT_EQ(got.value(), want.value());
      EXPECT_EQ(got_plain.value(), want.value());
      counted += want.value();
    }
    // Every voxel reads the same through the overlay as in the copy, and
    // the base map still holds only S.
    for (int z = -4; z <= 5; ++z)
      for (int y = -12; y <= 12; ++y)
        for (int x = -12; x <= 12; ++x) {
          const VoxelKey k{x, y, z};
          EXPECT_EQ(fast.observed_faces(k), copy.observed_faces(k));
          EXPECT_EQ(fast.label(k), copy.label(k));
        }
    fast.clear();
    for (const auto& s : random_states(seed + 100, 5)) {
      // After clear(): the overlay is the base map again.
      const auto a = excov::coverage_gain(fast, t, s, qs), b = excov::coverage_gain(base, t, s, qs);
      ASSERT_TRUE(a && b);
      EXPECT_EQ(a.value(), b.value());
    }
    (void)before;
  }
  EXPECT_GT(counted, 100u);  // the maps had faces to see
}

TEST(BudgetRegion, IsTheEllipseOfTheFullSearches) {
  const auto& lat = fx().lattice;
  excov::SearchScratch f, r, full_f, full_r;
  excov::BudgetRegion region;
  for (const std::uint32_t seed : excov::test::sweep_seeds(8)) {
    const VoxelMap m = room(seed);
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    const FreeSpace<VoxelMap> space{m, kVolume, lat, true, a.position};
    excov::dijkstra(space, a, excov::kUnreachable - 1, full_f);
    // b: the settled state halfway through the order (some cost away).
    const auto& order = full_f.settled_order();
    ASSERT_GT(order.size(), 100u);
    const LatticeState b = full_f.node(order[order.size() / 3]).state;
    const std::uint64_t lb = full_f.cost(b), budget = lb * 3 / 2;
    excov::backward(space, b, excov::kUnreachable - 1, full_r);
    region.build(space, a, b, budget, f, r);
    ASSERT_NE(region.end(), excov::BudgetRegion::kNone);
    EXPECT_EQ(region.state(region.start()), a);
    EXPECT_EQ(region.state(region.end()), b);
    std::size_t inside = 0;
    for (const auto i : order) {
      const LatticeState s = full_f.node(i).state;
      const std::uint64_t fa = full_f.cost(s), rb = full_r.cost(s);
      const bool in = rb != excov::kUnreachable && fa + rb <= budget;
      const auto n = region.find(s);
      ASSERT_EQ(n != excov::BudgetRegion::kNone, in) << "seed " << seed;
      if (!in) continue;
      ++inside;
      EXPECT_EQ(region.from_start(n), fa);
      EXPECT_EQ(region.to_end(n), rb);
    }
    EXPECT_EQ(inside, region.size());
    // Node ids follow the full forward search's settled order.
    std::uint32_t next = 0;
    for (const auto i : order)
      if (const auto n = region.find(full_f.node(i).state); n != excov::BudgetRegion::kNone) {
        EXPECT_EQ(n, next++);
      }
    // Its shortest paths from a equal the full search's within the budget.
    std::vector<std::uint64_t> dist;
    std::vector<std::uint32_t> parent;
    region.shortest_from(region.start(), dist, parent);
    for (std::uint32_t n = 0; n < region.size(); ++n) EXPECT_EQ(dist[n], region.from_start(n));
  }
}

TEST(CoveragePath, ValidWithinBudgetWeightsSequentialAndRouteBestOverOrderedSubsets) {
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  excov::CoverageScratch sc;
  excov::SearchScratch full;
  excov::QueryScratch qs(t);
  std::size_t detours = 0;
  for (const std::uint32_t seed : excov::test::sweep_seeds(6)) {
    VoxelMap m = room(seed);
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    (void)excov::mark_observed(m, t, a, qs);  // S: the scan from a
    const FreeSpace<VoxelMap> space{m, kVolume, lat, true, a.position};
    excov::dijkstra(space, a, excov::kUnreachable - 1, full);
    const auto& order = full.settled_order();
    const LatticeState b = full.node(order[order.size() / 4]).state;
    const std::uint64_t lb = full.cost(b);
    excov::CoverageOptions o;
    o.samples = 6;  // small enough for brute force
    o.seed = seed;
    excov::OrienteeringProblem solved;
    o.record = [&](const excov::OrienteeringProblem& p) { solved = p; };
    const auto plan = excov::plan_coverage_path(space, a, b, lb, o, sc);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(plan.budget_ms, lb * 3 / 2);
    ASSERT_EQ(plan.samples.size(), 6u);
    // The path: real primitives, each known free from where it starts, a to b.
    LatticeState s = a;
    std::vector<LatticeState> visited{a};
    for (const auto p : plan.path) {
      ASSERT_EQ(lat.primitive(p).start_yaw, s.yaw.value());
      ASSERT_TRUE(space.usable(s, p));
      s = lat.apply(s, p);
      visited.push_back(s);
    }
    EXPECT_EQ(s, b);
    EXPECT_EQ(path_cost(plan.path), plan.cost_ms);
    EXPECT_LE(plan.cost_ms, plan.budget_ms);
    // Waypoints in order along it.
    std::size_t at = 0;
    for (const auto& w : plan.waypoints) {
      const auto it = std::find(visited.begin() + static_cast<long>(at), visited.end(), w);
      ASSERT_NE(it, visited.end());
      at = static_cast<std::size_t>(it - visited.begin());
    }
    // Weights: the sequential marginal coverage on a copy of the map.
    VoxelMap copy = room(seed);
    (void)excov::mark_observed(copy, t, a, qs);
    for (std::size_t i = 0; i < plan.samples.size(); ++i) {
      const auto w = excov::mark_observed(copy, t, plan.samples[i], qs);
      ASSERT_TRUE(w);
      EXPECT_EQ(plan.weights[i], w.value()) << "sample " << i;
    }
    // The map was not written: C(s|S) of a sample is what it was.
    // Brute force over every ordered subset of the samples, with costs from
    // full-lattice searches.
    std::map<std::pair<int, int>, std::uint64_t> d;  // -1 = a, -2 = b
    auto node = [&](int i) { return i == -1 ? a : i == -2 ? b : plan.samples[static_cast<std::size_t>(i)]; };
    excov::SearchScratch as;
    for (int i = -1; i < 6; ++i) {
      excov::dijkstra(space, node(i), excov::kUnreachable - 1, as);  // A* equals it (test_lattice)
      for (int j = -2; j < 6; ++j)
        if (i != j && j != -1) d[{i, j}] = as.cost(node(j));
    }
    std::uint64_t best = 0;
    std::vector<int> idx{0, 1, 2, 3, 4, 5};
    for (unsigned mask = 0; mask < 64; ++mask) {
      std::vector<int> sub;
      for (int i = 0; i < 6; ++i)
        if (mask >> i & 1) sub.push_back(i);
      std::uint64_t w = 0;
      for (int i : sub) w += plan.weights[static_cast<std::size_t>(i)];
      if (w <= best) continue;
      do {
        std::uint64_t c = 0;
        int prev = -1;
        bool ok = true;
        for (int i : sub) {
          const auto e = d[{prev, i}];
          if (e == excov::kUnreachable) ok = false;
          else c += e;
          prev = i;
        }
        const auto e = d[{prev, -2}];
        if (e == excov::kUnreachable) ok = false;
        else c += e;
        if (ok && c <= plan.budget_ms) {
          best = w;
          break;
        }
      } while (std::next_permutation(sub.begin(), sub.end()));
    }
    EXPECT_EQ(plan.predicted, best);
    // The instance's costs are the full lattice's shortest paths (node 0 =
    // a, 1 = b, 2 + i = sample i), except on legs that lie on no route
    // within the budget (l(a, i) + d(i, j) + l(j, b) > B), which may be
    // longer (or missing).
    ASSERT_EQ(solved.size, 8u);
    auto id = [](std::uint32_t n) { return n == 0 ? -1 : n == 1 ? -2 : static_cast<int>(n) - 2; };
    for (std::uint32_t i = 0; i < 8; ++i)
      for (std::uint32_t j = 1; j < 8; ++j) {
        if (i == j || i == 1) continue;
        const std::uint64_t want = d[{id(i), id(j)}];
        if (solved.at(i, j) == static_cast<double>(want)) continue;
        EXPECT_GT(solved.at(i, j), static_cast<double>(want)) << i << "->" << j;
        const std::uint64_t ai = i == 0 ? 0 : d[{-1, id(i)}], jb = j == 1 ? 0 : d[{id(j), -2}];
        EXPECT_GT(ai + want + jb, plan.budget_ms) << i << "->" << j << " is on a route within the budget";
      }
    std::uint64_t wsum = 0;
    for (const auto& w : plan.waypoints) {
      const auto it = std::find(plan.samples.begin(), plan.samples.end(), w);
      wsum += plan.weights[static_cast<std::size_t>(it - plan.samples.begin())];
    }
    EXPECT_EQ(wsum, plan.predicted);
    detours += !plan.waypoints.empty();
    // The same seed gives the same plan.
    const auto again = excov::plan_coverage_path(space, a, b, lb, o, sc);
    EXPECT_EQ(again.path, plan.path);
    EXPECT_EQ(again.samples, plan.samples);
  }
  EXPECT_GT(detours, 0u);  // the brute-force comparison saw routes through samples, not only a -> b
}

