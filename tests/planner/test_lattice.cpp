// The lattice and its searches against a naive fixed point written here
// (every state of a box, every primitive, relaxed until nothing changes),
// and goal selection's lazy U1 against the exhaustive evaluation, on random
// maps of the tiny table.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <queue>
#include <random>
#include <set>

#include "excov/planner/detail/bucket_queue.hpp"
#include "excov/planner/exploration_planner.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/free_space.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/planner/lattice_search.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/plain_map.hpp"
#include "support/tiny_lattice.hpp"
#include "support/sweep.hpp"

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

// A random map over `box`: free with probability p_free, else occupied or unknown.
VoxelMap random_map(std::uint32_t seed, const KeyBox& box, double p_free, double p_occupied) {
  VoxelMap m(fx().tables.voxel_size_um());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x) {
        const double r = u(rng);
        if (r < p_free) m.set_label({x, y, z}, Label::kFree);
        else if (r < p_free + p_occupied) m.set_label({x, y, z}, Label::kOccupied);
      }
  return m;
}

// The naive reference: costs of every state of `volume` from `source`, by
// relaxing every edge of every state until nothing changes. An edge is
// usable when its end is in the volume and every swath voxel is free.
std::map<LatticeState, std::uint64_t> fixed_point(const VoxelMap& m, const KeyBox& volume, LatticeState source) {
  const auto& tv = fx().tables.view();
  std::map<LatticeState, std::uint64_t> cost{{source, 0}};
  for (bool changed = true; changed;) {
    changed = false;
    const auto snapshot = cost;
    for (const auto& [s, c] : snapshot) {
      for (std::uint32_t p = tv.primitive_begin(s.yaw.value()); p < tv.yaws()[s.yaw.value()].primitive_end; ++p) {
        const auto& r = tv.primitives()[p];
        const LatticeState t{{s.position.x + r.dx, s.position.y + r.dy, s.position.z + r.dz}, YawBin(r.end_yaw)};
        if (!volume.contains(t.position)) continue;
        bool ok = true;
        for (const auto& v : tv.swath_of(p)) ok = ok && m.label({s.position.x + v.dx, s.position.y + v.dy, s.position.z + v.dz}) == Label::kFree;
        if (!ok) continue;
        const auto it = cost.find(t);
        if (it == cost.end() || c + r.cost_ms < it->second) {
          cost[t] = c + r.cost_ms;
          changed = true;
        }
      }
    }
  }
  return cost;
}

}  // namespace

TEST(Lattice, SuccessorsArePrimitivesAndPredecessorsInvertThem) {
  const auto& lat = fx().lattice;
  std::size_t into = 0;
  for (std::uint16_t y = 0; y < lat.yaw_count(); ++y) {
    const auto [first, last] = lat.moves_from(YawBin(y));
    EXPECT_LT(first, last);
    for (std::uint32_t p = first.value(); p < last.value(); ++p) {
      EXPECT_EQ(lat.primitive(PrimitiveId(p)).start_yaw, y);
      const LatticeState s{{3, -2, 1}, YawBin(y)};
      EXPECT_EQ(lat.unapply(lat.apply(s, PrimitiveId(p)), PrimitiveId(p)), s);
    }
    for (const PrimitiveId p : lat.moves_into(YawBin(y))) EXPECT_EQ(lat.primitive(p).end_yaw, y);
    into += lat.moves_into(YawBin(y)).size();
  }
  EXPECT_EQ(into, fx().tables.view().primitives().size());
  // Tiny config: 1 m/s, so a 0.1 m move costs 100 ms: 1000 um per ms; the
  // costs are rounded up, so no move is faster.
  EXPECT_LE(lat.max_speed_um_per_ms(), 1000.0);
  EXPECT_GT(lat.max_speed_um_per_ms(), 990.0);
  EXPECT_FALSE(lat.body().empty());
}

