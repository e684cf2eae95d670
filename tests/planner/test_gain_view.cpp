// The planners' view of the map for I(s) (gain_view.hpp): unknown voxels
// outside the flight volume read as free.
//  - its gathered bytes, labels and queries equal those of a copy of the map
//    in which every unknown voxel outside the volume was set free, voxel by
//    voxel, for volumes that cut the frustum every way and one holding it;
//    through a VoxelMap (gather) and a label-only map alike;
//  - on a map that is all unknown, I(s) through the view is the number of
//    V_psi voxels whose key lies in the volume, counted from the records;
//  - C(s|S) is the same through the view as through the map;
//  - VoxelMap's gather, with and without a flight volume, equals the map
//    (and the view's rule) key by key, over written and never-written
//    blocks, boxes of every size and alignment.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "excov/planner/gain_bound.hpp"
#include "excov/planner/gain_view.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/plain_map.hpp"
#include "support/tiny_lattice.hpp"

using excov::GainView;
using excov::KeyBox;
using excov::Label;
using excov::LatticeState;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;

namespace {
excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

// The same random labels into any number of maps (VoxelMap cannot be copied).
void randomise(std::uint32_t seed, std::vector<VoxelMap*> maps) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> at(-20, 20), z(-8, 8), label(0, 9), face(0, 63);
  for (int i = 0; i < 9000; ++i) {
    const VoxelKey k{at(rng), at(rng), z(rng)};
    const int l = label(rng);
    const Label v = l < 5 ? Label::kFree : l < 7 ? Label::kOccupied : Label::kUnknown;
    const auto f = static_cast<std::uint8_t>(face(rng));
    for (VoxelMap* m : maps) {
      m->set_label(k, v);
      if (v == Label::kOccupied) m->mark_faces_observed(k, f);
    }
  }
}

// Sets free every unknown voxel of `box` outside `volume`, one by one.
void free_outside(VoxelMap& m, const KeyBox& box, const KeyBox& volume) {
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x)
        if (!volume.contains({x, y, z}) && m.label({x, y, z}) == Label::kUnknown) m.set_label({x, y, z}, Label::kFree);
}

// Volumes around state s that cut its frustum box on each side in turn, at
// several depths, plus one holding it and one missing it.
std::vector<KeyBox> cutting_volumes(const KeyBox& f) {
  std::vector<KeyBox> out{f, KeyBox{f.min - VoxelKey{1, 1, 1}, f.max + VoxelKey{1, 1, 1}},
                          KeyBox{f.max + VoxelKey{1, 1, 1}, f.max + VoxelKey{5, 5, 5}}};
  for (int axis = 0; axis < 3; ++axis)
    for (const int cut : {1, 3, 6}) {
      KeyBox lo = f, hi = f;
      (axis == 0 ? lo.min.x : axis == 1 ? lo.min.y : lo.min.z) += cut;
      (axis == 0 ? hi.max.x : axis == 1 ? hi.max.y : hi.max.z) -= cut;
      out.push_back(lo);
      out.push_back(hi);
    }
  out.push_back(KeyBox{f.min + VoxelKey{2, 3, 1}, f.max - VoxelKey{4, 1, 2}});  // cut on all sides
  return out;
}
}  // namespace

