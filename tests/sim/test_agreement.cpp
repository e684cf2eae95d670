// What the planner optimises against what the metric measures. With the map
// equal to the truth, the runtime's C(s) (tables, Alg. 2, integer) and the
// simulator's metric (its own float renderer, exact pose) are two independent
// implementations of the same face rule. They differ by design in one way:
// the tables' V_psi holds the voxels whose centre is in the frustum (the
// paper's Alg. 1 and 2), while the metric takes every face with p pixels in
// the image. So the metric alone counts faces of voxels whose centre projects
// outside the image, and the runtime alone counts faces hidden only by such
// voxels (docs/runtime.md, "Known limitation"). Every other disagreement
// would be a bug in one of them, so this test pins each side's to its cause.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <map>
#include <set>

#include "config.hpp"
#include "support/reference_config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "office_world.hpp"
#include "table_builder.hpp"
#include "truth_lattice.hpp"

using excov::VoxelKey;
using excov::YawBin;

TEST(Agreement, RuntimeCoverageAndTheMetricSeeTheSameFaces) {
  const auto c = excov::test::reference_config();
  const auto built = excov::gen::build_table(c, {});
  auto tables = excov::Tables::from_memory(
      {reinterpret_cast<const std::byte*>(built.image.data()), built.image.size() * 8}, "reference");
  ASSERT_TRUE(tables) << tables.error().message;
  const auto w = excov::sim::make_office({});
  const excov::sim::CoverageMetric metric(w, c);
  const excov::gen::CameraModel cam(c.camera);
  const excov::sim::TruthLattice lat(c, cam);
  auto states = lat.reachable(w, {w.start, YawBin(0)});
  std::mt19937 rng(5);
  std::shuffle(states.begin(), states.end(), rng);
  states.resize(40);
  excov::QueryScratch scratch(*tables);
  std::size_t both = 0, only_runtime = 0, only_metric = 0, mo_absent = 0, mo_bad = 0, mo_good_hidden = 0, ro = 0, mo_outside_image = 0, mo_far = 0, ro_centre_blocked = 0, ro_by_outside = 0;
  for (const auto& s : states) {
    excov::VoxelMap map(w.voxel_size_um());
    for (int z = s.position.z - 45; z <= s.position.z + 45; ++z)
      for (int y = s.position.y - 45; y <= s.position.y + 45; ++y)
        for (int x = s.position.x - 45; x <= s.position.x + 45; ++x)
          map.set_label({x, y, z}, w.occupied({x, y, z}) ? excov::Label::kOccupied : excov::Label::kFree);
    ASSERT_TRUE(excov::mark_observed(map, *tables, s, scratch));
    std::set<std::uint64_t> rt, mt;
    for (int z = s.position.z - 45; z <= s.position.z + 45; ++z)
      for (int y = s.position.y - 45; y <= s.position.y + 45; ++y)
        for (int x = s.position.x - 45; x <= s.position.x + 45; ++x)
          if (const auto bits = map.observed_faces({x, y, z}))
            for (int d = 0; d < 6; ++d)
              if (bits & (1u << d)) rt.insert(excov::sim::CoverageMetric::key({{x, y, z}, d}));
    for (const auto& f : metric.faces_seen(excov::sim::lattice_camera_pose(c, s.position, s.yaw.value())))
      mt.insert(excov::sim::CoverageMetric::key(f));
    for (auto k : rt) (mt.count(k) ? both : only_runtime) += 1;
    for (auto k : mt) only_metric += !rt.count(k);
    // Diagnosis: where the table stands on each disagreement.
    const auto& y = tables->yaw(s.yaw);
    const auto& f = *y.frustum;
    std::map<std::uint64_t, std::pair<bool, std::uint32_t>> table_faces;  // good, pixels
    for (std::uint32_t v = 0; v < f.record->coverage_voxel_count; ++v) {
      const VoxelKey k = s.position + excov::rotated_offset(f.voxels.records[v], y.quarter_turns);
      for (std::uint32_t fi = f.face_begin(v); fi < f.voxels.records[v].face_end; ++fi) {
        const auto& fr = f.faces.records[fi];
        const int d = static_cast<int>(excov::format::rotate_quarter(static_cast<excov::format::FaceDir>(fr.dir), y.quarter_turns));
        table_faces[excov::sim::CoverageMetric::key({k, d})] = {(fr.flags & excov::format::kFaceGood) != 0, fr.pixel_count};
      }
    }
    for (auto k : mt)
      if (!rt.count(k)) {
        auto it = table_faces.find(k);
        if (it == table_faces.end()) {
          ++mo_absent;
          const auto pose = excov::sim::lattice_camera_pose(c, s.position, s.yaw.value());
          const VoxelKey v = excov::sim::CoverageMetric::face_of(k).voxel;
          const Eigen::Vector3d pc = pose.R_wc.transpose() * (Eigen::Vector3d(v.x + 0.5, v.y + 0.5, v.z + 0.5) * 0.1 - pose.centre);
          const double u = c.camera.fx * pc.x() / pc.z() + c.camera.cx, vv = c.camera.fy * pc.y() / pc.z() + c.camera.cy;
          mo_outside_image += pc.z() <= 0 || u < -0.5 || u > c.camera.width - 0.5 || vv < -0.5 || vv > c.camera.height - 0.5;
          mo_far += (Eigen::Vector3d(v.x + 0.5, v.y + 0.5, v.z + 0.5) * 0.1 - pose.centre).norm() > 3.9;
        }
        else if (!it->second.first) ++mo_bad;
        else ++mo_good_hidden;
      }
    std::set<std::uint64_t> vpsi;  // V_psi voxel keys (all frustum voxels, not only coverage ones)
    for (std::uint32_t v = 0; v < f.voxels.records.size(); ++v)
      vpsi.insert(excov::sim::CoverageMetric::key({s.position + excov::rotated_offset(f.voxels.records[v], y.quarter_turns), 0}));
    const auto pose = excov::sim::lattice_camera_pose(c, s.position, s.yaw.value());
    for (auto k : rt)
      if (!mt.count(k)) {
        ++ro;
        const auto [v, d] = excov::sim::CoverageMetric::face_of(k);
        Eigen::Vector3d fc(v.x + 0.5, v.y + 0.5, v.z + 0.5);
        fc[d / 2] += d % 2 ? 0.5 : -0.5;  // the face centre, voxel units
        const Eigen::Vector3d C = pose.centre / 0.1;
        bool blocked = false, by_outside = false;
        for (int i = 1; i < 2000; ++i) {
          const Eigen::Vector3d p = C + (fc - C) * (i / 2000.0);
          const VoxelKey q{static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())), static_cast<int>(std::floor(p.z()))};
          if (q == v || !w.occupied(q)) continue;
          blocked = true;
          by_outside |= !vpsi.count(excov::sim::CoverageMetric::key({q, 0}));
        }
        ro_centre_blocked += blocked;
        ro_by_outside += by_outside;
      }

  }
  const double total = static_cast<double>(both + only_runtime + only_metric);
  std::printf("faces: both %zu, runtime only %zu, metric only %zu (agreement %.2f %%)\n", both, only_runtime, only_metric,
              100.0 * both / total);
  std::printf("metric only: not in the table's coverage voxels %zu, bad in the table %zu, good but hidden by Alg. 2 %zu\n", mo_absent,
              mo_bad, mo_good_hidden);
  std::printf("  of those absent: centre outside the image %zu, centre beyond 3.9 m %zu\n", mo_outside_image, mo_far);
  std::printf("runtime only %zu: face centre hidden from the camera %zu, by a voxel outside V_psi %zu\n", ro, ro_centre_blocked,
              ro_by_outside);
  EXPECT_GT(both, 40u * 100);
  EXPECT_GE(static_cast<double>(both) / total, 0.80);
  // Metric only: faces the tables do not hold, of voxels centred outside the image.
  EXPECT_EQ(mo_bad + mo_good_hidden, 0u);
  EXPECT_GE(static_cast<double>(mo_outside_image), 0.98 * static_cast<double>(mo_absent));
  // Runtime only: faces whose centre is hidden, mostly by a voxel outside V_psi.
  EXPECT_GE(static_cast<double>(ro_centre_blocked), 0.98 * static_cast<double>(ro));
  EXPECT_GE(static_cast<double>(ro_by_outside), 0.6 * static_cast<double>(ro));
}
