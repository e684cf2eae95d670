// The depth integrator (depth_integrator.hpp) on its own, standard library
// only: single beams worked out by hand (free up to the return, the
// return's voxel occupied), the pixel rules of both encodings, a map of any
// type, frames with padded rows, the fast path against the reference path
// with one and two threads on random scenes, and every refused input
// leaving the map untouched. The simulator's use of it is tested in
// tests/sim/test_sensor.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "excov/runtime/depth_integrator.hpp"
#include "excov/runtime/voxel_map.hpp"

using excov::BeamModel;
using excov::DepthEncoding;
using excov::DepthFrame;
using excov::DepthIntegrator;
using excov::DepthIntrinsics;
using excov::DepthPose;
using excov::VoxelKey;

namespace {

// Any map: it records each update (the concept needs no more).
struct RecordingMap {
  std::uint32_t voxel_um = 100000;  // 0.1 m
  std::uint32_t voxel_size_um() const { return voxel_um; }
  void integrate(VoxelKey k, std::int16_t delta) {
    auto [it, fresh] = updates.emplace(std::array<int, 3>{k.x, k.y, k.z}, delta);
    if (!fresh) ++twice;
  }
  std::map<std::array<int, 3>, std::int16_t> updates;
  int twice = 0;
};
static_assert(excov::LogOddsMap<RecordingMap>);
static_assert(excov::LogOddsMap<excov::VoxelMap>);

// The camera looking along world +x: its z is +x, its x (right) is -y, its
// y (down) is -z. Centre in voxel (0, 0, 0), at its middle.
DepthPose looking_along_x() {
  DepthPose p;
  p.centre = {0.05, 0.05, 0.05};
  p.R_wc = {0, 0, 1, -1, 0, 0, 0, -1, 0};
  return p;
}

DepthIntegrator one_pixel(BeamModel m = {}, excov::DepthValidity v = {}) {
  // A 1 x 1 image whose pixel centre is the principal point: the ray is the optical axis.
  auto made = DepthIntegrator::pinhole({1, 1, 100, 100, 0, 0}, m, v);
  EXPECT_TRUE(made.ok());
  return std::move(made).value();
}

DepthFrame frame_of(const float* px, int w = 1, int h = 1) {
  return {w, h, DepthEncoding::kFloat32Metres, px, static_cast<std::size_t>(w) * 4};
}
DepthFrame frame_of(const std::uint16_t* px, int w = 1, int h = 1) {
  return {w, h, DepthEncoding::kUint16Millimetres, px, static_cast<std::size_t>(w) * 2};
}

constexpr std::int16_t kOcc = 217, kFree = -104;

}  // namespace

TEST(DepthIntegrator, OneBeamFreeUpToTheReturnAndTheReturnsVoxelOccupied) {
  // From x = 0.05 m along +x a return at 1.0 m lies at x = 1.05, inside
  // voxel 10: voxels 0..9 are left before it (free), voxel 10 holds it.
  auto integ = one_pixel();
  RecordingMap m;
  const float d = 1.0f;
  const auto r = integ.integrate(m, frame_of(&d), looking_along_x());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value(), 11u);
  ASSERT_EQ(m.updates.size(), 11u);
  for (int x = 0; x < 10; ++x) EXPECT_EQ((m.updates[{x, 0, 0}]), kFree) << x;
  EXPECT_EQ((m.updates[{10, 0, 0}]), kOcc);
  EXPECT_EQ(m.twice, 0);
  // A band of 0.22 m: the voxels the beam enters less than 0.22 m behind
  // the return are occupied too; along the beam voxel 11 is entered at
  // depth 1.05 and voxel 12 at 1.15, voxel 13 at 1.25 is not.
  BeamModel wide;
  wide.sigma = 0.22;
  auto integ2 = one_pixel(wide);
  RecordingMap m2;
  ASSERT_TRUE(integ2.integrate(m2, frame_of(&d), looking_along_x()).ok());
  EXPECT_EQ(m2.updates.size(), 13u);
  for (int x = 10; x <= 12; ++x) EXPECT_EQ((m2.updates[{x, 0, 0}]), kOcc) << x;
  EXPECT_FALSE(m2.updates.count({13, 0, 0}));
}