TEST(GainView, ReadsAsTheMapWithUnknownOutsideTheVolumeSetFree) {
  const auto& t = fx().tables;
  excov::QueryScratch qs(t), qs2(t);
  std::size_t states = 0, differ = 0;
  for (const std::uint32_t seed : {3u, 4u, 5u}) {
    VoxelMap m(t.voxel_size_um());
    randomise(seed, {&m});
    const excov::test::PlainMap plain{m};
    for (std::uint16_t y = 0; y < t.yaw_count(); ++y) {
      const LatticeState s{{static_cast<int>(seed) - 4, 1 - static_cast<int>(y % 3), 0}, YawBin(y)};
      const KeyBox& fb = t.yaw(s.yaw).box;
      const KeyBox box{s.position + fb.min, s.position + fb.max};
      for (const KeyBox& volume : cutting_volumes(box)) {
        VoxelMap edited(t.voxel_size_um());
        randomise(seed, {&edited});
        // The box grown to whole 4^3 cells, which GainBound counts.
        free_outside(edited, {box.min - VoxelKey{3, 3, 3}, box.max + VoxelKey{3, 3, 3}}, volume);
        const GainView<VoxelMap> view{m, volume};
        const GainView<excov::test::PlainMap> plain_view{plain, volume};
        // The gathered bytes: labels and face bits.
        const std::size_t n = std::size_t(box.max.x - box.min.x + 1) * (box.max.y - box.min.y + 1) * (box.max.z - box.min.z + 1);
        std::vector<std::uint8_t> got(n), got_plain(n), want(n);
        view.gather(box, got.data());
        plain_view.gather(box, got_plain.data());
        excov::gather_cells(edited, box, want.data());
        ASSERT_EQ(got, want) << "seed " << seed << " yaw " << y;
        ASSERT_EQ(got_plain, want) << "seed " << seed << " yaw " << y << " (label-only map)";
        for (int z = box.min.z; z <= box.max.z; z += 3)
          for (int yy = box.min.y; yy <= box.max.y; yy += 2)
            for (int x = box.min.x; x <= box.max.x; ++x) ASSERT_EQ(view.label({x, yy, z}), edited.label({x, yy, z}));
        const auto i = excov::information_gain(view, t, s, qs), i_want = excov::information_gain(edited, t, s, qs2);
        ASSERT_TRUE(i && i_want);
        EXPECT_EQ(i.value(), i_want.value());
        EXPECT_EQ(excov::information_gain(plain_view, t, s, qs).value(), i_want.value());
        // Its bound counts the same unknown voxels.
        const KeyBox at{s.position, s.position};  // where the bound counts
        excov::GainBound b_view(t, at), b_edited(t, at);
        EXPECT_EQ(b_view.upper_bound(view, s), b_edited.upper_bound(edited, s));
        const auto c = excov::coverage_gain(view, t, s, qs), c_map = excov::coverage_gain(m, t, s, qs2);
        ASSERT_TRUE(c && c_map);
        EXPECT_EQ(c.value(), c_map.value());
        differ += i.value() != excov::information_gain(m, t, s, qs).value();
        ++states;
      }
    }
  }
  std::printf("%zu states and volumes, %zu where the volume changes I(s)\n", states, differ);
  EXPECT_GT(differ, 0u);  // not vacuous: some cut hides unknown voxels from I(s)
}

TEST(GainView, OnAnUnknownMapIsTheFrustumsVoxelsInsideTheVolume) {
  const auto& t = fx().tables;
  excov::QueryScratch qs(t);
  const VoxelMap m(t.voxel_size_um());  // all unknown: nothing hides
  for (std::uint16_t y = 0; y < t.yaw_count(); ++y) {
    const LatticeState s{{1, -2, 0}, YawBin(y)};
    const auto& f = t.yaw(s.yaw);
    const KeyBox box{s.position + f.box.min, s.position + f.box.max};
    for (const KeyBox& volume : cutting_volumes(box)) {
      std::uint32_t inside = 0, all = 0;
      for (const auto& r : f.frustum->voxels.records) {
        if (r.flags & excov::format::kVoxelOccluder) continue;  // not in V_psi
        ++all;
        inside += volume.contains(s.position + excov::rotated_offset(r, f.quarter_turns));
      }
      const auto i = excov::information_gain(GainView<VoxelMap>{m, volume}, t, s, qs);
      ASSERT_TRUE(i);
      EXPECT_EQ(i.value(), inside) << "yaw " << y;
      EXPECT_EQ(excov::information_gain(m, t, s, qs).value(), all);
    }
  }
}

