// The node's excov side without ROS (explorer_bridge.hpp): the camera pose
// it builds from a body pose and the mount is the simulator's (and so the
// table generator's) for every yaw and a tilted, offset mount; the explorer
// refuses what it cannot use, naming it, and plans from a rendered frame;
// a distorted camera's rays are the inverse of its distortion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "beam_integrator.hpp"
#include "config.hpp"
#include "depth_camera.hpp"
#include "excov/runtime/depth_integrator.hpp"
#include "explorer_bridge.hpp"
#include "two_rooms_world.hpp"
#include "yaw_set.hpp"

namespace {

excov::gen::Config reference() { return excov::gen::load_config(EXCOV_SOURCE_DIR "/data/configs/reference.yaml"); }

std::array<double, 4> yaw_quaternion(double yaw) { return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}; }

void expect_camera_pose_is_the_simulators(const excov::gen::Config& c) {
  const auto ys = excov::gen::make_yaw_set(c.yaws);
  const excov::VoxelKey k{37, -5, 9};
  const auto mount = excov_ros::camera_to_body(c.camera_to_body.translation, c.camera_to_body.rotation_rpy_deg);
  for (std::size_t y = 0; y < ys.yaws.size(); ++y) {
    const double s = c.voxel_size, yaw = ys.yaws[y].angle_rad;
    const auto q = yaw_quaternion(yaw);
    EXPECT_NEAR(std::remainder(excov_ros::yaw_of(q) - yaw, 2 * M_PI), 0, 1e-12);
    const auto cam = excov_ros::compose(excov_ros::body_pose({(k.x + 0.5) * s, (k.y + 0.5) * s, (k.z + 0.5) * s}, q), mount);
    const auto sim = excov::sim::lattice_camera_pose(c, k, y);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(cam.t[a], sim.centre[a], 1e-9) << "yaw " << y << ", axis " << a;
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(cam.R[3 * a + b], sim.R_wc(a, b), 1e-9) << "yaw " << y;
    }
  }
}

// The reference camera with a distortion.
excov_ros::Settings distorted_camera(const std::string& model, std::vector<double> D) {
  excov_ros::Settings s;
  s.width = 640, s.height = 480, s.fx = 525, s.fy = 520, s.cx = 319.5, s.cy = 239.5;
  s.distortion_model = model;
  s.D = std::move(D);
  return s;
}

// The forward models, as ROS's camera_info documents them (OpenCV's): the
// pixel a normalised ray (x, y) lands on.
std::array<double, 2> distort(const excov_ros::Settings& s, double x, double y) {
  const auto& d = s.D;
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double k4 = d.size() == 8 ? d[5] : 0, k5 = d.size() == 8 ? d[6] : 0, k6 = d.size() == 8 ? d[7] : 0;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + k1 * r2 + k2 * r4 + k3 * r6) / (1 + k4 * r2 + k5 * r4 + k6 * r6);
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {s.fx * xd + s.cx, s.fy * yd + s.cy};
}

void expect_rays_land_on_their_pixels(const excov_ros::Settings& s) {
  std::vector<excov_ros::Ray> rays;
  std::string error;
  ASSERT_TRUE(excov_ros::camera_rays(s, &rays, &error)) << error;
  ASSERT_EQ(rays.size(), 640u * 480u);
  // A 14 x 13 grid of pixels, the image's corners and edges included.
  for (int j = 0; j <= 12; ++j)
    for (int i = 0; i <= 13; ++i) {
      const int u = i * 639 / 13, v = j * 479 / 12;
      const auto& r = rays[static_cast<std::size_t>(v) * 640 + u];
      const auto px = distort(s, r.x, r.y);
      EXPECT_NEAR(px[0], u, 1e-9) << s.distortion_model << " pixel " << u << ", " << v;
      EXPECT_NEAR(px[1], v, 1e-9) << s.distortion_model << " pixel " << u << ", " << v;
    }
}

}  // namespace

