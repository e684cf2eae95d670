// The depth camera against a brute-force ray/box intersection, a wall at a
// distance worked out by hand, and the beam integrator's free / occupied /
// untouched classification on that wall.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

#include "beam_integrator.hpp"
#include "excov/runtime/depth_integrator.hpp"
#include "clearance.hpp"
#include "config.hpp"
#include "support/reference_config.hpp"
#include "depth_camera.hpp"
#include "excov/planner/flown_space.hpp"
#include "office_world.hpp"
#include "support/tiny_table.hpp"

using excov::VoxelKey;
using excov::sim::WorldGrid;
using excov::test::reference_config;

namespace {
WorldGrid wall_world() {
  // Wall: voxels x = 30 (the face at x = 3.0 m), spanning y, z widely.
  WorldGrid w(100000, {0, -60, -40}, 40, 140, 100);
  w.fill({30, -60, -40}, {30, 79, 59});
  w.start = {10, 10, 10};
  return w;
}
}  // namespace

TEST(DepthCamera, WallAtAKnownDistance) {
  const auto c = reference_config();
  const excov::sim::DepthCamera cam(c);
  const auto w = wall_world();
  // MAV at voxel (10,10,10): centre x = 1.05 m, camera 0.1 m ahead: 1.15 m;
  // yaw 0 looks along +x, so every pixel sees the wall at depth 3.0 - 1.15.
  const auto pose = excov::sim::lattice_camera_pose(c, {10, 10, 10}, 0);
  EXPECT_NEAR(pose.centre.x(), 1.15, 1e-12);
  const auto img = cam.render(w, pose);
  ASSERT_EQ(img.width, 640);
  for (int v = 0; v < img.height; v += 7)
    for (int u = 0; u < img.width; u += 7) ASSERT_NEAR(img.at(u, v), 1.85, 1e-6) << u << "," << v;
  // Beyond the range: nothing.
  const auto far_pose = excov::sim::lattice_camera_pose(c, {-30, 10, 10}, 0);  // 5.9 m away, range 4 m
  const auto none = cam.render(w, far_pose);
  for (float d : none.depth) ASSERT_EQ(d, excov::sim::kNoReturn);
  // Nearer than the 0.3 m near limit: too close, which is not a miss.
  const auto near_pose = excov::sim::lattice_camera_pose(c, {27, 10, 10}, 0);  // camera at 2.85 m, wall at 3.0 m
  const auto close = cam.render(w, near_pose);
  for (float d : close.depth) ASSERT_EQ(d, excov::sim::kTooClose);
}

TEST(DepthCamera, MatchesBruteForceRayBoxIntersection) {
  const auto c = excov::test::tiny_config();  // 64x48, f = 40, range 0.15-1.0 m
  const excov::sim::DepthCamera cam(c);
  WorldGrid w(100000, {-15, -15, -12}, 30, 30, 24);
  std::mt19937 rng(11);
  for (int i = 0; i < 400; ++i) w.set_occupied({static_cast<int>(rng() % 30) - 15, static_cast<int>(rng() % 30) - 15,
                                               static_cast<int>(rng() % 24) - 12});
  for (std::size_t yaw : {0u, 1u, 2u, 5u, 11u}) {
    const VoxelKey at{0, 0, 0};
    w.set_occupied(at, false);
    const auto pose = excov::sim::lattice_camera_pose(c, at, yaw);
    const auto img = cam.render(w, pose, 2);
    int hits = 0;
    for (int v = 0; v < img.height; ++v)
      for (int u = 0; u < img.width; ++u) {
        // Brute force: slab test against every occupied voxel's open cube
        // (the ray must enter its interior: t0 < t1), nearest entry; in voxel
        // units, where the tiny config's geometry is exact.
        const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d((u - 31.5) / 40.0, (v - 23.5) / 40.0, 1.0);
        const Eigen::Vector3d o = pose.centre / 0.1;
        double best = INFINITY;
        for (int z = w.min().z; z <= w.max().z; ++z)
          for (int y = w.min().y; y <= w.max().y; ++y)
            for (int x = w.min().x; x <= w.max().x; ++x) {
              if (!w.occupied({x, y, z})) continue;
              double t0 = 0, t1 = INFINITY;
              const double lo[3] = {double(x), double(y), double(z)};
              for (int a = 0; a < 3 && t0 < t1; ++a) {
                if (d[a] == 0) {
                  if (!(o[a] > lo[a] && o[a] < lo[a] + 1)) t0 = INFINITY;
                  continue;
                }
                double ta = (lo[a] - o[a]) / d[a], tb = (lo[a] + 1 - o[a]) / d[a];
                if (ta > tb) std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
              }
              if (t0 < t1 && t0 > 0) best = std::min(best, t0);
            }
        best *= 0.1;
        const double got = img.at(u, v);
        if (best > 1.0) ASSERT_EQ(got, excov::sim::kNoReturn) << "yaw " << yaw << " pixel " << u << "," << v;
        else if (best < 0.15) ASSERT_EQ(got, excov::sim::kTooClose) << "yaw " << yaw << " pixel " << u << "," << v;
        else ASSERT_NEAR(got, best, 1e-6) << "yaw " << yaw << " pixel " << u << "," << v;
        hits += best <= 1.0 && best >= 0.15;
      }
    EXPECT_GT(hits, 100) << "yaw " << yaw;
  }
}

