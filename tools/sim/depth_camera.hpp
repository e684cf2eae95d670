// The simulated depth camera: exact ray traversal (Amanatides-Woo) of the
// ground-truth grid for every pixel, with the config's intrinsics (and
// distortion) and depth range, optional Kinect-like noise, rows split over
// threads. Depth is along the optical axis, metres. Two kinds of pixel carry
// no depth, as on a real RGB-D camera, but mean different things:
//   kNoReturn (+infinity): nothing within the range: free space up to it;
//   kTooClose (0): something nearer than the near limit: no information.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "camera_model.hpp"
#include "clearance.hpp"
#include "config.hpp"
#include "depth_range.hpp"
#include "world_grid.hpp"

namespace excov::sim {

struct CameraPose {
  Eigen::Vector3d centre;  // metres, world frame
  Eigen::Matrix3d R_wc;    // columns: camera x (right), y (down), z (forward)
};

// Camera pose of the MAV at lattice voxel `position` with the yaw set's yaw k.
CameraPose lattice_camera_pose(const gen::Config& c, VoxelKey position, std::size_t yaw_index);

// The camera centre in voxel units, rounded to a multiple of 2^-20 voxel.
// A lattice pose went through a multiplication by the voxel size; the
// rounding gives its exact voxel-unit centre back (1.5 + 100, not
// 101.49999999999999), so the depth camera and the metric decide a voxel on
// the near plane as the tables do. Any other pose moves by < 1e-6 voxel.
Eigen::Vector3d camera_centre_voxels(const CameraPose& pose, double voxel_size);

struct DepthNoise {
  bool enabled = false;
  // sigma(z) = a + b (z - c)^2 metres (Nguyen et al. 2012 for a Kinect).
  double a = 0.0012, b = 0.0019, c = 0.4;
  std::uint32_t seed = 1;
  // The standard deviation at depth z (metres), whether enabled or not.
  [[nodiscard]] double sigma(double z) const { return a + b * (z - c) * (z - c); }
};

inline constexpr float kNoReturn = __builtin_inff();
inline constexpr float kTooClose = 0.f;

struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth;  // row-major
  [[nodiscard]] float at(int u, int v) const { return depth[static_cast<std::size_t>(v) * width + u]; }
};

class DepthCamera {
 public:
  // pixel_step k >= 1: measure only the pixels whose row and column are
  // multiples of k; the others are kTooClose (no information), so the beam
  // integrator skips them. A k x k coarser depth camera with the same field
  // of view, k^2 times cheaper to render and integrate; the coverage metric
  // renders on its own and does not see it.
  DepthCamera(const gen::Config& c, DepthNoise noise = {}, int pixel_step = 1);
  // One image of the world (its Clearance: build it once per world; the
  // WorldGrid overload builds one per call).
  [[nodiscard]] DepthImage render(const Clearance& w, const CameraPose& pose, unsigned threads = 2,
                                  std::uint32_t frame = 0) const;
  [[nodiscard]] DepthImage render(const WorldGrid& w, const CameraPose& pose, unsigned threads = 2,
                                  std::uint32_t frame = 0) const;
  [[nodiscard]] const gen::CameraModel& model() const { return model_; }
  // The depth range in voxel units (the one near-plane rule, gen::DepthRange).
  [[nodiscard]] const gen::DepthRange& range() const { return range_; }
  [[nodiscard]] int pixel_step() const { return step_; }

 private:
  gen::CameraModel model_;
  gen::DepthRange range_;
  double far_m_;  // metres, for the noisy depth
  DepthNoise noise_;
  int step_;
};

// Depth of the first occupied voxel along a ray, or 0 when there is none
// within max_depth, all in voxel units: the direction's camera-frame z
// component is 1 so the ray parameter is depth. The camera's own voxel never
// blocks; only a voxel whose interior the ray enters does.
double trace_depth_voxels(const Clearance& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_depth);
// The same answer, bit for bit, cell by cell (the reference; also the path
// for a camera outside the grid).
double trace_depth_voxels_stepwise(const WorldGrid& w, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                   double max_depth);

}  // namespace excov::sim
