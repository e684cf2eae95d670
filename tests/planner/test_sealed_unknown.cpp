// Sealed pockets (sealed_unknown.hpp) and the bound that leaves them out:
//  - by hand: the inside of a closed box is sealed, and so it is with a
//    corner of the box open; with a voxel of a side open it is not; beyond
//    the flight volume's sides nothing counts;
//    what a second search reports as changed is exactly what changed;
//  - on random maps, the pockets equal a flood fill written out here with a
//    std::set, voxel by voxel;
//  - GainBound leaving them out equals the cell sum written out with the
//    flood fill's answer, is at least I(s) for every state whose body is free,
//    and is lower than the plain bound where pockets are in view; after a
//    pocket is opened it is recounted; a state whose camera is outside the
//    volume gets |V_psi|;
//  - the far goals chosen lazily with it are those of the exhaustive
//    evaluation, with no more I(s) walks than with the plain bound.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "excov/planner/gain_bound.hpp"
#include "excov/planner/gain_view.hpp"
#include "excov/planner/goal_selection.hpp"
#include "excov/planner/sealed_unknown.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/cell_sum_bound.hpp"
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

void fill(VoxelMap& m, VoxelKey lo, VoxelKey hi, Label l) {
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) m.set_label({x, y, z}, l);
}
// A closed box: an occupied shell from lo to hi, unknown inside.
void closed_box(VoxelMap& m, VoxelKey lo, VoxelKey hi) {
  fill(m, lo, hi, Label::kOccupied);
  fill(m, lo + VoxelKey{1, 1, 1}, hi + VoxelKey{-1, -1, -1}, Label::kUnknown);
}

// The sealed voxels written out: for each unknown voxel of the volume, its
// face-connected unknown pocket (inside the volume) by a flood fill over a
// std::set, sealed when no voxel of the volume sharing a face with it is free.
std::set<VoxelKey> flood_fill_sealed(const VoxelMap& m, const KeyBox& volume) {
  const GainView<VoxelMap> view{m, volume};
  std::set<VoxelKey> sealed, done;
  for (int z = volume.min.z; z <= volume.max.z; ++z)
    for (int y = volume.min.y; y <= volume.max.y; ++y)
      for (int x = volume.min.x; x <= volume.max.x; ++x) {
        const VoxelKey seed{x, y, z};
        if (done.count(seed) || view.label(seed) != Label::kUnknown) continue;
        std::set<VoxelKey> pocket{seed};
        std::vector<VoxelKey> todo{seed};
        bool open = false;
        while (!todo.empty()) {
          const VoxelKey k = todo.back();
          todo.pop_back();
          for (const VoxelKey d : excov::kFaceSteps) {
            const VoxelKey n = k + d;
            if (!volume.contains(n)) continue;
            const Label l = view.label(n);
            if (l == Label::kFree) open = true;
            if (l == Label::kUnknown && pocket.insert(n).second) todo.push_back(n);
          }
        }
        done.insert(pocket.begin(), pocket.end());
        if (!open) sealed.insert(pocket.begin(), pocket.end());
      }
  return sealed;
}

std::size_t voxels_in(const std::vector<KeyBox>& boxes) {
  std::size_t n = 0;
  for (const KeyBox& b : boxes)
    n += static_cast<std::size_t>(b.max.x - b.min.x + 1) * (b.max.y - b.min.y + 1) * (b.max.z - b.min.z + 1);
  return n;
}
bool in_some(const std::vector<KeyBox>& boxes, VoxelKey k) {
  for (const KeyBox& b : boxes)
    if (b.contains(k)) return true;
  return false;
}

// B(s) written out (support/cell_sum_bound.hpp), the sealed voxels left out.
std::uint32_t written_out_bound(const VoxelMap& m, const KeyBox& volume, const std::set<VoxelKey>& sealed, LatticeState s) {
  const GainView<VoxelMap> view{m, volume};
  return excov::test::cell_sum_bound(fx().tables, s,
                                     [&](VoxelKey k) { return view.label(k) == Label::kUnknown && !sealed.count(k); });
}