TEST(Clearance, IsTheLargestAllFreeCubeWrittenOut) {
  // Brute force: the largest r whose (2r+1)^3 cube around the cell holds no
  // occupied cell (outside the grid is free), -1 on an occupied cell.
  std::mt19937 rng(5);
  for (int density : {2, 30, 300}) {  // occupied cells per 1000
    WorldGrid w(100000, {-3, 4, -2}, 13, 9, 7);
    for (int z = -2; z < 5; ++z)
      for (int y = 4; y < 13; ++y)
        for (int x = -3; x < 10; ++x) w.set_occupied({x, y, z}, static_cast<int>(rng() % 1000) < density);
    const excov::sim::Clearance c(w);
    for (int z = -2; z < 5; ++z)
      for (int y = 4; y < 13; ++y)
        for (int x = -3; x < 10; ++x) {
          int want = -1;
          for (int r = 0; r < 20; ++r) {
            bool free = true;
            for (int dz = -r; dz <= r && free; ++dz)
              for (int dy = -r; dy <= r && free; ++dy)
                for (int dx = -r; dx <= r && free; ++dx) free = !w.occupied({x + dx, y + dy, z + dz});
            if (!free) break;
            want = r;
          }
          if (want == 19) want = excov::sim::Clearance::kMax;  // no occupied cell at all: the cap
          ASSERT_EQ(c.radius({x, y, z}), want) << "density " << density << " cell " << x << "," << y << "," << z;
        }
  }
  // A grid with no occupied cell: every cell at the cap.
  const WorldGrid empty(100000, {0, 0, 0}, 5, 5, 5);
  EXPECT_EQ(excov::sim::Clearance(empty).radius({2, 2, 2}), excov::sim::Clearance::kMax);
}

TEST(DepthCamera, JumpingOverClearCubesGivesTheStepwiseDepthBitForBit) {
  // The fast traversal against the cell-by-cell one, every answer equal as a
  // double: random rays (axis-parallel and diagonal ones included, which
  // graze edges and corners), origins on the lattice's exact centres and
  // anywhere, inside and outside the grid, in an open world (no walls: rays
  // leave the grid) and in a cluttered one, and every pixel ray of the
  // reference camera at every yaw in the office.
  using excov::sim::trace_depth_voxels;
  using excov::sim::trace_depth_voxels_stepwise;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(0, 1);
  std::size_t compared = 0, hits = 0;
  for (int world = 0; world < 3; ++world) {
    WorldGrid w(100000, {-20, -16, -6}, 48, 40, 14);
    const int n = world == 0 ? 30 : world == 1 ? 600 : 3000;
    for (int i = 0; i < n; ++i) {
      const VoxelKey a{static_cast<int>(rng() % 48) - 20, static_cast<int>(rng() % 40) - 16, static_cast<int>(rng() % 14) - 6};
      const int len = static_cast<int>(rng() % 6);
      w.fill(a, {a.x + (i % 3 == 0 ? len : 0), a.y + (i % 3 == 1 ? len : 0), a.z + (i % 3 == 2 ? len : 0)});
    }
    const excov::sim::Clearance c(w);
    for (int i = 0; i < 40000; ++i) {
      Eigen::Vector3d o;
      for (int a = 0; a < 3; ++a) {
        const double lo = a == 0 ? -26 : a == 1 ? -22 : -9, span = a == 0 ? 60 : a == 1 ? 52 : 20;  // some outside
        o[a] = lo + span * uni(rng);
        if (i % 4 == 0) o[a] = std::floor(o[a]) + 0.5;  // a cell centre: rays through edges and corners
        if (i % 4 == 1) o[a] = std::floor(o[a] * 1048576.0) / 1048576.0;
      }
      Eigen::Vector3d d;
      for (int a = 0; a < 3; ++a) d[a] = 2 * uni(rng) - 1;
      switch (i % 7) {
        case 0: d[rng() % 3] = 0; break;                                       // in a coordinate plane
        case 1: d = Eigen::Vector3d(rng() % 3 - 1.0, rng() % 3 - 1.0, rng() % 3 - 1.0); break;  // axes, diagonals
        case 2: d[rng() % 3] = -0.0; break;
        default: break;
      }
      if (d.isZero()) d.x() = 1;
      const double tmax = 1 + 60 * uni(rng);
      const double want = trace_depth_voxels_stepwise(w, o, d, tmax), got = trace_depth_voxels(c, o, d, tmax);
      ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0)
          << "world " << world << " ray " << i << ": stepwise " << want << ", fast " << got;
      ++compared;
      hits += want != 0;
    }
  }
  // Every pixel of the reference camera at every yaw, from the office's start
  // and from a lattice state beside a wall.
  const auto cfg = reference_config();
  const auto office = excov::sim::make_office({});
  const excov::sim::Clearance c(office);
  const excov::sim::DepthCamera cam(cfg);
  const auto range = cam.range();
  for (VoxelKey at : {office.start, VoxelKey{office.start.x, office.min().y + 4, office.start.z}})
    for (std::size_t yaw = 0; yaw < 16; ++yaw) {
      const auto pose = excov::sim::lattice_camera_pose(cfg, at, yaw);
      const Eigen::Vector3d o = excov::sim::camera_centre_voxels(pose, office.voxel_size());
      const auto& rays = cam.model().pixel_rays();
      for (std::size_t i = 0; i < rays.size(); i += 3) {
        const Eigen::Vector3d d = pose.R_wc * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0);
        const double want = trace_depth_voxels_stepwise(office, o, d, range.far), got = trace_depth_voxels(c, o, d, range.far);
        ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0) << "office yaw " << yaw << " pixel " << i;
        ++compared;
        hits += want != 0;
      }
    }
  EXPECT_GT(hits, compared / 4);  // most rays end on something: the comparison is not of misses only
}