TEST(Lattice, DijkstraEqualsTheNaiveFixedPointOnRandomMaps) {
  const auto& lat = fx().lattice;
  const KeyBox volume{{-6, -6, -1}, {6, 6, 2}};
  const KeyBox map_box{{-9, -9, -4}, {9, 9, 5}};
  std::size_t compared = 0, ties[2] = {0, 0};  // [forward, backward]
  excov::SearchScratch sc;
  for (const std::uint32_t seed : excov::test::sweep_seeds(12)) {
    const VoxelMap m = random_map(seed, map_box, 0.80 + 0.015 * seed, 0.05);
    const LatticeState src{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % 16))};
    const auto ref = fixed_point(m, volume, src);
    const FreeSpace<VoxelMap> space{m, volume, lat};
    excov::dijkstra(space, src, excov::kUnreachable - 1, sc);
    std::size_t settled = 0;
    for (std::uint32_t i : sc.settled_order()) {
      const auto& n = sc.node(i);
      ++settled;
      ASSERT_TRUE(ref.count(n.state)) << "seed " << seed;
      EXPECT_EQ(n.cost, ref.at(n.state)) << "seed " << seed;
      EXPECT_TRUE(volume.contains(n.state.position));
    }
    EXPECT_EQ(settled, ref.size()) << "seed " << seed;
    // Settled in nondecreasing cost, ties in key order: deterministic. The
    // same for the backward search.
    for (const bool reversed : {false, true}) {
      if (reversed) excov::backward(space, src, excov::kUnreachable - 1, sc);
      std::size_t& tied = ties[reversed];
      for (std::size_t k = 1; k < sc.settled_order().size(); ++k) {
        const auto& a = sc.node(sc.settled_order()[k - 1]);
        const auto& b = sc.node(sc.settled_order()[k]);
        EXPECT_TRUE(a.cost < b.cost || (a.cost == b.cost && a.state < b.state)) << "seed " << seed << (reversed ? " backward" : "");
        tied += a.cost == b.cost;
      }
    }
    compared += ref.size();
  }
  // Not vacuous: states of equal cost, whose order the tie rule decides.
  EXPECT_GT(ties[0], 100u);
  EXPECT_GT(ties[1], 100u);
  EXPECT_GT(compared, 2000u * excov::test::sweep(12) / 12);  // states per map: the comparison is not of tiny searches
}

// The searches' bucket queue against a binary heap (std::priority_queue):
// a Dijkstra-like run (each pop pushes keys 1 .. span - 1 above it, items
// repeating, several at the first key), reset with items left over, and
// spans that are and are not powers of two. The same (key, item) sequence.
TEST(Lattice, BucketQueuePopsInKeyThenItemOrderAsAHeap) {
  excov::detail::BucketQueue<std::uint32_t> q;
  std::mt19937 rng(17);
  std::size_t popped = 0, ties = 0;
  for (const std::uint32_t span : {2u, 7u, 64u, 449u}) {
    for (int run = 0; run < 3; ++run) {
      const std::uint64_t first = run == 0 ? 0 : 1000u * run + span;
      q.reset(span, first);
      std::priority_queue<std::pair<std::uint64_t, std::uint32_t>, std::vector<std::pair<std::uint64_t, std::uint32_t>>,
                          std::greater<>>
          ref;
      for (int i = 0; i < 5; ++i) {
        const std::uint32_t item = rng() % 50;
        q.push(first, item);
        ref.push({first, item});
      }
      std::uint64_t last_key = first;
      for (int step = 0; step < 3000 && !ref.empty(); ++step) {
        ASSERT_FALSE(q.empty());
        const auto got = q.pop();
        ASSERT_EQ(got, ref.top()) << "span " << span << " run " << run << " step " << step;
        ties += step > 0 && got.first == last_key;
        last_key = got.first;
        ref.pop();
        ++popped;
        // The queue grows (1.5 pushes a pop), then drains a while; the
        // items left are there when the next run resets it.
        const int pushes = step < 2500 ? 1 + static_cast<int>(rng() % 2) : 0;
        for (int i = 0; i < pushes; ++i) {
          const std::uint64_t key = got.first + 1 + rng() % (span - 1);
          const std::uint32_t item = rng() % 50;
          q.push(key, item);
          ref.push({key, item});
        }
      }
      EXPECT_EQ(q.empty(), ref.empty());
    }
  }
  EXPECT_EQ(popped, 4u * 3u * 3000u);
  EXPECT_GT(ties, 1000u);  // many pops share a key: the item order is tested
}

