// The NBVP-style planner (nbv_planner.hpp) on maps of the tiny table, every
// expectation recomputed here from the recorded tree and the definitions:
//  - every tree edge is a table primitive of its parent's yaw, its child is
//    lattice.apply(parent, primitive), its swath is known free (or the body
//    at the root) and its end in the volume, checked voxel by voxel here;
//  - costs, I(s) (of the unknown space inside the volume) and the branch
//    scores recomputed by brute force equal the
//    planner's; the tree stops growing where the rule says (horizon, a
//    branch worth flying, the largest tree, or nothing left to reach, the
//    last checked by trying every move of every node);
//  - the move is the first edge of the best-scoring branch;
//  - the same map and seed give the same tree, other seeds other trees;
//  - the rest of the best branch is re-inserted first after flying its edge;
//  - a fully known room: it stops, and says why;
//  - an exploration loop scanning a synthetic truth (Alg. 1 visibility) makes
//    progress, never flies an unusable or colliding move, and ends by itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "excov/planner/nbv_planner.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/synthetic_halls.hpp"
#include "support/tiny_lattice.hpp"

using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::NbvNode;
using excov::NbvOptions;
using excov::NbvPlanner;
using excov::PrimitiveId;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {

using excov::test::Halls;
using excov::test::kVolume;
using excov::test::kWorld;
using excov::test::scan;
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

// The map the MAV would have after looking around the start: the truth
// within `known` (Chebyshev in x and y) of the origin, unknown beyond.
VoxelMap known_around_start(const Halls& h, int known) {
  VoxelMap m(fx().tables.voxel_size_um());
  for (int z = kWorld.min.z; z <= kWorld.max.z; ++z)
    for (int y = -known; y <= known; ++y)
      for (int x = -known; x <= known; ++x) m.set_label({x, y, z}, h.label({x, y, z}));
  return m;
}

// Usable, from the definition: the end in the volume, and every swath voxel
// known free in the map or under the body standing at `root`.
bool usable(const VoxelMap& m, const KeyBox& volume, VoxelKey root, LatticeState s, PrimitiveId p) {
  const auto& lat = fx().lattice;
  const auto& r = lat.primitive(p);
  if (!volume.contains(s.position + VoxelKey{r.dx, r.dy, r.dz})) return false;
  for (const auto& v : lat.swath(p)) {
    const VoxelKey k = s.position + VoxelKey{v.dx, v.dy, v.dz};
    if (m.label(k) == Label::kFree) continue;
    bool body = false;
    for (const auto& b : lat.body()) body = body || root + VoxelKey{b.dx, b.dy, b.dz} == k;
    if (!body) return false;
  }
  return true;
}

// Checks the last tree of `p`, planned from `root` on `m` with `o`, against
// brute force; returns the best node's index by brute force (0: none).
// `seeded`: how many nodes the last best branch put in first.
std::uint32_t check_tree(const NbvPlanner& p, const VoxelMap& m, const NbvOptions& o, LatticeState root, std::size_t seeded = 0) {
  const auto& lat = fx().lattice;
  const auto& tree = p.tree();
  excov::QueryScratch qs(fx().tables);
  EXPECT_FALSE(tree.empty());
  if (tree.empty()) return 0;
  EXPECT_EQ(tree[0].state, root);
  EXPECT_EQ(tree[0].parent, NbvNode::kNoParent);
  EXPECT_EQ(tree[0].score, 0.0);
  std::set<LatticeState> states{root};
  std::uint32_t best = 0, first_worth = 0;
  for (std::uint32_t i = 1; i < tree.size(); ++i) {
    const NbvNode& n = tree[i];
    SCOPED_TRACE("node " + std::to_string(i));
    EXPECT_LT(n.parent, i);  // a parent precedes its children
    if (n.parent >= i) return 0;
    const NbvNode& par = tree[n.parent];
    const auto [first, last] = lat.moves_from(par.state.yaw);
    EXPECT_TRUE(n.via.value() >= first.value() && n.via.value() < last.value()) << "not a move of the parent's yaw";
    EXPECT_EQ(n.state, lat.apply(par.state, n.via));
    EXPECT_TRUE(usable(m, o.volume, root.position, par.state, n.via));
    EXPECT_TRUE(states.insert(n.state).second) << "a state twice in the tree";
    EXPECT_EQ(n.cost_ms, par.cost_ms + lat.primitive(n.via).cost_ms);
    // I(s) of unknown space inside the flight volume only (GainView).
    const auto gain = excov::information_gain(excov::GainView<VoxelMap>{m, o.volume}, fx().tables, n.state, qs);
    EXPECT_TRUE(gain);
    // A state looked from before gains nothing.
    EXPECT_EQ(n.gain, p.looked_from().contains(n.state) ? 0u : gain ? gain.value() : 0u);
    const double want = par.score + n.gain * std::exp(-o.lambda_per_s * static_cast<double>(n.cost_ms) / 1000.0);
    EXPECT_DOUBLE_EQ(n.score, want);
    if (n.score > tree[best].score) best = i;
    if (!first_worth && n.score > o.min_gain) first_worth = i;
  }
  // Where the growth stops: at the horizon once a branch is worth flying,
  // at the largest tree, or when no move of any node reaches a new state.
  const std::size_t size = tree.size() - 1;
  EXPECT_LE(size, std::max(o.max_tree_nodes, o.tree_nodes));
  bool every_move_tried = true;
  for (const NbvNode& n : tree) {
    const auto [first, last] = lat.moves_from(n.state.yaw);
    for (auto q = first.value(); q < last.value(); ++q)
      if (usable(m, o.volume, root.position, n.state, PrimitiveId(q)) && !states.count(lat.apply(n.state, PrimitiveId(q))))
        every_move_tried = false;
  }
  EXPECT_EQ(p.exhausted(), every_move_tried);
  if (!p.exhausted()) {
    const std::size_t want = first_worth ? std::max<std::size_t>({o.tree_nodes, first_worth, seeded}) : o.max_tree_nodes;
    EXPECT_EQ(size, std::min<std::size_t>(want, o.max_tree_nodes));
  }
  return tree[best].score > o.min_gain ? best : 0;
}

// The branch to `node` from the root, in flight order, from the parents.
std::vector<PrimitiveId> branch_to(const std::vector<NbvNode>& tree, std::uint32_t node) {
  std::vector<PrimitiveId> out;
  for (; node != 0; node = tree[node].parent) out.push_back(tree[node].via);
  std::reverse(out.begin(), out.end());
  return out;
}

using Fingerprint = std::vector<std::tuple<LatticeState, std::uint32_t, std::uint32_t>>;
Fingerprint fingerprint(const NbvPlanner& p) {
  Fingerprint f;
  for (const auto& n : p.tree()) f.emplace_back(n.state, n.parent, n.via.value());
  return f;
}

}  // namespace