TEST(DepthCamera, PixelStepMeasuresItsGridAsTheFullImageAndNothingElse) {
  // Steps 2, 3 and 7 (7 and 3 do not divide the 640 x 480 image, and 7 not the
  // two threads' 240-row halves: the second half's first row is 245), from a
  // state beside a wall in the office: a kept pixel holds the full image's
  // depth bit for bit, every other pixel is kTooClose, which the integrator
  // skips.
  const auto cfg = reference_config();
  const auto office = excov::sim::make_office({});
  const excov::sim::Clearance c(office);
  const auto pose = excov::sim::lattice_camera_pose(cfg, {office.start.x, office.min().y + 4, office.start.z}, 3);
  const auto full = excov::sim::DepthCamera(cfg).render(c, pose, 2);
  std::size_t returns = 0;
  for (int k : {2, 3, 7}) {
    const excov::sim::DepthCamera cam(cfg, {}, k);
    EXPECT_EQ(cam.pixel_step(), k);
    for (unsigned threads : {1u, 2u}) {
      const auto img = cam.render(c, pose, threads);
      ASSERT_EQ(img.width, full.width);
      ASSERT_EQ(img.height, full.height);
      std::size_t kept = 0;
      for (int v = 0; v < img.height; ++v)
        for (int u = 0; u < img.width; ++u) {
          const float want = u % k == 0 && v % k == 0 ? full.at(u, v) : excov::sim::kTooClose, got = img.at(u, v);
          ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0) << "step " << k << ", " << threads << " threads, pixel " << u << "," << v;
          if (u % k == 0 && v % k == 0) ++kept, returns += std::isfinite(got) && got > 0;
        }
      EXPECT_EQ(kept, static_cast<std::size_t>((640 + k - 1) / k) * ((480 + k - 1) / k));
    }
  }
  EXPECT_GT(returns, 0u);  // the wall is in view: kept pixels are not all misses
  EXPECT_THROW(excov::sim::DepthCamera(cfg, {}, 0), std::invalid_argument);
}

TEST(DepthCamera, NoiseIsSeededAndGrowsWithDepth) {
  const auto c = reference_config();
  excov::sim::DepthNoise n;
  n.enabled = true;
  const excov::sim::DepthCamera cam(c, n);
  const auto w = wall_world();
  const auto pose = excov::sim::lattice_camera_pose(c, {10, 10, 10}, 0);
  const auto a = cam.render(w, pose, 2, 3), b = cam.render(w, pose, 1, 3), d = cam.render(w, pose, 2, 4);
  EXPECT_EQ(a.depth, cam.render(w, pose, 2, 3).depth);  // same frame, same noise
  EXPECT_NE(a.depth, d.depth);
  double sum2 = 0;
  for (float z : a.depth) sum2 += (z - 1.85) * (z - 1.85);
  const double sigma = std::sqrt(sum2 / a.depth.size()), want = 0.0012 + 0.0019 * (1.85 - 0.4) * (1.85 - 0.4);
  EXPECT_NEAR(sigma, want, want * 0.05);
  (void)b;
}