// Known free space with closed boxes of random sizes (sealed pockets, some
// with a corner voxel free), open ones (a voxel of a side free) and unknown
// blobs.
VoxelMap furnished(std::mt19937& rng, const KeyBox& known) {
  VoxelMap m(fx().tables.voxel_size_um());
  fill(m, known.min, known.max, Label::kFree);
  std::uniform_int_distribution<int> x(known.min.x, known.max.x - 3), y(known.min.y, known.max.y - 3),
      z(known.min.z, known.max.z - 3), size(3, 6);
  for (int b = 0; b < 10; ++b) {
    const VoxelKey lo{x(rng), y(rng), z(rng)};
    const VoxelKey hi = lo + VoxelKey{size(rng) - 1, size(rng) - 1, std::min(size(rng), 4) - 1};
    if (b % 4 == 3) {
      fill(m, lo, hi, Label::kUnknown);  // a blob: open to the free space around it
    } else {
      closed_box(m, lo, hi);
      if (b % 4 == 2) m.set_label(lo + VoxelKey{0, 1, 1}, Label::kFree);  // a side open: the inside shares a face with it
      if (b % 4 == 1) m.set_label(lo, Label::kFree);  // a corner open: the inside touches it at a corner only, still sealed
    }
  }
  return m;
}

}  // namespace

TEST(SealedUnknown, TheInsideOfAClosedBoxIsSealedEvenOpenAtACornerNotOpenAtASideAndBeyondTheVolumeNothingCounts) {
  VoxelMap m(fx().tables.voxel_size_um());
  const KeyBox volume{{-10, -10, -5}, {10, 10, 5}};
  fill(m, volume.min, volume.max, Label::kFree);
  closed_box(m, {1, 1, 0}, {4, 4, 3});      // 2 x 2 x 2 inside: sealed
  closed_box(m, {-6, 1, 0}, {-3, 4, 3});    // the same, with a voxel of a side free:
  m.set_label({-6, 2, 1}, Label::kFree);    // (-5, 2, 1) shares a face with it
  closed_box(m, {1, -6, 0}, {4, -3, 3});    // the same, with a corner free: (2, -5, 1)
  m.set_label({1, -6, 0}, Label::kFree);    // touches it at a corner only: sealed
  fill(m, {6, 6, 2}, {9, 9, 5}, Label::kOccupied);  // up to the volume's top, unknown inside,
  fill(m, {7, 7, 3}, {8, 8, 5}, Label::kUnknown);   // free above it, beyond the volume:
  fill(m, {7, 7, 6}, {8, 8, 6}, Label::kFree);      // no line of sight from inside passes there
  fill(m, {-9, -9, -4}, {-7, -7, -2}, Label::kOccupied);
  m.set_label({-8, -8, -3}, Label::kUnknown);  // one voxel, 26 occupied around it: sealed
  excov::SealedUnknown sealed(volume);
  ASSERT_TRUE(sealed.searching());
  std::vector<KeyBox> changed;
  sealed.find(GainView<VoxelMap>{m, volume}, changed);
  EXPECT_EQ(sealed.count(), 8u + 8u + 12u + 1u);
  for (int z = 1; z <= 2; ++z)
    for (int y = 2; y <= 3; ++y)
      for (int x = 2; x <= 3; ++x) {
        EXPECT_TRUE(sealed.sealed({x, y, z}));
        EXPECT_FALSE(sealed.sealed({x - 7, y, z}));
        EXPECT_TRUE(sealed.sealed({x, y - 7, z}));
        EXPECT_TRUE(in_some(changed, {x, y, z}));
      }
  EXPECT_TRUE(sealed.sealed({-8, -8, -3}));
  EXPECT_TRUE(sealed.sealed({7, 7, 3}) && sealed.sealed({8, 8, 5}));
  EXPECT_FALSE(sealed.sealed({7, 7, 6}));  // beyond the volume
  EXPECT_FALSE(sealed.sealed({2, 2, 0}));  // occupied
  EXPECT_EQ(voxels_in(changed), 29u);      // exactly the sealed voxels
  // The same map again: nothing changed.
  changed.clear();
  sealed.find(GainView<VoxelMap>{m, volume}, changed);
  EXPECT_TRUE(changed.empty());
  // The first box opened at a side: its eight voxels change, nothing else.
  m.set_label({1, 2, 1}, Label::kFree);
  sealed.find(GainView<VoxelMap>{m, volume}, changed);
  EXPECT_EQ(sealed.count(), 21u);
  EXPECT_EQ(voxels_in(changed), 8u);
  EXPECT_TRUE(in_some(changed, {2, 2, 1}) && in_some(changed, {3, 3, 2}));
  // A volume too large to search seals nothing.
  EXPECT_FALSE(excov::SealedUnknown(excov::kKeyRange).searching());
}