TEST(Lattice, PathsReplayAndBackwardAndAStarAgreeWithDijkstra) {
  const auto& lat = fx().lattice;
  const KeyBox volume{{-6, -6, -1}, {6, 6, 2}};
  const VoxelMap m = random_map(77, {{-9, -9, -4}, {9, 9, 5}}, 0.93, 0.03);
  const FreeSpace<VoxelMap> space{m, volume, lat};
  const LatticeState a{{0, 0, 0}, YawBin(0)};
  excov::SearchScratch fwd, bwd, star;
  excov::dijkstra(space, a, excov::kUnreachable - 1, fwd);
  std::mt19937 rng(3);
  std::size_t checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const auto& goal = fwd.node(fwd.settled_order()[rng() % fwd.settled_order().size()]).state;
    const std::uint64_t c = fwd.cost(goal);
    // The path flies real primitives, each usable, ending at the goal, costing c.
    LatticeState s = a;
    std::uint64_t sum = 0;
    for (const PrimitiveId p : fwd.path(goal)) {
      ASSERT_EQ(lat.primitive(p).start_yaw, s.yaw.value());
      EXPECT_TRUE(space.usable(s, p));
      sum += lat.primitive(p).cost_ms;
      s = lat.apply(s, p);
    }
    EXPECT_EQ(s, goal);
    EXPECT_EQ(sum, c);
    EXPECT_EQ(excov::astar(space, a, goal, star), c);
    // l(a, goal) from the backward search over reversed edges.
    excov::backward(space, goal, excov::kUnreachable - 1, bwd);
    EXPECT_EQ(bwd.cost(a), c);
    s = a;
    for (const PrimitiveId p : bwd.path(a)) s = lat.apply(s, p);
    EXPECT_EQ(s, goal);
    ++checked;
  }
  EXPECT_EQ(checked, 40u);
  // A cost bound stops the search there.
  excov::dijkstra(space, a, 500, fwd);
  for (std::uint32_t i : fwd.settled_order()) EXPECT_LE(fwd.node(i).cost, 500u);
}