TEST(NbvPlanner, TreeIsUsablePrimitivesScoresRecomputeAndTheMoveIsTheBestBranchsFirstEdge) {
  const auto& lat = fx().lattice;
  std::size_t planned = 0, grew_past_horizon = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Halls h(seed);
    const VoxelMap m = known_around_start(h, 3 + static_cast<int>(seed % 4));
    NbvOptions o;
    o.volume = kVolume;
    o.seed = seed;
    o.lambda_per_s = 0.1 * (seed % 5);
    o.tree_nodes = 20 + 10 * (seed % 3);
    o.max_tree_nodes = 200;
    o.min_gain = seed % 2 ? 0 : 500;  // a high bar makes it grow past the horizon
    NbvPlanner p(lat, o);
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed % lat.yaw_count()))};
    const auto move = p.next(m, a);
    const std::uint32_t best = check_tree(p, m, o, a);
    EXPECT_EQ(p.replans(), 1u);
    ASSERT_EQ(p.timings().size(), 1u);
    EXPECT_EQ(p.timings()[0].solver, "nbv");
    EXPECT_GE(p.timings()[0].total_ms, p.timings()[0].goal_ms);
    if (p.tree().size() - 1 > o.tree_nodes) ++grew_past_horizon;
    if (!best) {
      EXPECT_FALSE(move);
      EXPECT_FALSE(p.stop().text.empty());
      continue;
    }
    ASSERT_TRUE(move);
    ++planned;
    EXPECT_EQ(p.best(), best);
    const auto branch = branch_to(p.tree(), best);
    EXPECT_EQ(p.branch(), branch);
    EXPECT_EQ(*move, branch.front());
    EXPECT_GT(p.scratch_bytes(), 0u);
  }
  EXPECT_GE(planned, 10u);
  EXPECT_GT(grew_past_horizon, 0u);  // the "grow on while nothing is worth it" rule was exercised
}

TEST(NbvPlanner, SameMapAndSeedSameTreeAndMoveOtherSeedsOtherTrees) {
  const auto& lat = fx().lattice;
  const Halls h(5);
  const VoxelMap m = known_around_start(h, 5);
  const LatticeState a{{0, 0, 0}, YawBin(2)};
  std::set<Fingerprint> trees;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    NbvOptions o;
    o.volume = kVolume;
    o.seed = seed;
    NbvPlanner p1(lat, o), p2(lat, o);
    const auto m1 = p1.next(m, a), m2 = p2.next(m, a);
    ASSERT_TRUE(m1 && m2);
    EXPECT_EQ(*m1, *m2);
    EXPECT_EQ(fingerprint(p1), fingerprint(p2));
    trees.insert(fingerprint(p1));
  }
  EXPECT_GE(trees.size(), 5u);  // the seed decides the tree
}

