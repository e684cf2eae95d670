// Generate, write, map back, read every record; the same config gives the
// same bytes whatever the thread count; quarter turns equal direct computation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "excov/format/writer.hpp"
#include "provenance.hpp"
#include "support/tiny_table.hpp"

namespace fmt = excov::format;

TEST(RoundTrip, DeterministicAcrossRunsAndThreadCounts) {
  const auto c = excov::test::tiny_config();
  const auto a = excov::gen::build_table(c, {1, {}}).image;
  const auto b = excov::gen::build_table(c, {2, {}}).image;
  const auto d = excov::gen::build_table(c, {2, {}}).image;
  EXPECT_EQ(a, b);
  EXPECT_EQ(b, d);
}

TEST(RoundTrip, WriteReadBackEveryRecord) {
  const auto c = excov::test::tiny_config();
  const auto built = excov::gen::build_table(c);
  const auto dir = std::filesystem::temp_directory_path() / ("excov-rt-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "tiny.excov";
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(built.image.data()), built.image.size() * 8);
  fmt::TableWriter::write_file_atomically(path, bytes);
  // Nothing but the file is left behind.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint64_t> words(built.image.size());
  in.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(words.size() * 8));
  ASSERT_EQ(in.gcount(), static_cast<std::streamsize>(words.size() * 8));
  EXPECT_EQ(words, built.image);
  fmt::TableView v;
  ASSERT_FALSE(fmt::TableView::open({reinterpret_cast<const std::byte*>(words.data()), words.size() * 8}, v));
  // Counts read back equal what the builder reported.
  ASSERT_EQ(v.frustums().size(), built.frustums.size());
  for (std::size_t f = 0; f < built.frustums.size(); ++f) {
    const auto& fr = v.frustums()[f];
    const auto& st = built.frustums[f];
    EXPECT_EQ(fr.voxels.records.size(), st.voxels);
    EXPECT_EQ(fr.record->coverage_voxel_count, st.coverage_voxels);
    EXPECT_EQ(fr.occlusion.records.size(), st.occlusion_pairs);
    EXPECT_EQ(fr.faces.records.size(), st.faces);
    EXPECT_EQ(fr.spans.records.size(), st.spans);
    std::uint64_t pixels = 0, good = 0, via_voxels = 0;
    for (std::size_t u = 0; u < fr.voxels.records.size(); ++u) {
      for (const auto& face : fr.faces_of(u)) {
        pixels += face.pixel_count;
        good += (face.flags & fmt::kFaceGood) != 0;
        ++via_voxels;
      }
    }
    EXPECT_EQ(via_voxels, st.faces);
    EXPECT_EQ(pixels, st.pixels);
    EXPECT_EQ(good, st.good_faces);
  }
  EXPECT_EQ(v.primitives().size(), built.primitives);
  EXPECT_EQ(v.swath_voxels().size(), built.swath_voxels);
  EXPECT_EQ(v.header().config_signature, fmt::fnv1a64(excov::gen::config_to_yaml(c)));
  std::filesystem::remove_all(dir);
}

TEST(RoundTrip, QuarterTurnEqualsDirectComputation) {
  // Yaw 90 deg computed directly (an explicit single-angle yaw set, so it is
  // its own stored frustum) must equal yaw 0's frustum turned by 90 degrees.
  auto c = excov::test::tiny_config();
  const auto quad = excov::test::build(c);
  c.yaws.count = 0;
  c.yaws.angles_deg = {90};
  const auto direct = excov::test::build(c);
  const auto& f0 = quad.view.frustums()[quad.view.yaws()[4].frustum];
  ASSERT_EQ(quad.view.yaws()[4].quarter_turns, 1);
  const auto& f90 = direct.view.frustums()[0];
  ASSERT_EQ(f0.voxels.records.size(), f90.voxels.records.size());
  std::map<std::array<int, 3>, std::uint32_t> direct_index;
  for (std::uint32_t i = 0; i < f90.voxels.records.size(); ++i) {
    const auto& r = f90.voxels.records[i];
    direct_index[{r.dx, r.dy, r.dz}] = i;
  }
  std::vector<std::uint32_t> map(f0.voxels.records.size());
  for (std::uint32_t i = 0; i < f0.voxels.records.size(); ++i) {
    const auto& r = f0.voxels.records[i];
    int dx = r.dx, dy = r.dy;
    fmt::rotate_quarter(dx, dy, 1);
    const auto it = direct_index.find({dx, dy, r.dz});
    ASSERT_NE(it, direct_index.end()) << "rotated voxel " << i << " missing from direct frustum";
    map[i] = it->second;
    EXPECT_NEAR(f90.voxels.records[it->second].distance_um, r.distance_um, 1.0);
  }
  // Occlusion lists agree under the index map.
  for (std::uint32_t v = 0; v < map.size(); ++v) {
    std::set<std::uint32_t> a, b(f90.occluded_by(map[v]).begin(), f90.occluded_by(map[v]).end());
    for (auto u : f0.occluded_by(v)) a.insert(map[u]);
    EXPECT_EQ(a, b) << "voxel " << v;
  }
  // Faces: same pixels, direction turned.
  for (std::uint32_t v = 0; v < map.size(); ++v) {
    std::map<int, std::pair<std::uint32_t, std::uint8_t>> a, b;
    for (std::uint32_t fi = f0.face_begin(v); fi < f0.voxels.records[v].face_end; ++fi)
      a[int(fmt::rotate_quarter(fmt::FaceDir(f0.faces.records[fi].dir), 1))] = {f0.faces.records[fi].pixel_count, f0.faces.records[fi].flags};
    for (std::uint32_t fi = f90.face_begin(map[v]); fi < f90.voxels.records[map[v]].face_end; ++fi)
      b[f90.faces.records[fi].dir] = {f90.faces.records[fi].pixel_count, f90.faces.records[fi].flags};
    EXPECT_EQ(a, b) << "voxel " << v;
  }
}