// A scratch tells its searches apart by a 16-bit stamp in each node, and
// clears the stamps when theirs wraps: across the wrap, what a search 65,536
// searches earlier left must not read as reached, and a full search must
// answer as in a fresh scratch. On the scratch's own index and on a shared
// one (the planner's, with its edge cache).
TEST(Lattice, ScratchReusedPastItsStampWrapForgetsEarlierSearches) {
  const auto& lat = fx().lattice;
  const KeyBox volume{{-6, -6, -1}, {6, 6, 2}};
  const VoxelMap m = random_map(1, {{-9, -9, -4}, {9, 9, 5}}, 1.0, 0.0);  // all free
  for (const bool shared : {false, true}) {
    SCOPED_TRACE(shared ? "on a shared index, through its edge cache" : "on the scratch's own index");
    excov::StateIndex index(lat);
    excov::EdgeCache cache(lat, index);
    const FreeSpace<VoxelMap> space{m, volume, lat, false, {}, shared ? &cache : nullptr};
    const LatticeState a{{0, 0, 0}, YawBin(0)}, b{{2, 0, 0}, YawBin(3)};
    excov::SearchScratch sc, fresh;
    excov::dijkstra(space, a, excov::kUnreachable - 1, sc);
    EXPECT_EQ(sc.index() == &index, shared);
    std::vector<LatticeState> reached;
    for (std::uint32_t i : sc.settled_order())
      if (sc.node(i).state != b) reached.push_back(sc.node(i).state);
    ASSERT_GT(reached.size(), 1000u);
    EXPECT_EQ(cache.size(), shared ? sc.settled_order().size() : 0u);  // every settled state's moves are known
    // Searches of b alone (cost bound 0), past the wrap of the stamp.
    std::size_t checked = 0;
    for (std::uint32_t k = 1; k <= 65536 + 8; ++k) {
      excov::dijkstra(space, b, 0, sc);
      if (k < 65536 - 8) continue;
      ASSERT_EQ(sc.expanded(), 1u);
      EXPECT_EQ(sc.cost(b), 0u);
      for (const LatticeState& s : reached) ASSERT_EQ(sc.find(s), nullptr) << "search " << k;
      ++checked;
    }
    EXPECT_EQ(checked, 17u);
    excov::dijkstra(space, b, excov::kUnreachable - 1, sc);
    excov::dijkstra(FreeSpace<VoxelMap>{m, volume, lat}, b, excov::kUnreachable - 1, fresh);
    ASSERT_EQ(sc.settled_order().size(), fresh.settled_order().size());
    for (std::size_t k = 0; k < fresh.settled_order().size(); ++k) {
      const SearchNode& x = sc.node(sc.settled_order()[k]);
      const SearchNode& y = fresh.node(fresh.settled_order()[k]);
      ASSERT_EQ(x.state, y.state);
      EXPECT_EQ(x.cost, y.cost);
      EXPECT_EQ(sc.cost(y.state), y.cost);
    }
  }
}

