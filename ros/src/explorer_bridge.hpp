// The excov side of the ROS node, behind plain structs: the node's ROS code
// compiles as C++17 (Debian 12's ROS 1 message headers do not compile as
// C++20) and never includes an excov header; explorer_bridge.cpp, C++20,
// holds the OnboardExplorer and converts. A ROS 2 port keeps this file and
// explorer_bridge.cpp and replaces excov_ros_node.cpp.
//
// Frames: the world is the map's (REP 103, z up), the body x forward, z up;
// the camera is OpenCV's optical frame (x right, y down, z forward), mounted
// by camera_to_body on a body whose camera looks along +x when the mount's
// rotation is zero (as data/configs/*.yaml and the table generator).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace excov_ros {

// A rigid transform: translation (metres) and rotation, row-major.
struct Transform {
  std::array<double, 3> t{};
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

// The camera in the body: translation in the body frame and roll, pitch,
// yaw (degrees, applied as Rz(yaw) Ry(pitch) Rx(roll), as the configs) of
// the optical frame looking along body +x.
Transform camera_to_body(const std::array<double, 3>& xyz, const std::array<double, 3>& rpy_deg);
// The body's pose from a position and a unit quaternion (x, y, z, w).
Transform body_pose(const std::array<double, 3>& position, const std::array<double, 4>& xyzw);
// a then b (a maps b's frame into a's parent).
Transform compose(const Transform& a, const Transform& b);
// Yaw about z of a quaternion (x, y, z, w), radians.
double yaw_of(const std::array<double, 4>& xyzw);

struct Settings {
  std::string planner = "coverage";
  std::array<double, 6> volume_m{};  // xmin ymin zmin xmax ymax zmax, metres
  int width = 0, height = 0;         // the depth camera's intrinsics (camera_info)
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // camera_info's distortion_model and D. D empty or all zero: a rectified
  // pinhole camera, whatever the model.
  std::string distortion_model;
  std::vector<double> D;
  // The beam model (defaults: the reference config's sensor model); a
  // max_range of 0 takes the table's far depth.
  double p_occupied = 0.7, p_free = 0.4, clamp_min = 0.1192, clamp_max = 0.971, max_range = 0;
  unsigned seed = 1;
};

// Normalised camera coordinates (x/z, y/z) of a pixel's ray.
struct Ray {
  double x = 0, y = 0;
};

// Whether D has a non-zero coefficient (the camera is not a rectified pinhole).
bool distorted(const Settings& s);
// The undistorted ray through each pixel centre, row-major: for a D of
// zeros the pinhole rays ((u - cx) / fx, (v - cy) / fy), as the runtime's
// DepthIntegrator::pinhole; for plumb_bob (D: k1 k2 p1 p2 k3) and
// rational_polynomial (k1 k2 p1 p2 k3 k4 k5 k6) the distortion inverted at
// each pixel centre by fixed-point iteration, as OpenCV's undistortPoints
// but to convergence. False and `error` for another model with a non-zero
// D (naming it), a D of another length, or a pixel whose ray the
// distortion does not map back onto it (not invertible there).
bool camera_rays(const Settings& s, std::vector<Ray>* rays, std::string* error);

enum class Encoding { kFloat32Metres, kUint16Millimetres };

struct Image {
  int width = 0, height = 0;
  Encoding encoding = Encoding::kFloat32Metres;
  const void* data = nullptr;
  std::size_t step_bytes = 0;
};

struct Setpoint {
  double x = 0, y = 0, z = 0, yaw = 0;
  double t_s = 0;  // seconds from the state the path starts at
};

enum class Status { kFlying, kWaiting, kDone };

struct Plan {
  Status status = Status::kDone;
  Setpoint at;                 // the state the MAV counts as
  std::vector<Setpoint> path;  // from `at` along the planned moves
  bool has_setpoint = false;
  Setpoint setpoint;           // the next state, when has_setpoint
  bool replanned = false, reanchored = false;
  double plan_ms = 0;
  std::string stop;            // why the planner stopped, when done
};

struct Voxel {
  double x, y, z;  // centre, metres
};

// What the map holds inside the flight volume, for markers: the occupied
// voxels' centres, and the centres of their faces toward a voxel that is
// not occupied, split by whether a scan has observed them at a good angle
// (the faces the coverage planner counts).
struct MapView {
  std::vector<Voxel> occupied, faces_observed, faces_unobserved;
};
// The last replan's, for markers (empty when the planner records none): the
// candidate goals goal selection evaluated (frontier states) and the
// states the coverage path sampled. Positions are the states' voxel centres.
struct ReplanView {
  std::vector<Voxel> candidates, samples;
};

class Explorer {
 public:
  // Opens and verifies the table; null and `error` set when it does not verify.
  static std::unique_ptr<Explorer> open(const std::string& table_path, std::string* error);
  ~Explorer();

  [[nodiscard]] int image_width() const;
  [[nodiscard]] int image_height() const;
  [[nodiscard]] double voxel_size_m() const;

  // Makes the OnboardExplorer; false and `error` for what it refuses (a
  // planner not in the registry, a camera of another size, a distortion
  // camera_rays refuses, an empty volume). A distorted camera's frames are
  // integrated along camera_rays.
  bool start(const Settings& s, std::string* error);
  [[nodiscard]] bool started() const;

  // One depth image from the camera's pose in the world; false and `error`
  // when it is refused (nothing written).
  bool add_frame(const Image& image, const Transform& camera_in_world, double* ms, std::string* error);
  bool plan(double x, double y, double z, double yaw, Plan* out, std::string* error);

  // The occupied voxels of the map inside the flight volume.
  [[nodiscard]] std::vector<Voxel> occupied() const;
  [[nodiscard]] MapView map_view() const;
  [[nodiscard]] ReplanView replan_view() const;
  [[nodiscard]] std::size_t frames() const;

 private:
  struct Impl;
  explicit Explorer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace excov_ros
