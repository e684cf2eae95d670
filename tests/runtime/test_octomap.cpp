// The OctoMap adapter on a real scan: ../shared/data/environments/geb079.bt
// (OctoMap's FR-079 corridor, 0.08 m). Skips when that folder is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "excov/runtime/octomap_adapter.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/tiny_table.hpp"

namespace {
const std::string kScan = std::string(EXCOV_SOURCE_DIR) + "/../shared/data/environments/geb079.bt";

struct Scan {
  std::unique_ptr<octomap::OcTree> tree;
  Scan() {
    if (std::filesystem::exists(kScan)) tree = std::make_unique<octomap::OcTree>(kScan);
  }
};
const Scan& scan() {
  static Scan s;
  return s;
}
}  // namespace

#define SKIP_WITHOUT_SCAN() \
  if (!scan().tree) GTEST_SKIP() << kScan << " not found: the shared data folder is absent in this checkout"

TEST(OctoMapAdapter, LabelsMatchTheTreeByCoordinates) {
  SKIP_WITHOUT_SCAN();
  const auto& tree = *scan().tree;
  ASSERT_DOUBLE_EQ(tree.getResolution(), 0.08);
  excov::OctoMapAdapter a(tree);
  EXPECT_EQ(a.voxel_size_um(), 80000u);
  std::mt19937 rng(3);
  int occupied = 0, free = 0, unknown = 0;
  for (int i = 0; i < 20000; ++i) {
    // Keys over the scan's bounding box (x -8..31 m, y -7.5..7.5 m, z -0.3..2.8 m).
    const excov::VoxelKey k{static_cast<int>(rng() % 490) - 100, static_cast<int>(rng() % 190) - 95,
                            static_cast<int>(rng() % 40) - 4};
    // Independent path: OctoMap's own coordinate search at the voxel centre.
    const octomap::OcTreeNode* n = tree.search((k.x + 0.5) * 0.08, (k.y + 0.5) * 0.08, (k.z + 0.5) * 0.08);
    const excov::Label want = !n ? excov::Label::kUnknown : tree.isNodeOccupied(n) ? excov::Label::kOccupied : excov::Label::kFree;
    ASSERT_EQ(a.label(k), want) << k.x << "," << k.y << "," << k.z;
    occupied += want == excov::Label::kOccupied;
    free += want == excov::Label::kFree;
    unknown += want == excov::Label::kUnknown;
  }
  EXPECT_GT(occupied, 100);
  EXPECT_GT(free, 1000);
  EXPECT_GT(unknown, 100);
}

TEST(OctoMapAdapter, GatherEqualsPerVoxelLabels) {
  SKIP_WITHOUT_SCAN();
  excov::OctoMapAdapter a(*scan().tree);
  a.mark_faces_observed({10, 2, 5}, 0x11);
  const excov::KeyBox box{{-3, -40, -6}, {60, 30, 36}};
  std::vector<std::uint8_t> out(64 * 71 * 43);
  a.gather(box, out.data());
  std::size_t i = 0, known = 0;
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x, ++i) {
        ASSERT_EQ(out[i], excov::pack_cell(a.label({x, y, z}), a.observed_faces({x, y, z}))) << x << "," << y << "," << z;
        known += (out[i] & 3) != 0;
      }
  EXPECT_GT(known, out.size() / 10);
}

TEST(OctoMapAdapter, QueriesAgreeWithTheDefaultMapOnTheScan) {
  SKIP_WITHOUT_SCAN();
  auto cfg = excov::test::tiny_config();
  cfg.voxel_size = 0.08;
  cfg.lattice_spacing = 0.08;
  cfg.camera.depth_near = 0.16;
  const auto built = excov::test::build(cfg);
  auto t = excov::Tables::from_memory(built.bytes(), "tiny-0.08");
  ASSERT_TRUE(t) << t.error().message;
  excov::OctoMapAdapter a(*scan().tree);
  excov::QueryScratch scratch(*t);
  int states = 0;
  std::uint64_t total_i = 0, total_c = 0;
  for (int x = -80; x < 380 && states < 40; x += 9)
    for (int y = -60; y < 60 && states < 40; y += 7) {
      const excov::VoxelKey p{x, y, 12};  // ~1 m high
      if (a.label(p) != excov::Label::kFree) continue;
      // The same region copied into a VoxelMap through label(): the other gather path.
      excov::VoxelMap m(a.voxel_size_um());
      const auto& box = t->yaw(excov::YawBin(0)).box;
      for (std::uint16_t yaw = 0; yaw < 16; yaw += 5) {
        const auto& b = t->yaw(excov::YawBin(yaw)).box;
        for (int z = b.min.z; z <= b.max.z; ++z)
          for (int yy = b.min.y; yy <= b.max.y; ++yy)
            for (int xx = b.min.x; xx <= b.max.x; ++xx) {
              const excov::VoxelKey k = p + excov::VoxelKey{xx, yy, z};
              const auto l = a.label(k);
              if (l != excov::Label::kUnknown) m.set_label(k, l);
            }
      }
      (void)box;
      for (std::uint16_t yaw = 0; yaw < 16; yaw += 5) {
        const excov::LatticeState s{p, excov::YawBin(yaw)};
        const auto ia = excov::information_gain(a, *t, s, scratch).value();
        const auto ca = excov::coverage_gain(a, *t, s, scratch).value();
        EXPECT_EQ(ia, excov::information_gain(m, *t, s, scratch).value());
        EXPECT_EQ(ca, excov::coverage_gain(m, *t, s, scratch).value());
        total_i += ia;
        total_c += ca;
      }
      ++states;
    }
  EXPECT_EQ(states, 40);
  EXPECT_GT(total_c, 0u);  // the scan's walls are in view somewhere
  EXPECT_GT(total_i, 0u);
}