// Searches on a shared StateIndex through its EdgeCache (the planner's
// way: successors and predecessors from the index, usability from the
// cache) against the same searches on a scratch's own index without a
// cache, over maps that change between rounds (the cache invalidated as the
// planner does, so its ids and their neighbours outlive the changes) with
// the MAV's body exempt somewhere each round (states near it bypass the
// cached answers, not the ids): the same settled states in the same order,
// costs, parents and moves, and find() for every state of the volume,
// reached or not; forward, backward, toward a second state, A*. One scratch
// alternates between the two ways.
TEST(Lattice, SearchesOnASharedIndexAndItsEdgeCacheEqualSearchesWithout) {
  const auto& lat = fx().lattice;
  const KeyBox area{{-12, -12, -4}, {12, 12, 4}}, volume{{-8, -8, -2}, {8, 8, 2}};
  VoxelMap m = random_map(11, area, 0.97, 0.02);
  (void)m.take_label_changes();
  excov::StateIndex index(lat);
  excov::EdgeCache cache(lat, index);
  excov::SearchScratch by_state, on_ids, mixed;
  std::mt19937 rng(21);
  auto coord = [&](int lo, int hi) { return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1)); };
  auto same = [&](const excov::SearchScratch& want, const excov::SearchScratch& got, const char* what) {
    SCOPED_TRACE(what);
    ASSERT_EQ(got.settled_order().size(), want.settled_order().size());
    for (std::size_t k = 0; k < want.settled_order().size(); ++k) {
      const SearchNode& x = want.node(want.settled_order()[k]);
      const SearchNode& y = got.node(got.settled_order()[k]);
      ASSERT_EQ(y.state, x.state) << k;
      ASSERT_EQ(y.cost, x.cost) << k;
      ASSERT_EQ(y.parent == SearchNode::kNoParent, x.parent == SearchNode::kNoParent) << k;
      if (x.parent != SearchNode::kNoParent) {
        ASSERT_EQ(got.node(y.parent).state, want.node(x.parent).state) << k;
        ASSERT_EQ(y.via, x.via) << k;
      }
    }
    for (int z = volume.min.z; z <= volume.max.z; ++z)
      for (int y = volume.min.y; y <= volume.max.y; ++y)
        for (int x = volume.min.x; x <= volume.max.x; ++x)
          for (std::uint16_t yaw = 0; yaw < lat.yaw_count(); ++yaw) {
            const LatticeState s{{x, y, z}, YawBin(yaw)};
            const SearchNode* a = want.find(s);
            const SearchNode* b = got.find(s);
            ASSERT_EQ(a == nullptr, b == nullptr) << s.position.x << "," << s.position.y << "," << s.position.z;
            if (a) {
              ASSERT_EQ(b->settled, a->settled);
              ASSERT_EQ(b->cost, a->cost);
            }
            ASSERT_EQ(got.path(s), want.path(s));
          }
  };
  std::size_t settled = 0, numbered = 0;
  for (int round = 0; round < 8; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    // The MAV at the start, or elsewhere.
    const VoxelKey mav{coord(-4, 4), coord(-4, 4), coord(-1, 1)};
    const LatticeState a{round % 3 ? mav : VoxelKey{coord(-6, 6), coord(-6, 6), coord(-1, 1)},
                         YawBin(static_cast<std::uint16_t>(rng() % lat.yaw_count()))};
    const FreeSpace<VoxelMap> plain{m, volume, lat, true, mav}, cached{m, volume, lat, true, mav, &cache};
    // Whole, bounded by a cost, and toward a second state within a budget.
    const std::uint64_t bound = round % 2 ? excov::kUnreachable - 1 : 600;
    excov::dijkstra(plain, a, bound, by_state);
    excov::dijkstra(cached, a, bound, on_ids);
    same(by_state, on_ids, "dijkstra");
    excov::dijkstra(plain, a, bound, mixed);
    same(by_state, mixed, "dijkstra on its own index, the mixed scratch");
    excov::dijkstra(cached, a, bound, mixed);
    same(by_state, mixed, "dijkstra on the shared index, the mixed scratch");
    settled += by_state.settled_order().size();
    for (const std::uint32_t i : on_ids.settled_order()) numbered += index.find(on_ids.node(i).state) == i && on_ids.node(i).id == i;
    excov::backward(plain, a, bound, by_state);
    excov::backward(cached, a, bound, on_ids);
    same(by_state, on_ids, "backward");
    if (by_state.settled_order().size() > 1) {
      excov::dijkstra(plain, a, bound, by_state);
      const LatticeState b = by_state.node(by_state.settled_order()[by_state.settled_order().size() / 2]).state;
      const std::uint64_t budget = by_state.cost(b) * 3 / 2;
      excov::dijkstra_toward(plain, a, b, budget, by_state);
      excov::dijkstra_toward(cached, a, b, budget, on_ids);
      same(by_state, on_ids, "dijkstra_toward");
      excov::backward_toward(plain, b, a, budget, by_state);
      excov::backward_toward(cached, b, a, budget, on_ids);
      same(by_state, on_ids, "backward_toward");
      const std::uint64_t l = excov::astar(plain, a, b, by_state);
      EXPECT_EQ(excov::astar(cached, a, b, on_ids), l);
      EXPECT_EQ(on_ids.path(b), by_state.path(b));
    }
    // The map changes in a few places, any way, as the planner's scans do.
    for (int k = 0; k < 60; ++k) {
      const VoxelKey v{coord(area.min.x, area.max.x), coord(area.min.y, area.max.y), coord(area.min.z, area.max.z)};
      const auto r = rng() % 20;
      m.set_label(v, r < 17 ? Label::kFree : r < 19 ? Label::kOccupied : Label::kUnknown);
    }
    cache.invalidate(m.take_label_changes());
  }
  EXPECT_GT(settled, 2000u) << "the searches go somewhere";
  EXPECT_EQ(numbered, settled) << "the cached searches ran on the shared index's ids";
}

