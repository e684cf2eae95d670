// OnboardExplorer (onboard_explorer.hpp) on the tiny table with nothing but
// the standard library, as a flight computer builds it (this test runs in
// the aarch64 suite too): a closed box room, depth images rendered by
// intersecting each pixel's ray with the room's six inner faces (a float
// reference of its own, not the simulator's renderer), the MAV at each
// setpoint. The loop ends by itself; every state it flies to is inside the
// room; the map holds no wall voxel free and no inside voxel occupied; the
// timed path's clock is the lattice's edge costs; the same run twice is the
// same run; and the pose rules (waiting, arrived, drifted) by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "excov/planner/onboard_explorer.hpp"
#include "support/tiny_lattice.hpp"

using excov::BodyPose;
using excov::Label;
using excov::LatticeState;
using excov::OnboardStatus;
using excov::VoxelKey;

namespace {

excov::test::TinyLattice& fx() { return excov::test::tiny_lattice(); }

constexpr double kVoxel = 0.1;
// The room's inside, in voxel keys (key k spans [k, k + 1) voxels): keys
// -8..8 across, -3..3 high. Its walls are the layer of keys around it.
constexpr int kIn = 8, kInZ = 3;
// Its inner faces, metres.
constexpr double kLo = -kIn * kVoxel, kHi = (kIn + 1) * kVoxel, kLoZ = -kInZ * kVoxel, kHiZ = (kInZ + 1) * kVoxel;

bool inside(VoxelKey k) { return std::abs(k.x) <= kIn && std::abs(k.y) <= kIn && std::abs(k.z) <= kInZ; }
bool wall(VoxelKey k) {
  const bool in_shell = k.x >= -kIn - 1 && k.x <= kIn + 1 && k.y >= -kIn - 1 && k.y <= kIn + 1 && k.z >= -kInZ - 1 &&
                        k.z <= kInZ + 1;
  return in_shell && !inside(k);
}

// The tiny config's camera (tests/support/tiny_table.hpp) and its mount:
// 0.1 m ahead of the body, looking along body +x (OpenCV's optical frame:
// x right, y down, z forward).
const excov::DepthIntrinsics kCamera{64, 48, 40, 40, 31.5, 23.5};

excov::DepthPose camera_pose(const BodyPose& b) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  excov::DepthPose p;
  p.centre = {b.x + 0.1 * c, b.y + 0.1 * s, b.z};
  // Columns: camera x = body -y, camera y = body -z, camera z = body +x.
  p.R_wc = {s, 0, c, -c, 0, s, 0, -1, 0};
  return p;
}

// The depth (along the optical axis) of each pixel: the nearest of the six
// faces along the ray R_wc (x, y, 1), in double, stored as float metres.
std::vector<float> render(const excov::DepthPose& p) {
  std::vector<float> img(static_cast<std::size_t>(kCamera.width) * kCamera.height);
  for (int v = 0; v < kCamera.height; ++v)
    for (int u = 0; u < kCamera.width; ++u) {
      const double x = (u - kCamera.cx) / kCamera.fx, y = (v - kCamera.cy) / kCamera.fy;
      double d[3];
      for (int a = 0; a < 3; ++a) d[a] = p.R_wc[3 * a] * x + p.R_wc[3 * a + 1] * y + p.R_wc[3 * a + 2];
      const double lo[3] = {kLo, kLo, kLoZ}, hi[3] = {kHi, kHi, kHiZ};
      double t = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (d[a] > 0) t = std::min(t, (hi[a] - p.centre[a]) / d[a]);
        if (d[a] < 0) t = std::min(t, (lo[a] - p.centre[a]) / d[a]);
      }
      img[static_cast<std::size_t>(v) * kCamera.width + u] = static_cast<float>(t);
    }
  return img;
}