TEST(DepthIntegrator, NoReturnClearsToTheRangeAndPixelsWithoutInformationDoNothing) {
  // +inf, or a return beyond max_range (4 m): free through the voxel the
  // range ends in, x = 0.05 + 4.0 = 4.05 in voxel 40.
  for (const float d : {std::numeric_limits<float>::infinity(), 4.5f}) {
    auto integ = one_pixel();
    RecordingMap m;
    ASSERT_TRUE(integ.integrate(m, frame_of(&d), looking_along_x()).ok());
    EXPECT_EQ(m.updates.size(), 41u) << d;
    for (const auto& [k, v] : m.updates) EXPECT_EQ(v, kFree);
    EXPECT_TRUE(m.updates.count({40, 0, 0}));
    // Not clearing on no return: nothing.
    auto quiet = one_pixel({}, {0, false});
    RecordingMap q;
    ASSERT_TRUE(quiet.integrate(q, frame_of(&d), looking_along_x()).ok());
    EXPECT_TRUE(q.updates.empty()) << d;
  }
  // NaN, -inf, 0, negative, and nearer than min_range: no information.
  for (const float d : {std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::infinity(), 0.f, -1.f}) {
    auto integ = one_pixel();
    RecordingMap m;
    ASSERT_TRUE(integ.integrate(m, frame_of(&d), looking_along_x()).ok());
    EXPECT_TRUE(m.updates.empty()) << d;
  }
  auto near = one_pixel({}, {0.5, true});
  RecordingMap m;
  const float close = 0.3f, far = 0.62f;
  ASSERT_TRUE(near.integrate(m, frame_of(&close), looking_along_x()).ok());
  EXPECT_TRUE(m.updates.empty());
  ASSERT_TRUE(near.integrate(m, frame_of(&far), looking_along_x()).ok());
  EXPECT_EQ(m.updates.size(), 7u);  // voxels 0..5 free, 6 (x = 0.67) holds the return
  EXPECT_EQ((m.updates[{6, 0, 0}]), kOcc);
}

TEST(DepthIntegrator, ARayFarFromTheAxisGoesFartherThanTheRangeAndStaysOnItsLine) {
  // Depth is along the optical axis: the ray (3, 0, 1) reaches 4 m of depth
  // 12 m to the side. With the camera's axes the world's, its no-return beam
  // clears the voxels along x - 0.5 = 3 (z - 0.5) (voxel units) from the
  // camera's voxel to depth 40 (voxel (120, 0, 40)): 120 x crossings and 40
  // z crossings, each z crossing at a corner where an x crossing is too
  // (x = 3k - 1 at z = k), counted once: 121 voxels, each within a voxel of
  // the line, none wrapped around to the other side of the cube.
  auto made = DepthIntegrator::from_rays(1, 1, {{3, 0}}, {});
  ASSERT_TRUE(made.ok());
  DepthPose p;
  p.centre = {0.05, 0.05, 0.05};
  RecordingMap m;
  const float miss = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(made.value().integrate(m, frame_of(&miss), p).ok());
  EXPECT_EQ(m.updates.size(), 121u);
  EXPECT_TRUE(m.updates.count({120, 0, 40}));
  for (const auto& [k, v] : m.updates) {
    EXPECT_EQ(k[1], 0);
    EXPECT_GE(k[0], 0);
    EXPECT_LE(std::abs(k[0] + 0.5 - 3 * (k[2] + 0.5) + 1), 4.0) << k[0] << " " << k[2];
  }
}

