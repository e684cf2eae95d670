// The queries see what the camera sees, at the two places the format-1
// tables did not (before format 2.0), built by hand with the shipped configs:
//  - a wall nearer than the near plane hides everything behind it (I, C, the
//    metric and the depth camera agree: nothing is measured, nothing counts);
//  - a voxel whose centre lies just outside the image but whose cube reaches
//    into it hides what lies behind its visible part.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <set>

#include "config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"
#include "excov/runtime/queries.hpp"
#include "excov/runtime/tables.hpp"
#include "excov/runtime/voxel_map.hpp"
#include "support/built_tables.hpp"
#include "support/reference_config.hpp"

using excov::Label;
using excov::LatticeState;
using excov::VoxelKey;
using excov::VoxelMap;
using excov::YawBin;
using excov::sim::WorldGrid;

namespace {

using Built = excov::test::BuiltTables;
using excov::test::build_tables;
const Built& reference() { return excov::test::reference_tables(); }
const Built& stereo() {
  static const Built b = build_tables(excov::gen::load_config(std::string(EXCOV_SOURCE_DIR) + "/data/configs/stereo-752x480.yaml"));
  return b;
}

// The same scene as a map (labels as given) and as a truth world.
struct Scene {
  VoxelKey lo, hi;
  std::function<Label(VoxelKey)> label;
};
VoxelMap as_map(const Built& b, const Scene& s) {
  VoxelMap m(b.tables.voxel_size_um());
  for (int z = s.lo.z; z <= s.hi.z; ++z)
    for (int y = s.lo.y; y <= s.hi.y; ++y)
      for (int x = s.lo.x; x <= s.hi.x; ++x)
        if (const Label l = s.label({x, y, z}); l != Label::kUnknown) m.set_label({x, y, z}, l);
  return m;
}
WorldGrid as_world(const Built& b, const Scene& s) {
  WorldGrid w(b.tables.voxel_size_um(), s.lo, s.hi.x - s.lo.x + 1, s.hi.y - s.lo.y + 1, s.hi.z - s.lo.z + 1);
  for (int z = s.lo.z; z <= s.hi.z; ++z)
    for (int y = s.lo.y; y <= s.hi.y; ++y)
      for (int x = s.lo.x; x <= s.hi.x; ++x) w.set_occupied({x, y, z}, s.label({x, y, z}) == Label::kOccupied);
  w.start = {0, 0, 0};
  return w;
}

// Faces mark_observed records, as (voxel, world dir).
std::set<std::pair<VoxelKey, int>> marked(VoxelMap& m, const Built& b, LatticeState s) {
  excov::QueryScratch scratch(b.tables);
  EXPECT_TRUE(excov::mark_observed(m, b.tables, s, scratch));
  std::set<std::pair<VoxelKey, int>> out;
  const auto& box = b.tables.yaw(s.yaw).box;
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x)
        if (const auto bits = m.observed_faces(s.position + VoxelKey{x, y, z}))
          for (int d = 0; d < 6; ++d)
            if (bits & (1u << d)) out.insert({s.position + VoxelKey{x, y, z}, d});
  return out;
}

}  // namespace

TEST(Visibility, WallFourVoxelsAheadHidesEverythingBehindIt) {
  // Reference config, yaw 0: body radius 3 voxels, camera 1 voxel ahead of
  // the MAV voxel's centre (x = 1.5), near plane 3 voxels further. A
  // one-voxel wall at x = 4 is outside every swath and its centre (x = 4.5)
  // lies exactly on the near plane: not in V_psi, an occluder. Its front
  // face is at depth 2.5, nearer than the near plane, on every pixel.
  const Built& b = reference();
  const LatticeState s{{0, 0, 0}, YawBin(0)};
  const Scene room{{-6, -40, -40}, {24, 40, 40}, [](VoxelKey k) {
                     return k.x == 4 || k.x == 24 ? Label::kOccupied : Label::kFree;  // the wall, and a back wall
                   }};
  // I(s): in front is free, behind is unknown: nothing may count.
  const Scene unknown_behind{room.lo, room.hi, [](VoxelKey k) {
                               if (k.x == 4) return Label::kOccupied;
                               return k.x < 4 ? Label::kFree : Label::kUnknown;
                             }};
  excov::QueryScratch scratch(b.tables);
  VoxelMap m = as_map(b, unknown_behind);
  EXPECT_EQ(excov::information_gain(m, b.tables, s, scratch).value(), 0u);
  // Without the wall the same map counts the whole unknown half.
  const Scene no_wall{room.lo, room.hi, [](VoxelKey k) { return k.x < 4 ? Label::kFree : Label::kUnknown; }};
  VoxelMap open = as_map(b, no_wall);
  EXPECT_GT(excov::information_gain(open, b.tables, s, scratch).value(), 15000u);
  // C(s): the wall's faces are too near to count, and it hides the back wall.
  VoxelMap rm = as_map(b, room);
  EXPECT_EQ(excov::coverage_gain(rm, b.tables, s, scratch).value(), 0u);
  EXPECT_TRUE(marked(rm, b, s).empty());
  // The camera and the metric agree: every pixel is too close, no face seen.
  const WorldGrid w = as_world(b, room);
  const auto pose = excov::sim::lattice_camera_pose(b.config, s.position, 0);
  const excov::sim::DepthCamera camera(b.config);
  const auto img = camera.render(w, pose, 1);
  for (float d : img.depth) ASSERT_EQ(d, excov::sim::kTooClose);
  const excov::sim::CoverageMetric metric(w, b.config);
  EXPECT_TRUE(metric.faces_seen(pose).empty());
  // One voxel further (x = 5, centre depth 4 > 3) the wall is measured and counts.
  const Scene farther{room.lo, room.hi, [](VoxelKey k) { return k.x == 5 || k.x == 24 ? Label::kOccupied : Label::kFree; }};
  VoxelMap fm = as_map(b, farther);
  const auto faces = marked(fm, b, s);
  EXPECT_GT(faces.size(), 20u);
  for (const auto& [k, d] : faces) {
    EXPECT_EQ(k.x, 5);
    EXPECT_EQ(d, 0);  // -x faces of the wall only: nothing of the back wall
  }
}