TEST(NbvPlanner, ReinsertsTheRestOfTheBestBranchFirst) {
  const auto& lat = fx().lattice;
  std::size_t seeded = 0;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Halls h(seed);
    const VoxelMap m = known_around_start(h, 5);
    NbvOptions o;
    o.volume = kVolume;
    o.seed = seed;
    NbvPlanner p(lat, o);
    LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed))};
    const auto move = p.next(m, a);
    ASSERT_TRUE(move);
    const auto branch = p.branch();
    a = lat.apply(a, *move);
    ASSERT_TRUE(p.next(m, a));  // the same map: every edge of the branch is still usable
    (void)check_tree(p, m, o, a, branch.size() - 1);
    // Nodes 1..k-1 are the branch's remaining edges, a chain from the root.
    ASSERT_GE(p.tree().size(), branch.size());
    for (std::size_t i = 1; i < branch.size(); ++i) {
      EXPECT_EQ(p.tree()[i].parent, i - 1);
      EXPECT_EQ(p.tree()[i].via, branch[i]);
    }
    seeded += branch.size() - 1;
    // Not flown (the MAV is still at the old root): nothing is seeded, so
    // the second tree is the one a fresh planner grows with the same random
    // numbers (seed + replan count).
    const LatticeState a0{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(seed))};
    NbvPlanner q(lat, o);
    ASSERT_TRUE(q.next(m, a0));
    ASSERT_TRUE(q.next(m, a0));
    NbvOptions o1 = o;
    o1.seed = o.seed + 1;
    NbvPlanner r(lat, o1);
    ASSERT_TRUE(r.next(m, a0));
    EXPECT_EQ(fingerprint(q), fingerprint(r));
  }
  EXPECT_GT(seeded, 8u);  // branches longer than one edge were seeded
}

TEST(NbvPlanner, StopsWhenEverythingReachableIsKnown) {
  const auto& lat = fx().lattice;
  // A closed room, known everywhere the frustums reach: no unknown voxel is
  // visible from anywhere, so every I(s) is 0.
  VoxelMap m(fx().tables.voxel_size_um());
  for (int z = -14; z <= 14; ++z)
    for (int y = -16; y <= 16; ++y)
      for (int x = -16; x <= 16; ++x)
        m.set_label({x, y, z}, std::max(std::abs(x), std::abs(y)) >= 4 || std::abs(z) >= 3 ? Label::kOccupied : Label::kFree);
  NbvOptions o;
  o.volume = {{-6, -6, 0}, {6, 6, 0}};  // one layer: fewer states than max_tree_nodes
  NbvPlanner p(lat, o);
  const LatticeState a{{0, 0, 0}, YawBin(0)};
  EXPECT_FALSE(p.next(m, a));
  EXPECT_EQ(check_tree(p, m, o, a), 0u);
  EXPECT_TRUE(p.exhausted());
  EXPECT_GT(p.tree().size(), 16u);  // it did reach states: turns in place at least
  for (const auto& n : p.tree()) EXPECT_EQ(n.gain, 0u);
  EXPECT_NE(p.stop().text.find("every state it could reach"), std::string::npos) << p.stop().text;
  EXPECT_TRUE(p.branch().empty());
  // The same with a smaller cut-off: it stops at the largest tree.
  o.tree_nodes = 10;
  o.max_tree_nodes = 30;
  NbvPlanner small(lat, o);
  EXPECT_FALSE(small.next(m, a));
  EXPECT_EQ(small.tree().size(), 31u);
  EXPECT_FALSE(small.exhausted());
  EXPECT_NE(small.stop().text.find("max_tree_nodes"), std::string::npos) << small.stop().text;
}