TEST(DepthIntegrator, MillimetresAreTheSameAsMetresAndZeroIsNoInformation) {
  // A 40 x 30 pinhole camera; each pixel a multiple of 125 mm (so that its
  // metres are the same number as a float and as mm x 0.001), as float
  // metres and as uint16 millimetres.
  auto made = DepthIntegrator::pinhole({40, 30, 35, 35, 19.5, 14.5}, {});
  ASSERT_TRUE(made.ok());
  std::mt19937 rng(7);
  std::vector<std::uint16_t> mm(40 * 30);
  std::vector<float> m(40 * 30);
  for (std::size_t i = 0; i < mm.size(); ++i) {
    mm[i] = i % 17 == 0 ? 0 : static_cast<std::uint16_t>(125 * (2 + rng() % 38));  // some beyond the 4 m range
    m[i] = static_cast<float>(mm[i] / 125) * 0.125f;
    ASSERT_EQ(static_cast<double>(m[i]), mm[i] * 0.001) << mm[i];
  }
  DepthPose p = looking_along_x();
  p.centre = {1.234, -0.5, 1.1};
  RecordingMap a, b;
  auto i1 = made.value(), i2 = made.value();
  const auto ra = i1.integrate(a, frame_of(mm.data(), 40, 30), p), rb = i2.integrate(b, frame_of(m.data(), 40, 30), p);
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_GT(ra.value(), 100u);
  EXPECT_EQ(a.updates, b.updates);
}

namespace {
// A random scene: a pinhole camera at a random pose, random depths with
// some no-return and no-information pixels.
struct Scene {
  std::vector<float> depth;
  DepthPose pose;
};
Scene random_scene(std::mt19937& rng, int w, int h) {
  Scene s;
  std::uniform_real_distribution<double> u(-1, 1), z(0.2, 4.6);
  // A random rotation from a random unit quaternion.
  double q[4], n = 0;
  for (double& x : q) {
    x = u(rng);
    n += x * x;
  }
  n = std::sqrt(n);
  for (double& x : q) x /= n;
  const double a = q[0], b = q[1], c = q[2], d = q[3];
  s.pose.R_wc = {a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c),
                 2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b),
                 2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d};
  s.pose.centre = {u(rng) * 3, u(rng) * 3, u(rng) * 3};
  s.depth.resize(static_cast<std::size_t>(w) * h);
  for (float& x : s.depth) {
    const unsigned k = rng() % 20;
    x = k == 0 ? std::numeric_limits<float>::infinity() : k == 1 ? 0.f : static_cast<float>(z(rng));
  }
  // Some pixels on exact voxel boundaries (the tie rule).
  for (std::size_t i = 0; i < s.depth.size(); i += 13) s.depth[i] = 0.1f * static_cast<float>(1 + i % 30);
  return s;
}
}  // namespace

TEST(DepthIntegrator, FastPathEqualsTheReferenceWithOneAndTwoThreadsAndEachVoxelOnce) {
  BeamModel noisy;
  noisy.noise.enabled = true;
  noisy.sigma = 0.02;
  std::mt19937 rng(11);
  std::size_t updates = 0;
  for (const BeamModel& model : {BeamModel{}, noisy})
    for (int k = 0; k < 6; ++k) {
      const Scene s = random_scene(rng, 48, 36);
      auto made = DepthIntegrator::pinhole({48, 36, 40, 41, 23.5, 17.5}, model);
      ASSERT_TRUE(made.ok());
      DepthIntegrator fast = made.value(), fast2 = made.value(), ref = made.value();
      RecordingMap a, b, c;
      ASSERT_TRUE(fast.integrate(a, frame_of(s.depth.data(), 48, 36), s.pose, 1).ok());
      ASSERT_TRUE(fast2.integrate(b, frame_of(s.depth.data(), 48, 36), s.pose, 2).ok());
      ASSERT_TRUE(ref.integrate_reference(c, frame_of(s.depth.data(), 48, 36), s.pose).ok());
      EXPECT_EQ(a.updates, c.updates) << "scene " << k;
      EXPECT_EQ(b.updates, c.updates) << "scene " << k;
      EXPECT_EQ(a.twice + b.twice + c.twice, 0);
      updates += a.updates.size();
      // The same integrator again on the same frame: the same updates (its
      // scratch is clean between frames).
      RecordingMap again;
      ASSERT_TRUE(fast.integrate(again, frame_of(s.depth.data(), 48, 36), s.pose, 1).ok());
      EXPECT_EQ(again.updates, a.updates);
    }
  EXPECT_GT(updates, 10000u);
}