TEST(Visibility, ClosedRoomSeesNothingBeyondItsWallsFromAnyYaw) {
  // A closed cube of walls around the MAV, a corridor, and an outer shell:
  // from every yaw the queries, the metric and the depth camera see the
  // room's own inner faces only. The reference room (walls at +-4 voxels)
  // puts walls on the near plane; the stereo one (0.2 m voxels, near 2.5
  // voxels from a camera 0.6 voxel ahead, walls at +-3) puts them nearer.
  for (const Built* b : {&reference(), &stereo()}) {
    const int R = b == &reference() ? 4 : 3, outer = 2 * R + 1;
    auto cheb = [](VoxelKey k) { return std::max({std::abs(k.x), std::abs(k.y), std::abs(k.z)}); };
    const Scene truth{{-outer, -outer, -outer}, {outer, outer, outer}, [&](VoxelKey k) {
                        const int d = cheb(k);
                        return d == R || d == outer ? Label::kOccupied : Label::kFree;
                      }};
    const Scene mapped{truth.lo, truth.hi, [&](VoxelKey k) {
                         const int d = cheb(k);
                         if (d == R || d == outer) return Label::kOccupied;
                         return d < R ? Label::kFree : Label::kUnknown;
                       }};
    const WorldGrid w = as_world(*b, truth);
    const excov::sim::CoverageMetric metric(w, b->config);
    const excov::sim::DepthCamera camera(b->config);
    excov::QueryScratch scratch(b->tables);
    const double s = w.voxel_size();
    for (std::uint16_t yaw = 0; yaw < b->tables.yaw_count(); ++yaw) {
      const LatticeState st{{0, 0, 0}, YawBin(yaw)};
      VoxelMap m = as_map(*b, mapped);
      EXPECT_EQ(excov::information_gain(m, b->tables, st, scratch).value(), 0u) << b->config.name << " yaw " << yaw;
      for (const auto& [k, d] : marked(m, *b, st)) EXPECT_EQ(cheb(k), R) << b->config.name << " yaw " << yaw;
      const auto pose = excov::sim::lattice_camera_pose(b->config, st.position, yaw);
      for (const auto& f : metric.faces_seen(pose)) EXPECT_EQ(cheb(f.voxel), R) << b->config.name << " yaw " << yaw;
      // No depth beyond the farthest corner of the room's free box
      // [-R+1, R]^3 (the outer shell is farther than that from the camera).
      const Eigen::Vector3d c = excov::sim::camera_centre_voxels(pose, s);
      double far2 = 0;
      for (int a = 0; a < 3; ++a) far2 += std::pow(std::max(c[a] + R - 1, R - c[a]), 2);
      ASSERT_LT(std::sqrt(far2), outer - 1.5);
      const auto img = camera.render(w, pose, 1);
      for (float d : img.depth) ASSERT_TRUE(d == excov::sim::kTooClose || d <= std::sqrt(far2) * s) << d;
    }
  }
}

namespace {
// Does the segment from `a` to `b` pass through the open box [lo, hi]
// shrunk by `eps` (slab test, float; robustly inside, never a touch)?
bool segment_enters_box(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& lo,
                        const std::array<double, 3>& hi, double eps) {
  double t0 = 0, t1 = 1;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i], l = lo[i] + eps, h = hi[i] - eps;
    if (d == 0) {
      if (a[i] <= l || a[i] >= h) return false;
      continue;
    }
    double ta = (l - a[i]) / d, tb = (h - a[i]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}
}  // namespace

