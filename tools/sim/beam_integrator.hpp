// The simulator's side of the one depth integrator
// (excov/runtime/depth_integrator.hpp, the paper's beam model, shared with
// a robot): the config's sensor model, the depth camera's rays (its
// distortion included) and its images and poses.
#pragma once

#include <cstdint>

#include "config.hpp"
#include "depth_camera.hpp"
#include "excov/runtime/depth_integrator.hpp"
#include "excov/runtime/voxel_map.hpp"

namespace excov::sim {

using excov::BeamModel;
using excov::log_odds_256;

// From the config's sensor_model section and depth range, and the noise
// the depth camera adds (the band must know it).
BeamModel beam_model(const gen::Config& c, const DepthNoise& noise = {});
// The map's clamping from the config's sensor_model.clamp.
VoxelMap::LogOddsLimits map_limits(const gen::Config& c);
// The config's camera as the integrator's pinhole intrinsics (its
// distortion, if any, left out: BeamIntegrator takes the camera's rays).
DepthIntrinsics depth_intrinsics(const gen::Config& c);

// The simulator's image and pose as the integrator reads them (no copy of
// the pixels: the frame points into `image`). kNoReturn is +inf and
// kTooClose is 0, the integrator's no-return and no-information pixels.
DepthFrame depth_frame(const DepthImage& image);
DepthPose depth_pose(const CameraPose& pose);

class BeamIntegrator {
 public:
  // Throws std::invalid_argument when the model is not one the integrator takes.
  BeamIntegrator(const gen::CameraModel& camera, BeamModel model);
  // Returns the number of voxels updated. threads: 1, or 2 to trace the two
  // halves of the image in parallel (the same map either way). Throws
  // std::invalid_argument for an image of another size.
  std::size_t integrate(VoxelMap& map, const DepthImage& image, const CameraPose& pose, unsigned threads = 1);
  // The same updates by the integrator's reference path (the baseline of
  // the tests and of bench_mapping).
  std::size_t integrate_reference(VoxelMap& map, const DepthImage& image, const CameraPose& pose);

 private:
  DepthIntegrator integrator_;
};

}  // namespace excov::sim