TEST(DepthIntegrator, LevelCameraColumnsEqualTheReferenceWhereCrossingsTie) {
  // A level camera (its y axis vertical in the world) steps each image
  // column's x and y crossings once. Here its rays have slopes of exactly
  // 0, 1/2, 1 and 2 against the optical axis, and the camera sits at voxel
  // centres and corners of 1/8 m voxels (exact in binary), and 1e-11 and
  // 1e-8 voxels beside them (inside and outside the tie limit), so that x,
  // y and z crossings coincide, nearly coincide, or just miss: the maps
  // must still be the reference's, voxel for voxel.
  const double h = std::sqrt(0.5);
  const double yaws[][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {h, h}, {-h, h}};
  BeamModel noisy;
  noisy.noise.enabled = true;
  std::mt19937 rng(3);
  std::size_t updates = 0, poses = 0;
  for (const BeamModel& model : {BeamModel{}, noisy})
    for (const auto& cs : yaws)
      for (const double at : {0.5, 0.0, 0.5 + 1e-11, 1e-8, 0.5 - 1e-8}) {
        DepthPose p;
        const double c = cs[0], s = cs[1];
        p.R_wc = {s, 0, c, -c, 0, s, 0, -1, 0};  // optical axis (c, s, 0), image down -z
        p.centre = {(3 + at) * 0.125, (-2 + at) * 0.125, (1 + at) * 0.125};
        std::vector<float> depth(41 * 41);
        std::uniform_real_distribution<float> z(0.1f, 4.5f);
        for (std::size_t i = 0; i < depth.size(); ++i) {
          const unsigned k = rng() % 16;
          depth[i] = k == 0   ? std::numeric_limits<float>::infinity()
                     : k == 1 ? 0.f
                     : k < 6  ? 0.125f * static_cast<float>(1 + rng() % 30)  // on a voxel boundary
                              : z(rng);
        }
        auto made = DepthIntegrator::pinhole({41, 41, 10, 10, 20, 20}, model);
        ASSERT_TRUE(made.ok());
        DepthIntegrator fast = made.value(), fast2 = made.value(), ref = made.value();
        RecordingMap a, b, r;
        a.voxel_um = b.voxel_um = r.voxel_um = 125000;
        ASSERT_TRUE(fast.integrate(a, frame_of(depth.data(), 41, 41), p, 1).ok());
        ASSERT_TRUE(fast2.integrate(b, frame_of(depth.data(), 41, 41), p, 2).ok());
        ASSERT_TRUE(ref.integrate_reference(r, frame_of(depth.data(), 41, 41), p).ok());
        EXPECT_EQ(a.updates, r.updates) << "yaw (" << c << ", " << s << "), at " << at;
        EXPECT_EQ(b.updates, r.updates) << "yaw (" << c << ", " << s << "), at " << at << ", 2 threads";
        EXPECT_EQ(a.twice + b.twice + r.twice, 0);
        updates += a.updates.size();
        ++poses;
      }
  EXPECT_EQ(poses, 60u);
  EXPECT_GT(updates, 60u * 1000);
}

TEST(DepthIntegrator, PaddedRowsReadTheSamePixels) {
  std::mt19937 rng(3);
  const Scene s = random_scene(rng, 20, 10);
  std::vector<std::uint8_t> padded(10 * 96, 0xff);  // rows of 96 bytes, 80 of them pixels; 0xff padding is NaN
  for (int v = 0; v < 10; ++v) std::memcpy(&padded[v * 96], &s.depth[v * 20], 80);
  auto made = DepthIntegrator::pinhole({20, 10, 18, 18, 9.5, 4.5}, {});
  ASSERT_TRUE(made.ok());
  auto i1 = made.value(), i2 = made.value();
  RecordingMap a, b;
  ASSERT_TRUE(i1.integrate(a, frame_of(s.depth.data(), 20, 10), s.pose).ok());
  ASSERT_TRUE(i2.integrate(b, {20, 10, DepthEncoding::kFloat32Metres, padded.data(), 96}, s.pose).ok());
  EXPECT_EQ(a.updates, b.updates);
}