excov::OnboardOptions options(const std::string& planner) {
  excov::OnboardOptions o;
  o.planner = planner;
  o.settings.volume = {{-6, -6, -1}, {6, 6, 1}};  // the body (0.15 m radius) clear of the walls
  o.settings.seed = 1;
  o.camera = kCamera;
  o.beam.max_range = 1.0;  // the tiny table's far depth
  return o;
}

struct Flight {
  std::vector<excov::TimedState> setpoints;
  std::vector<std::vector<excov::TimedState>> paths;
  bool done = false;
  std::string stop;
};

Flight fly(excov::OnboardExplorer& ex, BodyPose pose, std::size_t max_steps) {
  Flight f;
  for (std::size_t i = 0; i < max_steps; ++i) {
    const auto img = render(camera_pose(pose));
    const excov::DepthFrame frame{kCamera.width, kCamera.height, excov::DepthEncoding::kFloat32Metres, img.data(),
                                  kCamera.width * sizeof(float)};
    EXPECT_TRUE(ex.add_frame(frame, camera_pose(pose)).ok());
    const auto plan = ex.plan(pose);
    EXPECT_TRUE(plan.ok());
    if (!plan.ok()) break;
    if (plan->status == OnboardStatus::kDone) {
      f.done = true;
      f.stop = ex.planner().stop().text;
      break;
    }
    EXPECT_EQ(plan->status, OnboardStatus::kFlying) << "step " << i;
    if (!plan->setpoint) break;
    f.setpoints.push_back(*plan->setpoint);
    f.paths.push_back(plan->path);
    pose = {plan->setpoint->x, plan->setpoint->y, plan->setpoint->z, plan->setpoint->yaw};
  }
  return f;
}

const BodyPose kStart{0.05, 0.05, 0.05, 0};  // the centre of voxel (0, 0, 0)

}  // namespace

TEST(OnboardExplorerInABox, FliesUntilItStopsByItselfInsideTheRoomAndMapsOnlyWhatIsThere) {
  const auto& lat = fx().lattice;
  for (const std::string planner : {"frontier", "coverage", "tour"}) {
    SCOPED_TRACE(planner);
    auto made = excov::OnboardExplorer::create(fx().tables, options(planner));
    ASSERT_TRUE(made.ok()) << made.error().message;
    auto& ex = *made.value();
    const Flight f = fly(ex, kStart, 2000);
    ASSERT_TRUE(f.done) << "not done after " << f.setpoints.size() << " moves";
    EXPECT_FALSE(f.stop.empty());
    ASSERT_GT(f.setpoints.size(), 3u);  // it went somewhere before stopping
    // Every state flown to: its body inside the room.
    for (const auto& sp : f.setpoints)
      for (const auto& o : lat.body()) {
        const VoxelKey k = sp.state.position + VoxelKey{o.dx, o.dy, o.dz};
        ASSERT_TRUE(inside(k)) << "a body voxel of a state flown to is not inside the room";
      }
    // The map: occupied only on walls, free only inside (the exact-depth
    // rule and a collision-free flight), and some of both.
    std::size_t occupied = 0, free = 0;
    for (int z = -kInZ - 3; z <= kInZ + 3; ++z)
      for (int y = -kIn - 3; y <= kIn + 3; ++y)
        for (int x = -kIn - 3; x <= kIn + 3; ++x) {
          const VoxelKey k{x, y, z};
          const Label l = ex.map().label(k);
          if (l == Label::kOccupied) {
            ++occupied;
            ASSERT_TRUE(wall(k)) << "voxel " << x << " " << y << " " << z << " mapped occupied";
          } else if (l == Label::kFree) {
            ++free;
            ASSERT_TRUE(inside(k)) << "voxel " << x << " " << y << " " << z << " mapped free";
          }
        }
    EXPECT_GT(occupied, 0u);
    EXPECT_GT(free, 0u);
    // The timed paths: each step's time is its lattice move's cost.
    for (const auto& path : f.paths) {
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front().t_s, 0);
      for (std::size_t k = 1; k < path.size(); ++k) {
        bool found = false;
        const auto [first, last] = lat.moves_from(path[k - 1].state.yaw);
        for (auto p = first.value(); p < last.value(); ++p) {
          const excov::PrimitiveId id(p);
          if (lat.apply(path[k - 1].state, id) != path[k].state) continue;
          found = true;
          EXPECT_NEAR(path[k].t_s - path[k - 1].t_s, lat.primitive(id).cost_ms / 1000.0, 1e-9);
        }
        ASSERT_TRUE(found) << "no lattice move between a path's states " << k - 1 << " and " << k;
      }
    }
    // The same inputs, the same flight.
    auto again = excov::OnboardExplorer::create(fx().tables, options(planner));
    ASSERT_TRUE(again.ok());
    const Flight g = fly(*again.value(), kStart, 2000);
    ASSERT_EQ(g.setpoints.size(), f.setpoints.size());
    for (std::size_t i = 0; i < f.setpoints.size(); ++i) ASSERT_EQ(g.setpoints[i].state, f.setpoints[i].state) << i;
    EXPECT_EQ(g.stop, f.stop);
  }
}