TEST(Visibility, VoxelCentredOutsideTheImageHidesWhatIsBehindIt) {
  // Reference config, yaw 0, camera at (1.5, 0.5, 0.5) voxels looking along
  // +x; camera x is world -y, so the image's left edge (u = -0.5) is the
  // plane y - 0.5 = (320 / 525) (x - 1.5). A pillar of voxels (12, 7, k):
  // its centres (12.5, 7.5) are outside that plane (7.5 > 0.5 + 11 * 320 /
  // 525 = 7.20), but its cube reaches into the image (at x = 13 the edge is
  // at y = 7.51 > 7). Every ray through its visible part is blocked.
  const Built& b = reference();
  const LatticeState s{{0, 0, 0}, YawBin(0)};
  const std::array<double, 3> cam{1.5, 0.5, 0.5}, plo{12, 7, -20}, phi{13, 8, 21};
  auto pillar = [](VoxelKey k) { return k.x == 12 && k.y == 7 && k.z >= -20 && k.z <= 20; };
  const auto& frame = b.tables.yaw(s.yaw);
  const auto& f = *frame.frustum;
  // The pillar is not in V_psi: the occluders carry it.
  std::size_t pillar_in_table = 0;
  for (std::size_t v = 0; v < f.voxels.records.size(); ++v) {
    const VoxelKey k = excov::rotated_offset(f.voxels.records[v], frame.quarter_turns);
    if (pillar(k)) {
      EXPECT_TRUE(f.is_occluder(v));
      ++pillar_in_table;
    }
  }
  EXPECT_GT(pillar_in_table, 5u);
  // I(s): the V_psi voxels whose line of sight runs through the pillar are
  // unknown, everything else free. None may count.
  std::set<VoxelKey> shadow;
  for (std::size_t v = 0; v < f.voxels.records.size(); ++v) {
    if (f.is_occluder(v)) continue;
    const VoxelKey k = excov::rotated_offset(f.voxels.records[v], frame.quarter_turns);
    if (segment_enters_box(cam, {k.x + 0.5, k.y + 0.5, k.z + 0.5}, plo, phi, 1e-6)) shadow.insert(k);
  }
  EXPECT_GT(shadow.size(), 100u);
  const Scene hidden{{-6, -50, -40}, {45, 50, 40}, [&](VoxelKey k) {
                       if (pillar(k)) return Label::kOccupied;
                       return shadow.count(k) ? Label::kUnknown : Label::kFree;
                     }};
  excov::QueryScratch scratch(b.tables);
  VoxelMap m = as_map(b, hidden);
  EXPECT_EQ(excov::information_gain(m, b.tables, s, scratch).value(), 0u);
  const Scene no_pillar{hidden.lo, hidden.hi, [&](VoxelKey k) { return shadow.count(k) ? Label::kUnknown : Label::kFree; }};
  VoxelMap open = as_map(b, no_pillar);
  EXPECT_EQ(excov::information_gain(open, b.tables, s, scratch).value(), shadow.size());
  // C(s): a back wall at x = 30. Its -x faces whose in-image part lies
  // wholly in the pillar's shadow (sampled on a 21 x 21 grid of the face)
  // are not counted with the pillar, and some of them are without it.
  auto wall = [&](bool with_pillar) {
    return Scene{hidden.lo, hidden.hi, [&, with_pillar](VoxelKey k) {
                   return k.x == 30 || (with_pillar && pillar(k)) ? Label::kOccupied : Label::kFree;
                 }};
  };
  const double fx = 525, cx = 319.5, cy = 239.5;
  std::set<VoxelKey> shadowed_faces;
  for (int z = -20; z <= 20; ++z)
    for (int y = -30; y <= 30; ++y) {
      bool any_in_image = false, all_hidden = true;
      for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j) {
          const std::array<double, 3> p{30, y + i / 20.0, z + j / 20.0};
          // Camera frame: x = -(world y - 0.5), y = -(world z - 0.5), z = world x - 1.5.
          const double X = -(p[1] - cam[1]), Y = -(p[2] - cam[2]), Z = p[0] - cam[0];
          const double u = fx * X / Z + cx, v = fx * Y / Z + cy;
          if (u <= -0.5 + 1e-6 || u >= 639.5 - 1e-6 || v <= -0.5 + 1e-6 || v >= 479.5 - 1e-6) continue;
          any_in_image = true;
          all_hidden = all_hidden && segment_enters_box(cam, p, plo, phi, 1e-6);
        }
      if (any_in_image && all_hidden) shadowed_faces.insert({30, y, z});
    }
  EXPECT_GE(shadowed_faces.size(), 10u);
  VoxelMap with = as_map(b, wall(true)), without = as_map(b, wall(false));
  std::size_t counted_without = 0;
  for (const auto& [k, d] : marked(with, b, s)) EXPECT_FALSE(d == 0 && shadowed_faces.count(k)) << k.y << "," << k.z;
  for (const auto& [k, d] : marked(without, b, s)) counted_without += d == 0 && shadowed_faces.count(k);
  EXPECT_GE(counted_without, 10u);
  // The metric, from its own renderer, agrees on those faces.
  const WorldGrid w = as_world(b, wall(true));
  const excov::sim::CoverageMetric metric(w, b.config);
  for (const auto& face : metric.faces_seen(excov::sim::lattice_camera_pose(b.config, s.position, 0)))
    EXPECT_FALSE(face.dir == 0 && shadowed_faces.count(face.voxel)) << face.voxel.y << "," << face.voxel.z;
}