TEST(SealedUnknown, EqualsAFloodFillWrittenOutOnRandomMaps) {
  std::mt19937 rng(11);
  const KeyBox volume{{-7, -7, -4}, {7, 7, 4}};
  std::size_t sealed_seen = 0;
  for (int map_no = 0; map_no < 12; ++map_no) {
    VoxelMap m(fx().tables.voxel_size_um());
    // Mostly occupied (unknown under the face-neighbour percolation
    // threshold, about 31 %), so that pockets of unknown are closed in,
    // touch a free voxel, or reach past the volume's side.
    std::uniform_int_distribution<int> label(0, 99);
    const int unknown = 10 + 6 * (map_no % 3), free = map_no % 2 ? 4 : 0;
    for (int z = -8; z <= 8; ++z)
      for (int y = -9; y <= 9; ++y)
        for (int x = -9; x <= 9; ++x) {
          const int l = label(rng);
          if (l >= unknown + free) m.set_label({x, y, z}, Label::kOccupied);
          else if (l >= unknown) m.set_label({x, y, z}, Label::kFree);
        }
    excov::SealedUnknown sealed(volume);
    std::vector<KeyBox> changed;
    sealed.find(GainView<VoxelMap>{m, volume}, changed);
    const std::set<VoxelKey> want = flood_fill_sealed(m, volume);
    EXPECT_EQ(sealed.count(), want.size()) << "map " << map_no;
    for (int z = volume.min.z - 1; z <= volume.max.z + 1; ++z)
      for (int y = volume.min.y - 1; y <= volume.max.y + 1; ++y)
        for (int x = volume.min.x - 1; x <= volume.max.x + 1; ++x)
          ASSERT_EQ(sealed.sealed({x, y, z}), want.count({x, y, z}) == 1) << "map " << map_no << " at " << x << " " << y << " " << z;
    EXPECT_EQ(voxels_in(changed), want.size());
    sealed_seen += want.size();
  }
  EXPECT_GT(sealed_seen, 100u);  // the maps have pockets to find
}

TEST(SealedUnknown, TheCameraVoxelIsInTheTinyBodyAtEveryYawAndInNoEmptyBody) {
  EXPECT_TRUE(excov::camera_in_body(fx().tables, fx().lattice.body()));
  EXPECT_FALSE(excov::camera_in_body(fx().tables, {}));
}