TEST(OnboardExplorerInABox, WaitsOnTheWayGoesOnWhenArrivedAndReanchorsWhenPushed) {
  auto made = excov::OnboardExplorer::create(fx().tables, options("coverage"));
  ASSERT_TRUE(made.ok()) << made.error().message;
  auto& ex = *made.value();
  auto step = [&](const BodyPose& pose) {
    const auto img = render(camera_pose(pose));
    const excov::DepthFrame frame{kCamera.width, kCamera.height, excov::DepthEncoding::kFloat32Metres, img.data(),
                                  kCamera.width * sizeof(float)};
    EXPECT_TRUE(ex.add_frame(frame, camera_pose(pose)).ok());
    auto p = ex.plan(pose);
    EXPECT_TRUE(p.ok());
    return *p;
  };
  // Anchored at the voxel holding the start: the state at (0, 0, 0), yaw 0.
  const auto first = step({0.03, 0.08, 0.01, 0.02});
  ASSERT_EQ(first.status, OnboardStatus::kFlying);
  EXPECT_EQ(first.at.state, (LatticeState{{0, 0, 0}, excov::YawBin(0)}));
  EXPECT_DOUBLE_EQ(first.at.x, 0.05);  // the voxel's centre
  EXPECT_DOUBLE_EQ(first.at.y, 0.05);
  EXPECT_DOUBLE_EQ(first.at.z, 0.05);
  ASSERT_TRUE(first.setpoint);
  // Still at the start (within 0.1 m and 12 degrees): the same setpoint.
  const auto waiting = step({0.05, 0.05, 0.05, 0.1});
  EXPECT_EQ(waiting.status, OnboardStatus::kWaiting);
  EXPECT_FALSE(waiting.replanned);
  EXPECT_EQ(waiting.setpoint->state, first.setpoint->state);
  // At the setpoint but for a tracking error: it goes on from the setpoint.
  const auto sp = *first.setpoint;
  const auto arrived = step({sp.x + 0.04, sp.y - 0.03, sp.z + 0.02, sp.yaw + 0.1});
  EXPECT_EQ(arrived.status, OnboardStatus::kFlying);
  EXPECT_EQ(arrived.at.state, sp.state);
  EXPECT_FALSE(arrived.reanchored);
  // Pushed 0.33 m aside: re-anchored at the state the pose counts as.
  const BodyPose pushed{sp.x, sp.y + 0.33, sp.z, sp.yaw};
  const auto moved = step(pushed);
  EXPECT_TRUE(moved.reanchored);
  EXPECT_TRUE(moved.replanned);
  EXPECT_EQ(moved.at.state, ex.state_of(pushed));
  EXPECT_NEAR(moved.at.y, sp.y + 0.3, 1e-12);  // 3.3 voxels on: the voxel 3 on holds it
}