TEST(ExplorerBridge, UndistortedRaysLandOnTheirPixelCentresThroughTheForwardModel) {
  expect_rays_land_on_their_pixels(distorted_camera("plumb_bob", {-0.28, 0.07, 1e-4, -2e-4, 0}));
  expect_rays_land_on_their_pixels(distorted_camera("plumb_bob", {-0.28, 0.07, 1e-4, -2e-4, 0.01}));
  expect_rays_land_on_their_pixels(
      distorted_camera("rational_polynomial", {-0.28, 0.07, 1e-4, -2e-4, 0, 0.02, -0.01, 0.003}));
}

TEST(ExplorerBridge, ZeroDistortionGivesExactlyTheRuntimesPinholeRays) {
  const auto pinhole = excov::DepthIntegrator::pinhole({640, 480, 525, 520, 319.5, 239.5}, {});
  ASSERT_TRUE(pinhole) << pinhole.error().message;
  for (const auto& s : {distorted_camera("plumb_bob", {0, 0, 0, 0, 0}), distorted_camera("", {}),
                        distorted_camera("equidistant", {0, 0, 0, 0})}) {
    EXPECT_FALSE(excov_ros::distorted(s));
    std::vector<excov_ros::Ray> rays;
    std::string error;
    ASSERT_TRUE(excov_ros::camera_rays(s, &rays, &error)) << error;
    ASSERT_EQ(rays.size(), pinhole.value().rays().size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(rays[i].x, pinhole.value().rays()[i].x) << i;
      ASSERT_EQ(rays[i].y, pinhole.value().rays()[i].y) << i;
    }
  }
}

TEST(ExplorerBridge, AnUnknownDistortionModelOrAWrongDIsRefusedNamingIt) {
  std::vector<excov_ros::Ray> rays;
  std::string error;
  EXPECT_FALSE(excov_ros::camera_rays(distorted_camera("equidistant", {0.1, 0, 0, 0}), &rays, &error));
  EXPECT_NE(error.find("distortion model 'equidistant'"), std::string::npos) << error;
  EXPECT_FALSE(excov_ros::camera_rays(distorted_camera("plumb_bob", {-0.28, 0.07, 1e-4, -2e-4}), &rays, &error));
  EXPECT_NE(error.find("'plumb_bob' has 5 coefficients, D has 4"), std::string::npos) << error;

  const char* table = std::getenv("EXCOV_REFERENCE_TABLE");
  if (!table || !*table) GTEST_SKIP() << "EXCOV_REFERENCE_TABLE is not set";
  auto ex = excov_ros::Explorer::open(table, &error);
  ASSERT_NE(ex, nullptr) << error;
  auto s = distorted_camera("equidistant", {0.1, 0, 0, 0});
  s.volume_m = {0, 0, 0, 10, 4, 2};
  EXPECT_FALSE(ex->start(s, &error));
  EXPECT_NE(error.find("'equidistant'"), std::string::npos) << error;
  EXPECT_FALSE(ex->started());
  s = distorted_camera("plumb_bob", {-0.28, 0.07, 1e-4, -2e-4, 0});
  s.volume_m = {0, 0, 0, 10, 4, 2};
  EXPECT_TRUE(ex->start(s, &error)) << error;
}

TEST(ExplorerBridge, CameraPoseFromBodyAndMountIsTheSimulatorsForEveryYaw) {
  auto c = reference();
  expect_camera_pose_is_the_simulators(c);
  c.camera_to_body.translation = {0.12, -0.03, 0.05};
  c.camera_to_body.rotation_rpy_deg = {4, -15, 10};
  expect_camera_pose_is_the_simulators(c);
}

TEST(ExplorerBridge, ATableThatDoesNotVerifyIsRefusedNamingIt) {
  std::string error;
  EXPECT_EQ(excov_ros::Explorer::open("/nonexistent/table.excov", &error), nullptr);
  EXPECT_NE(error.find("/nonexistent/table.excov"), std::string::npos) << error;
}

