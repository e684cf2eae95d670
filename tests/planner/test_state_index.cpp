// The planner's one state index (state_index.hpp) against std::unordered_map
// written beside it: ids in order of first use through many growths of its
// table, states clustered as searches ask for them and scattered, lookups
// of present and absent states, the successor and predecessor rows against
// the lattice's moves, the block lists against the positions, and StateSet
// against std::set.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <unordered_map>
#include <vector>

#include "excov/planner/state_index.hpp"
#include "support/tiny_lattice.hpp"

using excov::KeyBox;
using excov::LatticeState;
using excov::StateIndex;
using excov::VoxelKey;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

LatticeState random_state(std::mt19937& rng, int spread, int yaws) {
  const auto c = [&](int s) { return static_cast<int>(rng() % static_cast<unsigned>(2 * s + 1)) - s; };
  return {{c(spread), c(spread), c(spread / 4)}, YawBin(static_cast<std::uint16_t>(rng() % static_cast<unsigned>(yaws)))};
}
}  // namespace

TEST(StateIndex, IdsInOrderOfFirstUseAsAnUnorderedMapGivesThemThroughGrowth) {
  const auto& lat = fx().lattice;
  const int yaws = static_cast<int>(lat.yaw_count());
  StateIndex index(lat);
  std::unordered_map<LatticeState, std::uint32_t> ref;
  std::vector<LatticeState> by_id;
  std::mt19937 rng(5);
  std::size_t asked = 0;
  for (int round = 0; round < 30; ++round) {
    // Clustered near a walking centre (as a search asks) and scattered.
    const VoxelKey centre{static_cast<int>(rng() % 400) - 200, static_cast<int>(rng() % 400) - 200, static_cast<int>(rng() % 20) - 10};
    for (int k = 0; k < 4000; ++k, ++asked) {
      LatticeState s = random_state(rng, k % 3 ? 6 : 300, yaws);
      if (k % 3) s.position = s.position + centre;
      const auto [it, fresh] = ref.emplace(s, static_cast<std::uint32_t>(by_id.size()));
      if (fresh) by_id.push_back(s);
      ASSERT_EQ(index.id_of(s), it->second) << "round " << round;
    }
    ASSERT_EQ(index.size(), ref.size());
    for (std::uint32_t id = 0; id < by_id.size(); id += 7) ASSERT_EQ(index.state(id), by_id[id]);
    for (int k = 0; k < 2000; ++k) {
      const LatticeState s = random_state(rng, 320, yaws);
      const auto it = ref.find(s);
      ASSERT_EQ(index.find(s), it == ref.end() ? StateIndex::kNoId : it->second);
    }
  }
  EXPECT_GT(ref.size(), 50000u);  // many growths of the table (it starts at 4,096 slots)
  EXPECT_LT(ref.size(), asked);   // and states asked again
  EXPECT_GT(index.bytes(), ref.size() * sizeof(LatticeState));
}

TEST(StateIndex, SuccessorsAndPredecessorsAreTheLatticesMovesAndBlocksHoldTheirPositions) {
  const auto& lat = fx().lattice;
  StateIndex index(lat);
  std::mt19937 rng(9);
  for (int k = 0; k < 3000; ++k) {
    const LatticeState s = random_state(rng, 40, static_cast<int>(lat.yaw_count()));
    const std::uint32_t id = index.id_of(s);
    const auto [first, last] = lat.moves_from(s.yaw);
    const std::uint32_t mk = static_cast<std::uint32_t>(rng() % (last.value() - first.value()));
    const LatticeState t = lat.apply(s, excov::PrimitiveId(first.value() + mk));
    // Asked twice: the second answer comes from the row.
    ASSERT_EQ(index.successor(id, mk, t), index.id_of(t));
    ASSERT_EQ(index.successor(id, mk, t), index.find(t));
    const auto into = lat.moves_into(s.yaw);
    const std::uint32_t j = static_cast<std::uint32_t>(rng() % into.size());
    const LatticeState f = lat.unapply(s, into[j]);
    ASSERT_EQ(index.predecessor(id, j, f), index.id_of(f));
    ASSERT_EQ(index.predecessor(id, j, f), index.find(f));
  }
  // for_each_near: every id positioned in the box, each once, and only ids
  // of the blocks that meet it (small boxes walk blocks, large ones the lists).
  for (const KeyBox box : {KeyBox{{-3, -5, -2}, {9, 2, 1}}, KeyBox{{-60, -60, -20}, {60, 60, 20}}, KeyBox{{100, 100, 0}, {101, 101, 0}}}) {
    std::multiset<std::uint32_t> seen;
    index.for_each_near(box, [&](std::uint32_t id) { seen.insert(id); });
    const KeyBox blocks{StateIndex::block_of(box.min), StateIndex::block_of(box.max)};
    std::size_t inside = 0;
    for (std::uint32_t id = 0; id < index.size(); ++id) {
      const VoxelKey p = index.state(id).position;
      ASSERT_EQ(seen.count(id), blocks.contains(StateIndex::block_of(p)) ? 1u : 0u) << id;
      inside += box.contains(p);
    }
    if (box.min.x == -3) {
      EXPECT_GT(inside, 0u);
    }
  }
}

TEST(StateIndex, AStateSetIsASetOfStates) {
  const auto& lat = fx().lattice;
  StateIndex index(lat);
  excov::StateSet set(index);
  std::set<LatticeState> ref;
  std::mt19937 rng(13);
  for (int k = 0; k < 20000; ++k) {
    const LatticeState s = random_state(rng, 30, static_cast<int>(lat.yaw_count()));
    if (k % 3 == 0) {
      set.insert(s);
      ref.insert(s);
    } else {
      index.id_of(s);  // the index grows beside the set
    }
    const LatticeState q = random_state(rng, 32, static_cast<int>(lat.yaw_count()));
    ASSERT_EQ(set.contains(q), ref.count(q) == 1);
    const std::uint32_t id = index.find(q);
    if (id != StateIndex::kNoId) {
      ASSERT_EQ(set.contains(id), ref.count(q) == 1);
    }
  }
  EXPECT_EQ(set.size(), ref.size());
}
