// The one near-plane rule. The generator, the depth camera and the coverage
// metric all take the camera's depth range from here, in voxel units, as
// exact decimal ratios (0.3 m / 0.1 m is 3, not 2.9999999999999996), so a
// voxel centre exactly on the near plane is decided the same way everywhere.
#pragma once

#include "config.hpp"

namespace excov::gen {

struct DepthRange {
  double near = 0;      // along the optical axis, voxel units
  double far = 0;       // along the optical axis, voxel units
  double coverage = 0;  // Euclidean, camera centre to voxel centre, voxel units

  // The camera measures a point at this depth (along the optical axis):
  // nearer than `near` it reports "too close", beyond `far` nothing.
  [[nodiscard]] bool measures(double depth) const { return depth >= near && depth <= far; }
  // A voxel centre at this depth is beyond the near plane: its faces may
  // count. Nearer voxels still hide what lies behind them.
  [[nodiscard]] bool beyond_near(double centre_depth) const { return centre_depth > near; }
  // A voxel centre at this squared distance from the camera centre is inside
  // the coverage range (squared, so that every user compares the same double).
  [[nodiscard]] bool in_coverage(double centre_distance2) const { return centre_distance2 < coverage * coverage; }
};

inline DepthRange depth_range_voxels(const Config& c) {
  return {decimal_ratio(c.camera.depth_near, c.voxel_size), decimal_ratio(c.camera.depth_far, c.voxel_size),
          decimal_ratio(c.camera.coverage_far, c.voxel_size)};
}

}  // namespace excov::gen