TEST(ExplorerBridge, RefusesWhatItCannotUseAndPlansFromARenderedFrame) {
  const char* table = std::getenv("EXCOV_REFERENCE_TABLE");
  if (!table || !*table) GTEST_SKIP() << "EXCOV_REFERENCE_TABLE is not set";
  std::string error;
  auto ex = excov_ros::Explorer::open(table, &error);
  ASSERT_NE(ex, nullptr) << error;
  const auto c = reference();
  excov_ros::Settings s;
  s.volume_m = {0, 0, 0, 10, 4, 2};
  s.width = 320, s.height = 240, s.fx = s.fy = 262.5, s.cx = 159.5, s.cy = 119.5;
  EXPECT_FALSE(ex->start(s, &error));
  EXPECT_NE(error.find("640 x 480"), std::string::npos) << error;
  s.width = 640, s.height = 480, s.fx = s.fy = 525, s.cx = 319.5, s.cy = 239.5;
  s.volume_m = {0, 0, 0, 10, 4, 0.02};
  EXPECT_FALSE(ex->start(s, &error));
  EXPECT_NE(error.find("axis z"), std::string::npos) << error;
  s.volume_m = {0, 0, 0, 10, 4, 2};
  s.planner = "nope";
  EXPECT_FALSE(ex->start(s, &error));
  EXPECT_NE(error.find("'nope'"), std::string::npos) << error;
  EXPECT_FALSE(ex->started());
  s.planner = "coverage";
  ASSERT_TRUE(ex->start(s, &error)) << error;

  const auto w = excov::sim::make_two_rooms();
  const excov::sim::Clearance clearance(w);
  const excov::sim::DepthCamera camera(c, {}, 2);
  const auto img = camera.render(clearance, excov::sim::lattice_camera_pose(c, w.start, 0), 1);
  const double v = c.voxel_size;
  const std::array<double, 3> body{(w.start.x + 0.5) * v, (w.start.y + 0.5) * v, (w.start.z + 0.5) * v};
  const auto cam = excov_ros::compose(excov_ros::body_pose(body, yaw_quaternion(0)),
                                      excov_ros::camera_to_body(c.camera_to_body.translation, c.camera_to_body.rotation_rpy_deg));
  const excov_ros::Image im{img.width, img.height, excov_ros::Encoding::kFloat32Metres, img.depth.data(),
                            static_cast<std::size_t>(img.width) * 4};
  double ms = 0;
  const excov_ros::Image small{img.width / 2, img.height, excov_ros::Encoding::kFloat32Metres, img.depth.data(),
                               static_cast<std::size_t>(img.width) * 4};
  EXPECT_FALSE(ex->add_frame(small, cam, &ms, &error));
  EXPECT_EQ(ex->frames(), 0u);
  ASSERT_TRUE(ex->add_frame(im, cam, &ms, &error)) << error;
  EXPECT_EQ(ex->frames(), 1u);
  EXPECT_FALSE(ex->occupied().empty());

  excov_ros::Plan plan;
  EXPECT_FALSE(ex->plan(std::nan(""), body[1], body[2], 0, &plan, &error));
  ASSERT_TRUE(ex->plan(body[0], body[1], body[2], 0, &plan, &error)) << error;
  EXPECT_EQ(plan.status, excov_ros::Status::kFlying);
  ASSERT_TRUE(plan.has_setpoint);
  ASSERT_GE(plan.path.size(), 2u);
  EXPECT_NEAR(plan.at.x, body[0], 1e-9);
  EXPECT_DOUBLE_EQ(plan.path[0].t_s, 0);
  EXPECT_GT(plan.path[1].t_s, 0);
  EXPECT_DOUBLE_EQ(plan.setpoint.x, plan.path[1].x);
}