// VoxelMap::gather against the map key by key (pack_cell of label() and
// observed_faces()), for boxes of every size from one voxel to several
// blocks, at every alignment to the 16^3 blocks, over a map whose blocks are
// partly written and partly never touched (those read as unknown, nothing
// observed). The output is filled with a sentinel first: every byte must be
// written.
TEST(GainView, VoxelMapGatherEqualsTheMapKeyByKey) {
  VoxelMap m(fx().tables.voxel_size_um());
  std::mt19937 rng(9);
  // Two written clusters with an untouched block between them (and around).
  for (int i = 0; i < 6000; ++i) {
    const int cluster = static_cast<int>(rng() % 2);
    const VoxelKey k{static_cast<int>(rng() % 24) - 12 + cluster * 40, static_cast<int>(rng() % 30) - 15,
                     static_cast<int>(rng() % 20) - 10};
    const auto l = rng() % 3;
    m.set_label(k, l == 0 ? Label::kFree : l == 1 ? Label::kOccupied : Label::kUnknown);
    if (l == 1) m.mark_faces_observed(k, static_cast<std::uint8_t>(rng() % 64));
  }
  std::size_t boxes = 0, bytes = 0, inside = 0, outside_known = 0, outside_unknown = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const VoxelKey lo{static_cast<int>(rng() % 70) - 20, static_cast<int>(rng() % 40) - 20, static_cast<int>(rng() % 30) - 15};
    const int sx = 1 + static_cast<int>(rng() % (trial % 4 == 0 ? 3 : 40)), sy = 1 + static_cast<int>(rng() % 20),
              sz = 1 + static_cast<int>(rng() % 20);
    const KeyBox box{lo, lo + VoxelKey{sx - 1, sy - 1, sz - 1}};
    std::vector<std::uint8_t> got(std::size_t(sx) * sy * sz, 0xFF);  // label 3: no cell packs to it
    m.gather(box, got.data());
    std::size_t i = 0;
    for (int z = box.min.z; z <= box.max.z; ++z)
      for (int y = box.min.y; y <= box.max.y; ++y)
        for (int x = box.min.x; x <= box.max.x; ++x, ++i) {
          const VoxelKey k{x, y, z};
          ASSERT_EQ(got[i], excov::pack_cell(m.label(k), m.observed_faces(k))) << "trial " << trial << " at " << x << "," << y << "," << z;
        }
    // With a flight volume (GainView's rule as the map copies): a random
    // box that meets this one, contains it or misses it.
    const VoxelKey vlo{static_cast<int>(rng() % 90) - 40, static_cast<int>(rng() % 60) - 30, static_cast<int>(rng() % 50) - 25};
    const KeyBox volume = trial % 7 == 0 ? KeyBox{box.min - VoxelKey{1, 1, 1}, box.max + VoxelKey{2, 2, 2}}
                                         : KeyBox{vlo, vlo + VoxelKey{static_cast<int>(rng() % 40), static_cast<int>(rng() % 30),
                                                                      static_cast<int>(rng() % 25)}};
    std::fill(got.begin(), got.end(), 0xFF);
    m.gather(box, got.data(), volume);
    i = 0;
    for (int z = box.min.z; z <= box.max.z; ++z)
      for (int y = box.min.y; y <= box.max.y; ++y)
        for (int x = box.min.x; x <= box.max.x; ++x, ++i) {
          const VoxelKey k{x, y, z};
          const Label l = m.label(k) == Label::kUnknown && !volume.contains(k) ? Label::kFree : m.label(k);
          ASSERT_EQ(got[i], excov::pack_cell(l, m.observed_faces(k))) << "trial " << trial << " at " << x << "," << y << "," << z << " (volume)";
          (volume.contains(k) ? inside : m.label(k) != Label::kUnknown ? outside_known : outside_unknown) += 1;
        }
    ++boxes;
    bytes += got.size();
  }
  EXPECT_EQ(boxes, 400u);
  EXPECT_GT(bytes, 100000u);
  // Every case of the volume gather met: inside, known outside, unknown outside.
  EXPECT_GT(inside, 10000u);
  EXPECT_GT(outside_known, 10000u);
  EXPECT_GT(outside_unknown, 10000u);
}