TEST(DepthIntegrator, RefusesWhatItCannotIntegrateNamingItAndWritesNothing) {
  auto integ = one_pixel();
  RecordingMap m;
  const float d = 1.0f;
  const auto expect_refused = [&](const excov::Result<std::size_t>& r, const std::string& says) {
    ASSERT_FALSE(r.ok()) << says;
    EXPECT_EQ(r.error().code, excov::ErrorCode::kBadArgument);
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
    EXPECT_TRUE(m.updates.empty());
  };
  expect_refused(integ.integrate(m, frame_of(&d, 2, 1), looking_along_x()), "expected 1 x 1 pixels, got 2 x 1");
  expect_refused(integ.integrate(m, {1, 1, DepthEncoding::kFloat32Metres, nullptr, 4}, looking_along_x()), "no pixel data");
  expect_refused(integ.integrate(m, {1, 1, DepthEncoding::kFloat32Metres, &d, 2}, looking_along_x()),
                 "row step of at least 4 bytes, got 2");
  DepthPose bad = looking_along_x();
  bad.centre[1] = std::nan("");
  expect_refused(integ.integrate(m, frame_of(&d), bad), "camera centre is not finite");
  bad = looking_along_x();
  bad.R_wc[4] = std::numeric_limits<double>::infinity();
  expect_refused(integ.integrate(m, frame_of(&d), bad), "rotation is not finite");
  bad = looking_along_x();
  bad.centre[0] = 1e12;
  expect_refused(integ.integrate(m, frame_of(&d), bad), "out of the map's key range");
  // The integrator itself.
  EXPECT_FALSE(DepthIntegrator::pinhole({0, 10, 1, 1, 0, 0}, {}).ok());
  EXPECT_FALSE(DepthIntegrator::pinhole({10, 10, 0, 1, 0, 0}, {}).ok());
  EXPECT_FALSE(DepthIntegrator::pinhole({10, 10, 1, std::nan(""), 0, 0}, {}).ok());
  EXPECT_FALSE(DepthIntegrator::from_rays(2, 2, std::vector<excov::PixelRay>(3), {}).ok());
  BeamModel no_range;
  no_range.max_range = 0;
  const auto r = DepthIntegrator::pinhole({1, 1, 1, 1, 0, 0}, no_range);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_range"), std::string::npos) << r.error().message;
  EXPECT_FALSE(DepthIntegrator::pinhole({1, 1, 1, 1, 0, 0}, {}, {-1, true}).ok());
  // A noise that shrinks with depth would make the band's front negative.
  BeamModel shrinking;
  shrinking.noise.enabled = true;
  shrinking.noise.b = -0.001;
  const auto n = DepthIntegrator::pinhole({1, 1, 1, 1, 0, 0}, shrinking);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.error().message.find("depth noise: expected finite a, b >= 0"), std::string::npos) << n.error().message;
  EXPECT_NE(n.error().message.find("b -0.001"), std::string::npos) << n.error().message;
}

TEST(DepthIntegrator, IntoAVoxelMapTheLabelsFollowTheLogOdds) {
  // The runtime's own map: one beam makes voxels 0..9 free and 10 occupied.
  excov::VoxelMap map(100000);
  auto integ = one_pixel();
  const float d = 1.0f;
  ASSERT_TRUE(integ.integrate(map, frame_of(&d), looking_along_x()).ok());
  for (int x = 0; x < 10; ++x) EXPECT_EQ(map.label({x, 0, 0}), excov::Label::kFree) << x;
  EXPECT_EQ(map.label({10, 0, 0}), excov::Label::kOccupied);
  EXPECT_EQ(map.label({11, 0, 0}), excov::Label::kUnknown);
}