TEST(BeamIntegrator, FreeInFrontOccupiedAtTheWallUntouchedBehind) {
  const auto c = reference_config();
  const excov::sim::DepthCamera cam(c);
  const auto w = wall_world();
  const auto pose = excov::sim::lattice_camera_pose(c, {10, 10, 10}, 0);
  const auto img = cam.render(w, pose);
  excov::VoxelMap map(100000);
  excov::sim::BeamIntegrator integ(cam.model(), {});
  EXPECT_GT(integ.integrate(map, img, pose), 1000u);
  // Along the optical axis (y = 10, z = 10): camera at x = 1.15 m, wall face
  // at 3.0 m, exact depth, band 0. Voxel 29 spans [2.9, 3.0]: the beam leaves
  // it at the return -> free (it is the free cell in front of the wall);
  // voxel 30 spans [3.0, 3.1] and holds the return -> occupied (the return on
  // its boundary: the band 0 still marks it); voxel 31 is behind -> untouched.
  for (int x = 12; x <= 29; ++x) EXPECT_EQ(map.label({x, 10, 10}), excov::Label::kFree) << x;
  EXPECT_EQ(map.label({30, 10, 10}), excov::Label::kOccupied);
  EXPECT_EQ(map.label({31, 10, 10}), excov::Label::kUnknown);
  // A view with no returns clears free space to the 4 m range and no further.
  excov::VoxelMap open(100000);
  const WorldGrid empty(100000, {0, 0, 0}, 1, 1, 1);
  excov::sim::BeamIntegrator(cam.model(), {}).integrate(open, cam.render(empty, pose), pose);
  EXPECT_EQ(open.label({45, 10, 10}), excov::Label::kFree);   // 4.5 m - 1.15 = 3.35 m ahead
  EXPECT_EQ(open.label({55, 10, 10}), excov::Label::kUnknown);  // 5.35 m ahead
  // Too close to measure: nothing is cleared (it is not a miss).
  excov::VoxelMap close(100000);
  const auto near_pose = excov::sim::lattice_camera_pose(c, {27, 10, 10}, 0);
  EXPECT_EQ(excov::sim::BeamIntegrator(cam.model(), {}).integrate(close, cam.render(w, near_pose), near_pose), 0u);
  EXPECT_EQ(close.label({40, 10, 10}), excov::Label::kUnknown);
}

namespace {
// A closed room 8 x 6 x 3 m whose walls, floor and ceiling are 3 voxels thick,
// optionally with three blocks (3 or more voxels thick) in it.
WorldGrid thick_room(bool blocks) {
  WorldGrid w(100000, {0, 0, 0}, 80, 60, 30);
  w.fill({0, 0, 0}, {79, 59, 29});
  w.fill({3, 3, 3}, {76, 56, 26}, false);
  if (blocks) {
    w.fill({20, 20, 3}, {24, 40, 12});  // a long low block
    w.fill({50, 10, 3}, {55, 14, 26});  // a pillar
    w.fill({35, 45, 15}, {60, 50, 18});  // a shelf in mid-air
  }
  w.start = {10, 10, 10};
  return w;
}

// f(k) for every voxel k of w's grid.
template <class F>
void for_each_voxel(const WorldGrid& w, F f) {
  for (int z = w.min().z; z <= w.max().z; ++z)
    for (int y = w.min().y; y <= w.max().y; ++y)
      for (int x = w.min().x; x <= w.max().x; ++x) f(VoxelKey{x, y, z});
}

struct Views {
  bool noisy = false;           // the camera adds its depth noise
  bool band_knows_noise = true; // the beam model's band follows it (as in pilot_run)
  double sigma = 0;             // the band's least depth (the reference config's)
};

// The map of 24 depth images of `w` from random free voxels, every third
// tilted and off the voxel centre (fast path; the reference must agree).
excov::VoxelMap map_of_random_views(const WorldGrid& w, Views v = {}) {
  auto c = reference_config();
  EXPECT_DOUBLE_EQ(c.sensor.sigma, 0.0);  // what Views{} stands for
  c.sensor.sigma = v.sigma;
  excov::sim::DepthNoise noise;
  noise.enabled = v.noisy;
  const excov::sim::DepthCamera cam(c, noise);
  const auto model = excov::sim::beam_model(c, v.band_knows_noise ? noise : excov::sim::DepthNoise{});
  excov::sim::BeamIntegrator fast(cam.model(), model), reference(cam.model(), model);
  excov::VoxelMap map(100000), ref(100000);
  std::mt19937 rng(5);
  for (int i = 0; i < 24;) {
    const VoxelKey k{3 + static_cast<int>(rng() % 74), 3 + static_cast<int>(rng() % 54), 4 + static_cast<int>(rng() % 22)};
    if (w.occupied(k)) continue;
    auto p = excov::sim::lattice_camera_pose(c, k, rng() % 16);
    if (i % 3 == 2) {
      p.R_wc = p.R_wc * Eigen::AngleAxisd(0.4 - 0.05 * i, Eigen::Vector3d::UnitX()).toRotationMatrix() *
               Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitY()).toRotationMatrix();
      p.centre += Eigen::Vector3d(0.031, -0.017, 0.023);
    }
    const auto img = cam.render(w, p, 1, static_cast<std::uint32_t>(i));
    fast.integrate(map, img, p);
    reference.integrate_reference(ref, img, p);
    ++i;
  }
  for_each_voxel(w, [&](VoxelKey k) { EXPECT_EQ(map.log_odds(k), ref.log_odds(k)) << k.x << "," << k.y << "," << k.z; });
  return map;
}

}  // namespace