// dijkstra_toward and backward_toward (the budget region's searches) against
// the full searches: every state they keep has its full cost and comes in the
// full search's settled order, and they keep exactly the states whose cost
// plus the straight-line time to the other end is within the budget (to 1 ms,
// the bound's rounding), computed here in double.
TEST(Lattice, SearchesTowardASecondStateKeepTheBudgetsStatesExactlyAndInOrder) {
  const auto& lat = fx().lattice;
  const KeyBox volume{{-6, -6, -1}, {6, 6, 2}};
  const VoxelMap m = random_map(77, {{-9, -9, -4}, {9, 9, 5}}, 0.93, 0.03);
  const LatticeState a{{0, 0, 0}, YawBin(1)};
  const FreeSpace<VoxelMap> space{m, volume, lat, true, a.position};
  excov::SearchScratch full_f, full_b, f, b;
  excov::dijkstra(space, a, excov::kUnreachable - 1, full_f);
  ASSERT_GT(full_f.settled_order().size(), 100u);
  const double per_voxel_ms = lat.voxel_size_um() / lat.max_speed_um_per_ms();
  auto straight_ms = [&](VoxelKey p, VoxelKey q) {
    const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
    return std::sqrt(dx * dx + dy * dy + dz * dz) * per_voxel_ms;
  };
  std::size_t pruned_states = 0;  // states within the budget the bound ruled out
  // Checks `pruned` against `full` for the far end `other` within `budget`.
  auto check = [&](const excov::SearchScratch& full, const excov::SearchScratch& pruned, LatticeState other,
                   std::uint64_t budget) {
    std::map<LatticeState, std::size_t> rank;
    for (const auto i : full.settled_order()) rank.emplace(full.node(i).state, rank.size());
    std::size_t last = 0, kept = 0, within = 0;
    for (const auto i : pruned.settled_order()) {
      const LatticeState s = pruned.node(i).state;
      ASSERT_TRUE(rank.count(s));
      EXPECT_TRUE(kept == 0 || rank[s] > last) << "out of the full search's order";
      last = rank[s];
      EXPECT_EQ(pruned.node(i).cost, full.cost(s));
      EXPECT_LE(static_cast<double>(pruned.node(i).cost) + straight_ms(s.position, other.position), budget + 1.0);
      ++kept;
    }
    for (const auto i : full.settled_order()) {
      const SearchNode& n = full.node(i);
      if (n.cost > budget) continue;
      ++within;
      if (static_cast<double>(n.cost) + straight_ms(n.state.position, other.position) + 1.0 <= budget) {
        EXPECT_NE(pruned.cost(n.state), excov::kUnreachable) << "a state the budget allows was pruned";
      }
    }
    pruned_states += within - kept;
  };
  std::mt19937 rng(5);
  for (int trial = 0; trial < 12; ++trial) {
    const LatticeState goal = full_f.node(full_f.settled_order()[1 + rng() % (full_f.settled_order().size() - 1)]).state;
    const std::uint64_t l = full_f.cost(goal), budget = l * (2 + trial % 3) / 2;  // 1, 1.5 and 2 times l
    SCOPED_TRACE("trial " + std::to_string(trial));
    excov::dijkstra_toward(space, a, goal, budget, f);
    check(full_f, f, goal, budget);
    EXPECT_EQ(f.cost(goal), l);
    excov::backward(space, goal, excov::kUnreachable - 1, full_b);
    excov::backward_toward(space, goal, a, budget, b);
    check(full_b, b, a, budget);
    EXPECT_EQ(b.cost(a), l);
    // The ellipse l(a, s) + l(s, goal) <= budget lies in both.
    for (const auto i : full_f.settled_order()) {
      const LatticeState s = full_f.node(i).state;
      if (full_b.cost(s) != excov::kUnreachable && full_f.cost(s) + full_b.cost(s) <= budget) {
        EXPECT_EQ(f.cost(s), full_f.cost(s));
        EXPECT_EQ(b.cost(s), full_b.cost(s));
      }
    }
  }
  EXPECT_GT(pruned_states, 0u) << "the straight-line bound never pruned: the test shows nothing";
}

