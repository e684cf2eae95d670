// The lattice and its searches against a naive fixed point
// (support/lattice_reference.hpp: every state of a box, every primitive,
// relaxed until nothing changes), on random maps of the tiny table.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <queue>
#include <random>
#include <set>

#include "excov/planner/detail/bucket_queue.hpp"
#include "excov/planner/free_space.hpp"
#include "excov/planner/lattice.hpp"
#include "excov/planner/lattice_search.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/lattice_reference.hpp"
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
using excov::test::fixed_point;
using excov::test::random_map;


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

