// Integrates a depth image into the runtime's VoxelMap with the paper's
// beam-based inverse sensor model. Along each pixel's beam (exact voxel
// traversal): voxels the beam leaves at or before the measured depth ->
// free (log-odds += l_free); the voxel holding the return and those the beam
// enters less than band(z) behind it -> occupied (+= l_occ); the rest ->
// untouched. The band follows the depth noise: max(sigma, 3 sigma_noise(z)),
// so exact depth (the reference, sigma 0) marks only the return's voxel;
// with noise, the cells left less than 3 sigma_noise(z) before the return
// are untouched rather than free.
// (The paper's band reaches sigma in front of the return too; on cells
// larger than sigma that marks the free cell in front of every surface
// occupied, since the beam leaves it exactly at the return; a fixed band
// behind it marks the free cells beyond a convex edge a beam clips:
// docs/sim.md, "The sensor model".) A pixel without a return (kNoReturn)
// clears free space up to the range; a pixel too close to measure
// (kTooClose) tells nothing and is skipped. Every voxel is updated at most once per image
// (occupied wins over free), as a beam-per-pixel model would otherwise count
// the many beams through a near voxel many times.
#pragma once

#include <cstdint>
#include <vector>

#include "config.hpp"
#include "depth_camera.hpp"
#include "excov/runtime/voxel_map.hpp"

namespace excov::sim {

struct BeamModel {
  double sigma = 0;              // metres: the band's least depth behind a return
  std::int16_t l_occ = 217;      // log-odds * 256 of p_occupied = 0.7
  std::int16_t l_free = -104;    // log-odds * 256 of p_free = 0.4
  double max_range = 4.0;        // beams without a return clear up to here
  DepthNoise noise;              // the depth camera's noise (enabled or not)
  static constexpr double kNoiseSigmas = 3;  // a short return reaches back to its surface 99.7 % of the time

  // How far in front of a return at depth z (metres) the beam marks nothing:
  // 3 sigma_noise(z), 0 when the noise is off. A cell left that close to a
  // noisy return may hold the surface itself (the return came back long).
  [[nodiscard]] double front(double z) const { return noise.enabled ? kNoiseSigmas * noise.sigma(z) : 0; }
  // How far behind it the beam marks occupied: max(sigma, front(z)).
  [[nodiscard]] double band(double z) const {
    const double n = front(z);
    return n > sigma ? n : sigma;
  }

  // From the config's sensor_model section and depth range, and the noise
  // the depth camera adds (the band must know it).
  static BeamModel from_config(const gen::Config& c, const DepthNoise& noise = {});
};

// log-odds * 256 of probability p, rounded (the VoxelMap's unit).
std::int16_t log_odds_256(double p);
// The map's clamping from the config's sensor_model.clamp.
VoxelMap::LogOddsLimits map_limits(const gen::Config& c);

class BeamIntegrator {
 public:
  BeamIntegrator(const gen::CameraModel& camera, BeamModel model) : camera_(camera), model_(model) {}
  // Returns the number of voxels updated. threads: 1, or 2 to trace the two
  // halves of the image in parallel (the same map either way).
  std::size_t integrate(VoxelMap& map, const DepthImage& image, const CameraPose& pose, unsigned threads = 1);
  // The same updates, written as the model reads: one traversal per beam that
  // decides each cell's mark from its depth span. Kept as the baseline of the
  // test (maps must be identical) and of bench_mapping.
  std::size_t integrate_reference(VoxelMap& map, const DepthImage& image, const CameraPose& pose);

 private:
  const gen::CameraModel& camera_;
  BeamModel model_;
  std::vector<std::uint8_t> marks_, marks2_;  // per-image dedupe over the box around the camera (per thread)
  std::vector<std::uint32_t> touched_;  // cells marked in this image (reference path)
};

}  // namespace excov::sim