TEST(Lattice, UnknownBlocksAndTheStartBodyIsFree) {
  const auto& lat = fx().lattice;
  VoxelMap m(fx().tables.voxel_size_um());  // all unknown
  const LatticeState a{{0, 0, 0}, YawBin(0)};
  excov::SearchScratch sc;
  excov::dijkstra(FreeSpace<VoxelMap>{m, excov::kKeyRange, lat}, a, excov::kUnreachable - 1, sc);
  EXPECT_EQ(sc.expanded(), 1u);  // nowhere to go: every swath is unknown
  // With the body exempt, turning in place is possible (its swath is the body).
  const FreeSpace<VoxelMap> exempt{m, excov::kKeyRange, lat, true, a.position};
  excov::dijkstra(exempt, a, excov::kUnreachable - 1, sc);
  std::set<VoxelKey> positions;
  for (std::uint32_t i : sc.settled_order()) positions.insert(sc.node(i).state.position);
  EXPECT_EQ(positions, (std::set<VoxelKey>{a.position}));
  EXPECT_EQ(sc.expanded(), lat.yaw_count());
  // Known free space ahead opens straight moves, inside the volume only.
  for (int x = -3; x <= 8; ++x)
    for (int y = -3; y <= 3; ++y)
      for (int z = -2; z <= 2; ++z) m.set_label({x, y, z}, Label::kFree);
  const FreeSpace<VoxelMap> boxed{m, {{-1, -1, -1}, {3, 1, 1}}, lat, true, a.position};
  excov::dijkstra(boxed, a, excov::kUnreachable - 1, sc);
  bool moved = false;
  for (std::uint32_t i : sc.settled_order()) {
    EXPECT_TRUE(boxed.volume.contains(sc.node(i).state.position));
    moved = moved || sc.node(i).state.position.x > 0;
  }
  EXPECT_TRUE(moved);
}

// The planners exempt the body only where it holds a voxel not known free
// (so that the edge cache need not bypass the states around the MAV): where
// it is all free, the exemption changes no edge's answer.
TEST(Lattice, TheExemptionOfABodyStandingInFreeSpaceChangesNothing) {
  const auto& lat = fx().lattice;
  std::size_t edges = 0, differ = 0;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const KeyBox box{{-14, -14, -4}, {14, 14, 4}};
    VoxelMap m = random_map(seed, box, 0.9, 0.05);
    const VoxelKey p{0, 0, 0};
    for (const auto& b : lat.body()) m.set_label(p + VoxelKey{b.dx, b.dy, b.dz}, Label::kFree);
    ASSERT_FALSE(excov::body_needs_exemption(m, lat, p));
    const FreeSpace<VoxelMap> exempt{m, box, lat, true, p}, plain{m, box, lat, false, p};
    for (int x = -6; x <= 6; x += 2)
      for (int y = -6; y <= 6; y += 2)
        for (int z = -2; z <= 2; z += 2)
          for (std::uint16_t yaw = 0; yaw < lat.yaw_count(); ++yaw) {
            const LatticeState s{{x, y, z}, YawBin(yaw)};
            const auto [first, last] = lat.moves_from(s.yaw);
            for (std::uint32_t q = first.value(); q < last.value(); ++q, ++edges)
              EXPECT_EQ(exempt.usable(s, PrimitiveId(q)), plain.usable(s, PrimitiveId(q)));
          }
    // One body voxel unknown: now the exemption matters, and it opens moves.
    m.set_label(p + VoxelKey{lat.body()[0].dx, lat.body()[0].dy, lat.body()[0].dz}, Label::kUnknown);
    EXPECT_TRUE(excov::body_needs_exemption(m, lat, p));
    const FreeSpace<VoxelMap> exempt2{m, box, lat, true, p}, plain2{m, box, lat, false, p};
    for (std::uint16_t yaw = 0; yaw < lat.yaw_count(); ++yaw) {
      const auto [first, last] = lat.moves_from(YawBin(yaw));
      for (std::uint32_t q = first.value(); q < last.value(); ++q)
        differ += exempt2.usable({p, YawBin(yaw)}, PrimitiveId(q)) != plain2.usable({p, YawBin(yaw)}, PrimitiveId(q));
    }
  }
  EXPECT_GT(edges, 10000u);
  EXPECT_GT(differ, 0u) << "an unknown body voxel should block some move the exemption opens";
}