TEST(BeamIntegrator, ExactDepthInARoomMarksNoFreeVoxelOccupied) {
  // From exact depth a return lies on the surface: every cell in front of it
  // is free, and the occupied band stays inside walls 3 voxels thick: the
  // reference's band 0 marks only the return's voxel, and a fixed band of
  // 0.05 m (half a voxel of depth, at most 0.62 voxel along a beam of this
  // camera) cannot leave the solid again from inside a box. So every voxel
  // the map calls occupied is occupied in the truth. (With the paper's band
  // reaching sigma = 0.05 m in front of the return too, 10,288 free voxels
  // here came out occupied: the layer in front of the walls.)
  for (const double sigma : {0.0, 0.05}) {
    SCOPED_TRACE(sigma);
    const auto w = thick_room(false);
    const auto map = map_of_random_views(w, {.sigma = sigma});
    std::size_t occupied = 0, free_on_surface = 0;
    for_each_voxel(w, [&](VoxelKey k) {
      if (map.label(k) == excov::Label::kOccupied) {
        ++occupied;
        EXPECT_TRUE(w.occupied(k)) << "free voxel " << k.x << "," << k.y << "," << k.z << " mapped occupied";
      }
      bool touches = false;
      for (const VoxelKey d : excov::kFaceSteps) touches = touches || w.occupied(k + d);
      free_on_surface += !w.occupied(k) && touches && map.label(k) == excov::Label::kFree;
    });
    // What the views covered (not a bound on the model: that the test saw walls
    // and the free layer in front of them at all).
    EXPECT_GT(occupied, 5000u);
    EXPECT_GT(free_on_surface, 5000u);
  }
}

TEST(BeamIntegrator, AFixedBandMarksFreeVoxelsOccupiedOnlyBehindAConvexEdge) {
  // The same room with blocks in it, and a fixed band of sigma = 0.05 m
  // behind every return (the sensor model before the band followed the
  // noise). A beam that clips a block's convex edge can leave the block again
  // within sigma of its return; the band then marks the free cells it enters
  // there. The band is at most 0.62 voxel long, so every wrongly occupied
  // cell v touches (face, edge or corner) a block voxel u on a convex edge:
  // u has free neighbours in two perpendicular directions. Nothing else may
  // be wrong, in particular no cell in front of a flat face. (Measured: 226 such cells
  // here; with the paper's band in front of the return too, 10,653 wrong cells,
  // 9,766 of them breaking this rule.)
  const auto w = thick_room(true);
  const auto map = map_of_random_views(w, {.sigma = 0.05});
  // u on a convex edge: free neighbours in two perpendicular directions.
  auto on_convex_edge = [&](VoxelKey u) {
    for (const VoxelKey e : excov::kFaceSteps)
      for (const VoxelKey f : excov::kFaceSteps)
        if (e.x * f.x + e.y * f.y + e.z * f.z == 0 && !w.occupied(u + e) && !w.occupied(u + f)) return true;
    return false;
  };
  std::size_t occupied = 0, behind_edges = 0;
  for_each_voxel(w, [&](VoxelKey v) {
    if (map.label(v) != excov::Label::kOccupied) return;
    ++occupied;
    if (w.occupied(v)) return;
    bool explained = false;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const VoxelKey u = v + VoxelKey{dx, dy, dz};
          explained = explained || (w.occupied(u) && on_convex_edge(u));
        }
    behind_edges += explained;
    EXPECT_TRUE(explained) << "free voxel " << v.x << "," << v.y << "," << v.z << " mapped occupied, not behind a convex edge";
  });
  EXPECT_GT(occupied, 5000u);     // what the views covered
  EXPECT_GT(behind_edges, 0u);    // and the case this test is about occurs
}

TEST(BeamIntegrator, ExactDepthWithTheReferenceBandMarksNoFreeVoxelOccupiedEvenAtConvexEdges) {
  // The room with blocks again, with the reference config's band: sigma 0
  // and no noise, so a beam marks only the voxel holding its return, which
  // exact depth puts on the surface. No free voxel may be mapped occupied,
  // behind a convex edge or anywhere (the case above: 226 with 0.05 m).
  const auto w = thick_room(true);
  const auto map = map_of_random_views(w);
  std::size_t occupied = 0;
  for_each_voxel(w, [&](VoxelKey k) {
    if (map.label(k) != excov::Label::kOccupied) return;
    ++occupied;
    EXPECT_TRUE(w.occupied(k)) << "free voxel " << k.x << "," << k.y << "," << k.z << " mapped occupied";
  });
  EXPECT_GT(occupied, 5000u);  // what the views covered
}