TEST(GainBound, LeavingOutSealedPocketsItIsTheWrittenOutSumAndStillAtLeastI) {
  const auto& t = fx().tables;
  const auto& lat = fx().lattice;
  excov::QueryScratch qs(t);
  std::mt19937 rng(3);
  const KeyBox volume{{-9, -9, -3}, {9, 9, 3}};
  std::uint64_t plain_sum = 0, sealed_sum = 0;
  std::size_t checked = 0;
  for (int map_no = 0; map_no < 4; ++map_no) {
    VoxelMap m = furnished(rng, {{-12, -12, -4}, {12, 12, 4}});
    excov::GainBound plain(t, volume), tight(t, volume, true);
    ASSERT_TRUE(tight.leaves_out_sealed());
    for (int round = 0; round < 2; ++round) {
      const GainView<VoxelMap> view{m, volume};
      const std::set<VoxelKey> sealed = flood_fill_sealed(m, volume);
      std::uniform_int_distribution<int> at(-8, 8), zz(-2, 2);
      for (std::uint16_t y = 0; y < t.yaw_count(); ++y)
        for (int i = 0; i < 12; ++i) {
          const LatticeState s{{at(rng), at(rng), zz(rng)}, YawBin(y)};
          bool body_free = true;
          for (const auto& b : lat.body()) body_free = body_free && m.label(s.position + VoxelKey{b.dx, b.dy, b.dz}) == Label::kFree;
          if (!body_free) continue;
          const std::uint32_t b = tight.upper_bound(view, s), p = plain.upper_bound(view, s);
          ASSERT_EQ(b, written_out_bound(m, volume, sealed, s)) << "map " << map_no << " round " << round;
          const auto gain = excov::information_gain(view, t, s, qs);
          ASSERT_TRUE(gain.ok());
          ASSERT_GE(b, gain.value()) << "map " << map_no;
          ASSERT_LE(b, p);
          plain_sum += p, sealed_sum += b, ++checked;
        }
      // Open every closed box at a side and report it: the pockets are
      // gone and the bound must count them again.
      std::vector<KeyBox> opened;
      for (int z = volume.min.z; z <= volume.max.z; ++z)
        for (int y = volume.min.y; y <= volume.max.y; ++y)
          for (int x = volume.min.x; x <= volume.max.x; ++x)
            if (sealed.count({x, y, z})) {
              for (const VoxelKey d : {VoxelKey{-1, 0, 0}, VoxelKey{1, 0, 0}})
                if (m.label(VoxelKey{x, y, z} + d) == Label::kOccupied) {
                  m.set_label(VoxelKey{x, y, z} + d, Label::kFree);
                  opened.push_back({VoxelKey{x, y, z} + d, VoxelKey{x, y, z} + d});
                }
            }
      tight.invalidate(opened);
      plain.invalidate(opened);
    }
    // On the volume's side looking out, the camera's voxel is outside it: |V_psi|.
    const GainView<VoxelMap> view{m, volume};
    const LatticeState edge{{volume.max.x, 0, 0}, YawBin(0)};
    const auto& rec = *t.yaw(edge.yaw).frustum->record;
    EXPECT_EQ(tight.upper_bound(view, edge), rec.voxel_count - rec.occluder_count);
  }
  EXPECT_GT(checked, 200u);
  EXPECT_LT(sealed_sum, plain_sum);  // pockets in view were left out
}

TEST(GainBound, FarGoalsChosenLazilyWithThePocketsLeftOutAreTheExhaustiveOnes) {
  const auto& t = fx().tables;
  const auto& lat = fx().lattice;
  excov::SearchScratch ss;
  excov::QueryScratch qs(t);
  std::mt19937 rng(8);
  std::size_t plain_walks = 0, tight_walks = 0, goals = 0;
  for (int map_no = 0; map_no < 6; ++map_no) {
    VoxelMap m = furnished(rng, {{-10, -10, -4}, {10, 10, 4}});
    const LatticeState a{{0, 0, 0}, YawBin(static_cast<std::uint16_t>(map_no % t.yaw_count()))};
    for (const auto& b : lat.body()) m.set_label(a.position + VoxelKey{b.dx, b.dy, b.dz}, Label::kFree);
    const KeyBox volume{{-9, -9, -3}, {9, 9, 3}};
    const excov::FreeSpace<VoxelMap> space{m, volume, lat, true, a.position};
    excov::GoalOptions o;
    o.frontier_candidates = false;  // every reachable state: the far goals
    o.min_gain = 4;
    o.lambda_per_s = 0.5;
    const excov::GoalChoice all = excov::select_goal_exhaustive(space, a, o, ss, qs);
    excov::GainBound plain(t, volume), tight(t, volume, true);
    o.bound = &plain;
    const excov::GoalChoice with_plain = excov::select_goal(space, a, o, ss, qs);
    o.bound = &tight;
    const excov::GoalChoice with_tight = excov::select_goal(space, a, o, ss, qs);
    ASSERT_EQ(with_tight.goal, all.goal) << "map " << map_no;
    ASSERT_EQ(with_tight.utility, all.utility) << "map " << map_no;
    // And counting only the heights a frustum at the start's reaches (the
    // tiny lattice climbs, so states at other heights get |V_psi|).
    excov::GainBound level(t, volume, true);
    level.level_flight(a.position.z, a.position.z);
    o.bound = &level;
    const excov::GoalChoice with_level = excov::select_goal(space, a, o, ss, qs);
    ASSERT_EQ(with_level.goal, all.goal) << "map " << map_no;
    ASSERT_EQ(with_level.utility, all.utility) << "map " << map_no;
    ASSERT_EQ(with_plain.goal, all.goal) << "map " << map_no;
    plain_walks += with_plain.gain_queries, tight_walks += with_tight.gain_queries;
    goals += all.goal.has_value();
  }
  EXPECT_GT(goals, 2u);
  EXPECT_LT(tight_walks, plain_walks);
}