TEST(NbvPlanner, ExplorationLoopMakesProgressWithUsableMovesOnlyAndEndsByItself) {
  const auto& lat = fx().lattice;
  std::size_t stopped = 0;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Halls h(seed);
    VoxelMap m(fx().tables.voxel_size_um());
    NbvOptions o;
    o.volume = kVolume;
    o.seed = seed;
    NbvPlanner p(lat, o);
    LatticeState s{{-5, 0, 0}, YawBin(0)};
    // Before the first scan the MAV knows only where it stands.
    for (const auto& b : lat.body()) m.set_label(s.position + VoxelKey{b.dx, b.dy, b.dz}, Label::kFree);
    // Known free voxels of the volume, all or those of the second hall (x > 0).
    auto known_free = [&](int x0) {
      std::size_t n = 0;
      for (int z = kVolume.min.z; z <= kVolume.max.z; ++z)
        for (int y = kVolume.min.y; y <= kVolume.max.y; ++y)
          for (int x = std::max(x0, kVolume.min.x); x <= kVolume.max.x; ++x) n += m.label({x, y, z}) == Label::kFree;
      return n;
    };
    std::size_t truth_free = 0, truth_free_second = 0;
    for (int z = kVolume.min.z; z <= kVolume.max.z; ++z)
      for (int y = kVolume.min.y; y <= kVolume.max.y; ++y)
        for (int x = kVolume.min.x; x <= kVolume.max.x; ++x) {
          truth_free += !h.solid({x, y, z});
          truth_free_second += x > 0 && !h.solid({x, y, z});
        }
    double first_share = 0;
    std::set<VoxelKey> visited;
    std::vector<std::uint8_t> hidden;
    std::size_t steps = 0;
    for (; steps < 600; ++steps) {
      scan(m, h, s, hidden);
      p.observe(m, s);
      visited.insert(s.position);
      if (steps == 0) first_share = static_cast<double>(known_free(kVolume.min.x)) / static_cast<double>(truth_free);
      const auto move = p.next(std::as_const(m), s);
      if (!move) break;
      ASSERT_EQ(lat.primitive(*move).start_yaw, s.yaw.value());
      ASSERT_TRUE(usable(m, kVolume, s.position, s, *move)) << "step " << steps;
      for (const auto& v : lat.swath(*move)) ASSERT_FALSE(h.solid(s.position + VoxelKey{v.dx, v.dy, v.dz})) << "collides";
      s = lat.apply(s, *move);
    }
    EXPECT_EQ(p.replans(), steps + (steps < 600));
    // Progress: most of the free volume is known, well past the first
    // scan's, the second hall's too (seen through the door, or flown into).
    const double share = static_cast<double>(known_free(kVolume.min.x)) / static_cast<double>(truth_free);
    const double second = static_cast<double>(known_free(1)) / static_cast<double>(truth_free_second);
    std::printf("seed %u: %zu steps, %zu positions, %.1f %% of the free volume known (first scan %.1f %%, second hall %.1f %%), %s\n",
                seed, steps, visited.size(), 100 * share, 100 * first_share, 100 * second,
                steps < 600 ? p.stop().text.c_str() : "(step limit)");
    // Measured: 100 % of both for seeds 2 and 3; seed 1 ends at 99.2 % and
    // 98.4 % of the second hall (voxels behind its pillars that no state
    // the tree reaches sees). I(s) counts unknown space inside the volume
    // only, so nothing outside draws the MAV on.
    EXPECT_GE(share, seed == 1 ? 0.99 : 1.0);
    EXPECT_GT(share, first_share + 0.3);
    EXPECT_GE(second, seed == 1 ? 0.98 : 1.0);
    EXPECT_GT(visited.size(), 1u);
    if (steps < 600) {
      ++stopped;
      EXPECT_NE(p.stop().text.find("gain above 0"), std::string::npos);
    }
  }
  EXPECT_EQ(stopped, 3u);  // each exploration ended by itself
}

TEST(NbvPlanner, AStateLookedFromGainsNothingSoTheMavDoesNotTurnBackToIt) {
  // The worst case of what a look leaves unknown: a map no scan changes (no
  // observe()), so every I(s) stays what it was. Each move must still lead
  // towards a state not looked from yet, and once the reachable states with
  // I(s) > 0 have all been looked from, the exploration ends by itself. (Without
  // the rule it turns between two yaws in place until the step limit.)
  const auto& lat = fx().lattice;
  const Halls h(1);
  const VoxelMap m = known_around_start(h, 3);
  NbvOptions o;
  o.volume = {{-2, -2, 0}, {2, 2, 0}};  // one layer of 5 x 5 positions, 16 yaws each
  NbvPlanner p(lat, o);
  LatticeState s{{0, 0, 0}, YawBin(0)};
  std::set<LatticeState> looked;
  std::size_t steps = 0;
  for (; steps < 2000; ++steps) {
    looked.insert(s);
    const auto move = p.next(m, s);
    if (!move) break;
    const std::uint32_t best = check_tree(p, m, o, s);
    ASSERT_NE(best, 0u) << "step " << steps;
    EXPECT_FALSE(looked.count(p.tree()[best].state)) << "step " << steps << ": the best branch ends where the MAV has looked from";
    s = lat.apply(s, *move);
  }
  EXPECT_LT(steps, 2000u) << "no end by itself";
  EXPECT_EQ(p.looked_from().size(), looked.size());
  EXPECT_LE(looked.size(), 5u * 5u * 16u);
  std::printf("%zu steps, %zu states looked from: %s\n", steps, looked.size(), p.stop().text.c_str());
}