TEST(BeamIntegrator, FastPathMakesTheReferenceMap) {
  // The office, seen from every yaw at the start, from random free lattice
  // states (with and without noise) and from tilted, off-lattice poses whose
  // beams cross edges and corners in every direction: the fast path's map
  // must equal the per-beam reference's, voxel for voxel.
  const auto c = reference_config();
  excov::sim::DepthNoise noisy;
  noisy.enabled = true;
  const excov::sim::DepthCamera cam(c), ncam(c, noisy);
  const auto w = excov::sim::make_office({});
  std::vector<excov::sim::CameraPose> poses;
  for (std::size_t yaw = 0; yaw < 16; ++yaw) poses.push_back(excov::sim::lattice_camera_pose(c, w.start, yaw));
  // Camera centres on voxel corners, level: pixel column u = 582 has a
  // lateral slope of exactly 1/2, so its beam crosses x and y planes at the
  // same depths: the tie rule decides which cells it visits.
  for (std::size_t yaw : {0u, 4u, 2u}) {
    auto p = excov::sim::lattice_camera_pose(c, w.start, yaw);
    p.centre = Eigen::Vector3d(2.0, 7.5, 1.0);
    poses.push_back(p);
  }
  std::mt19937 rng(11);
  while (poses.size() < 43) {
    const VoxelKey k{static_cast<int>(rng() % 200), static_cast<int>(rng() % 150), 5 + static_cast<int>(rng() % 20)};
    if (w.occupied(k)) continue;
    auto p = excov::sim::lattice_camera_pose(c, k, rng() % 16);
    if (poses.size() >= 35) {  // tilted: roll and pitch, position inside the voxel off-centre
      p.R_wc = p.R_wc * Eigen::AngleAxisd(0.3 * (poses.size() - 38.0), Eigen::Vector3d::UnitX()).toRotationMatrix() *
               Eigen::AngleAxisd(0.21, Eigen::Vector3d::UnitY()).toRotationMatrix();
      p.centre += Eigen::Vector3d(0.013, -0.027, 0.031);
    }
    poses.push_back(p);
  }
  excov::VoxelMap fast(100000), ref(100000), fast2(100000);
  // Exact images through the reference config's model (band 0: the return's
  // voxel only), noisy ones through the model whose band follows the noise.
  const auto exact_model = excov::sim::beam_model(c), noisy_model = excov::sim::beam_model(c, noisy);
  excov::sim::BeamIntegrator a(cam.model(), exact_model), b(cam.model(), exact_model), a2(cam.model(), exact_model);
  excov::sim::BeamIntegrator na(cam.model(), noisy_model), nb(cam.model(), noisy_model), na2(cam.model(), noisy_model);
  std::size_t updates = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto img = (i % 2 ? ncam : cam).render(w, poses[i], 2, static_cast<std::uint32_t>(i));
    auto& fa = i % 2 ? na : a;
    auto& fb = i % 2 ? nb : b;
    auto& fa2 = i % 2 ? na2 : a2;
    const std::size_t ua = fa.integrate(fast, img, poses[i]), ub = fb.integrate_reference(ref, img, poses[i]);
    ASSERT_EQ(ua, ub) << "pose " << i;
    ASSERT_EQ(fa2.integrate(fast2, img, poses[i], 2), ub) << "pose " << i << ", 2 threads";
    updates += ua;
  }
  EXPECT_GT(updates, 40u * 5000);
  std::size_t known = 0;
  for (int z = -45; z < 75; ++z)
    for (int y = -45; y < 195; ++y)
      for (int x = -45; x < 245; ++x) {
        ASSERT_EQ(fast.log_odds({x, y, z}), ref.log_odds({x, y, z})) << x << "," << y << "," << z;
        ASSERT_EQ(fast2.log_odds({x, y, z}), ref.log_odds({x, y, z})) << x << "," << y << "," << z << ", 2 threads";
        known += fast.label({x, y, z}) != excov::Label::kUnknown;
      }
  EXPECT_EQ(fast.block_count(), ref.block_count());
  EXPECT_GT(known, 100000u);
}