TEST(Lattice, UsableThroughTheMapsCursorEqualsLabelByLabel) {
  // VoxelMap is a CursorMap, so FreeSpace reads swaths through its cursor;
  // PlainMap has labels only: both must agree on every edge, with the start
  // body exempt and without.
  const auto& lat = fx().lattice;
  std::size_t edges = 0, usable = 0;
  for (std::uint32_t seed = 1; seed <= 2; ++seed) {
    const KeyBox box{{-14, -14, -4}, {14, 14, 4}};
    const VoxelMap m = random_map(seed, box, 0.93, 0.04);
    const excov::test::PlainMap plain{m};
    for (const bool exempt : {false, true}) {
      const FreeSpace<VoxelMap> fast{m, box, lat, exempt, {0, 0, 0}};
      const FreeSpace<excov::test::PlainMap> slow{plain, box, lat, exempt, {0, 0, 0}};
      for (int z = -2; z <= 2; ++z)
        for (int y = -11; y <= 11; ++y)
          for (int x = -11; x <= 11; ++x)
            for (std::uint16_t k = 0; k < fx().tables.yaw_count(); ++k) {
              const LatticeState s{{x, y, z}, YawBin(k)};
              const auto [first, last] = lat.moves_from(s.yaw);
              for (PrimitiveId p = first; p.value() < last.value(); p = PrimitiveId(p.value() + 1)) {
                const bool u = fast.usable_uncached(s, p);
                ASSERT_EQ(u, slow.usable_uncached(s, p)) << "seed " << seed << " state " << x << "," << y << "," << z;
                ++edges;
                usable += u;
              }
            }
    }
  }
  EXPECT_GT(usable, 0u);  // both answers occur
  EXPECT_LT(usable, edges);
}

TEST(GoalSelection, LazyU1EqualsExhaustiveEvaluation) {
  const auto& lat = fx().lattice;
  const auto& t = fx().tables;
  const KeyBox volume{{-10, -10, -2}, {10, 10, 3}};
  excov::SearchScratch sc;
  excov::QueryScratch qs(t);
  std::size_t lazy_queries[2] = {0, 0}, full_queries[2] = {0, 0}, found[2] = {0, 0}, floored[2] = {0, 0};  // [far, frontier]
  for (const std::uint32_t seed : excov::test::sweep_seeds(30)) {
    // Explored near the start, unknown further out.
    VoxelMap m(t.voxel_size_um());
    std::mt19937 rng(seed);
    const int r = 3 + static_cast<int>(seed % 5);
    for (int z = -2; z <= 3; ++z)
      for (int y = -10; y <= 10; ++y)
        for (int x = -10; x <= 10; ++x)
          if (std::max(std::abs(x), std::abs(y)) <= r) m.set_label({x, y, z}, rng() % 20 == 0 && std::abs(x) + std::abs(y) > 3 ? Label::kOccupied : Label::kFree);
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
  EXPECT_EQ(without.stop_reason(), "no reachable candidate goal has I(s) > 0");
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
  EXPECT_EQ(above.stop_reason(), "no reachable candidate goal has I(s) > 0, no reachable state has I(s) > " + std::to_string(max_gain));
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
  EXPECT_EQ(inside.stop_reason(), "no reachable candidate goal has I(s) > 0, no reachable state has I(s) > 0");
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
