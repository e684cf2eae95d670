// The coverage metric must not flatter: it counts what a camera really sees
// at a good angle, and nothing behind or edge-on.
#include <gtest/gtest.h>

#include <cmath>

#include "config.hpp"
#include "support/reference_config.hpp"
#include "coverage_metric.hpp"
#include "depth_camera.hpp"

using excov::VoxelKey;
using excov::sim::CoverageMetric;
using excov::sim::Face;
using excov::sim::WorldGrid;
using excov::test::reference_config;

namespace {
// A closed corridor: walls y = 0 and y = 10, floor z = 0, ceiling z = 19,
// end walls x = 0 and x = 79 (0.1 m voxels: 8 x 1.1 x 2 m).
WorldGrid corridor() {
  WorldGrid w(100000, {0, 0, 0}, 80, 11, 20);
  w.fill({0, 0, 0}, {79, 0, 19});
  w.fill({0, 10, 0}, {79, 10, 19});
  w.fill({0, 0, 0}, {79, 10, 0});
  w.fill({0, 0, 19}, {79, 10, 19});
  w.fill({0, 0, 0}, {0, 10, 19});
  w.fill({79, 0, 0}, {79, 10, 19});
  w.start = {40, 5, 10};
  return w;
}
}  // namespace

TEST(CoverageMetric, ExposedFacesOfAClosedCorridor) {
  const auto c = reference_config();
  const auto w = corridor();
  const CoverageMetric m(w, c);
  // Inner surfaces, counted by hand: side walls 78 x 18 faces each, floor and
  // ceiling 78 x 9 each, end walls 9 x 18 each.
  EXPECT_EQ(m.exposed_count(), 2u * 78 * 18 + 2u * 78 * 9 + 2u * 9 * 18);
  EXPECT_EQ(m.reachable_free_count(), 78u * 9 * 18);
  EXPECT_TRUE(m.exposed({{40, 0, 10}, 3}));    // +y face of the south wall
  EXPECT_FALSE(m.exposed({{40, 0, 10}, 2}));   // its -y face looks outside
  // Face keys invert, negative coordinates and the range's ends included.
  for (const Face f : {Face{{40, 0, 10}, 3}, Face{{-7, 123, -(1 << 19)}, 5}, Face{{(1 << 19) - 1, -1, 0}, 0}}) {
    const Face g = CoverageMetric::face_of(CoverageMetric::key(f));
    EXPECT_EQ(g.voxel, f.voxel);
    EXPECT_EQ(g.dir, f.dir);
  }
}

TEST(CoverageMetric, FlyingAlongOneWallScoresOnlyTheOther) {
  const auto c = reference_config();
  const auto w = corridor();
  CoverageMetric m(w, c);
  // Along the corridor at y = 2 (0.25 m from the south wall), looking north.
  for (int x = 10; x <= 70; x += 4) m.observe(excov::sim::lattice_camera_pose(c, {x, 2, 10}, 4));
  std::size_t north = 0, south = 0;
  for (int x = 1; x <= 78; ++x)
    for (int z = 1; z <= 18; ++z) {
      north += m.observed({{x, 10, z}, 2});  // -y faces of the north wall
      south += m.observed({{x, 0, z}, 3});   // +y faces of the south wall, behind the camera
    }
  EXPECT_EQ(south, 0u);
  // By hand: the camera is at y = 0.35 m, z = 1.05 m; the north wall's face
  // at y = 1.0 m is 0.65 m away, and the vertical half field of view
  // atan(240 / 525) = 24.6 deg spans +-0.30 m there: z in [0.75, 1.35] m,
  // rows 7..13 of 18, i.e. 6 full rows and two partial ones per column.
  EXPECT_GE(north, 78u * 5);
  EXPECT_LE(north, 78u * 8);
  EXPECT_GT(m.observed_percent(), 0.0);
  EXPECT_LT(m.observed_percent(), 60.0);
}

TEST(CoverageMetric, EdgeOnFacesAreNotCounted) {
  const auto c = reference_config();
  const auto w = corridor();
  const CoverageMetric m(w, c);
  // Looking down the corridor: the side walls are seen at grazing angles.
  const auto pose = excov::sim::lattice_camera_pose(c, {20, 5, 10}, 0);
  int side = 0;
  for (const Face& f : m.faces_seen(pose)) {
    const double cx = f.voxel.x + 0.5, cy = f.voxel.y + 0.5, cz = f.voxel.z + 0.5;
    const Eigen::Vector3d to_cam = pose.centre / 0.1 - Eigen::Vector3d(cx, cy, cz);
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[f.dir / 2] = f.dir % 2 ? 1 : -1;
    const double angle = std::acos(n.dot(to_cam) / to_cam.norm()) * 180 / M_PI;
    EXPECT_LT(angle, 70.0) << "face of voxel (" << f.voxel.x << "," << f.voxel.y << "," << f.voxel.z << ") dir " << f.dir;
    side += f.voxel.y == 0 || f.voxel.y == 10;
  }
  // Side-wall voxels 4 m ahead are 0.45 m to the side: about 84 degrees.
  EXPECT_GT(side, 0);
  for (const Face& f : m.faces_seen(pose)) EXPECT_FALSE((f.voxel.y == 0 || f.voxel.y == 10) && f.voxel.x > 40);
}

TEST(CoverageMetric, FaceBehindAPillarIsNotCounted) {
  const auto c = reference_config();
  auto w = corridor();
  const auto pose = excov::sim::lattice_camera_pose(c, {40, 2, 10}, 4);  // looking north from y = 2
  const CoverageMetric open(w, c);
  auto seen = [&](const CoverageMetric& m, Face f) {
    for (const Face& g : m.faces_seen(pose))
      if (g.voxel == f.voxel && g.dir == f.dir) return true;
    return false;
  };
  const Face target{{40, 10, 10}, 2};  // the north wall straight ahead
  EXPECT_TRUE(seen(open, target));
  auto near_pillar = w;
  w.fill({39, 7, 0}, {41, 7, 19});  // a pillar (3 voxels wide) between camera and wall
  const CoverageMetric blocked(w, c);
  EXPECT_FALSE(seen(blocked, target));
  EXPECT_TRUE(seen(blocked, {{40, 7, 10}, 2}));  // its own front face instead (centre depth 4 voxels)
  // One voxel nearer, the pillar's centre (y = 6.5) is exactly on the near
  // plane (camera at y = 3.5, near 3 voxels): the camera cannot measure it.
  // It still hides the wall, and its own face does not count either.
  near_pillar.fill({39, 6, 0}, {41, 6, 19});
  const CoverageMetric too_close(near_pillar, c);
  EXPECT_FALSE(seen(too_close, target));
  EXPECT_FALSE(seen(too_close, {{40, 6, 10}, 2}));
}