TEST(BeamIntegrator, NoReturnsAtEveryYawClearOnlyInsideTheFrustum) {
  // Nothing in range: every beam clears to 4 m of depth, the image's corner
  // beams 1.2564 times as far (|(x, y, 1)| at the corner pixels' centres,
  // (319.5 / 525, 239.5 / 525)). Every voxel
  // cleared must lie in front of the camera and within the range along the
  // longest ray; a cube of marks sized by the depth range alone wrapped the
  // far corner beams around to the cube's other side, behind the camera.
  const auto c = reference_config();
  const excov::sim::DepthCamera cam(c);
  const WorldGrid empty(100000, {0, 0, 0}, 1, 1, 1);
  std::size_t cleared = 0;
  for (std::size_t yaw = 0; yaw < 16; ++yaw) {
    const auto pose = excov::sim::lattice_camera_pose(c, {10, 10, 10}, yaw);
    excov::VoxelMap map(100000);
    excov::sim::BeamIntegrator(cam.model(), excov::sim::beam_model(c)).integrate(map, cam.render(empty, pose), pose);
    for (int z = -50; z <= 70; ++z)
      for (int y = -50; y <= 70; ++y)
        for (int x = -50; x <= 70; ++x) {
          if (map.label({x, y, z}) == excov::Label::kUnknown) continue;
          ++cleared;
          const Eigen::Vector3d v = pose.R_wc.transpose() * (Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5) * 0.1 - pose.centre);
          ASSERT_GT(v.z(), -0.1 * std::sqrt(3.0)) << "yaw " << yaw << ": " << x << "," << y << "," << z << " behind the camera";
          ASSERT_LT(v.norm(), 4.0 * 1.2565 + 0.1 * std::sqrt(3.0)) << "yaw " << yaw << ": " << x << "," << y << "," << z;
        }
  }
  EXPECT_GT(cleared, 16u * 20000);  // the frustum to 4 m is 23.7 m^3, 23,700 voxels, and the cells its beams cross
}

TEST(BeamIntegrator, ThePinholeIntegratorOfTheRuntimeIsTheSimulatorsOnAPinholeCamera) {
  // The runtime's own rays from camera_info-like intrinsics, ((u - cx) / fx,
  // (v - cy) / fy), are the generator's camera model's, bit for bit.
  const auto c = reference_config();
  const excov::sim::DepthCamera cam(c);
  const auto made = excov::DepthIntegrator::pinhole(excov::sim::depth_intrinsics(c), excov::sim::beam_model(c));
  ASSERT_TRUE(made.ok()) << made.error().message;
  const auto& rays = cam.model().pixel_rays();
  ASSERT_EQ(made.value().rays().size(), rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(made.value().rays()[i].x, rays[i].x()) << i;
    ASSERT_EQ(made.value().rays()[i].y, rays[i].y()) << i;
  }
}

TEST(BeamIntegrator, ModelComesFromTheConfig) {
  // By hand: 256 ln(0.7/0.3) = 216.9, 256 ln(0.4/0.6) = -103.8,
  // 256 ln(0.1192/0.8808) = -512.0, 256 ln(0.971/0.029) = 898.8.
  auto c = reference_config();
  const auto m = excov::sim::beam_model(c);
  EXPECT_DOUBLE_EQ(m.sigma, 0.0);
  EXPECT_DOUBLE_EQ(m.band(1.85), 0.0);  // exact depth: the return's voxel only
  EXPECT_DOUBLE_EQ(m.front(1.85), 0.0);
  // With the camera's noise, 3 sigma_noise(z) = 3 (0.0012 + 0.0019 (z - 0.4)^2):
  // at 1.85 m, 3 (0.0012 + 0.0019 x 2.1025) = 0.01558425; at 4 m,
  // 3 (0.0012 + 0.0019 x 12.96) = 0.077472. sigma is the band's floor only.
  excov::sim::DepthNoise noise;
  noise.enabled = true;
  auto noisy = excov::sim::beam_model(c, noise);
  EXPECT_NEAR(noisy.front(1.85), 0.01558425, 1e-12);
  EXPECT_NEAR(noisy.band(1.85), 0.01558425, 1e-12);
  EXPECT_NEAR(noisy.band(4.0), 0.077472, 1e-12);
  noisy.sigma = 0.02;
  EXPECT_DOUBLE_EQ(noisy.band(1.85), 0.02);
  EXPECT_NEAR(noisy.front(1.85), 0.01558425, 1e-12);
  EXPECT_NEAR(noisy.band(4.0), 0.077472, 1e-12);
  EXPECT_EQ(m.l_occ, 217);
  EXPECT_EQ(m.l_free, -104);
  EXPECT_DOUBLE_EQ(m.max_range, 4.0);
  const auto l = excov::sim::map_limits(c);
  EXPECT_EQ(l.min, -512);
  EXPECT_EQ(l.max, 899);
  c.sensor.p_occupied = 0.9;  // 256 ln 9 = 562.5 -> 562 (ln 9 = 2.19722, x 256 = 562.49)
  c.sensor.sigma = 0.2;
  EXPECT_EQ(excov::sim::beam_model(c).l_occ, 562);
  // A wider sigma makes more of the beam behind the return occupied, and
  // nothing in front of it. On the wall at depth 1.85 (see
  // FreeInFrontOccupiedAtTheWallUntouchedBehind), voxel k spans depths
  // [0.1 k - 1.15, 0.1 k - 1.05]. With sigma 0.2: voxels 26 [1.45, 1.55] and
  // 29 [1.75, 1.85] are left at or before the return -> free; 30 [1.85, 1.95]
  // holds it -> occupied; 31 [1.95, 2.05] starts before 1.85 + 0.2 ->
  // occupied (untouched with 0.05); 33 [2.15, 2.25] -> untouched. (32 sits
  // on the boundary.)
  const excov::sim::DepthCamera cam(c);
  const auto w = wall_world();
  const auto pose = excov::sim::lattice_camera_pose(c, {10, 10, 10}, 0);
  excov::VoxelMap map(100000);
  excov::sim::BeamIntegrator(cam.model(), excov::sim::beam_model(c)).integrate(map, cam.render(w, pose), pose);
  EXPECT_EQ(map.label({26, 10, 10}), excov::Label::kFree);
  EXPECT_EQ(map.label({29, 10, 10}), excov::Label::kFree);
  EXPECT_EQ(map.label({30, 10, 10}), excov::Label::kOccupied);
  EXPECT_EQ(map.label({31, 10, 10}), excov::Label::kOccupied);
  EXPECT_EQ(map.label({33, 10, 10}), excov::Label::kUnknown);
}

