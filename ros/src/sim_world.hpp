// The simulator's side of excov_ros_sim_bridge, behind plain structs: the
// bridge's ROS code compiles as C++17 and never includes a simulator
// header; sim_world.cpp (C++20) renders the two rooms with the simulator's
// depth camera and scores what was seen with its coverage metric.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace excov_ros {

struct SimPose {
  std::array<double, 3> body{};    // the lattice state's voxel centre, metres
  double yaw = 0;                  // the state's yaw, radians
  std::array<double, 3> camera{};  // the camera centre, metres
};

class SimWorld {
 public:
  // The procedural two rooms at the config's voxel size, the MAV at the
  // world's start with yaw 0; throws std::runtime_error naming a bad config.
  SimWorld(const std::string& config_path, int pixel_step);
  ~SimWorld();

  [[nodiscard]] int width() const;
  [[nodiscard]] int height() const;
  [[nodiscard]] std::array<double, 4> intrinsics() const;  // fx, fy, cx, cy
  // The world's box in metres: xmin ymin zmin xmax ymax zmax.
  [[nodiscard]] std::array<double, 6> volume_m() const;

  // The config's camera mount: translation in the body (metres) and roll,
  // pitch, yaw (degrees), as excov_ros::camera_to_body takes them.
  [[nodiscard]] std::array<double, 3> mount_xyz() const;
  [[nodiscard]] std::array<double, 3> mount_rpy_deg() const;

  [[nodiscard]] SimPose pose() const;
  // Renders from the MAV's state (32-bit metres, row-major, +inf no return,
  // 0 no information) and credits the coverage metric with what it sees.
  std::vector<float> render();
  // Moves the MAV to the lattice state that holds this position (its voxel)
  // and the table's yaw nearest this one; false when that voxel is occupied
  // in the truth or outside the world.
  bool move_to(double x, double y, double z, double yaw);

  [[nodiscard]] std::size_t faces_observed() const;
  [[nodiscard]] std::size_t faces_exposed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace excov_ros
