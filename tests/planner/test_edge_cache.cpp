// The edge cache (edge_cache.hpp): a cached edge is usable exactly when the
// swath check says so, over random maps changed between the queries (the
// body exemption included), and a change forgets exactly the moves whose
// swath box meets it.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <span>
#include <vector>

#include "excov/planner/edge_cache.hpp"
#include "excov/planner/free_space.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_lattice.hpp"

using excov::EdgeCache;
using excov::KeyBox;
using excov::LatticeState;
using excov::VoxelKey;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }
}  // namespace

TEST(EdgeCache, AgreesWithTheSwathCheckAcrossMapChanges) {
  const auto& lat = fx().lattice;
  std::mt19937 rng(7);
  excov::VoxelMap m(fx().tables.voxel_size_um());
  // Larger than the body exemption's reach around the MAV, so most states are cached.
  const KeyBox area{{-28, -28, -6}, {28, 28, 6}}, volume{{-22, -22, -2}, {22, 22, 2}};
  auto random_label = [&] {
    const auto r = rng() % 100;
    return r < 97 ? excov::Label::kFree : r < 99 ? excov::Label::kUnknown : excov::Label::kOccupied;
  };
  for (int z = area.min.z; z <= area.max.z; ++z)
    for (int y = area.min.y; y <= area.max.y; ++y)
      for (int x = area.min.x; x <= area.max.x; ++x) m.set_label({x, y, z}, random_label());
  (void)m.take_label_changes();
  excov::StateIndex index(lat);
  EdgeCache cache(lat, index);
  auto coord = [&](const KeyBox& b, int a) {
    const int lo = a == 0 ? b.min.x : a == 1 ? b.min.y : b.min.z, hi = a == 0 ? b.max.x : a == 1 ? b.max.y : b.max.z;
    return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1));
  };
  // The same states every round, so most answers come from the cache and a
  // stale entry would show.
  std::vector<LatticeState> pool;
  for (int i = 0; i < 300; ++i)
    pool.push_back({{coord(volume, 0), coord(volume, 1), coord(volume, 2)}, YawBin(static_cast<std::uint16_t>(rng() % fx().tables.yaw_count()))});
  std::size_t checked = 0, usable = 0, kept = 0, dropped = 0, kept_beyond_full_drop = 0, kept_beyond_blocks = 0;
  for (int round = 0; round < 20; ++round) {
    const VoxelKey mav{coord(volume, 0), coord(volume, 1), coord(volume, 2)};
    const excov::FreeSpace<excov::VoxelMap> cached{m, volume, lat, true, mav, &cache}, plain{m, volume, lat, true, mav};
    for (int q = 0; q < 600; ++q) {
      const LatticeState s = pool[rng() % pool.size()];
      const auto [first, last] = lat.moves_from(s.yaw);
      const excov::PrimitiveId p(first.value() + static_cast<std::uint32_t>(rng() % (last.value() - first.value())));
      const bool want = plain.usable(s, p);
      ASSERT_EQ(cached.usable(s, p), want) << "round " << round << ", query " << q;
      ++checked;
      usable += want;
      // All moves at once (what the searches ask) give the same answers.
      const LatticeState u = pool[rng() % pool.size()];
      std::vector<excov::PrimitiveId> all_cached, all_plain;
      cached.for_each_usable(u, [&](excov::PrimitiveId m) { all_cached.push_back(m); });
      for (std::uint32_t m = lat.moves_from(u.yaw).first.value(); m < lat.moves_from(u.yaw).second.value(); ++m)
        if (plain.usable(u, excov::PrimitiveId(m))) all_plain.push_back(excov::PrimitiveId(m));
      ASSERT_EQ(all_cached, all_plain) << "round " << round << ", query " << q;
    }
    // Between rounds the map changes in a few places, as a scan would: any
    // way (round 0 mod 3); only by unknown or occupied voxels becoming free
    // (1 mod 3: most of a scan), where the cache keeps what it knew usable
    // and must learn which unusable edges opened, in the freed 4^3 cells
    // only; or only by unknown voxels becoming occupied (2 mod 3), which
    // changes no answer: the cache keeps everything.
    const int kind = round % 3;
    // Unknown voxels are few: the last kind draws until 20 of them are occupied.
    for (int k = 0, occupied = 0; kind == 2 ? occupied < 20 && k < 100000 : k < 200; ++k) {
      const VoxelKey v{coord(area, 0), coord(area, 1), coord(area, 2)};
      const excov::Label now = m.label(v);
      if (kind == 0) {
        m.set_label(v, random_label());
      } else if (kind == 1 && now != excov::Label::kFree) {
        m.set_label(v, excov::Label::kFree);
      } else if (kind == 2 && now == excov::Label::kUnknown) {
        m.set_label(v, excov::Label::kOccupied);
        ++occupied;
      }
    }
    const std::size_t before = cache.size(), moves_before = cache.known_moves();
    const excov::LabelChanges changes = m.take_label_changes();
    ASSERT_FALSE(changes.changed.empty()) << "round " << round;
    EXPECT_EQ(kind != 0, changes.left_free.empty()) << "round " << round;
    EXPECT_EQ(kind == 2, changes.freed.empty()) << "round " << round;
    if (kind == 1) {  // what dropping everything near the changes would keep, and the unusable moves of their blocks
      EdgeCache full = cache, blockwise = cache;
      full.invalidate(std::span<const KeyBox>(changes.changed));
      blockwise.invalidate(changes.left_free, changes.changed);
      cache.invalidate(changes);
      ASSERT_GE(cache.size(), full.size());
      ASSERT_GE(cache.known_moves(), blockwise.known_moves());
      kept_beyond_full_drop += cache.size() - full.size();
      kept_beyond_blocks += cache.known_moves() - blockwise.known_moves();
    } else {
      cache.invalidate(changes);
    }
    if (kind == 2) {
      EXPECT_EQ(cache.known_moves(), moves_before) << "round " << round;
    }
    kept += cache.size();
    dropped += before - cache.size();
  }
  std::printf("%zu edge checks, %zu usable; over the rounds %zu cache entries kept and %zu dropped by map changes, %zu kept "
              "by the freeing rounds that a full drop would forget, %zu moves they kept that dropping the unusable moves of "
              "the changed blocks would forget\n",
              checked, usable, kept, dropped, kept_beyond_full_drop, kept_beyond_blocks);
  EXPECT_GT(kept, 0u);
  EXPECT_GT(dropped, 0u);
  EXPECT_GT(kept_beyond_full_drop, 0u) << "the freeing rounds kept usable edges a full drop forgets (checked by the next round)";
  EXPECT_GT(kept_beyond_blocks, 0u) << "and unusable ones outside the freed cells";
  EXPECT_GT(usable, checked / 20) << "the maps leave some edges usable";
  EXPECT_LT(usable, checked) << "and some not";
  EXPECT_GT(cache.size(), 0u);
}