TEST(BeamIntegrator, NoisyDepthMarksNoOccupiedVoxelFree) {
  // With Kinect-like noise a return on a grid-aligned surface lands in front
  // of it half the time, in the free cell there, which is then marked
  // occupied for that image: the map thickens again (measured here: 10,580
  // of the 24,455 occupied voxels are free in the truth; 10,575 of 23,156
  // with a fixed band of 0.05 m). What must hold for a planner that flies
  // through known free space is the other way: no occupied voxel of the
  // truth mapped free. A beam that clips a surface voxel and comes back long
  // would mark it free; the band that follows the noise leaves the cells
  // within 3 sigma_noise(z) in front of the return untouched, so it does not.
  // A model blind to the noise (band 0, every cell left before the return
  // free) maps such voxels free (measured: 27), which is the case this test
  // is about.
  const auto w = thick_room(true);
  auto wrongly_free = [&](const excov::VoxelMap& map) {
    std::size_t n = 0;
    for_each_voxel(w, [&](VoxelKey k) { n += w.occupied(k) && map.label(k) == excov::Label::kFree; });
    return n;
  };
  const auto map = map_of_random_views(w, {.noisy = true});
  EXPECT_EQ(wrongly_free(map), 0u);
  std::size_t occupied = 0;
  for_each_voxel(w, [&](VoxelKey k) { occupied += map.label(k) == excov::Label::kOccupied; });
  EXPECT_GT(occupied, 5000u);  // what the views covered
  EXPECT_GT(wrongly_free(map_of_random_views(w, {.noisy = true, .band_knows_noise = false})), 0u);
}

TEST(FlownSpace, TheSweptVoxelsStayFreeThroughTwoWrongOccupiedImages) {
  // The swath the MAV flew is set free at the clamp's floor: from -512, one
  // or two occupied updates (+217 each) leave it free (-295, -78), a third
  // makes it occupied (+139). Voxels outside the swath are untouched.
  const auto c = reference_config();
  const auto model = excov::sim::beam_model(c);
  excov::VoxelMap map(100000, excov::sim::map_limits(c));
  const std::vector<excov::format::VoxelOffset> swept{{0, 0, 0, 0}, {1, 0, 0, 0}, {1, 1, -1, 0}};
  const VoxelKey at{5, 6, 7};
  for (const auto& v : swept) map.integrate(at + VoxelKey{v.dx, v.dy, v.dz}, model.l_occ);  // a wrong occupied mark
  map.integrate({9, 9, 9}, model.l_occ);
  (void)map.take_label_changes();
  excov::carve_flown(map, swept, at);
  const auto changed = map.take_label_changes();
  EXPECT_FALSE(changed.changed.empty());  // the caches hear of it, as of any label change
  for (const auto& v : swept) {
    const VoxelKey k = at + VoxelKey{v.dx, v.dy, v.dz};
    EXPECT_EQ(map.label(k), excov::Label::kFree);
    EXPECT_EQ(map.log_odds(k), -512);
  }
  EXPECT_EQ(map.label({9, 9, 9}), excov::Label::kOccupied);
  const VoxelKey k = at + VoxelKey{1, 1, -1};
  map.integrate(k, model.l_occ);
  map.integrate(k, model.l_occ);
  EXPECT_EQ(map.label(k), excov::Label::kFree);
  EXPECT_EQ(map.log_odds(k), -78);
  map.integrate(k, model.l_occ);
  EXPECT_EQ(map.label(k), excov::Label::kOccupied);
}