// Per move, not per state: a change forgets the answers of the moves whose
// swath's box meets a changed box (all of them where a voxel left free, the
// unusable ones where one became free) and keeps the other moves of the
// same state. Each trial caches every move of one state, changes one voxel
// near it, and counts the moves the cache still knows against that rule
// worked out here from the swaths; and against the rule by the box of all
// the yaw's swaths, which forgets more.
TEST(EdgeCache, AChangeForgetsOnlyTheMovesWhoseSwathBoxMeetsIt) {
  const auto& lat = fx().lattice;
  std::mt19937 rng(17);
  const KeyBox area{{-20, -20, -6}, {20, 20, 6}}, volume{{-16, -16, -3}, {16, 16, 3}};
  auto coord = [&](int lo, int hi) { return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1)); };
  auto box_of = [&](LatticeState s, excov::PrimitiveId p) {
    KeyBox b{s.position, s.position};
    for (const auto& v : lat.swath(p)) b = b.hull(s.position + VoxelKey{v.dx, v.dy, v.dz});
    return b;
  };
  std::size_t trials = 0, kept_by_move = 0, kept_by_yaw = 0;
  for (int trial = 0; trial < 300; ++trial) {
    excov::VoxelMap m(fx().tables.voxel_size_um());
    for (int z = area.min.z; z <= area.max.z; ++z)
      for (int y = area.min.y; y <= area.max.y; ++y)
        for (int x = area.min.x; x <= area.max.x; ++x)
          m.set_label({x, y, z}, rng() % 100 < 95 ? excov::Label::kFree : excov::Label::kOccupied);
    const LatticeState s{{coord(-6, 6), coord(-6, 6), coord(-1, 1)}, YawBin(static_cast<std::uint16_t>(rng() % lat.yaw_count()))};
    const excov::FreeSpace<excov::VoxelMap> space{m, volume, lat, false, {}, nullptr};
    excov::StateIndex index(lat);
  EdgeCache cache(lat, index);
    const excov::FreeSpace<excov::VoxelMap> cached{m, volume, lat, false, {}, &cache};
    cached.for_each_usable(s, [](excov::PrimitiveId) {});
    const auto [first, last] = lat.moves_from(s.yaw);
    ASSERT_EQ(cache.known_moves(), last.value() - first.value());
    std::vector<bool> was_usable;
    for (std::uint32_t p = first.value(); p < last.value(); ++p) was_usable.push_back(space.usable(s, excov::PrimitiveId(p)));
    (void)m.take_label_changes();
    // One voxel near s: freed (odd trials) or made occupied where it was free.
    const VoxelKey v = s.position + VoxelKey{coord(-6, 6), coord(-6, 6), coord(-3, 3)};
    const bool freeing = trial % 2 == 1;
    if (freeing == (m.label(v) == excov::Label::kFree)) continue;
    m.set_label(v, freeing ? excov::Label::kFree : excov::Label::kOccupied);
    const excov::LabelChanges c = m.take_label_changes();
    const std::vector<KeyBox>& boxes = freeing ? c.freed : c.left_free;
    ASSERT_FALSE(boxes.empty());
    cache.invalidate(c);
    KeyBox yaw_box = box_of(s, first);
    for (std::uint32_t p = first.value(); p < last.value(); ++p) yaw_box = yaw_box.hull(box_of(s, excov::PrimitiveId(p)));
    std::size_t want = 0, by_yaw = 0;
    for (std::uint32_t p = first.value(); p < last.value(); ++p) {
      const bool may_forget = !freeing || !was_usable[p - first.value()];
      bool meets = false, meets_yaw = false;
      for (const KeyBox& b : boxes) {
        meets = meets || box_of(s, excov::PrimitiveId(p)).meets(b);
        meets_yaw = meets_yaw || yaw_box.meets(b);
      }
      want += !(may_forget && meets);
      by_yaw += !(may_forget && meets_yaw);
    }
    ASSERT_EQ(cache.known_moves(), want) << "trial " << trial;
    // And what it keeps is right.
    for (std::uint32_t p = first.value(); p < last.value(); ++p)
      ASSERT_EQ(cached.usable(s, excov::PrimitiveId(p)), space.usable(s, excov::PrimitiveId(p))) << "trial " << trial;
    ++trials;
    kept_by_move += want;
    kept_by_yaw += by_yaw;
  }
  std::printf("%zu trials: %zu moves kept, %zu by the yaw's box\n", trials, kept_by_move, kept_by_yaw);
  EXPECT_GT(trials, 100u);
  EXPECT_GT(kept_by_move, kept_by_yaw) << "the per-move rule keeps moves the yaw's box would forget";
}

